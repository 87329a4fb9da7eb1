"""Bad input raises: ParseError with the CLI's one-line message for a bad file, ValueError
naming the argument for arrays of the wrong shape or dtype, OptionsError (a ValueError) for a
bad option, MeshError (a ValueError) for a bad mesh."""

import numpy as np
import pytest

import hexflow
from conftest import run_cli


def cube():
    p = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
                  [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], dtype=np.float64)
    return p, np.arange(8, dtype=np.int32).reshape(1, 8)


def cli_error(*args):
    p = run_cli(*args, check=False)
    assert p.returncode == 2
    line = p.stderr.strip().splitlines()[-1]
    assert line.startswith("hexflow: ")
    return line[len("hexflow: "):]


@pytest.mark.parametrize("text", [
    "# vtk DataFile Version 4.2\nbad\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 2 double\n0 0 0\n",
    "# vtk DataFile Version 4.2\nbad\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 double\n"
    "0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1\nCELLS 1 9\n8 0 1 2 3 4 5 6 x\n",
    "not a mesh at all\n",
])
def test_a_bad_file_raises_parse_error_with_the_cli_message(tmp_path, text):
    path = tmp_path / "bad.vtk"
    path.write_text(text)
    with pytest.raises(hexflow.ParseError) as e:
        hexflow.read(path)
    assert str(e.value) == cli_error("quality", path)
    assert e.value.file == str(path)
    assert isinstance(e.value, hexflow.Error)


def test_a_missing_file_raises_io_error_with_the_cli_message(tmp_path):
    path = tmp_path / "missing.vtk"
    with pytest.raises(hexflow.IoError) as e:
        hexflow.read(path)
    assert str(e.value) == cli_error("quality", path)
    assert isinstance(e.value, OSError)


def test_a_mesh_error_in_a_file_has_the_cli_message(tmp_path):
    path = tmp_path / "repeated.vtk"
    path.write_text("# vtk DataFile Version 4.2\nr\nASCII\nDATASET UNSTRUCTURED_GRID\n"
                    "POINTS 8 double\n0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1\n"
                    "CELLS 1 9\n8 0 1 2 3 4 5 6 6\nCELL_TYPES 1\n12\n")
    with pytest.raises(hexflow.MeshError) as e:
        hexflow.read(path)
    assert str(e.value) == cli_error("quality", path)
    assert "appears twice" in str(e.value)


@pytest.mark.parametrize("points,message", [
    (np.zeros((8, 2)), "points: expected an array of shape (n, 3), got shape (8, 2)"),
    (np.zeros(24), "points: expected an array of shape (n, 3), got shape (24,)"),
    (np.zeros((8, 3), dtype=complex), "points: expected real coordinates (float64), got dtype complex128"),
    (np.array([["a"] * 3] * 8), "points: expected real coordinates (float64), got dtype <U1"),
])
def test_points_of_the_wrong_shape_or_dtype_raise_value_error_naming_points(points, message):
    _, cells = cube()
    for f in (hexflow.quality, hexflow.improve, hexflow.compare, hexflow.validate):
        with pytest.raises(ValueError) as e:
            f(points, cells)
        assert str(e.value) == message


@pytest.mark.parametrize("cells,message", [
    (np.zeros((1, 6), dtype=np.int32),
     "cells: expected an array of shape (n, 8) (hexahedra) or (n, 4) (quads), got shape (1, 6)"),
    (np.arange(8.0).reshape(1, 8), "cells: expected integer vertex ids, got dtype float64"),
    (np.arange(8).reshape(1, 2, 4),
     "cells: expected an array of shape (n, 8) (hexahedra) or (n, 4) (quads), got shape (1, 2, 4)"),
])
def test_cells_of_the_wrong_shape_or_dtype_raise_value_error_naming_cells(cells, message):
    points, _ = cube()
    for f in (hexflow.quality, hexflow.improve, hexflow.validate):
        with pytest.raises(ValueError) as e:
            f(points, cells)
        assert str(e.value) == message
    with pytest.raises(ValueError, match="^cells: "):
        hexflow.write("/tmp/never-written.vtk", points, cells)


@pytest.mark.parametrize("dtype", [np.int32, np.int64, np.uint16])
def test_a_vertex_id_out_of_range_raises_mesh_error_naming_the_hex(dtype):
    points, cells = cube()
    cells = cells.astype(dtype)
    cells[0, 5] = 8
    with pytest.raises(hexflow.MeshError) as e:
        hexflow.quality(points, cells)
    assert str(e.value) == "cells: hex 0: vertex index 8 out of range (8 vertices)"
    assert isinstance(e.value, ValueError)


def test_a_non_finite_coordinate_and_no_cells_raise_mesh_error():
    points, cells = cube()
    points[3, 1] = np.nan
    with pytest.raises(hexflow.MeshError, match="^points: vertex 3 has a non-finite coordinate$"):
        hexflow.quality(points, cells)
    with pytest.raises(hexflow.MeshError, match="^cells: no hexes$"):
        hexflow.quality(cube()[0], np.zeros((0, 8), dtype=np.int32))


def test_duplicate_and_repeated_vertex_cells_raise_mesh_error_in_improve_and_validate():
    points, cells = cube()
    twice = np.vstack([cells, cells])
    for f in (hexflow.improve, hexflow.validate):
        with pytest.raises(hexflow.MeshError, match="hex 1 duplicates hex 0"):
            f(points, twice)
    repeated = cells.copy()
    repeated[0, 7] = 0
    with pytest.raises(hexflow.MeshError, match="hex 0: vertex 0 appears twice"):
        hexflow.improve(points, repeated)


@pytest.mark.parametrize("kwargs,message", [
    ({"free_bondary": True}, "unknown option 'free_bondary'"),
    ({"free_boundary": "yes"}, "free_boundary: expected True or False, got 'yes'"),
    ({"normal_steps": 2.5}, "normal_steps: expected an integer, got 2.5"),
    ({"dt": "fast"}, "dt: expected a number, got 'fast'"),
    ({"mode": "best"}, "best"),
])
def test_a_bad_option_raises_options_error_a_value_error(kwargs, message):
    points, cells = cube()
    with pytest.raises(hexflow.OptionsError) as e:
        hexflow.improve(points, cells, **kwargs)
    assert message in str(e.value)
    assert isinstance(e.value, ValueError)
    assert "\n" not in str(e.value)


def test_an_invalid_option_value_has_the_cli_message(data):
    points, cells = cube()
    with pytest.raises(hexflow.OptionsError) as e:
        hexflow.improve(points, cells, tangent_steps=-3)
    # the CLI names its option, Python its keyword: the same message otherwise
    assert str(e.value) == "tangent_steps must be >= 0, got -3"
    assert cli_error("improve", data / "single_hex.vtk", "/tmp/x.vtu",
                     "--tangent-steps=-3") == "--tangent-steps must be >= 0, got -3"

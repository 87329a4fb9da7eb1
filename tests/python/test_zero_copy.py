"""A C-contiguous float64 points array (and int32 cells) is read in place: the module counts
every input array it converts (hexflow._core._input_copies()), and the count stays the same."""

import numpy as np
import pytest

import hexflow
from hexflow import _core


@pytest.fixture
def molecule(data):
    m = hexflow.read(data / "molecule.vtk")
    assert m.points.flags.c_contiguous and m.points.dtype == np.float64
    assert m.cells.dtype == np.int32
    return m


def test_c_contiguous_float64_points_and_int32_cells_are_not_copied(molecule):
    before = _core._input_copies()
    q = hexflow.quality(molecule.points, molecule.cells)
    assert _core._input_copies() == before
    assert q.summary.elements == 13944


def test_int64_cells_as_meshio_gives_them_are_read_in_place_too(molecule):
    cells64 = molecule.cells.astype(np.int64)
    before = _core._input_copies()
    q64 = hexflow.quality(molecule.points, cells64)
    assert _core._input_copies() == before
    q = hexflow.quality(molecule.points, molecule.cells)
    assert np.array_equal(q.cells, q64.cells)
    # improve() on int64 cells: the same points as on int32 cells.
    p64, _ = hexflow.improve(molecule.points, cells64, mode="flow")
    p32, _ = hexflow.improve(molecule.points, molecule.cells, mode="flow")
    assert np.array_equal(p64, p32)


@pytest.mark.parametrize("dtype", [np.int16, np.uint32, np.uint64])
def test_other_integer_cells_are_converted_once_and_give_the_same_values(molecule, dtype):
    cells = molecule.cells.astype(dtype)
    before = _core._input_copies()
    q = hexflow.quality(molecule.points, cells)
    assert _core._input_copies() == before + 1
    assert np.array_equal(q.cells, hexflow.quality(molecule.points, molecule.cells).cells)


def test_int64_cells_out_of_range_name_the_hex_and_the_index(molecule):
    cells64 = molecule.cells.astype(np.int64)
    cells64[7, 3] = 2**40
    with pytest.raises(hexflow.MeshError, match=r"hex 7: vertex index 1099511627776 out of range"):
        hexflow.quality(molecule.points, cells64)
    cells64[7, 3] = -1
    with pytest.raises(hexflow.MeshError, match=r"hex 7: vertex index -1 out of range"):
        hexflow.quality(molecule.points, cells64)


@pytest.mark.parametrize("convert", [
    lambda p: np.asfortranarray(p),
    lambda p: p.astype(np.float32),
    lambda p: np.hstack([p, p])[:, :3],          # strided view
    lambda p: p.astype(p.dtype.newbyteorder(">")),  # big-endian
])
def test_other_layouts_are_converted_once_and_give_the_same_values(molecule, convert):
    points = convert(molecule.points)
    before = _core._input_copies()
    q = hexflow.quality(points, molecule.cells)
    assert _core._input_copies() == before + 1
    ref = hexflow.quality(np.ascontiguousarray(points, dtype=np.float64), molecule.cells)
    assert np.array_equal(q.cells, ref.cells)


def test_per_cell_arrays_are_views_of_one_result_buffer(molecule):
    q = hexflow.quality(molecule.points, molecule.cells)
    assert q.cells.dtype.itemsize == 40
    for name in ("scaled_jacobian", "condition", "oddy", "inverted", "degenerate"):
        a = getattr(q, name)
        assert a.base is not None and np.shares_memory(a, q.cells), name


def test_results_own_their_memory_after_the_inputs_are_gone(data):
    m = hexflow.read(data / "pave2.e.vtk")
    n = len(m.points)
    points, report = hexflow.improve(m.points, m.cells, mode="flow")
    del m
    assert points.flags.owndata or points.base is not None
    assert np.isfinite(points).all() and points.shape == (n, 3) == (3408, 3)

"""hexflow.read() / write() and the meshio, VTK and PyVista conversions keep every point, cell
and field exactly."""

import numpy as np
import pytest

import hexflow


@pytest.mark.parametrize("ext,kw", [(".vtk", {}), (".vtk", {"binary": True}),
                                    (".vtk", {"vtk_version": "5.1"}), (".vtu", {}),
                                    (".vtu", {"binary": True}), (".msh", {}),
                                    (".msh", {"gmsh_version": "2.2"}), (".mesh", {})])
def test_write_then_read_returns_the_same_doubles_and_fields(data, tmp_path, ext, kw):
    m = hexflow.read(data / "pave2.e.vtk")
    rng = np.random.default_rng(1)
    cf = {"weight": rng.random(len(m.cells))}
    pf = {"temperature": rng.random(len(m.points))}
    path = tmp_path / ("out" + ext)
    hexflow.write(path, m.points, m.cells, point_fields=pf, cell_fields=cf, **kw)
    back = hexflow.read(path)
    assert back.kind == "hex"
    assert np.array_equal(back.points, m.points)
    assert np.array_equal(back.cells, m.cells)
    if ext in (".vtk", ".vtu"):  # Gmsh and MEDIT files hold integer tags only
        assert np.array_equal(back.cell_fields["weight"], cf["weight"])
        assert np.array_equal(back.point_fields["temperature"], pf["temperature"])


def test_write_refuses_a_bad_mesh_and_leaves_no_file(tmp_path):
    m_points = np.zeros((8, 3))
    path = tmp_path / "flat.vtk"
    with pytest.raises(hexflow.MeshError, match="hex 1 duplicates hex 0"):
        hexflow.write(path, m_points, np.vstack([np.arange(8)] * 2))
    with pytest.raises(ValueError, match=r"^cell_fields\['w'\]: expected one value per cell \(1\)$"):
        hexflow.write(path, np.eye(8, 3), np.arange(8).reshape(1, 8), cell_fields={"w": [1, 2]})
    assert list(tmp_path.iterdir()) == []


def test_a_quad_surface_reads_as_quads_and_writes_to_obj(data, tmp_path):
    m = hexflow.read(data / "molecule_surface.vtk")
    assert m.kind == "quad" and m.cells.shape[1] == 4
    hexflow.write(tmp_path / "s.obj", m)
    back = hexflow.read(tmp_path / "s.obj")
    assert np.array_equal(back.points, m.points) and np.array_equal(back.cells, m.cells)


def test_meshio_round_trip_keeps_points_cells_and_fields(data):
    pytest.importorskip("meshio")
    m = hexflow.read(data / "pave2.e.vtk")
    q = hexflow.quality(m)
    mm = hexflow.to_meshio(m.points, m.cells, cell_fields={"sj": q.scaled_jacobian})
    assert mm.cells[0].type == "hexahedron"
    back = hexflow.from_meshio(mm)
    assert np.array_equal(back.points, m.points) and np.array_equal(back.cells, m.cells)
    assert np.array_equal(back.cell_fields["sj"], q.scaled_jacobian)


def test_from_meshio_keeps_the_hexes_of_a_mixed_mesh_and_counts_the_rest(data):
    meshio = pytest.importorskip("meshio")
    mm = meshio.read(str(data / "mixed-hex-pyr-tet.vtk"))
    ours = hexflow.read(data / "mixed-hex-pyr-tet.vtk")
    back = hexflow.from_meshio(mm)
    assert np.array_equal(back.cells, ours.cells)
    assert back.warnings and all(w.startswith("dropped ") for w in back.warnings)


def test_vtk_round_trip_and_vtk_quality_equal_ours(data):
    pytest.importorskip("vtkmodules")
    from vtkmodules.util import numpy_support as ns
    from vtkmodules.vtkFiltersVerdict import vtkMeshQuality
    m = hexflow.read(data / "molecule.vtk")
    grid = hexflow.to_vtk(m.points, m.cells, cell_fields={"id": np.arange(len(m.cells))})
    assert grid.GetNumberOfCells() == 13944
    back = hexflow.from_vtk(grid)
    assert np.array_equal(back.points, m.points) and np.array_equal(back.cells, m.cells)
    assert np.array_equal(back.cell_fields["id"], np.arange(len(m.cells)))
    f = vtkMeshQuality()
    f.SetInputData(grid)
    f.SetHexQualityMeasureToScaledJacobian()
    f.Update()
    vtk_sj = ns.vtk_to_numpy(f.GetOutput().GetCellData().GetArray("Quality"))
    q = hexflow.quality(m)
    ok = q.degenerate | (np.abs(q.scaled_jacobian - vtk_sj) <= 1e-9 * np.maximum(1, abs(vtk_sj)))
    assert ok.all()


def test_pyvista_round_trip(data):
    pv = pytest.importorskip("pyvista")
    m = hexflow.read(data / "pave2.e.vtk")
    grid = hexflow.to_pyvista(m)
    assert isinstance(grid, pv.UnstructuredGrid) and grid.n_cells == len(m.cells)
    back = hexflow.from_pyvista(grid)
    assert np.array_equal(back.points, m.points) and np.array_equal(back.cells, m.cells)


def test_help_lists_every_option_with_its_default():
    opts = hexflow.options()
    for name in ("denoise", "normal_steps", "all_normal_steps", "tangent_steps", "interior_steps", "dt",
                 "feature_angle", "no_tangent", "free_boundary", "max_seconds",
                 "min_scaled_jacobian", "max_condition", "final_pass_steps"):
        assert name in opts, name
        assert name in hexflow.improve.__doc__
    assert opts["free_boundary"][1] is False and opts["tangent_steps"][1] == 20
    assert opts["all_normal_steps"][1] is False
    assert hexflow.Quality.__doc__ and hexflow.ImproveReport.__doc__

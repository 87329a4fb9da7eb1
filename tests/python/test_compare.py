"""hexflow.compare(): the four modes' points and table rows equal the CLI's bit for bit."""

import json

import numpy as np

import hexflow
from conftest import run_cli

MESH = "pave2.e.vtk"  # 2,704 hexes, 4 inverted, 1 degenerate (Mesquite tangled mesh)


def test_compare_rows_equal_the_cli_meshes_and_table_json(data, tmp_path):
    # The arrays carry no point field `fixed`, which the CLI would honour: the CLI runs on the
    # same points and hexes without fields.
    (tmp_path / "in").mkdir()
    plain = tmp_path / "in" / MESH
    hexflow.write(plain, hexflow.read(data / MESH), fields=False)
    # Boundary held, which makes the four modes' runs shorter; the rows are compared all the same.
    run_cli("compare", plain, "--out", tmp_path, "--quiet", "--fixed-boundary")
    table = json.loads((tmp_path / "table.json").read_text())
    mesh = hexflow.read(data / MESH)
    comparison = hexflow.compare(mesh.points, mesh.cells, fixed_boundary=True)
    assert [r.mode for r in comparison] == ["original", "optimize", "flow", "combined"]
    for row in comparison:
        cli = hexflow.read(tmp_path / "pave2.e-{}.vtu".format(row.mode))
        assert np.array_equal(row.points, cli.points), row.mode
        assert np.array_equal(row.cells["scaled_jacobian"], cli.cell_fields["scaled_jacobian"])
        want = dict(table["modes"][row.mode])
        got = row.to_dict()
        for d in (want, got):
            d.pop("seconds")
            d.pop("mesh", None)
            for s in d.get("stages", []):
                s.pop("seconds")
        assert got == want, row.mode
        # The row's own attributes: the ten worst elements, the worst first and equal to the
        # summary's worst; the boundary's distance to its surface for the modes that ran.
        assert len(row.worst_elements) == 10, row.mode
        assert row.worst_elements[0]["scaled_jacobian"] == row.quality.scaled_jacobian.worst
        sjs = [e["scaled_jacobian"] for e in row.worst_elements]
        assert sjs == sorted(sjs), row.mode
        if row.mode == "original":
            assert row.max_surface_distance_diagonal is None
        else:
            assert row.boundary_vertices_off_surface >= 0
            assert 0 <= row.max_surface_distance_diagonal < 1
    assert comparison["combined"].quality.inverted == 0
    shared = set(comparison.options) & set(table["options"])
    assert len(shared) >= 10
    assert all(comparison.options[k] == table["options"][k] for k in shared)
    lines = comparison.table().splitlines()
    assert len(lines) == 6 and lines[2].startswith("| arrays | original | 2704 | 4 |")


def test_quad_surface_improve_equals_the_cli(data, tmp_path):
    out = tmp_path / "out.vtk"
    run_cli("improve", data / "molecule_surface.vtk", out, "--quiet", "--binary")
    mesh = hexflow.read(data / "molecule_surface.vtk")
    points, report = hexflow.improve(mesh.points, mesh.cells)
    assert report.element == "quad"
    assert np.array_equal(points, hexflow.read(out).points)

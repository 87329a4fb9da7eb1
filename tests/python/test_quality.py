"""hexflow.quality(): the CLI's numbers bit for bit, and VTK's vtkMeshQuality values on
data/verdict-reference (columns read by header name)."""

import csv

import numpy as np
import pytest

import hexflow
from conftest import cli_json, run_cli


def summary_of_cli(path):
    j = cli_json("quality", path, "--format", "json")
    for key in ("mesh", "vertices", "warnings", "timing"):
        j.pop(key, None)
    return j


@pytest.mark.parametrize("name", ["molecule.vtk", "pave2.e.vtk", "molecule_surface.vtk",
                                  "tangled_quad.vtk"])
def test_summary_equals_cli_json_in_all_17_digits(data, name):
    mesh = hexflow.read(data / name)
    q = hexflow.quality(mesh.points, mesh.cells)
    assert q.summary.to_dict() == summary_of_cli(data / name)


def test_per_cell_values_equal_the_cli_cells_output_bit_for_bit(data, tmp_path):
    out = tmp_path / "cells.vtu"
    run_cli("quality", data / "molecule.vtk", "--cells", out)
    cli = hexflow.read(out)
    mesh = hexflow.read(data / "molecule.vtk")
    q = hexflow.quality(mesh.points, mesh.cells)
    assert len(q) == 13944
    for name in ("scaled_jacobian", "condition", "oddy"):
        assert np.array_equal(getattr(q, name), cli.cell_fields[name]), name
    assert np.array_equal(q.inverted, cli.cell_fields["inverted"] == 1)
    assert np.array_equal(q.degenerate, cli.cell_fields["degenerate"] == 1)
    assert int(q.inverted.sum()) == q.summary.inverted == 89


def test_meshio_arrays_print_the_cli_table_numbers(data):
    meshio = pytest.importorskip("meshio")
    m = meshio.read(str(data / "molecule.vtk"))
    q = hexflow.quality(m.points, m.cells_dict["hexahedron"])
    cli = run_cli("quality", data / "molecule.vtk").stdout.splitlines()
    ours = str(q).splitlines()
    assert len(ours) == len(cli) == 5
    assert ours[0] == cli[0]
    for a, b in zip(ours[1:], cli[1:]):  # the same numbers; the name column differs
        assert a[28:] == b[28:]


def reference_rows(path, corners):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    pts = np.array([[[float(r["{}{}".format(c, k)]) for c in "xyz"] for k in range(corners)]
                    for r in rows])
    want = {m: np.array([float(r[m]) for r in rows])
            for m in ("scaled_jacobian", "condition", "oddy")}
    return pts, want


def agrees(ours, vtk, degenerate):
    """Within 1e-9 relative (1e-12 absolute near zero); VTK's 1e30 (or 1e30/3) matched exactly
    or by an element flagged degenerate."""
    big = np.abs(vtk) >= 1e29
    ok_big = degenerate | (np.abs(ours - vtk) <= 1e-9 * np.abs(vtk))
    err = np.abs(ours - vtk)
    ok = (err <= 1e-9 * np.abs(vtk)) | (err <= 1e-12)
    return np.where(big, ok_big, ok)


@pytest.mark.parametrize("kind,corners", [("hex", 8), ("quad", 4)])
def test_metrics_equal_vtk_on_all_1000_reference_elements_within_1e9(data, kind, corners):
    pts, want = reference_rows(data / "verdict-reference" / (kind + ".csv"), corners)
    assert len(pts) == 1000
    cells = np.arange(1000 * corners, dtype=np.int64).reshape(1000, corners)
    # VTK computed either on the double coordinates or on them rounded to float32 (vtkPoints'
    # default): every row of the file must agree under one of the two readings.
    results = []
    for p in (pts, pts.astype(np.float32).astype(np.float64)):
        q = hexflow.quality(p.reshape(-1, 3), cells)
        ok = np.ones(1000, bool)
        for m in want:
            ok &= agrees(getattr(q, m), want[m], q.degenerate)
        results.append(int(ok.sum()))
    assert max(results) == 1000, results

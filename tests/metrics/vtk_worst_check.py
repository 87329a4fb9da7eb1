"""Checks `hexflow quality MESH --worst N --format json` against VTK: vtkMeshQuality's per-cell
hex scaled Jacobian (python3-vtk9, the Verdict inside ParaView), sorted by value then cell id, must
give the same N ids in the same order, and the same values to 1e-12. Exit 1 on a mismatch.
Run with /usr/bin/python3:  vtk_worst_check.py HEXFLOW MESH N
"""
import json
import subprocess
import sys

import vtk
from vtk.util.numpy_support import vtk_to_numpy


def main():
    exe, mesh, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
    r = vtk.vtkUnstructuredGridReader()
    r.SetFileName(mesh)
    r.Update()
    q = vtk.vtkMeshQuality()
    q.SetInputConnection(r.GetOutputPort())
    q.SetHexQualityMeasureToScaledJacobian()
    q.Update()
    sj = vtk_to_numpy(q.GetOutput().GetCellData().GetArray("Quality")).astype(float)
    expect = sorted(range(len(sj)), key=lambda i: (sj[i], i))[:n]
    out = subprocess.run([exe, "quality", mesh, "--worst", str(n), "--format", "json"],
                         check=True, capture_output=True, text=True).stdout
    got = json.loads(out)["worst_elements"]
    ids = [e["id"] for e in got]
    print("VTK    :", expect)
    print("hexflow:", ids)
    bad = ids != expect
    for e in got:
        if e["id_1based"] != e["id"] + 1:
            bad = True
        v = sj[e["id"]]
        if abs(e["scaled_jacobian"] - v) > 1e-12 * max(1.0, abs(v)):
            print("value of", e["id"], e["scaled_jacobian"], "VTK", v)
            bad = True
    if len(ids) != min(n, len(sj)):
        bad = True
    sys.exit(1 if bad else 0)


main()

#!/usr/bin/python3
"""Reading speed and `hexflow quality` end to end, side by side with VTK and meshio in one run.

    /usr/bin/python3 bench/read_speed.py [--n 100] [--repeats 3] [--hexflow build/drivers/hexflow] [--mesh FILE]

Without --mesh it writes an n^3 perturbed grid (1,000,000 hexes for n = 100) as binary legacy
.vtk with `hexflow generate grid --binary` into a temporary folder. Then, `repeats` times each,
in turn (so the load of the machine falls on all alike), it times:
  - VTK's vtkUnstructuredGridReader (wall seconds of Update());
  - meshio.read;
  - `hexflow quality MESH --format json`: the process's wall time, and its own read_seconds
    and metrics_seconds; its peak memory (GNU time's maximum resident set);
  - VTK read + vtkMeshQuality for the three metrics of `hexflow quality` (scaled Jacobian,
    condition, Oddy), what a VTK user runs for the same table.
It prints the best (smallest) time of each and the ratios. Needs python3-vtk9 and python3-meshio
(Debian) and GNU time (/usr/bin/time); it is run by hand, not by the tests.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time


def vtk_read(path):
    import vtk
    r = vtk.vtkUnstructuredGridReader()
    r.SetFileName(path)
    r.ReadAllScalarsOn()
    t0 = time.perf_counter()
    r.Update()
    return time.perf_counter() - t0, r.GetOutput()


def vtk_read_and_quality(path):
    import vtk
    t0 = time.perf_counter()
    _, grid = vtk_read(path)
    for setter in ("SetHexQualityMeasureToScaledJacobian", "SetHexQualityMeasureToCondition",
                   "SetHexQualityMeasureToOddy"):
        q = vtk.vtkMeshQuality()
        q.SetInputData(grid)
        getattr(q, setter)()
        q.Update()
    return time.perf_counter() - t0


def meshio_read(path):
    import meshio
    t0 = time.perf_counter()
    meshio.read(path)
    return time.perf_counter() - t0


def hexflow_quality(exe, path):
    """Wall seconds, read_seconds, metrics_seconds, elements and peak memory (KiB) of one run.
    The peak is GNU time's %M: the child of this (large) Python process would count the pages
    it shares with it before exec."""
    t0 = time.perf_counter()
    out = subprocess.run(["/usr/bin/time", "-f", "peak_kib %M", exe, "quality", path, "--format", "json"],
                         check=True, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    j = json.loads(out.stdout)
    peak = int(out.stderr.strip().splitlines()[-1].split()[-1])
    return wall, j["timing"]["read_seconds"], j["timing"]["metrics_seconds"], j["elements"], peak


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=100)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--hexflow", default=os.path.join(os.path.dirname(__file__), "..", "build", "drivers", "hexflow"))
    ap.add_argument("--mesh")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path = a.mesh
        if not path:
            path = os.path.join(tmp, f"grid{a.n}.vtk")
            subprocess.run([a.hexflow, "generate", "grid", "--n", str(a.n), "--binary", "--quiet", path], check=True)
        size_mb = os.path.getsize(path) / 1e6
        best = {}

        def keep(key, value):
            best[key] = min(best.get(key, float("inf")), value)

        elements = 0
        peak_kb = 0
        for _ in range(a.repeats):
            keep("vtk_read", vtk_read(path)[0])
            keep("meshio_read", meshio_read(path))
            wall, read_s, metrics_s, elements, peak_kb = hexflow_quality(a.hexflow, path)
            keep("hexflow_wall", wall)
            keep("hexflow_read", read_s)
            keep("hexflow_metrics", metrics_s)
            keep("vtk_read_quality", vtk_read_and_quality(path))
        print(f"{path}: {elements} hexes, {size_mb:.1f} MB, best of {a.repeats}, threads "
              f"{os.environ.get('OMP_NUM_THREADS', 'all')}")
        print(f"  VTK vtkUnstructuredGridReader        {best['vtk_read']:.3f} s")
        print(f"  meshio.read                          {best['meshio_read']:.3f} s")
        print(f"  hexflow quality: read_seconds        {best['hexflow_read']:.3f} s")
        print(f"  hexflow quality: metrics_seconds     {best['hexflow_metrics']:.3f} s")
        print(f"  hexflow quality, end to end (wall)   {best['hexflow_wall']:.3f} s, peak {peak_kb / 1024:.0f} MiB "
              f"= {peak_kb * 1024 / max(elements, 1):.0f} bytes per hex")
        print(f"  VTK read + vtkMeshQuality (3 metrics) {best['vtk_read_quality']:.3f} s")
        print(f"  reading: hexflow is {best['vtk_read'] / best['hexflow_read']:.2f}x VTK's speed; "
              f"end to end {best['vtk_read_quality'] / best['hexflow_wall']:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())

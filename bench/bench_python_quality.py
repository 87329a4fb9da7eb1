#!/usr/bin/env python3
"""Per-call overhead of the Python module on a large quality pass.

    /usr/bin/python3 bench/bench_python_quality.py [--size N] [--repeat R] [--exe build/drivers/hexflow]

Writes an N^3-hex grid with jittered interior vertices (default N = 100: 1,000,000 hexes) as
binary .vtk in a temporary folder, then times, interleaved, R times each:
  C++      `hexflow quality MESH --format json`: its timing.metrics_seconds (metrics + summary);
  C++      the same library pass inside this Python process (hexflow._core._library_quality_seconds);
  Python   hexflow.quality(points, cells) on the same mesh as read by hexflow.read()
           (float64 points and int32 cells, both read in place), wall time of the call;
  Python   the same with int64 cells (as meshio gives them: converted once per call).
Prints the minimum and median of each and the overhead (Python - C++) / C++. OMP_NUM_THREADS
applies to both (e.g. OMP_NUM_THREADS=1 for a figure less disturbed by other load). The module is found on
sys.path (scripts/setup.sh puts build/python there) or through PYTHONPATH=build/python.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "build", "python"))
import hexflow  # noqa: E402


def grid(n, seed=1):
    i = np.arange(n + 1)
    x, y, z = np.meshgrid(i, i, i, indexing="ij")
    points = np.stack([x, y, z], axis=-1).reshape(-1, 3).astype(np.float64)
    interior = ((x > 0) & (x < n) & (y > 0) & (y < n) & (z > 0) & (z < n)).reshape(-1)
    rng = np.random.default_rng(seed)
    points[interior] += rng.uniform(-0.25, 0.25, size=(int(interior.sum()), 3))
    v = lambda a, b, c: (a * (n + 1) + b) * (n + 1) + c  # noqa: E731
    a, b, c = np.meshgrid(np.arange(n), np.arange(n), np.arange(n), indexing="ij")
    a, b, c = a.ravel(), b.ravel(), c.ravel()
    cells = np.stack([v(a, b, c), v(a + 1, b, c), v(a + 1, b + 1, c), v(a, b + 1, c),
                      v(a, b, c + 1), v(a + 1, b, c + 1), v(a + 1, b + 1, c + 1),
                      v(a, b + 1, c + 1)], axis=1).astype(np.int32)
    return points, cells


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=100, help="hexes per side (default 100)")
    ap.add_argument("--repeat", type=int, default=7, help="runs of each (default 7)")
    ap.add_argument("--exe", default=os.path.join(ROOT, "build", "drivers", "hexflow"))
    args = ap.parse_args()

    points, cells = grid(args.size)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "grid.vtk")
        hexflow.write(path, points, cells, binary=True)
        mesh = hexflow.read(path)
        cells64 = mesh.cells.astype(np.int64)
        cpp, lib, py32, py64 = [], [], [], []
        for _ in range(args.repeat):
            out = subprocess.run([args.exe, "quality", path, "--format", "json"],
                                 capture_output=True, text=True, check=True).stdout
            j = json.loads(out)
            cpp.append(j["timing"]["metrics_seconds"])
            lib.append(hexflow._core._library_quality_seconds(mesh.points, mesh.cells))
            t0 = time.perf_counter()
            q = hexflow.quality(mesh.points, mesh.cells)
            py32.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            q64 = hexflow.quality(mesh.points, cells64)
            py64.append(time.perf_counter() - t0)
            del q64
        assert q.summary.to_dict() == {k: v for k, v in j.items()
                                       if k not in ("mesh", "vertices", "warnings", "timing")}
    c, cm = min(cpp), statistics.median(cpp)
    print("hexes {:,}, OMP_NUM_THREADS {}, runs {}".format(
        len(cells), os.environ.get("OMP_NUM_THREADS", "unset"), args.repeat))
    print("C++    hexflow quality metrics_seconds   min {:.4f} s  median {:.4f} s".format(c, cm))
    print("C++    the same pass inside this process  min {:.4f} s  median {:.4f} s".format(
        min(lib), statistics.median(lib)))
    for name, ts in (("int32 cells", py32), ("int64 cells", py64)):
        p, pm = min(ts), statistics.median(ts)
        print("Python hexflow.quality, {}       min {:.4f} s  median {:.4f} s  overhead min "
              "{:+.1f} %, median {:+.1f} %".format(name, p, pm, 100 * (p - c) / c,
                                                    100 * (pm - cm) / cm))


if __name__ == "__main__":
    main()

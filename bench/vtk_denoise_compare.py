#!/usr/bin/python3
"""Denoising side by side: `hexflow improve --mode flow --denoise` against VTK's
vtkWindowedSincPolyDataFilter (50 iterations, pass band 0.1, normalised coordinates) on the same
noisy surfaces, in one run. Needs python3-vtk9 and numpy; run by hand:

    /usr/bin/python3 bench/vtk_denoise_compare.py build/drivers/hexflow [seeds] [workdir]

Surfaces (the same file goes to both smoothers):
  sphere  `hexflow generate sphere --n 24 --noise 0.02` (3,456 quads, radius 1);
  cube    unit cube, 12 x 12 quads per face, every vertex moved along its normal by 1 % of the
          side times N(0,1) (made here, numpy's default_rng(seed)); VTK once with its defaults and
          once with feature-edge smoothing (feature angle 45 degrees), which is its sharp-edge mode.
Figures per run: spread before / after and its ratio (sphere: standard deviation of the radius;
cube: of the face vertices' distance from their face planes), the relative volume change (quads
split along both diagonals, averaged), and for the cube the largest distance of an edge vertex
from its edge line."""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np
import vtk
from vtk.util.numpy_support import numpy_to_vtk, vtk_to_numpy


def read(path):
    r = vtk.vtkDataSetReader()
    r.SetFileName(path)
    r.Update()
    g = vtk.vtkGeometryFilter()
    g.SetInputData(r.GetOutput())
    g.Update()
    poly = g.GetOutput()
    quads = vtk_to_numpy(poly.GetPolys().GetData()).reshape(-1, 5)[:, 1:]
    return poly, vtk_to_numpy(poly.GetPoints().GetData()).astype(float), quads


def write_quads(path, points, quads):
    with open(path, "w") as f:
        f.write("# vtk DataFile Version 4.2\nnoisy cube\nASCII\nDATASET POLYDATA\n")
        f.write(f"POINTS {len(points)} double\n")
        for p in points:
            f.write(f"{p[0]!r} {p[1]!r} {p[2]!r}\n")
        f.write(f"POLYGONS {len(quads)} {5 * len(quads)}\n")
        for q in quads:
            f.write(f"4 {q[0]} {q[1]} {q[2]} {q[3]}\n")


def volume(points, quads):
    p = points[quads]
    v = 0.0
    for a, b, c in ((0, 1, 2), (0, 2, 3), (0, 1, 3), (1, 2, 3)):
        v += np.einsum("ij,ij->i", p[:, a], np.cross(p[:, b], p[:, c])).sum()
    return v / 12.0  # two splits, each (1/6) sum det, averaged


def windowed_sinc(poly, feature):
    f = vtk.vtkWindowedSincPolyDataFilter()
    f.SetInputData(poly)
    f.SetNumberOfIterations(50)
    f.SetPassBand(0.1)
    f.NormalizeCoordinatesOn()
    f.BoundarySmoothingOff()
    if feature:
        f.FeatureEdgeSmoothingOn()
        f.SetFeatureAngle(45)
    else:
        f.FeatureEdgeSmoothingOff()
    f.Update()
    return vtk_to_numpy(f.GetOutput().GetPoints().GetData()).astype(float)


def hexflow(exe, src, dst, workdir):
    report = os.path.join(workdir, "report.json")
    subprocess.run([exe, "improve", src, dst, "--mode", "flow", "--denoise", "--report", report,
                    "--quiet"], check=True)
    return read(dst)[1]


def cube(n, noise, seed):
    """Cube [-0.5, 0.5]^3 of n x n quads per face (counter-clockwise from outside), one vertex per
    lattice point of the cube's surface, moved along its area-weighted normal."""
    ids, pts = {}, []
    def vid(i, j, k):
        key = (i, j, k)
        if key not in ids:
            ids[key] = len(pts)
            pts.append(np.array([i, j, k], float) / n - 0.5)
        return ids[key]
    quads = []
    for axis in range(3):
        for side in (0, n):
            u, w = (axis + 1) % 3, (axis + 2) % 3
            for a in range(n):
                for b in range(n):
                    corner = []
                    for da, db in ((0, 0), (1, 0), (1, 1), (0, 1)):
                        c = [0, 0, 0]
                        c[axis], c[u], c[w] = side, a + da, b + db
                        corner.append(vid(*c))
                    quads.append(corner if side == n else corner[::-1])
    pts, quads = np.array(pts), np.array(quads)
    normals = np.zeros_like(pts)
    for q in quads:
        for k in range(4):
            p, nx, pv = pts[q[k]], pts[q[(k + 1) % 4]], pts[q[(k + 3) % 4]]
            normals[q[k]] += np.cross(nx - p, pv - p)
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    clean = pts.copy()
    pts = pts + noise * np.random.default_rng(seed).standard_normal(len(pts))[:, None] * normals
    return clean, pts, quads


def flatness(points, clean):
    on = np.abs(np.abs(clean) - 0.5) < 1e-12
    face = on.sum(axis=1) == 1
    axis = on[face].argmax(axis=1)
    c, p = clean[face], points[face]
    rows = np.arange(len(c))
    return np.std(np.sign(c[rows, axis]) * p[rows, axis] - 0.5)


def edge_deviation(points, clean):
    on = np.abs(np.abs(clean) - 0.5) < 1e-12
    edge = on.sum(axis=1) == 2
    d = (points[edge] - clean[edge]) * on[edge]
    return np.linalg.norm(d, axis=1).max()


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    exe = sys.argv[1]
    seeds = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    workdir = sys.argv[3] if len(sys.argv) > 3 else tempfile.mkdtemp(prefix="hexflow_denoise_")
    rows = []
    print(f"{'surface':<8} {'seed':>4} {'smoother':<16} {'spread0':>9} {'spread1':>9} {'ratio':>7} "
          f"{'dvolume':>10} {'edge_dev':>9}")
    for seed in range(1, seeds + 1):
        src = os.path.join(workdir, f"sphere{seed}.vtk")
        subprocess.run([exe, "generate", "sphere", src, "--n", "24", "--noise", "0.02", "--seed",
                        str(seed), "--quiet"], check=True)
        poly, p0, quads = read(src)
        v0, s0 = volume(p0, quads), np.linalg.norm(p0, axis=1).std()
        for name, p1 in (("hexflow", hexflow(exe, src, os.path.join(workdir, f"sphere{seed}_hf.vtk"), workdir)),
                         ("vtk-sinc", windowed_sinc(poly, False))):
            s1 = np.linalg.norm(p1, axis=1).std()
            dv = volume(p1, quads) / v0 - 1
            rows.append(dict(surface="sphere", seed=seed, smoother=name, spread0=s0, spread1=s1, dvolume=dv))
            print(f"{'sphere':<8} {seed:>4} {name:<16} {s0:>9.5f} {s1:>9.5f} {s0 / s1:>7.2f} {dv:>10.2e}")
        clean, pts, cq = cube(12, 0.01, seed)
        src = os.path.join(workdir, f"cube{seed}.vtk")
        write_quads(src, pts, cq)
        poly, p0, quads = read(src)
        order = np.array([np.argmin(np.linalg.norm(pts - p, axis=1)) for p in p0])  # reader order
        c0 = clean[order]
        v0, s0 = volume(p0, quads), flatness(p0, c0)
        for name, p1 in (("hexflow", hexflow(exe, src, os.path.join(workdir, f"cube{seed}_hf.vtk"), workdir)),
                         ("vtk-sinc", windowed_sinc(poly, False)),
                         ("vtk-sinc-feature", windowed_sinc(poly, True))):
            s1 = flatness(p1, c0)
            dv = volume(p1, quads) / v0 - 1
            e1 = edge_deviation(p1, c0)
            rows.append(dict(surface="cube", seed=seed, smoother=name, spread0=s0, spread1=s1, dvolume=dv,
                             edge_deviation=e1, edge_deviation0=edge_deviation(p0, c0)))
            print(f"{'cube':<8} {seed:>4} {name:<16} {s0:>9.5f} {s1:>9.5f} {s0 / s1:>7.2f} {dv:>10.2e} {e1:>9.5f}")
        sys.stdout.flush()
    print(f"(edge vertices' largest distance from their edge lines in the noisy cube: "
          f"{max(r['edge_deviation0'] for r in rows if r['surface'] == 'cube'):.5f})")
    with open(os.path.join(workdir, "denoise_compare.json"), "w") as f:
        json.dump(rows, f, indent=1)
    print(f"rows written to {os.path.join(workdir, 'denoise_compare.json')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

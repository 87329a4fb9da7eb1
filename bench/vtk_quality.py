#!/usr/bin/python3
"""Times VTK's vtkMeshQuality (Verdict) on a hex mesh for the three metrics of hexflow quality
(scaled Jacobian, condition, Oddy), for comparison with bench_metrics. Needs python3-vtk9;
run by hand:  /usr/bin/python3 bench/vtk_quality.py MESH.vtu [repeats]"""
import sys
import time

import vtk


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    path = sys.argv[1]
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    reader = vtk.vtkXMLUnstructuredGridReader() if path.endswith(".vtu") else vtk.vtkUnstructuredGridReader()
    reader.SetFileName(path)
    t0 = time.perf_counter()
    reader.Update()
    grid = reader.GetOutput()
    print(f"read {grid.GetNumberOfCells()} cells in {time.perf_counter() - t0:.2f} s "
          f"(points stored as {grid.GetPoints().GetData().GetDataTypeAsString()})")
    setters = {"scaled_jacobian": "SetHexQualityMeasureToScaledJacobian",
               "condition": "SetHexQualityMeasureToCondition",
               "oddy": "SetHexQualityMeasureToOddy"}
    best_total = None
    best_cpu = None
    for r in range(repeats):
        total = 0.0
        cpu = 0.0
        values = {}
        for name, setter in setters.items():
            q = vtk.vtkMeshQuality()
            q.SetInputData(grid)
            getattr(q, setter)()
            t0 = time.perf_counter()
            c0 = time.process_time()
            q.Update()
            dt = time.perf_counter() - t0
            cpu += time.process_time() - c0
            total += dt
            arr = q.GetOutput().GetCellData().GetArray("Quality")
            values[name] = arr.GetRange()
        best_total = total if best_total is None else min(best_total, total)
        best_cpu = cpu if best_cpu is None else min(best_cpu, cpu)
        print(f"run {r + 1}: three metrics in {total:.3f} s (CPU {cpu:.3f} s); ranges " +
              ", ".join(f"{k} [{v[0]:.4f}, {v[1]:.4f}]" for k, v in values.items()))
    n = grid.GetNumberOfCells()
    print(f"VTK vtkMeshQuality, three metrics: best {best_total:.3f} s = {n / best_total / 1e6:.2f} M hexes/s "
          f"(best CPU time {best_cpu:.3f} s = {n / best_cpu / 1e6:.2f} M hexes/s of CPU)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Helper of tests/mesh/test_io_interop.cpp: VTK 9 (python3-vtk9, the reader inside ParaView)
reads each FILE (.vtk legacy or .vtu) and writes FILE.txt in the format of meshio_check.py's dump
("npoints ncells nodes_per_cell", points as float.hex, one cell per line); exit code 1 when VTK
reports an error. Run with /usr/bin/python3.

  vtk_check.py read FILE...
  vtk_check.py write SRC OUTDIR   (VTK writes SRC again as vtu appended/zlib (its default),
                                   vtu base64, vtu ascii, legacy 5.1 binary, legacy 4.2 ascii)
  vtk_check.py fields FILE...     (with the reader's default settings: writes FILE.fields.txt,
                                   the active cell scalar's name on the first line, then one line
                                   per cell array "name v0 v1 ..." with values as float.hex)
"""
import sys

import vtk
from vtk.util.numpy_support import vtk_to_numpy


def reader_for(path):
    r = vtk.vtkXMLUnstructuredGridReader() if path.endswith(".vtu") else vtk.vtkUnstructuredGridReader()
    r.SetFileName(path)
    return r


def read(path):
    r = reader_for(path)
    failed = []
    r.AddObserver("ErrorEvent", lambda *a: failed.append(1))
    r.Update()
    g = r.GetOutput()
    if failed or g.GetPoints() is None:
        raise SystemExit("VTK could not read " + path)
    return g


def dump(path):
    g = read(path)
    pts = vtk_to_numpy(g.GetPoints().GetData()).astype(float)
    cells = g.GetCells()
    off = vtk_to_numpy(cells.GetOffsetsArray())
    conn = vtk_to_numpy(cells.GetConnectivityArray())
    k = int(off[1] - off[0]) if len(off) > 1 else 0
    with open(path + ".txt", "w") as f:
        f.write("%d %d %d\n" % (pts.shape[0], len(off) - 1, k))
        for p in pts:
            f.write(" ".join(float(x).hex() for x in p) + "\n")
        for c in range(len(off) - 1):
            f.write(" ".join(str(int(v)) for v in conn[off[c]:off[c + 1]]) + "\n")


def write(src, outdir):
    g = read(src)
    outs = []

    def xml(name, mode):
        w = vtk.vtkXMLUnstructuredGridWriter()
        w.SetFileName(outdir + "/" + name)
        w.SetInputData(g)
        mode(w)
        w.Write()
        outs.append(outdir + "/" + name)

    xml("vtk_default.vtu", lambda w: None)
    xml("vtk_base64.vtu", lambda w: (w.SetDataModeToBinary(), w.SetCompressorTypeToNone()))
    xml("vtk_ascii.vtu", lambda w: w.SetDataModeToAscii())
    for name, binary, version in (("vtk_51b.vtk", True, None), ("vtk_42a.vtk", False, 42)):
        w = vtk.vtkUnstructuredGridWriter()
        w.SetFileName(outdir + "/" + name)
        w.SetInputData(g)
        if binary:
            w.SetFileTypeToBinary()
        if version:
            w.SetFileVersion(version)
        w.Write()
        outs.append(outdir + "/" + name)
    for o in outs:
        dump(o)


def fields(path):
    cd = read(path).GetCellData()
    active = cd.GetScalars()
    lines = [active.GetName() if active is not None else "-"]
    for i in range(cd.GetNumberOfArrays()):
        a = cd.GetArray(i)
        lines.append(a.GetName() + " " + " ".join(float(v).hex() for v in vtk_to_numpy(a).ravel()))
    with open(path + ".fields.txt", "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    if sys.argv[1] == "read":
        for f in sys.argv[2:]:
            dump(f)
    elif sys.argv[1] == "fields":
        for f in sys.argv[2:]:
            fields(f)
    else:
        write(sys.argv[2], sys.argv[3])

"""Helper of the interoperability tests (tests/mesh/test_io_interop.cpp); run with /usr/bin/python3.

  meshio_check.py dump FILE...
      reads each FILE with meshio and writes its points (float.hex) and its one block of hex or
      quad cells to FILE.txt: "npoints ncells nodes_per_cell", then one point per line, then one
      cell per line.
  meshio_check.py write IN OUT:WRITER[:key=value,...] ...
      reads IN with meshio and writes each OUT with meshio.<WRITER>.write(OUT, mesh, **options)
      (values True/False/None and integers are converted), then dumps OUT as above.
  One python process handles many files (importing meshio takes about a second).
"""
import sys

import meshio
import numpy as np


def dump(path, out):
    m = meshio.read(path)
    blocks = [c for c in m.cells if c.type in ("hexahedron", "quad")]
    if len(blocks) != 1:
        raise SystemExit("expected one block of hexahedra or quads, got %s" % [c.type for c in m.cells])
    cells = blocks[0].data
    pts = np.asarray(m.points, dtype=np.float64)
    if pts.shape[1] == 2:
        pts = np.hstack([pts, np.zeros((pts.shape[0], 1))])
    with open(out, "w") as f:
        f.write("%d %d %d\n" % (pts.shape[0], cells.shape[0], cells.shape[1]))
        for p in pts:
            f.write(" ".join(float(x).hex() for x in p) + "\n")
        for c in cells:
            f.write(" ".join(str(int(v)) for v in c) + "\n")


def value(v):
    if v in ("True", "False"):
        return v == "True"
    if v == "None":
        return None
    try:
        return int(v)
    except ValueError:
        return v


def write(src, out, writer, opts):
    m = meshio.read(src)
    m.point_data = {}
    m.cell_data = {}
    kwargs = dict(o.split("=", 1) for o in opts if o)
    kwargs = {k: value(v) for k, v in kwargs.items()}
    module = {"vtk": meshio.vtk, "vtu": meshio.vtu, "gmsh": meshio.gmsh, "medit": meshio.medit,
              "obj": meshio.obj, "ply": meshio.ply, "off": meshio.off, "abaqus": meshio.abaqus}[writer]
    module.write(out, m, **kwargs)


if __name__ == "__main__":
    if sys.argv[1] == "dump":
        for f in sys.argv[2:]:
            dump(f, f + ".txt")
    elif sys.argv[1] == "write":
        for spec in sys.argv[3:]:
            parts = spec.split(":")
            write(sys.argv[2], parts[0], parts[1], parts[2].split(",") if len(parts) > 2 else [])
            dump(parts[0], parts[0] + ".txt")
    else:
        raise SystemExit("unknown mode " + sys.argv[1])

"""Helper of the Exodus II interoperability test (tests/mesh/test_io_exodus.cpp); run with
/usr/bin/python3.

  exodus_check.py FILE...
      reads each Exodus II FILE twice, with meshio (its netCDF4-based reader) and with VTK's
      vtkExodusIIReader, and writes FILE.meshio.txt and FILE.vtk.txt:
        "npoints ncells nnodesets"
        one point per line (float.hex of x y z)
        one cell per line: "VTK-type n v1 .. vn" (0-based vertex ids), in the file's block order
        one node set per line: "size v1 .. vn" (sorted 0-based ids)
        "S nsidesets", then for each side set its face count and one face per line: "n v1 .. vn"
        (the face's vertex ids, sorted; VTK only: meshio reads no side sets)
  exodus_check.py --meshio-write IN OUT
      reads IN with meshio and writes OUT with meshio's Exodus II writer (netCDF4), without the
      fields (meshio 7 writes a point field of shape (n, 1) as a 3-dimensional nodal variable that
      neither the Exodus library nor vtkExodusIIReader reads back), then dumps OUT as above.
"""
import sys

import numpy as np

MESHIO_TO_VTK = {"hexahedron": 12, "tetra": 10, "tetra4": 10, "tetra10": 24, "pyramid": 14,
                 "wedge": 13, "quad": 9, "triangle": 5, "line": 3}


def write_dump(out, points, cells, node_sets, side_sets=()):
    with open(out, "w") as f:
        f.write("%d %d %d\n" % (len(points), len(cells), len(node_sets)))
        for p in points:
            f.write(" ".join(float(x).hex() for x in p) + "\n")
        for t, c in cells:
            f.write("%d %d %s\n" % (t, len(c), " ".join(str(int(v)) for v in c)))
        for s in node_sets:
            f.write("%d %s\n" % (len(s), " ".join(str(int(v)) for v in sorted(s))))
        f.write("S %d\n" % len(side_sets))
        for faces in side_sets:
            f.write("%d\n" % len(faces))
            for face in faces:
                f.write("%d %s\n" % (len(face), " ".join(str(int(v)) for v in sorted(face))))


def with_meshio(path):
    import meshio
    m = meshio.read(path, file_format="exodus")
    pts = np.asarray(m.points, dtype=np.float64)
    if pts.shape[1] == 2:
        pts = np.hstack([pts, np.zeros((pts.shape[0], 1))])
    cells = []
    for block in m.cells:
        t = MESHIO_TO_VTK[block.type]
        cells += [(t, c) for c in block.data]
    sets = [np.asarray(v) for v in m.point_sets.values()]
    write_dump(path + ".meshio.txt", pts, cells, sets)


def with_vtk(path):
    from vtkmodules.vtkIOExodus import vtkExodusIIReader
    from vtkmodules.util.numpy_support import vtk_to_numpy
    r = vtkExodusIIReader()
    r.SetFileName(path)
    r.SetSqueezePoints(False)  # every block holds all the file's nodes, in file order
    r.UpdateInformation()
    for i in range(r.GetNumberOfObjects(vtkExodusIIReader.ELEM_BLOCK)):
        r.SetObjectStatus(vtkExodusIIReader.ELEM_BLOCK, i, 1)
    for i in range(r.GetNumberOfObjects(vtkExodusIIReader.NODE_SET)):
        r.SetObjectStatus(vtkExodusIIReader.NODE_SET, i, 1)
    for i in range(r.GetNumberOfObjects(vtkExodusIIReader.SIDE_SET)):
        r.SetObjectStatus(vtkExodusIIReader.SIDE_SET, i, 1)
    r.Update()
    out = r.GetOutput()
    points = None
    cells = []
    node_sets = []
    side_sets = []
    # Element blocks, side sets, node sets: blocks 0, 4 and 7 of the reader's output, each a
    # multiblock of the file's objects in file order.
    for index, dest in ((0, "cells"), (4, "sides"), (7, "sets")):
        group = out.GetBlock(index)
        if group is None:
            continue
        for b in range(group.GetNumberOfBlocks()):
            ug = group.GetBlock(b)
            if ug is None:
                continue
            if dest == "cells":
                p = vtk_to_numpy(ug.GetPoints().GetData()).astype(np.float64)
                if points is None:
                    points = p
                elif not np.array_equal(points, p):
                    raise SystemExit("%s: blocks hold different points" % path)
                for c in range(ug.GetNumberOfCells()):
                    ids = ug.GetCell(c).GetPointIds()
                    cells.append((ug.GetCellType(c), [ids.GetId(k) for k in range(ids.GetNumberOfIds())]))
            elif dest == "sides":
                faces = []
                for c in range(ug.GetNumberOfCells()):
                    ids = ug.GetCell(c).GetPointIds()
                    faces.append([ids.GetId(k) for k in range(ids.GetNumberOfIds())])
                side_sets.append(faces)
            else:
                # A node set is one vertex cell per node (points not squeezed: global ids).
                node_sets.append([ug.GetCell(c).GetPointId(0) for c in range(ug.GetNumberOfCells())])
    write_dump(path + ".vtk.txt", points if points is not None else np.zeros((0, 3)), cells, node_sets,
               side_sets)


if __name__ == "__main__":
    if sys.argv[1] == "--meshio-write":
        import meshio
        m = meshio.read(sys.argv[2])
        m.point_data = {}
        m.cell_data = {}
        meshio.write(sys.argv[3], m, file_format="exodus")
        del sys.argv[1:3]
    for f in sys.argv[1:]:
        with_meshio(f)
        with_vtk(f)

"""Conversions between hexflow's arrays and meshio, VTK and PyVista meshes (each only when that
package is installed; the import happens on first use)."""

import numpy as np

from ._core import MeshError
from ._results import Mesh, mesh_parts

# VTK cell types and the node order of VTK's voxel / pixel relative to hexahedron / quad.
_VTK_HEXAHEDRON, _VTK_VOXEL, _VTK_QUAD, _VTK_PIXEL = 12, 11, 9, 8
_VOXEL_ORDER = [0, 1, 3, 2, 4, 5, 7, 6]
_PIXEL_ORDER = [0, 1, 3, 2]


def _from_blocks(points, blocks, point_data, name):
    """Mesh from (kind, cells, {field: values}) blocks: the hexahedra if any, else the quads;
    cell fields only where every kept block has them."""
    kinds = [b[0] for b in blocks]
    chosen = "hex" if "hex" in kinds else "quad" if "quad" in kinds else None
    if chosen is None:
        raise MeshError("mesh: no hexahedra or quadrilaterals")
    kept = [b for b in blocks if b[0] == chosen]
    dropped = {}
    for kind, cells, _ in blocks:
        if kind != chosen:
            dropped[kind] = dropped.get(kind, 0) + len(cells)
    cells = np.concatenate([b[1] for b in kept]).astype(np.int32, copy=False)
    names = set.intersection(*[set(b[2]) for b in kept])
    cell_fields = {n: np.concatenate([np.asarray(b[2][n], dtype=np.float64).reshape(len(b[1]), -1)[:, 0]
                                      for b in kept]) for n in sorted(names)}
    pf = {}
    for n, v in point_data.items():
        v = np.asarray(v)
        if v.ndim == 1 and v.dtype.kind in "fiub":
            pf[n] = v.astype(np.float64)
    warnings = ["dropped {} {} cells".format(c, k) for k, c in sorted(dropped.items())]
    return Mesh(np.ascontiguousarray(points, dtype=np.float64), np.ascontiguousarray(cells),
                pf, cell_fields, warnings, None, name)


# ---- meshio ----

def from_meshio(mesh):
    """A hexflow.Mesh from a meshio.Mesh: its hexahedron blocks (else its quad blocks)
    concatenated, scalar point data and the cell data of those blocks as fields. Other cell
    types are dropped (mesh.warnings says how many)."""
    kinds = {"hexahedron": "hex", "quad": "quad"}
    blocks = []
    for i, block in enumerate(mesh.cells):
        kind = kinds.get(block.type, block.type)
        data = {n: arrays[i] for n, arrays in mesh.cell_data.items()
                if np.asarray(arrays[i]).ndim == 1}
        blocks.append((kind, np.asarray(block.data), data))
    return _from_blocks(mesh.points, blocks, mesh.point_data, "meshio")


def to_meshio(points, cells=None, point_fields=None, cell_fields=None):
    """A meshio.Mesh with one "hexahedron" or "quad" block (or from a hexflow.Mesh)."""
    import meshio
    points, cells, point_fields, cell_fields = mesh_parts(points, cells, point_fields,
                                                          cell_fields)
    cells = np.asarray(cells)
    kind = "hexahedron" if cells.shape[-1] == 8 else "quad"
    return meshio.Mesh(np.asarray(points), [(kind, cells)],
                       point_data=dict(point_fields or {}),
                       cell_data={n: [np.asarray(v)] for n, v in (cell_fields or {}).items()})


# ---- VTK (and PyVista, whose UnstructuredGrid is a vtkUnstructuredGrid) ----

def to_vtk(points, cells=None, point_fields=None, cell_fields=None):
    """A vtkUnstructuredGrid (VTK 9) of hexahedra or quads, fields as point / cell data."""
    from vtkmodules.util import numpy_support as ns
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkUnstructuredGrid
    points, cells, point_fields, cell_fields = mesh_parts(points, cells, point_fields,
                                                          cell_fields)
    pts = np.ascontiguousarray(points, dtype=np.float64)
    cells = np.asarray(cells)
    width = cells.shape[1]
    vp = vtkPoints()
    vp.SetData(ns.numpy_to_vtk(pts, deep=True))
    offsets = np.arange(0, (len(cells) + 1) * width, width, dtype=np.int64)
    ca = vtkCellArray()
    ca.SetData(ns.numpy_to_vtk(offsets, deep=True),
               ns.numpy_to_vtk(np.ascontiguousarray(cells, dtype=np.int64).ravel(), deep=True))
    grid = vtkUnstructuredGrid()
    grid.SetPoints(vp)
    grid.SetCells(_VTK_HEXAHEDRON if width == 8 else _VTK_QUAD, ca)
    for data, fields in ((grid.GetPointData(), point_fields), (grid.GetCellData(), cell_fields)):
        for name, values in (fields or {}).items():
            a = ns.numpy_to_vtk(np.ascontiguousarray(values, dtype=np.float64), deep=True)
            a.SetName(name)
            data.AddArray(a)
    return grid


def from_vtk(grid):
    """A hexflow.Mesh from a vtkUnstructuredGrid (or pyvista.UnstructuredGrid): its hexahedra
    and voxels (else quads and pixels), reordered to VTK hexahedron / quad node order; one-
    component point and cell arrays as fields."""
    from vtkmodules.util import numpy_support as ns
    pts = ns.vtk_to_numpy(grid.GetPoints().GetData())
    types = ns.vtk_to_numpy(grid.GetCellTypesArray())
    ca = grid.GetCells()
    offsets = ns.vtk_to_numpy(ca.GetOffsetsArray())
    conn = ns.vtk_to_numpy(ca.GetConnectivityArray())

    def cells_of(t, width, order=None):
        ids = np.flatnonzero(types == t)
        c = conn[offsets[ids][:, None] + np.arange(width)] if len(ids) else np.zeros((0, width), int)
        return ids, (c[:, order] if order is not None else c)

    def cell_data(ids):
        out = {}
        cd = grid.GetCellData()
        for i in range(cd.GetNumberOfArrays()):
            a = cd.GetArray(i)
            if a is not None and a.GetNumberOfComponents() == 1:
                out[a.GetName()] = ns.vtk_to_numpy(a)[ids]
        return out

    blocks = []
    for t, kind, width, order in ((_VTK_HEXAHEDRON, "hex", 8, None),
                                  (_VTK_VOXEL, "hex", 8, _VOXEL_ORDER),
                                  (_VTK_QUAD, "quad", 4, None),
                                  (_VTK_PIXEL, "quad", 4, _PIXEL_ORDER)):
        ids, c = cells_of(t, width, order)
        if len(ids):
            blocks.append((kind, c, cell_data(ids)))
    other = int(np.count_nonzero(~np.isin(types, [_VTK_HEXAHEDRON, _VTK_VOXEL, _VTK_QUAD,
                                                  _VTK_PIXEL])))
    if other:
        blocks.append(("other", np.zeros((other, 1), int), {}))
    pd = grid.GetPointData()
    point_data = {}
    for i in range(pd.GetNumberOfArrays()):
        a = pd.GetArray(i)
        if a is not None and a.GetNumberOfComponents() == 1:
            point_data[a.GetName()] = ns.vtk_to_numpy(a)
    return _from_blocks(pts, blocks, point_data, "vtk")


def to_pyvista(points, cells=None, point_fields=None, cell_fields=None):
    """A pyvista.UnstructuredGrid (needs PyVista): to_vtk() wrapped by pyvista.wrap()."""
    import pyvista
    return pyvista.wrap(to_vtk(points, cells, point_fields, cell_fields))


def from_pyvista(grid):
    """A hexflow.Mesh from a pyvista.UnstructuredGrid (any vtkUnstructuredGrid): from_vtk()."""
    return from_vtk(grid)

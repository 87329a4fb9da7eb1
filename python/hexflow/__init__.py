"""HexFlow on numpy arrays: quality, improvement and comparison of hex meshes and quad surfaces.

    import hexflow, meshio
    m = meshio.read("data/molecule.vtk")
    q = hexflow.quality(m.points, m.cells_dict["hexahedron"])   # summary + per-cell arrays
    print(q)                                                     # the table of `hexflow quality`
    points, report = hexflow.improve(m.points, m.cells_dict["hexahedron"], free_boundary=True)
    table = hexflow.compare(m.points, m.cells_dict["hexahedron"], denoise=True)

Arrays: points (n, 3) real numbers, read in place when C-contiguous float64 (otherwise converted
once); cells (m, 8) hexahedra or (m, 4) quads, integer vertex ids in VTK node order. Options of
improve() and compare() are the command line's flags with '_' for '-' (see options()). Every
call releases the GIL while the C++ library works. Errors: ParseError (a bad file), MeshError
(a bad mesh; also a ValueError), OptionsError (a bad option; also a ValueError), IoError,
ValueError (an array of the wrong shape or dtype, naming the argument), ImproveError (improve()
refused its result); all but ValueError derive from hexflow.Error. The messages are the CLI's.
"""


from . import _core
from ._core import (Error, ImproveReport, IoError, MeshError, MetricStats, OptionsError,
                    ParseError, QualitySummary, Stage)
from ._results import Comparison, CompareRow, ImproveError, Mesh, Quality, mesh_parts
from ._interop import from_meshio, from_pyvista, from_vtk, to_meshio, to_pyvista, to_vtk

__all__ = [
    "quality", "validate", "improve", "compare", "read", "write", "options",
    "from_meshio", "to_meshio", "from_vtk", "to_vtk", "from_pyvista", "to_pyvista",
    "Mesh", "Quality", "QualitySummary", "MetricStats", "ImproveReport", "Stage", "Comparison",
    "CompareRow", "Error", "ParseError", "IoError", "MeshError", "OptionsError", "ImproveError",
]



def _mesh_args(points, cells):
    """(points, cells, name) from arrays or from a Mesh given as the first argument."""
    name = points.name if cells is None and isinstance(points, Mesh) else "arrays"
    points, cells, _, _ = mesh_parts(points, cells, None, None)
    return points, cells, name


def quality(points, cells=None):
    """Verdict's scaled Jacobian, condition number and Oddy of every element, and the summary.

    points: (n, 3) coordinates; cells: (m, 8) hexahedra or (m, 4) quads (or a Mesh alone).
    Returns a Quality: .summary (QualitySummary: the row of `hexflow quality`), per-element
    arrays .scaled_jacobian, .condition, .oddy, .inverted, .degenerate; print() it for the CLI's
    table. C-contiguous float64 points and int32 cells are read in place (no copy); quad
    surfaces are judged against the surface's orientation, as the CLI does.
    Raises ValueError (wrong shape or dtype), MeshError (a vertex id out of range, a non-finite
    coordinate, no cells).
    """
    points, cells, name = _mesh_args(points, cells)
    summary, per_cell = _core.quality(points, cells)
    return Quality(summary, per_cell, name)


def validate(points, cells=None):
    """The checks run when a mesh is read; returns the warnings (list of str).

    Raises MeshError for what makes a mesh unusable: a vertex id out of range, a non-finite
    coordinate, an element with a repeated vertex, duplicate elements, no elements."""
    points, cells, _ = _mesh_args(points, cells)
    return _core.validate(points, cells)[0]


def improve(points, cells=None, mode="combined", *, progress=None, allow_more_inverted=False,
            **options):
    """Improve a hex mesh or quad surface, as `hexflow improve` does; returns (points, report).

    mode: "combined" (flow, then optimisation where elements are still bad; the default),
    "flow" or "optimize". options: the CLI's flags as keywords (see hexflow.options()).
    progress: optional callable progress(stage, step, total), called between steps (it may
    raise, e.g. KeyboardInterrupt, to stop the run; Ctrl-C also stops it).
    The input arrays are not modified: the result is a new (n, 3) float64 array with the same
    vertex order (the cells stay valid; when every hex was mirrored the mesh is reoriented as
    the CLI does and report.cells holds the reoriented cells).
    report: ImproveReport (before / after QualitySummary, stages, selected, options, to_dict()).
    Raises ImproveError when the CLI would not write the result: a failed stage, or more
    inverted elements than the input (unless allow_more_inverted=True); OptionsError for a bad
    option; ValueError / MeshError for bad arrays.
    """
    points, cells, _ = _mesh_args(points, cells)
    out, report = _core.improve(points, cells, mode, options, progress)
    if report.failed:
        raise ImproveError("improve ({}) {}".format(mode, report.failed), out, report)
    if report.after.inverted > report.before.inverted and not allow_more_inverted:
        raise ImproveError(
            "the result has {} inverted elements, the input {}: not returned "
            "(allow_more_inverted=True to return it anyway)".format(
                report.after.inverted, report.before.inverted), out, report)
    return out, report


def compare(points, cells=None, *, progress=None, **options):
    """Run the four modes of `hexflow compare` on the mesh: original, optimize, flow, combined.

    Each mode starts from the input with the same options (keywords as for improve()); combined
    reuses the optimize mode's result as its fallback candidate, as the CLI does. Returns a
    Comparison: four CompareRow (mode, quality, cells, points, seconds, status, ...), indexable
    by mode name; str() is the CLI's table.md, to_dict() its table.json.
    """
    points, cells, name = _mesh_args(points, cells)
    rows = _core.compare(points, cells, options, progress)
    return Comparison(rows, rows[0]["options"], rows[0]["quality"].element, name,
                      rows[0]["warnings"])


def read(path, validate=True):
    """Read a mesh file (.vtk .vtu .msh .mesh; quad surfaces also .obj .off .ply) into a Mesh.

    A file with hexes gives a hex mesh (other cells dropped with a warning), else quads. With
    validate (default) the input checks run (errors raise MeshError, warnings are listed in
    mesh.warnings). Raises ParseError for a malformed file, IoError when it cannot be opened.
    """
    path = str(path)
    d = _core.read(path, validate)
    import os
    return Mesh(d["points"], d["cells"], d["point_fields"], d["cell_fields"], d["warnings"],
                d["format"], os.path.basename(path))


def write(path, points, cells=None, *, point_fields=None, cell_fields=None, binary=False,
          vtk_version="4.2", gmsh_version="4.1", fields=True):
    """Write a mesh; the format is chosen by the extension (as read()). Atomic: a temporary
    file beside the target is renamed over it when complete, so a failure leaves no file.

    points, cells: arrays (or a Mesh as `points`, whose fields are written unless given).
    point_fields / cell_fields: dict name -> one number per point / cell. binary: .vtk binary,
    .vtu base64, .ply binary. vtk_version: "4.2" or "5.1" (.vtk). gmsh_version: "2.2" or "4.1".
    fields=False writes no fields. The mesh is checked first (MeshError, nothing written).
    """
    points, cells, point_fields, cell_fields = mesh_parts(points, cells, point_fields,
                                                          cell_fields)
    _core.write(str(path), points, cells, point_fields, cell_fields, bool(binary),
                str(vtk_version), str(gmsh_version), bool(fields))


def options():
    """The keyword options of improve() and compare(): {name: (type, default, help)}."""
    return {name: (type_, default, help_) for name, type_, help_, default in _core.options()}


def _options_doc():
    lines = ["", "Options (keyword, type, default):"]
    for name, (type_, default, help_) in options().items():
        lines.append("    {} ({}, default {!r}): {}".format(name, type_, default, help_))
    return "\n".join(lines) + "\n"


improve.__doc__ += _options_doc()
compare.__doc__ += _options_doc()

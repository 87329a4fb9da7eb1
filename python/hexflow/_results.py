"""Result classes of the hexflow package: Quality, Mesh, CompareRow, Comparison, ImproveError."""

import numpy as np

from . import _core


def _g(v):
    return format(v, ".6g")


def _metric_text(v, spec):
    """A value as the CLI's tables print it: Verdict's unbounded values (|v| >= 1e29) as inf."""
    if abs(v) >= 1e29:
        return "inf" if v > 0 else "-inf"
    return format(v, spec)


class Quality:
    """Quality of every element of a mesh and the summary row (what `hexflow quality` prints).

    Attributes:
        summary: QualitySummary (elements, inverted, degenerate; scaled_jacobian, condition and
            oddy as MetricStats with best / average / worst ...).
        cells: numpy structured array, one record per element, fields scaled_jacobian,
            condition, oddy, min_corner_jacobian (float64), inverted, degenerate (bool); the
            properties below are views of its fields (no copies).
        name: shown in the table (the file name for a mesh read from a file).

    str(quality) is the table of `hexflow quality`; quality.to_dict() its JSON (`--format json`).
    """

    def __init__(self, summary, cells, name="arrays"):
        self.summary = summary
        self.cells = cells
        self.name = name

    scaled_jacobian = property(lambda self: self.cells["scaled_jacobian"],
                               doc="per-element scaled Jacobian (1 best, <= 0 inverted)")
    condition = property(lambda self: self.cells["condition"],
                         doc="per-element condition number (1 best)")
    oddy = property(lambda self: self.cells["oddy"], doc="per-element Oddy metric (0 best)")
    min_corner_jacobian = property(lambda self: self.cells["min_corner_jacobian"],
                                   doc="per-element smallest corner determinant (not normalised)")
    inverted = property(lambda self: self.cells["inverted"],
                        doc="per-element flag: a corner Jacobian <= 0")
    degenerate = property(lambda self: self.cells["degenerate"],
                          doc="per-element flag: zero-length edge or zero corner Jacobian")

    def to_dict(self):
        """The summary as `hexflow quality --format json` prints it (without timing)."""
        return self.summary.to_dict()

    def __len__(self):
        return len(self.cells)

    def __str__(self):
        s = self.summary

        def triple(m):
            return "{} / {} / {}".format(_g(m.best), _g(m.average), _g(m.worst))

        row = "{:<28} {:>9} {:>8} {:>10}  {:<34} {:<34} {:<34}\n"
        text = row.format("mesh", "quads" if s.element == "quad" else "hexes", "inverted",
                          "degenerate", "scaled Jacobian best/avg/worst",
                          "condition best/avg/worst", "Oddy best/avg/worst")
        text += row.format(self.name, s.elements, s.inverted, s.degenerate,
                           triple(s.scaled_jacobian), triple(s.condition), triple(s.oddy))
        if s.inverted + s.degenerate > 0:
            def valid(m):
                return "avg {} / worst {}".format(_g(m.average_valid), _g(m.worst_valid))
            text += row.format("  valid elements only", s.elements - s.inverted - s.degenerate,
                               "-", "-", valid(s.scaled_jacobian), valid(s.condition),
                               valid(s.oddy))
        text += ("(averages over the non-degenerate elements; acceptable share: scaled Jacobian "
                 "{:.1f} %, condition {:.1f} %, Oddy {:.1f} %)".format(
                     100 * s.scaled_jacobian.acceptable, 100 * s.condition.acceptable,
                     100 * s.oddy.acceptable))
        text += "\n(standard deviation: scaled Jacobian {}, condition {}, Oddy {})".format(
            _g(s.scaled_jacobian.stddev), _g(s.condition.stddev), _g(s.oddy.stddev))
        return text

    def __repr__(self):
        return "<hexflow.Quality of {} {}es, {} inverted>".format(
            self.summary.elements, self.summary.element, self.summary.inverted)


class Mesh:
    """A hex mesh or quad surface as numpy arrays.

    Attributes:
        kind: "hex" or "quad".
        points: (n, 3) float64 coordinates.
        cells: (m, 8) hexahedra or (m, 4) quads, int32 vertex ids in VTK node order.
        point_fields, cell_fields: dict name -> float64 array (one value per point / cell).
        warnings: list of the reader's and the input checks' warnings.
        format: the file format read ("vtk-legacy", "vtu", "gmsh", "medit", "obj", "off", "ply"),
            or None.
        name: the file name, or "arrays".
    """

    def __init__(self, points, cells, point_fields=None, cell_fields=None, warnings=(),
                 format=None, name="arrays"):
        self.points = points
        self.cells = cells
        self.kind = "hex" if np.shape(cells)[-1] == 8 else "quad"
        self.point_fields = dict(point_fields or {})
        self.cell_fields = dict(cell_fields or {})
        self.warnings = list(warnings)
        self.format = format
        self.name = name

    def __repr__(self):
        return "<hexflow.Mesh {}: {} points, {} {}es>".format(
            self.name, len(self.points), len(self.cells), self.kind)


def mesh_parts(points, cells, point_fields, cell_fields):
    """(points, cells, point_fields, cell_fields): the arguments as given, or, when `points` is
    a Mesh and cells is None, its arrays and (unless given) its fields."""
    if cells is None and isinstance(points, Mesh):
        m = points
        return (m.points, m.cells, m.point_fields if point_fields is None else point_fields,
                m.cell_fields if cell_fields is None else cell_fields)
    if cells is None:
        raise TypeError("cells: missing (give points and cells, or a hexflow.Mesh)")
    return points, cells, point_fields, cell_fields


class ImproveError(_core.Error):
    """improve() refused its result: a stage failed (mode flow or optimize), or the result has
    more inverted elements than the input and allow_more_inverted was not given. The message is
    the CLI's; the attributes points and report hold the result anyway."""

    def __init__(self, message, points=None, report=None):
        super().__init__(message)
        self.points = points
        self.report = report


class CompareRow:
    """One mode of compare(): original, optimize, flow or combined.

    Attributes:
        mode: "original", "optimize", "flow" or "combined".
        quality: QualitySummary of the mode's result.
        cells: per-element quality (structured array, as Quality.cells).
        points: the mode's resulting (n, 3) coordinates.
        seconds: run time of the mode (combined includes the reused optimisation's seconds).
        status: "ok" or "failed: <message>".
        selected: combined's selected candidate ("" for the other modes).
        measure, measure_change: "volume" (or "area" for open surfaces) and its relative change.
        stages: list of Stage (empty for original).
        worst_elements: the 10 worst elements of the result (lowest scaled Jacobian first), each
            a dict as in `hexflow quality --worst` (id, id_1based, centroid, scaled_jacobian,
            condition, oddy, inverted, degenerate).
        max_surface_distance_diagonal, boundary_vertices_off_surface: hex meshes, modes other
            than original: the boundary's largest distance to its surface (relative to the
            surface's bounding-box diagonal) and how many boundary vertices are off it; None
            otherwise.
    """

    def __init__(self, d):
        for key in ("mode", "quality", "cells", "points", "seconds", "status", "selected",
                    "measure", "measure_change", "stages"):
            setattr(self, key, d[key])
        self._json = d["json"]
        self.worst_elements = list(self._json["worst_elements"])
        self.max_surface_distance_diagonal = self._json.get("max_surface_distance_diagonal")
        self.boundary_vertices_off_surface = self._json.get("boundary_vertices_off_surface")

    def to_dict(self):
        """The row of the CLI's table.json (`hexflow compare --json`, under "modes")."""
        return dict(self._json)

    def __repr__(self):
        return "<hexflow.CompareRow {}: {} inverted, worst scaled Jacobian {:.3f}>".format(
            self.mode, self.quality.inverted, self.quality.scaled_jacobian.worst)


class Comparison:
    """The four rows of compare() (original, optimize, flow, combined), in that order.

    Index by position or by mode name (comparison["combined"]); str() is the CLI's table.md;
    to_dict() is its table.json for one mesh ("options", "element", "modes")."""

    def __init__(self, rows, options, element, name="arrays", warnings=()):
        self.rows = [CompareRow(r) for r in rows]
        self.options = options
        self.element = element
        self.name = name
        self.warnings = list(warnings)

    def __iter__(self):
        return iter(self.rows)

    def __len__(self):
        return len(self.rows)

    def __getitem__(self, key):
        if isinstance(key, str):
            for r in self.rows:
                if r.mode == key:
                    return r
            raise KeyError(key)
        return self.rows[key]

    def to_dict(self):
        return {"options": dict(self.options), "element": self.element,
                "modes": {r.mode: r.to_dict() for r in self.rows}}

    def table(self):
        """The comparison table as markdown (the CLI's table.md)."""
        def fixed3(v):
            return _metric_text(v, ".3f")

        def g3(v):
            return _metric_text(v, ".3g") if abs(v) >= 1000 else _metric_text(v, ".3f")

        def triple(m, sj):
            f = fixed3 if sj else g3
            return "{}, {}, {}".format(f(m.best), f(m.average), f(m.worst))

        t = ("| mesh | mode | elements | inverted | degenerate | scaled Jacobian (best, avg, worst) "
             "| condition (best, avg, worst) | Oddy (best, avg, worst) | seconds |\n"
             "| --- | --- | ---: | ---: | ---: | --- | --- | --- | ---: |\n")
        for r in self.rows:
            q = r.quality
            mode = r.mode if r.status == "ok" else r.mode + " (failed)"
            t += "| {} | {} | {} | {} | {} | {} | {} | {} | {:.2f} |\n".format(
                self.name, mode, q.elements, q.inverted, q.degenerate,
                triple(q.scaled_jacobian, True), triple(q.condition, False),
                triple(q.oddy, False), r.seconds)
        return t

    __str__ = table

    def __repr__(self):
        return "<hexflow.Comparison of {} modes on {} {}es>".format(
            len(self.rows), self.rows[0].quality.elements, self.element)

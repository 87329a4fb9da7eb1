// hexflow._core: the library's quality, pipeline and file functions on numpy arrays. The public
// module is the package hexflow (python/hexflow/__init__.py), which wraps these with keyword
// arguments, docstrings and result classes. Every call releases the GIL while the library works.
#include <chrono>
#include <cmath>
#include <exception>
#include <memory>
#include <type_traits>
#include <string>
#include <vector>

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "arrays.h"
#include "json_py.h"
#include "drivers/option_names.h"
#include "improve/compare.h"
#include "improve/pipeline.h"
#include "mesh/errors.h"
#include "mesh/io/mesh_io.h"
#include "mesh/validate.h"
#include "metrics/mesh_quality.h"
#include "options.h"
#include "report/report_json.h"

namespace py = pybind11;
using namespace hexflow;
using namespace hexflow::py_bindings;

namespace {

// ---- exceptions: hexflow.Error and its subclasses, raised with the library's message ----

struct ErrorTypes {
  py::handle error, parse, io, mesh, options;
};
ErrorTypes g_errors;

py::handle new_exception(py::module_& m, const char* name, py::tuple bases, const char* doc) {
  const std::string full = std::string("hexflow.") + name;
  PyObject* t = PyErr_NewExceptionWithDoc(full.c_str(), doc, bases.ptr(), nullptr);
  if (!t) throw py::error_already_set();
  m.attr(name) = py::handle(t);
  return t;
}

void set_error(py::handle type, const std::exception& e) { PyErr_SetString(type.ptr(), e.what()); }

void register_exceptions(py::module_& m) {
  py::handle exc(PyExc_Exception), value(PyExc_ValueError), os(PyExc_OSError);
  g_errors.error = new_exception(m, "Error", py::make_tuple(exc),
                                 "Base of every error of the hexflow library.");
  g_errors.parse = new_exception(
      m, "ParseError", py::make_tuple(g_errors.error),
      "A file could not be read (malformed, truncated, bad counts). The message names the file "
      "and the line or byte offset; attributes file, line (-1 for binary data), byte_offset.");
  g_errors.io = new_exception(m, "IoError", py::make_tuple(g_errors.error, os),
                              "A file could not be opened or written.");
  g_errors.mesh = new_exception(
      m, "MeshError", py::make_tuple(g_errors.error, value),
      "A mesh is not usable: vertex index out of range, non-finite coordinate, repeated vertex in "
      "an element, duplicate elements, no elements. The message names the element.");
  g_errors.options = new_exception(m, "OptionsError", py::make_tuple(g_errors.error, value),
                                   "An option has an invalid value or is unknown.");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ParseError& e) {
      py::object err = py::handle(g_errors.parse)(e.what());
      err.attr("file") = e.file();
      err.attr("line") = e.line();
      err.attr("byte_offset") = e.byte_offset();
      PyErr_SetObject(g_errors.parse.ptr(), err.ptr());
    } catch (const IoError& e) {
      set_error(g_errors.io, e);
    } catch (const MeshError& e) {
      set_error(g_errors.mesh, e);
    } catch (const OptionsError& e) {
      // The field as the keyword that sets it (the CLI's option with '_'): "tangent_steps must
      // be >= 0, got -3".
      std::string option = cli::option_for_field(e.owner(), e.field());
      if (option.empty()) {
        set_error(g_errors.options, e);
      } else {
        option.erase(0, 2);
        for (char& c : option) c = c == '-' ? '_' : c;
        PyErr_SetString(g_errors.options.ptr(), (option + " " + e.problem()).c_str());
      }
    } catch (const Error& e) {
      set_error(g_errors.error, e);
    }
  });
}

// ---- progress: the user's callback (and Ctrl-C) between the library's steps ----

// Thrown through the library when the callback raised or a signal arrived; the Python error is
// already set. Not a hexflow::Error, so the pipeline does not take it for a failed stage.
struct Interrupted {};

// The library copies its options (and so this function) without the GIL: the callback is held
// through a shared_ptr, whose last copy is the caller's (destroyed with the GIL held).
ProgressFn progress_fn(py::object callback) {
  auto cb = std::make_shared<py::object>(std::move(callback));
  return [cb](const std::string& stage, int step, int total) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw Interrupted{};
    if (cb->is_none()) return;
    try {
      (*cb)(stage, step, total);
    } catch (py::error_already_set& e) {
      e.restore();
      throw Interrupted{};
    }
  };
}

// Runs work() without the GIL; an Interrupted becomes the Python error that caused it.
template <class F>
auto without_gil(F&& work) {
  try {
    py::gil_scoped_release release;
    return work();
  } catch (const Interrupted&) {
    throw py::error_already_set();
  }
}

// ---- meshes from arrays ----

template <class Mesh>
ValidationReport checked(Mesh& mesh, bool fix_orientation) {
  ValidationOptions vo;
  vo.fix_orientation = fix_orientation;
  return validate(mesh, vo);
}

// The options given to run_pipeline, with the fields of the report the CLI adds.
struct ImproveReport : PipelineReport {
  py::dict options;
  std::vector<std::string> warnings;
  py::object cells = py::none();  // the reoriented cells when every hex was mirrored
  py::dict to_dict() const {
    py::dict d;
    d["options"] = options;
    for (auto kv : py::reinterpret_steal<py::dict>(to_python(hexflow::to_json(static_cast<const PipelineReport&>(*this))).release())) d[kv.first] = kv.second;
    d["warnings"] = warnings;
    d["flipped"] = !cells.is_none();
    return d;
  }
};

// One mode of hexflow.compare(): the library's row (improve/compare.h) with the mode's points
// and per-element qualities.
struct ComparedMode {
  CompareRow row;
  std::vector<Vec3> points;
  std::vector<HexQuality> hex_cells;
  std::vector<QuadQuality> quad_cells;
};

void set_cells(ComparedMode& r, std::vector<HexQuality>&& q) { r.hex_cells = std::move(q); }
void set_cells(ComparedMode& r, std::vector<QuadQuality>&& q) { r.quad_cells = std::move(q); }

template <class Mesh, class Quality>
std::vector<ComparedMode> compare_mesh(const Mesh& input, const PipelineOptions& base) {
  CompareOptions co;
  co.pipeline = base;
  std::vector<ComparedMode> rows;
  compare_modes(input, co, CompareSink<Mesh, Quality>([&](CompareRow& row, Mesh& m,
                                                          std::vector<Quality>& q) {
                  ComparedMode r;
                  r.row = std::move(row);
                  set_cells(r, std::move(q));
                  r.points = std::move(m.points());
                  rows.push_back(std::move(r));
                }));
  return rows;
}

py::array quality_array(std::vector<HexQuality>&& q) {
  const auto n = static_cast<py::ssize_t>(q.size());
  return owning_array(std::move(q), py::dtype::of<HexQuality>(), {n});
}
py::array quality_array(std::vector<QuadQuality>&& q) {
  const auto n = static_cast<py::ssize_t>(q.size());
  return owning_array(std::move(q), py::dtype::of<QuadQuality>(), {n});
}

// ---- the module's functions ----

py::tuple quality(py::handle points_obj, py::handle cells_obj) {
  const PointsArg pts = points_arg(points_obj, "points");
  const CellsArg hex_cells = cells_arg(cells_obj, "cells", pts.size, false);
  if (hex_cells.width == 8) {
    // The vertex ids are checked block by block inside the quality pass (no separate scan).
    std::vector<HexQuality> q;
    bool ok = true;
    QualitySummary s = without_gil([&] {
      ok = hex_cells.data64
               ? hex_mesh_quality_checked(pts.data, pts.size, hex_cells.data64, hex_cells.size, q)
               : hex_mesh_quality_checked(pts.data, pts.size,
                                          reinterpret_cast<const Hex*>(hex_cells.data),
                                          hex_cells.size, q);
      return ok ? summarize(q) : QualitySummary{};
    });
    if (!ok) throw_bad_cell_id(hex_cells, "cells", pts.size);
    return py::make_tuple(s, quality_array(std::move(q)));
  }
  const CellsArg cells = cells_arg(cells_obj, "cells", pts.size);
  std::vector<QuadQuality> q;
  QualitySummary s = without_gil([&] {
    const QuadMesh mesh(pts.vector(), cells.quads());
    q = quad_mesh_quality(mesh);
    return summarize(q);
  });
  return py::make_tuple(s, quality_array(std::move(q)));
}

py::tuple validate_arrays(py::handle points_obj, py::handle cells_obj, bool fix_orientation) {
  const PointsArg pts = points_arg(points_obj, "points");
  const CellsArg cells = cells_arg(cells_obj, "cells", pts.size);
  if (cells.width == 8) {
    HexMesh mesh(pts.vector(), cells.hexes());
    const ValidationReport r = without_gil([&] { return checked(mesh, fix_orientation); });
    std::vector<Hex> hexes = mesh.hexes();
    return py::make_tuple(r.warnings, r.flipped ? py::object(cells_array(std::move(hexes))) : py::none());
  }
  QuadMesh mesh(pts.vector(), cells.quads());
  const ValidationReport r = without_gil([&] { return checked(mesh, fix_orientation); });
  return py::make_tuple(r.warnings, py::none());
}

template <class Mesh>
py::tuple improve_mesh(Mesh& mesh, PipelineOptions o, py::object progress) {
  ImproveReport report;
  o.progress = progress_fn(progress);
  const ValidationReport v = without_gil([&] { return checked(mesh, true); });
  static_cast<PipelineReport&>(report) = without_gil([&] { return run_pipeline(mesh, o); });
  report.options = options_dict(o);
  report.warnings = v.warnings;
  if constexpr (std::is_same_v<Mesh, HexMesh>)
    if (v.flipped) report.cells = cells_array(std::vector<Hex>(mesh.hexes()));
  return py::make_tuple(points_array(std::move(mesh.points())), std::move(report));
}

py::tuple improve(py::handle points_obj, py::handle cells_obj, const std::string& mode,
                  const py::dict& kwargs, py::object progress) {
  PipelineOptions o = pipeline_options(kwargs);
  o.mode = parse_pipeline_mode(mode);
  const PointsArg pts = points_arg(points_obj, "points");
  const CellsArg cells = cells_arg(cells_obj, "cells", pts.size);
  if (cells.width == 8) {
    HexMesh mesh(pts.vector(), cells.hexes());
    return improve_mesh(mesh, o, progress);
  }
  QuadMesh mesh(pts.vector(), cells.quads());
  return improve_mesh(mesh, o, progress);
}

py::list compare(py::handle points_obj, py::handle cells_obj, const py::dict& kwargs,
                 py::object progress) {
  PipelineOptions o = pipeline_options(kwargs);
  o.progress = progress_fn(progress);
  const PointsArg pts = points_arg(points_obj, "points");
  const CellsArg cells = cells_arg(cells_obj, "cells", pts.size);
  std::vector<ComparedMode> rows;
  std::vector<std::string> warnings;
  if (cells.width == 8) {
    HexMesh mesh(pts.vector(), cells.hexes());
    rows = without_gil([&] {
      warnings = checked(mesh, true).warnings;
      return compare_mesh<HexMesh, HexQuality>(mesh, o);
    });
  } else {
    QuadMesh mesh(pts.vector(), cells.quads());
    rows = without_gil([&] {
      warnings = checked(mesh, true).warnings;
      return compare_mesh<QuadMesh, QuadQuality>(mesh, o);
    });
  }
  py::dict options = options_dict(o);
  options.attr("pop")("mode");
  py::list out;
  for (ComparedMode& m : rows) {
    const CompareRow& r = m.row;
    py::dict d;
    d["mode"] = r.mode;
    d["quality"] = r.quality;
    d["seconds"] = r.seconds;
    d["status"] = r.status_text();
    d["selected"] = r.selected;
    d["measure"] = r.measure;
    d["measure_change"] = r.measure_change;
    d["stages"] = r.stages;
    d["json"] = to_python(to_json(r));
    d["points"] = points_array(std::move(m.points));
    d["cells"] = m.hex_cells.empty() ? quality_array(std::move(m.quad_cells))
                                     : quality_array(std::move(m.hex_cells));
    d["options"] = options;
    d["warnings"] = warnings;
    out.append(d);
  }
  return out;
}

py::dict fields_dict(Fields& fields) {
  py::dict d;
  for (auto& kv : fields) d[py::str(kv.first)] = values_array(std::move(kv.second));
  return d;
}

py::dict read_file(const std::string& path, bool validate) {
  ReadOptions ro;
  ro.validate = validate;
  ReadResult r = without_gil([&] { return read_mesh(path, ro); });
  py::dict d;
  d["kind"] = r.kind == MeshKind::hex ? "hex" : "quad";
  d["format"] = r.format;
  d["warnings"] = r.warnings;
  if (r.kind == MeshKind::hex) {
    d["points"] = points_array(std::move(r.hex.points()));
    d["cells"] = cells_array(std::vector<Hex>(r.hex.hexes()));
    d["point_fields"] = fields_dict(r.hex.point_fields());
    d["cell_fields"] = fields_dict(r.hex.cell_fields());
  } else {
    d["points"] = points_array(std::move(r.quad.points()));
    d["cells"] = cells_array(std::vector<Quad>(r.quad.quads()));
    d["point_fields"] = fields_dict(r.quad.point_fields());
    d["cell_fields"] = fields_dict(r.quad.cell_fields());
  }
  return d;
}

void fill_fields(Fields& out, py::handle fields, std::size_t n, const char* what) {
  if (fields.is_none()) return;
  if (!py::isinstance<py::dict>(fields))
    throw py::value_error(std::string(what) + ": expected a dict {name: values}");
  for (auto kv : py::reinterpret_borrow<py::dict>(fields)) {
    const std::string name = py::str(kv.first).cast<std::string>();
    const std::string arg = std::string(what) + "['" + name + "']";
    py::array a = py::module_::import("numpy").attr("asarray")(kv.second);
    const char kind = a.dtype().kind();
    if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b')
      throw py::value_error(arg + ": expected numbers, got dtype " + py::str(a.dtype()).cast<std::string>());
    if (a.ndim() != 1 || static_cast<std::size_t>(a.shape(0)) != n)
      throw py::value_error(arg + ": expected one value per " +
                            (std::string(what) == "point_fields" ? "point" : "cell") + " (" +
                            std::to_string(n) + ")");
    auto v = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
    out[name] = std::vector<double>(v.data(), v.data() + n);
  }
}

void write_file(const std::string& path, py::handle points_obj, py::handle cells_obj,
           py::handle point_fields, py::handle cell_fields, bool binary,
           const std::string& vtk_version, const std::string& gmsh_version, bool fields) {
  if (vtk_version != "4.2" && vtk_version != "5.1")
    throw OptionsError("vtk_version must be \"4.2\" or \"5.1\", not \"" + vtk_version + "\"");
  WriteOptions wo;
  wo.binary = binary;
  wo.vtk_legacy_51 = vtk_version == "5.1";
  wo.gmsh_version = gmsh_version;
  wo.write_fields = fields;
  const PointsArg pts = points_arg(points_obj, "points");
  const CellsArg cells = cells_arg(cells_obj, "cells", pts.size);
  auto finish = [&](auto& mesh, std::size_t ncells) {
    fill_fields(mesh.point_fields(), point_fields, pts.size, "point_fields");
    fill_fields(mesh.cell_fields(), cell_fields, ncells, "cell_fields");
    without_gil([&] {
      checked(mesh, false);
      write_mesh(path, mesh, wo);
      return 0;
    });
  };
  if (cells.width == 8) {
    HexMesh mesh(pts.vector(), cells.hexes());
    finish(mesh, cells.size);
  } else {
    QuadMesh mesh(pts.vector(), cells.quads());
    finish(mesh, cells.size);
  }
}

// For bench/bench_python_quality.py: seconds of the library's own quality pass on a HexMesh
// built from the arrays (the copy not timed), as `hexflow quality` times it (metrics + summary).
double library_quality_seconds(py::handle points_obj, py::handle cells_obj) {
  const PointsArg pts = points_arg(points_obj, "points");
  const CellsArg cells = cells_arg(cells_obj, "cells", pts.size);
  if (cells.width != 8) throw py::value_error("cells: expected hexahedra");
  return without_gil([&] {
    const HexMesh mesh(pts.vector(), cells.hexes());
    const auto t0 = std::chrono::steady_clock::now();
    const QualitySummary s = summarize(hex_mesh_quality(mesh));
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return s.elements > 0 ? seconds : 0.0;
  });
}

py::list options() {
  py::list l;
  for (const OptionInfo& o : option_infos()) l.append(py::make_tuple(o.name, o.type, o.help, o.default_value));
  return l;
}

// ---- classes ----

void bind_classes(py::module_& m) {
  py::class_<MetricStats>(m, "MetricStats",
                          "One metric over a mesh (scaled Jacobian, condition number or Oddy).")
      .def_readonly("best", &MetricStats::best, "best value over the non-degenerate elements")
      .def_readonly("average", &MetricStats::average, "average over the non-degenerate elements")
      .def_readonly("worst", &MetricStats::worst, "worst value over all elements")
      .def_readonly("worst_valid", &MetricStats::worst_valid,
                    "worst over the elements neither inverted nor degenerate")
      .def_readonly("average_valid", &MetricStats::average_valid,
                    "average over the elements neither inverted nor degenerate")
      .def_readonly("stddev", &MetricStats::stddev,
                    "standard deviation over the non-degenerate elements")
      .def_readonly("stddev_valid", &MetricStats::stddev_valid,
                    "standard deviation over the elements neither inverted nor degenerate")
      .def_readonly("acceptable", &MetricStats::acceptable,
                    "share (0..1) of all elements inside Verdict's acceptable range")
      .def_readonly("hist_lo", &MetricStats::hist_lo, "lower end of the histogram")
      .def_readonly("hist_hi", &MetricStats::hist_hi, "upper end of the histogram")
      .def_readonly("histogram", &MetricStats::histogram,
                    "counts of equal-width bins over [hist_lo, hist_hi] (values outside are "
                    "counted in the first / last bin)")
      .def("__repr__", [](const MetricStats& s) {
        return "MetricStats(best=" + py::repr(py::float_(s.best)).cast<std::string>() +
               ", average=" + py::repr(py::float_(s.average)).cast<std::string>() +
               ", worst=" + py::repr(py::float_(s.worst)).cast<std::string>() + ")";
      });

  py::class_<QualitySummary>(
      m, "QualitySummary",
      "The quality row of a mesh as `hexflow quality` prints it: counts and, per metric, best / "
      "average / worst (averages over the non-degenerate elements).")
      .def_readonly("element", &QualitySummary::element, "'hex' or 'quad'")
      .def_readonly("elements", &QualitySummary::elements, "number of elements")
      .def_readonly("inverted", &QualitySummary::inverted, "elements with a corner Jacobian <= 0")
      .def_readonly("degenerate", &QualitySummary::degenerate,
                    "elements with a zero-length edge or a zero corner Jacobian")
      .def_readonly("scaled_jacobian", &QualitySummary::scaled_jacobian, "MetricStats")
      .def_readonly("condition", &QualitySummary::condition, "MetricStats")
      .def_readonly("oddy", &QualitySummary::oddy, "MetricStats")
      .def("to_dict", [](const QualitySummary& s) { return to_python(to_json(s)); },
           "The summary as `hexflow quality --format json` gives it (without timing).")
      .def("__repr__", [](const QualitySummary& s) {
        return "QualitySummary(element='" + s.element + "', elements=" + std::to_string(s.elements) +
               ", inverted=" + std::to_string(s.inverted) + ", degenerate=" +
               std::to_string(s.degenerate) + ")";
      });

  py::class_<PipelineStage>(m, "Stage", "One stage of the pipeline (flow, optimize, fallback, smart).")
      .def_readonly("name", &PipelineStage::name, "'flow', 'optimize', 'fallback' or 'smart'")
      .def_property_readonly("status", &PipelineStage::status_text,
                    "'ok', 'kept', 'discarded' or 'failed: <message>'")
      .def_readonly("seconds", &PipelineStage::seconds)
      .def_readonly("after", &PipelineStage::after, "QualitySummary after the stage")
      .def_readonly("inverted_fixed", &PipelineStage::inverted_fixed,
                    "inverted elements before the stage minus after")
      .def_readonly("bad_fixed", &PipelineStage::bad_fixed,
                    "bad elements (inverted, degenerate, below the thresholds) before minus after")
      .def_property_readonly("detail", [](const PipelineStage& s) { return to_python(stage_report_json(s)); },
                             "the stage's own report (dict)")
      .def("__repr__", [](const PipelineStage& s) {
        return "Stage(name='" + s.name + "', status='" + s.status_text() + "')";
      });

  py::class_<ImproveReport>(
      m, "ImproveReport",
      "What hexflow.improve() did: quality before and after, the stages, the selected candidate "
      "(combined), the options; to_dict() gives the JSON report of `hexflow improve --json`.")
      .def_readonly("element", &ImproveReport::element, "'hex' or 'quad'")
      .def_property_readonly("mode", [](const ImproveReport& r) { return to_string(r.mode); })
      .def_readonly("before", &ImproveReport::before, "QualitySummary of the input")
      .def_readonly("after", &ImproveReport::after, "QualitySummary of the result")
      .def_readonly("bad_before", &ImproveReport::bad_before)
      .def_readonly("bad_after", &ImproveReport::bad_after)
      .def_readonly("measure", &ImproveReport::measure, "'volume' or 'area'")
      .def_readonly("measure_before", &ImproveReport::measure_before)
      .def_readonly("measure_after", &ImproveReport::measure_after)
      .def_readonly("stages", &ImproveReport::stages, "list of Stage")
      .def_readonly("selected", &ImproveReport::selected,
                    "combined: 'input', 'flow', 'flow+optimize' or 'optimize' (+ '+smart')")
      .def_property_readonly(
          "failed",
          [](const ImproveReport& r) { return r.failed.empty() ? std::string() : "failed: " + r.failed; },
          "single modes: why the stage failed")
      .def_readonly("seconds", &ImproveReport::seconds)
      .def_readonly("options", &ImproveReport::options, "the options used ({keyword: value})")
      .def_readonly("warnings", &ImproveReport::warnings, "the input checks' warnings")
      .def_readonly("cells", &ImproveReport::cells,
                    "the cells reoriented (top and bottom swapped) when every hex was mirrored, "
                    "else None")
      .def("to_dict", &ImproveReport::to_dict)
      .def("__repr__", [](const ImproveReport& r) {
        return "ImproveReport(mode='" + to_string(r.mode) + "', inverted " +
               std::to_string(r.before.inverted) + " -> " + std::to_string(r.after.inverted) +
               (r.selected.empty() ? "" : ", selected='" + r.selected + "'") + ")";
      });
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "HexFlow's C++ library on numpy arrays (use the package hexflow).";
  PYBIND11_NUMPY_DTYPE(HexQuality, scaled_jacobian, condition, oddy, min_corner_jacobian,
                       inverted, degenerate);
  PYBIND11_NUMPY_DTYPE(QuadQuality, scaled_jacobian, condition, oddy, min_corner_jacobian,
                       inverted, degenerate);
  register_exceptions(m);
  bind_classes(m);
  m.def("quality", &quality, py::arg("points"), py::arg("cells"));
  m.def("validate", &validate_arrays, py::arg("points"), py::arg("cells"),
        py::arg("fix_orientation") = false);
  m.def("improve", &improve, py::arg("points"), py::arg("cells"), py::arg("mode"),
        py::arg("options"), py::arg("progress"));
  m.def("compare", &compare, py::arg("points"), py::arg("cells"), py::arg("options"),
        py::arg("progress"));
  m.def("read", &read_file, py::arg("path"), py::arg("validate") = true);
  m.def("write", &write_file, py::arg("path"), py::arg("points"), py::arg("cells"),
        py::arg("point_fields"), py::arg("cell_fields"), py::arg("binary"),
        py::arg("vtk_version"), py::arg("gmsh_version"), py::arg("fields"));
  m.def("options", &options);
  m.def("_library_quality_seconds", &library_quality_seconds, py::arg("points"), py::arg("cells"));
  m.def("_input_copies", &input_copies,
        "How many input arrays were converted (copied) so far; a C-contiguous float64 points "
        "array and a C-contiguous int32 or int64 cells array are read in place.");
}

// hexflow improve IN OUT [--mode combined|flow|optimize] [options]: improve a hex mesh or a quad
// surface (improve/pipeline.h), print quality before/after, write OUT atomically.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "drivers/command.h"
#include "report/report_json.h"
#include "drivers/metric_text.h"
#include "drivers/output_check.h"
#include "drivers/pipeline_flags.h"
#include "drivers/progress.h"
#include "mesh/io/atomic_file.h"
#include "mesh/io/mesh_io.h"
#include "mesh/surface_projection.h"
#include "metrics/worst_elements.h"

namespace hexflow::cli {
namespace {

struct ImproveArgs {
  std::string input, output, report;
  PipelineFlags flags;
  bool quiet = false, json = false, allow_more_inverted = false, allow_inverted = false;
  bool binary = false;
  bool quality_fields = false;
  bool drop_other_cells = false;
  bool progress = false;  // --progress: show progress even when stderr is not a terminal
};

std::string num(double v) { return metric_text(v, "{:.4g}"); }

void print_quality_table(const PipelineReport& r) {
  auto row = [](const char* name, const QualitySummary& s, std::size_t bad) {
    fmt::print("  {:<8} {:>9} {:>10} {:>6} {:>9} {:>9} {:>10} {:>9} {:>10}\n", name, s.inverted,
               s.degenerate, bad, num(s.scaled_jacobian.worst), num(s.scaled_jacobian.average),
               num(s.condition.worst), num(s.condition.average), num(s.oddy.worst));
  };
  fmt::print("  {:<8} {:>9} {:>10} {:>6} {:>9} {:>9} {:>10} {:>9} {:>10}\n", "", "inverted",
             "degenerate", "bad", "SJ worst", "SJ avg", "cond worst", "cond avg", "oddy worst");
  row("before", r.before, r.bad_before);
  row("after", r.after, r.bad_after);
}

// A stage's effect on a count: "3 fixed", "5 more", "unchanged".
std::string change_text(long long fixed) {
  if (fixed == 0) return "unchanged";
  return fixed > 0 ? fmt::format("{} fixed", fixed) : fmt::format("{} more", -fixed);
}

// A relative change in per cent: "0 %" when exactly none, small ones in significant digits
// (never "-0.0000 %").
std::string percent_text(double change) {
  const double p = 100 * change;
  if (p == 0) return "0 %";
  if (std::abs(p) < 0.01) return fmt::format("{:+.2g} %", p);
  return fmt::format("{:+.4f} %", p);
}

void print_stages(const PipelineReport& r) {
  for (const PipelineStage& s : r.stages) {
    fmt::print("  stage {:<9} {:>8.2f} s  inverted {:<13} bad {:<13} SJ worst {:>8}  {}\n", s.name,
               s.seconds, change_text(s.inverted_fixed), change_text(s.bad_fixed),
               num(s.after.scaled_jacobian.worst), s.status_text());
    // Elements the optimiser found it cannot fix, and why (all of them in the JSON report).
    if (s.optimize && !s.optimize->unfixable.empty()) {
      const std::vector<UnfixableElement>& u = s.optimize->unfixable;
      fmt::print("    {} {} cannot be fixed with this freedom (listed with reasons in the report's "
                 "\"unfixable\"), e.g.\n",
                 u.size(), r.element == "hex" ? "hexes" : "quads");
      for (std::size_t i = 0; i < std::min<std::size_t>(2, u.size()); ++i)
        fmt::print("      {}\n", u[i].reason);
    }
  }
}

// The largest distance of the output's surface vertices from the input surface (the surface of a
// hex mesh is its boundary; both have the same vertex set since topology is unchanged).
double max_distance_to_input(const QuadMesh& input_surface, const QuadMesh& output_surface) {
  SurfaceProjector projector(input_surface, detect_features(input_surface));
  double worst = 0;
  for (const Vec3& p : output_surface.points()) worst = std::max(worst, projector.distance(p));
  return worst;
}

// How many of the worst elements the summary and the report list, before and after.
constexpr std::size_t kWorstListed = 5;

// The mesh's worst elements by scaled Jacobian (metrics/worst_elements.h, as `quality --worst`).
std::vector<ElementQuality> worst_of(const ReadResult& in) {
  WorstSelection sel;
  sel.worst = kWorstListed;
  return in.kind == MeshKind::hex ? worst_elements(in.hex, hex_mesh_quality(in.hex), sel)
                                  : worst_elements(in.quad, quad_mesh_quality(in.quad), sel);
}

nlohmann::json worst_json(const std::vector<ElementQuality>& list) {
  nlohmann::json a = nlohmann::json::array();
  for (const ElementQuality& e : list) a.push_back(to_json(e));
  return a;
}

// "  worst 5 before   id (0-based)  scaled Jac.  condition  inverted", then one line each.
void print_worst(const char* when, const std::vector<ElementQuality>& list) {
  fmt::print("  {:<16} {:>12} {:>12} {:>12}  {}\n", fmt::format("worst {} {}", list.size(), when),
             "id (0-based)", "scaled Jac.", "condition", "inverted");
  for (const ElementQuality& e : list)
    fmt::print("  {:<16} {:>12} {:>12} {:>12}  {}\n", "", e.id, num(e.scaled_jacobian),
               num(e.condition), e.inverted ? "yes" : (e.degenerate ? "degenerate" : "no"));
}

// Writes the report to `path` (nothing when empty); a failure is the work's failure (exit 1).
void save_report(const std::string& path, const nlohmann::json& j) {
  if (path.empty()) return;
  try {
    write_atomically(path, [&](std::ostream& os) { os << j.dump(2) << "\n"; });
  } catch (const IoError& e) {
    throw WorkFailed(e.what());
  }
}

void run(const ImproveArgs& a) {
  const PipelineOptions base = pipeline_options(a.flags);
  if (!is_supported_extension(a.output)) throw UsageError("unsupported output extension: " + a.output);
  check_outputs({a.input}, {{"OUT", a.output}, {"--report", a.report}});
  ReadOptions ro;
  ro.validation.fix_orientation = true;
  ro.keep_other_cells = !a.drop_other_cells;
  ReadResult in = read_mesh(a.input, ro);
  if (!a.quiet)
    for (const std::string& w : in.warnings) std::cerr << "hexflow: warning: " << w << "\n";
  if (in.kind == MeshKind::hex && !extension_holds_hexes(a.output))
    throw UsageError(a.output + ": this format cannot hold hexahedra (use .vtk, .vtu, .msh, .mesh, .inp, .exo)");
  if (in.kind == MeshKind::hex && in.hex.num_other_cells() > 0 && !extension_holds_other_cells(a.output))
    throw UsageError(a.output + ": this format cannot hold the input's " + std::to_string(in.hex.num_other_cells()) +
                     " non-hex cells (use .vtk, .vtu, .inp, .mesh, .exo, or --drop-other-cells)");

  const QuadMesh input_surface = in.kind == MeshKind::hex ? in.hex.boundary_surface() : in.quad;

  // Unmerged points: their vertices are boundary corners, which no mode moves.
  const std::size_t unmerged = in.validation.coincident_vertex_groups;
  std::vector<Vec3> points_before;
  if (unmerged > 0) points_before = in.kind == MeshKind::hex ? in.hex.points() : in.quad.points();

  Progress progress(!a.quiet && !a.json, a.progress);
  PipelineOptions o = base;
  SurfaceInputs surface_inputs;
  load_surface_inputs(a.flags, in.kind == MeshKind::hex ? &in.hex : nullptr, surface_inputs, o);
  // The pinned vertices' input positions, to count those that moved (a copy of them only).
  std::vector<std::pair<std::size_t, Vec3>> pinned_at;
  {
    const std::vector<Vec3>& pts = in.kind == MeshKind::hex ? in.hex.points() : in.quad.points();
    const std::vector<char>& pinned = o.surface_domain.pinned;
    for (std::size_t v = 0; v < pinned.size() && v < pts.size(); ++v)
      if (pinned[v]) pinned_at.emplace_back(v, pts[v]);
  }
  o.progress = progress.callback();
  o.optimize.on_round = progress.left_callback();
  nlohmann::json j;
  j["command"] = "improve";
  j["input"] = a.input;
  j["output"] = a.output;
  j["options"] = options_json(o);
  if (!a.flags.surface.empty()) j["options"]["surface"] = a.flags.surface;
  const std::vector<ElementQuality> worst_before = worst_of(in);
  PipelineReport r;
  try {
    r = in.kind == MeshKind::hex ? run_pipeline(in.hex, o) : run_pipeline(in.quad, o);
  } catch (const Error& e) {
    progress.clear();
    j["written"] = false;
    j["error"] = e.what();
    save_report(a.report, j);
    throw;
  }
  progress.clear();
  j.update(to_json(r));
  const std::vector<ElementQuality> worst_after = worst_of(in);
  j["worst_before"] = worst_json(worst_before);
  j["worst_after"] = worst_json(worst_after);
  if (unmerged > 0) {
    const bool moved = points_before != (in.kind == MeshKind::hex ? in.hex.points() : in.quad.points());
    j["coincident_vertex_groups"] = unmerged;
    j["note"] = fmt::format(
        "{}{} groups of coincident vertices were never merged: their vertices are boundary corners "
        "of separate elements and stay fixed (merge the points of the mesh first)",
        moved ? "" : "nothing moved: ", unmerged);
  }
  {
    // Pinned vertices: where they came from, how many, how many moved (0 by construction).
    const std::vector<Vec3>& out = in.kind == MeshKind::hex ? in.hex.points() : in.quad.points();
    std::size_t moved = 0;
    for (const auto& [v, x] : pinned_at) moved += out[v] != x;
    j["fixed_vertices"] = {{"from", surface_inputs.pinned_from},
                           {"count", surface_inputs.pinned},
                           {"moved", moved}};
  }
  {
    const double d = in.kind == MeshKind::hex
                         ? max_distance_to_input(input_surface, in.hex.boundary_surface())
                         : max_distance_to_input(input_surface, in.quad);  // no copy of the quads
    Vec3 lo, hi;
    bounding_box(input_surface.points(), lo, hi);
    const double diag = (hi - lo).norm();
    j["max_distance_to_input"] = d;
    j["max_distance_to_input_relative"] = diag > 0 ? d / diag : 0.0;
  }

  std::string refusal;
  if (!r.failed.empty()) refusal = "improve (" + to_string(o.mode) + ") failed: " + r.failed;
  else if (r.after.inverted > r.before.inverted && !a.allow_more_inverted)
    refusal = fmt::format(
        "the result has {} inverted elements, the input {}: not written (--allow-more-inverted to "
        "write it anyway)",
        r.after.inverted, r.before.inverted);
  j["written"] = refusal.empty();

  if (refusal.empty()) {
    WriteOptions wo;
    wo.binary = a.binary;
    try {
      if (in.kind == MeshKind::hex) {
        if (a.quality_fields) add_quality_fields(in.hex);
        write_mesh(a.output, in.hex, wo);
      } else {
        if (a.quality_fields) add_quality_fields(in.quad);
        write_mesh(a.output, in.quad, wo);
      }
    } catch (const IoError& e) {
      j["written"] = false;
      j["error"] = e.what();
      save_report(a.report, j);
      throw WorkFailed(e.what());
    }
  }
  save_report(a.report, j);
  if (a.json) {
    std::cout << j.dump(2) << "\n";
  } else if (!a.quiet) {
    fmt::print("improve ({}): {} -> {}, {} {}\n", to_string(o.mode), a.input,
               refusal.empty() ? a.output : "(not written)", r.before.elements,
               r.element == "hex" ? "hexes" : "quads");
    print_quality_table(r);
    print_stages(r);
    print_worst("before", worst_before);
    print_worst("after", worst_after);
    if (!r.selected.empty()) fmt::print("  selected: {}\n", r.selected);
    const double change = r.measure_change();
    fmt::print("  {} change: {}   ({:.6g} -> {:.6g})\n", r.measure, percent_text(change),
               r.measure_before, r.measure_after);
    fmt::print("  largest distance of the surface from the input: {:.3g} ({:.3g} of the diagonal)\n",
               j["max_distance_to_input"].get<double>(),
               j["max_distance_to_input_relative"].get<double>());
    if (r.surface) {
      const SurfaceDomainCounts& sd = r.surface->domain;
      fmt::print("  surface{}: {} corners, {} curve, {} face vertices, {} pinned ({}); {} boundary "
                 "vertices off it, largest distance {:.3g} of its diagonal\n",
                 a.flags.surface.empty() ? "" : " " + a.flags.surface, sd.corners,
                 sd.curve_vertices, sd.face_vertices, sd.pinned,
                 surface_inputs.pinned_from.empty() ? "none given" : surface_inputs.pinned_from,
                 r.surface->boundary_vertices_off_surface,
                 r.surface->max_surface_distance_diagonal);
    }
    fmt::print("  {:.2f} s\n", r.seconds);
  }
  if (unmerged > 0 && !a.quiet && !a.json)
    std::cerr << "hexflow: note: " << j["note"].get<std::string>() << "\n";
  if (!refusal.empty()) throw WorkFailed(refusal);
  // Written, but not what the user needs: a mesh with an inverted element (exit 1 unless
  // --allow-inverted); each such element is named with its reason.
  if (!r.left_inverted.empty()) {
    if (!a.quiet && !a.json)
      for (const UnfixableElement& u : r.left_inverted) fmt::print("  left inverted: {}\n", u.reason);
    if (!a.allow_inverted)
      throw WorkFailed(fmt::format("{} written with {} inverted {} (listed above and in the "
                                   "report's \"left_inverted\"; --allow-inverted: exit 0)",
                                   a.output, r.left_inverted.size(),
                                   r.element == "hex" ? "hexes" : "quads"));
  }
}

void setup(CLI::App& root) {
  auto args = std::make_shared<ImproveArgs>();
  CLI::App* cmd = root.add_subcommand(
      "improve",
      "Improve a hex mesh or quad surface: geometric flow, then local optimisation where elements "
      "are still bad (--mode combined, default), or one of the two alone");
  cmd->add_option("IN", args->input, "input mesh (.vtk .vtu .msh .mesh; quads also .obj .off .ply)")
      ->required();
  cmd->add_option("OUT", args->output, "output mesh (written atomically)")->required();
  add_pipeline_flags(*cmd, args->flags, true);
  cmd->add_option("--report", args->report, "write the report (JSON) to this file");
  cmd->add_flag("--quiet", args->quiet, "print nothing but errors (no progress)");
  cmd->add_flag("--progress", args->progress,
                "show progress on stderr even when it is not a terminal (one line a second)");
  cmd->add_flag("--json", args->json, "print the report as JSON on stdout");
  cmd->add_flag("--allow-more-inverted", args->allow_more_inverted,
                "write the result even when it has more inverted elements than the input");
  cmd->add_flag("--allow-inverted", args->allow_inverted,
                "exit 0 even when inverted elements are left (modes combined and optimize; the "
                "result is written either way)");
  cmd->add_flag("--binary", args->binary, "binary output (.vtk binary, .vtu base64, .ply binary)");
  cmd->add_flag("--quality-fields", args->quality_fields,
                "add per-cell fields scaled_jacobian, condition, oddy, inverted, degenerate");
  cmd->add_flag("--drop-other-cells", args->drop_other_cells,
                "drop the input's non-hex cells (tetra, pyramid, wedge, ...) instead of writing "
                "them back unchanged");
  cmd->callback([args] { run(*args); });
}

}  // namespace

HEXFLOW_COMMAND(40, setup);

}  // namespace hexflow::cli

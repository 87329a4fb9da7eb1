#include "report/report_json.h"

#include <string>

namespace hexflow {

namespace {

nlohmann::json stats_json(const MetricStats& s, const MetricRange& range) {
  nlohmann::json j;
  j["best"] = s.best;
  j["average"] = s.average;
  j["worst"] = s.worst;
  j["worst_valid"] = s.worst_valid;
  j["average_valid"] = s.average_valid;
  j["stddev"] = s.stddev;
  j["stddev_valid"] = s.stddev_valid;
  j["valid_over"] = "elements neither inverted nor degenerate";
  j["average_over"] = "non-degenerate elements";
  j["acceptable_range"] = {range.lo, range.hi};
  j["acceptable_share"] = s.acceptable;
  j["histogram"] = {{"lo", s.hist_lo}, {"hi", s.hist_hi}, {"counts", s.histogram},
                    {"over", "non-degenerate elements, values outside clamped to the end bins"}};
  return j;
}

template <class T>
nlohmann::json array_json(const std::vector<T>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (const T& x : v) a.push_back(to_json(x));
  return a;
}

}  // namespace

nlohmann::json to_json(const QualitySummary& q) {
  nlohmann::json j;
  j["element"] = q.element;
  j["elements"] = q.elements;
  j["inverted"] = q.inverted;
  j["degenerate"] = q.degenerate;
  j["scaled_jacobian"] = stats_json(q.scaled_jacobian, acceptable_range(q.element, Metric::scaled_jacobian));
  j["condition"] = stats_json(q.condition, acceptable_range(q.element, Metric::condition));
  j["oddy"] = stats_json(q.oddy, acceptable_range(q.element, Metric::oddy));
  return j;
}

nlohmann::json to_json(const ElementQuality& e) {
  return {{"id", e.id},
          {"id_1based", e.id + 1},
          {"centroid", {e.centroid.x(), e.centroid.y(), e.centroid.z()}},
          {"scaled_jacobian", e.scaled_jacobian},
          {"condition", e.condition},
          {"oddy", e.oddy},
          {"inverted", e.inverted},
          {"degenerate", e.degenerate}};
}

nlohmann::json to_json(const MoveCounts& m) {
  return {{"kept", m.kept}, {"shortened", m.shortened}, {"dropped", m.dropped},
          {"largest_move", m.largest_move}};
}

nlohmann::json to_json(const SurfaceDiffusionStep& s) {
  return {{"dt", s.dt},
          {"volume", s.volume},
          {"area", s.area},
          {"largest_move", s.largest_move},
          {"solver_iterations", s.solver_iterations},
          {"solver_error", s.solver_error},
          {"solver_converged", s.solver_converged}};
}

nlohmann::json to_json(const FoldRepair& r) {
  return {{"folding_quads", r.folding_quads}, {"halved", r.halved}, {"held", r.held},
          {"unfolded", r.unfolded}, {"folded_after", r.folded_after}};
}

nlohmann::json to_json(const FeatureCounts& f) {
  return {{"feature_edges", f.feature_edges},
          {"curves", f.curves},
          {"curve_vertices", f.curve_vertices},
          {"corner_vertices", f.corner_vertices}};
}

nlohmann::json to_json(const TangentRelaxationReport& r) {
  nlohmann::json steps = nlohmann::json::array();
  for (const TangentSweep& s : r.sweeps) steps.push_back(to_json(s.moves));
  return {{"sweeps", steps}, {"moves", to_json(r.moves)}, {"stop_reason", to_string(r.stop_reason)}};
}

nlohmann::json to_json(const SurfaceFlowReport& r) {
  nlohmann::json out;
  out["vertices"] = r.vertices;
  out["quads"] = r.quads;
  out["closed"] = r.closed;
  out["quality_before"] = to_json(r.quality_before);
  out["volume_before"] = r.volume_before;
  out["area_before"] = r.area_before;
  out["inverted_before"] = r.inverted_before;
  out["mean_edge_length"] = r.mean_edge_length;
  out["dt"] = r.dt;
  nlohmann::json normal_steps = nlohmann::json::array();
  for (const SurfaceNormalStep& s : r.normal_steps) {
    nlohmann::json row = to_json(s.diffusion);
    row["repair"] = to_json(s.repair);
    if (s.largest_curve_move) row["largest_curve_move"] = *s.largest_curve_move;
    row["move_rms"] = s.shape.rms;
    row["edge_correlation"] = s.shape.edge_correlation;
    row["undone"] = s.undone;
    normal_steps.push_back(std::move(row));
  }
  if (r.normal_ran) {
    out["normal_repair"] = to_json(r.normal_repair);
    out["curve_repair"] = to_json(r.curve_repair);
    out["smoothed_curves"] = r.smoothed_curves;
  }
  out["normal_steps"] = std::move(normal_steps);
  out["normal_stop_reason"] = to_string(r.normal_stop_reason);
  out["denoise_fixed_vertices"] = r.denoise_fixed_vertices;
  out["features"] = to_json(r.features);
  out["volume_offset"] = r.volume_offset;
  out["tangent_steps"] = array_json(r.tangent_steps);
  out["tangent_stop_reason"] = to_string(r.tangent_stop_reason);
  out["moves"] = to_json(r.moves);
  out["quality_after"] = to_json(r.quality_after);
  out["volume_after"] = r.volume_after;
  out["volume_change_relative"] = r.volume_change_relative;
  out["area_after"] = r.area_after;
  out["inverted_after"] = r.inverted_after;
  out["max_distance_to_input"] = r.max_distance_to_input;
  out["bounding_box_diagonal"] = r.bounding_box_diagonal;
  out["max_distance_to_input_relative"] = r.max_distance_to_input_relative;
  return out;
}

nlohmann::json to_json(const HexFlowReport& r) {
  nlohmann::json d;
  d["vertices"] = r.vertices;
  d["hexes"] = r.hexes;
  d["boundary_vertices"] = r.boundary_vertices;
  d["interior_vertices"] = r.interior_vertices;
  d["colours"] = r.colours;
  d["features"] = to_json(r.features);
  d["dt"] = r.dt;
  d["steps"] = {{"normal", r.normal_steps_done}, {"tangent", r.tangent_steps_done},
                {"interior", r.interior_steps_done}};
  nlohmann::json normal = nlohmann::json::array();
  for (const HexNormalStep& s : r.normal_steps) {
    nlohmann::json row = to_json(s.moves);
    row["dt"] = s.dt;
    row["solver_iterations"] = s.solver_iterations;
    row["solver_converged"] = s.solver_converged;
    row["move_rms"] = s.shape.rms;
    row["edge_correlation"] = s.shape.edge_correlation;
    row["undone"] = s.undone;
    normal.push_back(std::move(row));
  }
  d["normal_steps"] = std::move(normal);
  d["normal_stop_reason"] = to_string(r.normal_stop_reason);
  d["tangent_steps"] = array_json(r.tangent_steps);
  d["interior_steps"] = array_json(r.interior_steps);
  d["moves"] = {{"normal", to_json(r.normal_moves)},
                {"tangent", to_json(r.tangent_moves)},
                {"interior", to_json(r.interior_moves)},
                {"volume", to_json(r.volume_moves)}};
  d["volume_offset"] = r.volume_offset;
  d["volume_before"] = r.volume_before;
  d["volume_after"] = r.volume_after;
  d["volume_change_relative"] = r.volume_change_relative;
  d["max_distance_to_input"] = r.max_distance_to_input;
  d["bounding_box_diagonal"] = r.bounding_box_diagonal;
  d["inverted_before"] = r.inverted_before;
  d["inverted_after"] = r.inverted_after;
  d["quality_before"] = to_json(r.quality_before);
  d["quality_after"] = to_json(r.quality_after);
  d["seconds"] = r.seconds;
  return d;
}

nlohmann::json to_json(const SurfaceDomainCounts& c) {
  return {{"corners", c.corners},
          {"curve_vertices", c.curve_vertices},
          {"face_vertices", c.face_vertices},
          {"pinned", c.pinned},
          {"interior_vertices", c.interior_vertices},
          {"reference_corners", c.reference_corners},
          {"reference_curves", c.reference_curves},
          {"target", c.target},
          {"feature_angle", c.feature_angle},
          {"diagonal", c.diagonal}};
}

nlohmann::json to_json(const UnfixableElement& e) {
  return {{"element", e.element}, {"corner", e.corner}, {"reason", e.reason}};
}

nlohmann::json to_json(const OptimizeReport& r) {
  nlohmann::json j = nlohmann::json::object();
  // The stages' entries first (later ones of the same key, as a second pass's, win).
  for (const GlobalUntangle& g : r.global_untangle) {
    j["global_untangle_broken_before_" + std::to_string(g.pass)] = g.broken_before;
    j["global_untangle_broken_after_" + std::to_string(g.pass)] = g.broken_after;
  }
  if (r.sj_untangle_fixed > 0) j["sj_untangle_fixed"] = r.sj_untangle_fixed;
  if (r.max_min_worst_before) j["max_min_worst_before"] = *r.max_min_worst_before;
  if (r.max_min_rounds) j["max_min_rounds"] = *r.max_min_rounds;
  if (r.max_min_stop) j["max_min_stop"] = to_string(*r.max_min_stop);
  if (r.passes) j["passes"] = *r.passes;
  if (r.average_stage) {
    nlohmann::json runs = nlohmann::json::array();
    for (const AverageRun& a : *r.average_stage)
      runs.push_back({{"objective", to_string(a.objective)},
                      {"accepted", a.accepted},
                      {"vertices_moved", a.vertices_moved},
                      {"pair", a.pair},
                      {"average_scaled_jacobian", a.average_scaled_jacobian}});
    j["average_stage"] = std::move(runs);
  }
  if (r.held_boundary_rounds) j["held_boundary_rounds"] = *r.held_boundary_rounds;
  if (r.patient_attempt) j["patient_attempt"] = *r.patient_attempt;
  if (r.boundary_unfold_rounds) j["boundary_unfold_rounds"] = *r.boundary_unfold_rounds;
  if (r.exact_surface_rerun) j["exact_surface_rerun"] = *r.exact_surface_rerun;
  if (r.feature_curve_vertices) j["feature_curve_vertices"] = *r.feature_curve_vertices;
  if (r.feature_corner_vertices) j["feature_corner_vertices"] = *r.feature_corner_vertices;
  if (r.surface_domain) j["surface_domain"] = to_json(*r.surface_domain);
  if (r.boundary_vertices_moved) j["boundary_vertices_moved"] = *r.boundary_vertices_moved;
  if (r.boundary_vertices_off_surface)
    j["boundary_vertices_off_surface"] = *r.boundary_vertices_off_surface;
  if (r.max_surface_distance_diagonal)
    j["max_surface_distance_diagonal"] = *r.max_surface_distance_diagonal;
  j["element"] = r.element;
  j["before"] = to_json(r.before);
  j["after"] = to_json(r.after);
  j["inverted_before"] = r.inverted_before;
  j["inverted_after"] = r.inverted_after;
  j["worst_scaled_jacobian_before"] = r.worst_scaled_jacobian_before;
  j["worst_scaled_jacobian_after"] = r.worst_scaled_jacobian_after;
  j["worst_condition_before"] = r.worst_condition_before;
  j["worst_condition_after"] = r.worst_condition_after;
  j["rounds"] = r.rounds;
  j["patches_solved"] = r.patches_solved;
  j["patches_accepted"] = r.patches_accepted;
  j["vertices_moved"] = r.vertices_moved;
  j["seconds"] = r.seconds;
  j["stop_reason"] = to_string(r.stop_reason);
  j["max_surface_distance"] = r.max_surface_distance;
  j["max_surface_distance_relative"] = r.max_surface_distance_relative;
  j["unfixable"] = array_json(r.unfixable);
  return j;
}

nlohmann::json stage_report_json(const PipelineStage& s) {
  nlohmann::json j;  // null when the stage has no report (it failed)
  if (s.hex_flow) j = to_json(*s.hex_flow);
  else if (s.surface_flow) j = to_json(*s.surface_flow);
  else if (s.optimize) j = to_json(*s.optimize);
  if (s.start != OptimizeStart::none) j["start"] = s.start == OptimizeStart::input ? "input" : "flow";
  if (s.reused) j["reused"] = "the optimize mode's result on the same input and options";
  return j;
}

namespace {

nlohmann::json surface_domain_report_json(const SurfaceDomainReport& s) {
  nlohmann::json j = to_json(s.domain);
  j["boundary_vertices_off_surface"] = s.boundary_vertices_off_surface;
  j["max_surface_distance_diagonal"] = s.max_surface_distance_diagonal;
  return j;
}

}  // namespace

nlohmann::json to_json(const PipelineReport& r) {
  nlohmann::json j;
  j["element"] = r.element;
  j["mode"] = to_string(r.mode);
  j["quality_before"] = to_json(r.before);
  j["quality_after"] = to_json(r.after);
  j["bad_before"] = r.bad_before;
  j["bad_after"] = r.bad_after;
  j[r.measure + "_before"] = r.measure_before;
  j[r.measure + "_after"] = r.measure_after;
  j[r.measure + "_change"] = r.measure_change();
  nlohmann::json st = nlohmann::json::array();
  for (const PipelineStage& s : r.stages) {
    nlohmann::json e;
    e["name"] = s.name;
    e["status"] = s.status_text();
    e["seconds"] = s.seconds;
    e["inverted_fixed"] = s.inverted_fixed;
    e["bad_fixed"] = s.bad_fixed;
    e["quality_after"] = to_json(s.after);
    e["report"] = stage_report_json(s);
    st.push_back(std::move(e));
  }
  j["stages"] = std::move(st);
  if (r.surface) j["surface_domain"] = surface_domain_report_json(*r.surface);
  if (!r.selected.empty()) j["selected"] = r.selected;
  if (!r.failed.empty()) j["failed"] = "failed: " + r.failed;
  j["left_inverted"] = array_json(r.left_inverted);
  j["seconds"] = r.seconds;
  return j;
}

nlohmann::json to_json(const CompareRow& r) {
  nlohmann::json row = to_json(r.quality);
  row["seconds"] = r.seconds;
  row["status"] = r.status_text();
  if (r.mode != kCompareModes[0]) {
    row[r.measure + "_change"] = r.measure_change;
    nlohmann::json st = nlohmann::json::array();
    for (const PipelineStage& s : r.stages)
      st.push_back({{"name", s.name},
                    {"status", s.status_text()},
                    {"seconds", s.seconds},
                    {"inverted_fixed", s.inverted_fixed},
                    {"bad_fixed", s.bad_fixed},
                    {"scaled_jacobian_worst", s.after.scaled_jacobian.worst},
                    {"inverted_after", s.after.inverted}});
    row["stages"] = std::move(st);
    if (r.surface) {
      row["max_surface_distance_diagonal"] = r.surface->max_surface_distance_diagonal;
      row["boundary_vertices_off_surface"] = static_cast<int>(r.surface->boundary_vertices_off_surface);
    }
  }
  row["worst_elements"] = array_json(r.worst);
  if (!r.selected.empty()) row["selected"] = r.selected;
  return row;
}

}  // namespace hexflow

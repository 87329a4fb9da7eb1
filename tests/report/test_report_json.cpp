// The JSON serialisers of report/report_json.h: each typed result gives the documented keys
// with the typed values, optional entries appear only when set, and the status and stop-reason
// enums become the strings of the CLI's and the Python module's reports.
#include <catch2/catch.hpp>

#include <set>
#include <string>

#include "flow/hex_flow.h"
#include "mesh/generators.h"
#include "metrics/mesh_quality.h"
#include "report/report_json.h"

using namespace hexflow;

namespace {

std::set<std::string> keys(const nlohmann::json& j) {
  std::set<std::string> k;
  for (auto it = j.begin(); it != j.end(); ++it) k.insert(it.key());
  return k;
}

MoveCounts moves(std::size_t kept, std::size_t shortened, std::size_t dropped, double largest) {
  MoveCounts m;
  m.kept = kept;
  m.shortened = shortened;
  m.dropped = dropped;
  m.largest_move = largest;
  return m;
}

}  // namespace

TEST_CASE("a perfect 3x3x3 grid's summary serialises to elements 27, Verdict's hex ranges and "
          "the averages' element sets", "[report]") {
  const QualitySummary s =
      summarize(hex_mesh_quality(make_grid(3, 3, 3, Vec3(0, 0, 0), Vec3(3, 3, 3))));
  const nlohmann::json j = to_json(s);
  CHECK(keys(j) == std::set<std::string>{"element", "elements", "inverted", "degenerate",
                                         "scaled_jacobian", "condition", "oddy"});
  CHECK(j["element"] == "hex");
  CHECK(j["elements"] == 27);
  CHECK(j["inverted"] == 0);
  CHECK(keys(j["condition"]) ==
        std::set<std::string>{"best", "average", "worst", "worst_valid", "average_valid", "stddev",
                              "stddev_valid", "valid_over", "average_over", "acceptable_range",
                              "acceptable_share", "histogram"});
  CHECK(j["scaled_jacobian"]["average_over"] == "non-degenerate elements");
  CHECK(j["condition"]["best"].get<double>() == Approx(1.0));
  CHECK(j["condition"]["acceptable_range"] == nlohmann::json({1.0, 8.0}));
  CHECK(j["scaled_jacobian"]["acceptable_range"] == nlohmann::json({0.5, 1.0}));
  CHECK(j["scaled_jacobian"]["histogram"]["counts"].size() == 20);
  CHECK(j["scaled_jacobian"]["histogram"]["counts"][19] == 27);
  QualitySummary quad = s;
  quad.element = "quad";
  CHECK(to_json(quad)["scaled_jacobian"]["acceptable_range"] == nlohmann::json({0.3, 1.0}));
  CHECK(to_json(quad)["condition"]["acceptable_range"] == nlohmann::json({1.0, 4.0}));
}

TEST_CASE("move counts, fold repairs, features and elements serialise field by field", "[report]") {
  CHECK(to_json(moves(3, 2, 1, 0.5)) ==
        nlohmann::json({{"kept", 3}, {"shortened", 2}, {"dropped", 1}, {"largest_move", 0.5}}));
  FoldRepair r;
  r.folding_quads = 4;
  r.halved = 3;
  r.held = 2;
  r.unfolded = 1;
  r.folded_after = 0;
  CHECK(to_json(r) == nlohmann::json({{"folding_quads", 4}, {"halved", 3}, {"held", 2},
                                      {"unfolded", 1}, {"folded_after", 0}}));
  FeatureCounts f;
  f.feature_edges = 12;
  f.curves = 3;
  f.curve_vertices = 9;
  f.corner_vertices = 2;
  CHECK(to_json(f) == nlohmann::json({{"feature_edges", 12}, {"curves", 3}, {"curve_vertices", 9},
                                      {"corner_vertices", 2}}));
  ElementQuality e;
  e.id = 6;
  e.centroid = Vec3(1, 2, 3);
  e.scaled_jacobian = -0.5;
  e.inverted = true;
  const nlohmann::json je = to_json(e);
  CHECK(je["id"] == 6);
  CHECK(je["id_1based"] == 7);
  CHECK(je["centroid"] == nlohmann::json({1.0, 2.0, 3.0}));
  CHECK(je["inverted"] == true);
  CHECK(je["degenerate"] == false);
}

TEST_CASE("a hex flow report serialises its per-step records, move totals by kind and step "
          "counts", "[report]") {
  HexFlowReport r;
  r.hexes = 8;
  r.normal_steps_done = 1;
  r.tangent_steps_done = 2;
  r.interior_steps_done = 3;
  HexNormalStep n;
  n.moves = moves(5, 0, 1, 0.25);
  n.dt = 0.125;
  n.solver_iterations = 7;
  n.shape.rms = 0.0625;
  n.shape.edge_correlation = 0.75;
  n.undone = true;
  r.normal_steps = {n};
  r.normal_stop_reason = NormalStop::shape;
  r.tangent_steps = {moves(1, 0, 0, 0.1), moves(2, 0, 0, 0.2)};
  r.interior_steps = {moves(1, 1, 1, 0.3), moves(0, 0, 0, 0), moves(4, 0, 0, 0.4)};
  r.interior_moves = moves(5, 1, 1, 0.4);
  r.inverted_before = 2;
  r.volume_offset = 0.5;
  r.volume_moves = moves(3, 0, 0, 0.5);
  const nlohmann::json j = to_json(r);
  CHECK(j["volume_offset"] == 0.5);
  CHECK(j["moves"]["volume"]["kept"] == 3);
  CHECK(keys(j) == std::set<std::string>{
                       "vertices", "hexes", "boundary_vertices", "interior_vertices", "colours",
                       "features", "dt", "steps", "normal_steps", "normal_stop_reason",
                       "tangent_steps", "interior_steps", "moves", "volume_offset", "volume_before", "volume_after", "volume_change_relative",
                       "max_distance_to_input", "bounding_box_diagonal", "inverted_before",
                       "inverted_after", "quality_before", "quality_after", "seconds"});
  CHECK(j["steps"] == nlohmann::json({{"normal", 1}, {"tangent", 2}, {"interior", 3}}));
  CHECK(j["normal_steps"][0] == nlohmann::json({{"kept", 5}, {"shortened", 0}, {"dropped", 1},
                                                {"largest_move", 0.25}, {"dt", 0.125},
                                                {"solver_iterations", 7}, {"solver_converged", true},
                                                {"move_rms", 0.0625}, {"edge_correlation", 0.75},
                                                {"undone", true}}));
  CHECK(j["normal_stop_reason"] == "shape");
  CHECK(j["tangent_steps"].size() == 2);
  CHECK(j["interior_steps"].size() == 3);
  CHECK(j["moves"]["interior"]["kept"] == 5);
  CHECK(keys(j["moves"]) == std::set<std::string>{"normal", "tangent", "interior", "volume"});
  CHECK(j["inverted_before"] == 2);
}

TEST_CASE("a real hex flow's JSON agrees with its typed report", "[report]") {
  HexMesh mesh = make_grid(4, 4, 4, Vec3(0, 0, 0), Vec3(4, 4, 4));
  mesh.points()[1 + 5 * (1 + 5 * 1)] += Vec3(0.3, 0.2, 0.1);
  const HexFlowReport r = flow_hex(mesh, HexFlowOptions{});
  const nlohmann::json j = to_json(r);
  CHECK(j["moves"]["interior"]["kept"] == r.interior_moves.kept);
  CHECK(j["interior_steps"].size() == r.interior_steps.size());
  CHECK(j["steps"]["interior"] == r.interior_steps_done);
  CHECK(j["quality_after"]["elements"] == 64);
  CHECK(j["inverted_after"] == 0);
}

TEST_CASE("a surface flow report writes the normal-stage repairs only when the normal movement "
          "ran, and a step's curve move only when curves were smoothed", "[report]") {
  SurfaceFlowReport r;
  r.normal_stop_reason = NormalStop::off;
  r.tangent_stop_reason = TangentStop::no_steps;
  nlohmann::json j = to_json(r);
  CHECK(j.count("normal_repair") == 0);
  CHECK(j.count("curve_repair") == 0);
  CHECK(j.count("smoothed_curves") == 0);
  CHECK(j["normal_stop_reason"] == "off");
  CHECK(j["tangent_stop_reason"] == "no steps");
  CHECK(j["normal_steps"] == nlohmann::json::array());
  CHECK(j.count("max_distance_to_input_relative") == 1);

  r.normal_ran = true;
  r.smoothed_curves = 2;
  r.normal_stop_reason = NormalStop::solver_failed;
  SurfaceNormalStep a, b;
  a.diffusion.dt = 0.5;
  a.repair.held = 1;
  b.largest_curve_move = 0.01;
  r.normal_steps = {a, b};
  r.tangent_stop_reason = TangentStop::converged;
  j = to_json(r);
  CHECK(j["smoothed_curves"] == 2);
  CHECK(j.count("normal_repair") == 1);
  CHECK(j["normal_stop_reason"] == "solver failed");
  CHECK(j["tangent_stop_reason"] == "converged");
  CHECK(j["normal_steps"][0]["dt"] == 0.5);
  CHECK(j["normal_steps"][0]["repair"]["held"] == 1);
  CHECK(j["normal_steps"][0].count("largest_curve_move") == 0);
  CHECK(j["normal_steps"][1]["largest_curve_move"] == 0.01);
  CHECK(keys(j["normal_steps"][0]) ==
        std::set<std::string>{"dt", "volume", "area", "largest_move", "solver_iterations",
                              "solver_error", "solver_converged", "repair", "move_rms",
                              "edge_correlation", "undone"});
}

TEST_CASE("an optimize report writes its stage entries only when set, the stop reason as the "
          "CLI's string and the unfixable elements", "[report]") {
  OptimizeReport r;
  r.stop_reason = OptimizeStop::nothing_to_do;
  nlohmann::json j = to_json(r);
  CHECK(j["stop_reason"] == "nothing to do");
  CHECK(j.count("max_min_stop") == 0);
  CHECK(j.count("surface_domain") == 0);
  CHECK(j.count("average_stage") == 0);
  CHECK(j.count("exact_surface_rerun") == 0);
  CHECK(j.count("boundary_unfold_rounds") == 0);
  CHECK(j.count("patient_attempt") == 0);
  CHECK(j["unfixable"] == nlohmann::json::array());
  CHECK(j["before"]["element"] == "hex");

  r.stop_reason = OptimizeStop::no_improvement;
  r.max_min_stop = MaxMinStop::target;
  r.max_min_rounds = 4;
  r.passes = 2;
  r.global_untangle = {{0, 5, 3}, {1, 3, 0}};
  r.average_stage = std::vector<AverageRun>{{AverageRun::Objective::condition, true, 10, 1, 0.75},
                                            {AverageRun::Objective::scaled_jacobian, false, 0, 2, 0.75}};
  SurfaceDomainCounts d;
  d.corners = 8;
  d.feature_angle = 30;
  r.surface_domain = d;
  r.boundary_vertices_off_surface = 3;
  r.exact_surface_rerun = true;
  r.boundary_unfold_rounds = 6;
  r.patient_attempt = "undone";
  r.unfixable = {{12, 3, "hex 12: corner 3 ..."}};
  j = to_json(r);
  CHECK(j["stop_reason"] == "no_improvement");
  CHECK(j["max_min_stop"] == "target");
  CHECK(j["max_min_rounds"] == 4);
  CHECK(j["passes"] == 2);
  CHECK(j["global_untangle_broken_before_0"] == 5);
  CHECK(j["global_untangle_broken_after_1"] == 0);
  CHECK(j["average_stage"] ==
        nlohmann::json::array({{{"objective", "condition"}, {"accepted", true}, {"vertices_moved", 10}, {"pair", 1}, {"average_scaled_jacobian", 0.75}},
                               {{"objective", "scaled_jacobian"}, {"accepted", false}, {"vertices_moved", 0}, {"pair", 2}, {"average_scaled_jacobian", 0.75}}}));
  CHECK(keys(j["surface_domain"]) ==
        std::set<std::string>{"corners", "curve_vertices", "face_vertices", "pinned",
                              "interior_vertices", "reference_corners", "reference_curves",
                              "target", "feature_angle", "diagonal"});
  CHECK(j["surface_domain"]["feature_angle"] == 30.0);
  CHECK(j["boundary_vertices_off_surface"] == 3);
  CHECK(j["exact_surface_rerun"] == true);
  CHECK(j["boundary_unfold_rounds"] == 6);
  CHECK(j["patient_attempt"] == "undone");
  CHECK(j["unfixable"] == nlohmann::json::array({{{"element", 12}, {"corner", 3}, {"reason", "hex 12: corner 3 ..."}}}));
}

TEST_CASE("pipeline stages serialise their status as 'ok', 'kept', 'discarded' or 'failed: "
          "<message>' and their own report, null when they failed", "[report]") {
  PipelineStage failed;
  failed.name = "flow";
  failed.status = StageStatus::failed;
  failed.error = "hex flow guarantee violated";
  CHECK(failed.status_text() == "failed: hex flow guarantee violated");
  CHECK(stage_report_json(failed).is_null());

  PipelineStage opt;
  opt.name = "optimize";
  opt.optimize = OptimizeReport{};
  opt.start = OptimizeStart::input;
  CHECK(stage_report_json(opt)["start"] == "input");
  CHECK(stage_report_json(opt)["stop_reason"] == "converged");
  PipelineStage fb;
  fb.name = "fallback";
  fb.status = StageStatus::discarded;
  fb.optimize = OptimizeReport{};
  fb.reused = true;
  CHECK(fb.status_text() == "discarded");
  CHECK(stage_report_json(fb)["reused"] == "the optimize mode's result on the same input and options");

  PipelineReport r;
  r.mode = PipelineMode::flow;
  r.measure = "area";
  r.measure_before = 2;
  r.measure_after = 3;
  r.failed = "hex flow guarantee violated";
  r.stages = {failed};
  nlohmann::json j = to_json(r);
  CHECK(j["mode"] == "flow");
  CHECK(j["area_change"] == 0.5);
  CHECK(j.count("volume_change") == 0);
  CHECK(j["failed"] == "failed: hex flow guarantee violated");
  CHECK(j["stages"][0]["status"] == "failed: hex flow guarantee violated");
  CHECK(j["stages"][0]["report"].is_null());
  CHECK(j.count("surface_domain") == 0);
  CHECK(j.count("selected") == 0);

  SurfaceDomainReport s;
  s.boundary_vertices_off_surface = 2;
  s.max_surface_distance_diagonal = 1e-3;
  r.surface = s;
  r.failed.clear();
  r.selected = "flow+optimize";
  j = to_json(r);
  CHECK(j["surface_domain"]["boundary_vertices_off_surface"] == 2);
  CHECK(j["surface_domain"]["max_surface_distance_diagonal"] == 1e-3);
  CHECK(j["surface_domain"].count("corners") == 1);
  CHECK(j["selected"] == "flow+optimize");
  CHECK(j.count("failed") == 0);
}

TEST_CASE("a compare row lists stages only for the modes that run, with the stage's worst "
          "scaled Jacobian and inverted count", "[report]") {
  CompareRow original;
  original.mode = "original";
  nlohmann::json j = to_json(original);
  CHECK(j["status"] == "ok");
  CHECK(j.count("stages") == 0);
  CHECK(j.count("volume_change") == 0);
  CHECK(j["worst_elements"] == nlohmann::json::array());

  CompareRow flow;
  flow.mode = "flow";
  flow.measure_change = -0.25;
  PipelineStage s;
  s.name = "flow";
  s.after.inverted = 1;
  s.after.scaled_jacobian.worst = -0.125;
  flow.stages = {s};
  SurfaceDomainReport sd;
  sd.boundary_vertices_off_surface = 4;
  flow.surface = sd;
  flow.status = StageStatus::failed;
  flow.error = "no";
  j = to_json(flow);
  CHECK(j["status"] == "failed: no");
  CHECK(j["volume_change"] == -0.25);
  CHECK(j["stages"][0] == nlohmann::json({{"name", "flow"}, {"status", "ok"}, {"seconds", 0.0},
                                          {"inverted_fixed", 0}, {"bad_fixed", 0},
                                          {"scaled_jacobian_worst", -0.125}, {"inverted_after", 1}}));
  CHECK(j["boundary_vertices_off_surface"] == 4);
  CHECK(j.count("max_surface_distance_diagonal") == 1);
}

TEST_CASE("brief reports name the stop reason, the stages' status and the inverted counts",
          "[report]") {
  OptimizeReport o;
  o.stop_reason = OptimizeStop::nothing_to_do;
  o.inverted_before = 3;
  o.inverted_after = 1;
  const std::string ob = o.brief_report();
  CHECK(ob.find("nothing to do") != std::string::npos);
  CHECK(ob.find("inverted: 3 -> 1") != std::string::npos);

  PipelineReport p;
  p.mode = PipelineMode::optimize;
  PipelineStage s;
  s.name = "optimize";
  s.status = StageStatus::failed;
  s.error = "bad input";
  p.stages = {s};
  p.failed = s.error;
  const std::string pb = p.brief_report();
  CHECK(pb.find("pipeline (optimize, hex)") != std::string::npos);
  CHECK(pb.find("optimize: failed: bad input") != std::string::npos);

  SurfaceFlowReport f;
  f.normal_stop_reason = NormalStop::converged;
  f.tangent_stop_reason = TangentStop::steps;
  const std::string fb = f.brief_report();
  CHECK(fb.find("normal steps: 0 (converged)") != std::string::npos);
  CHECK(fb.find("tangent sweeps: 0 (steps)") != std::string::npos);

  HexFlowReport h;
  h.interior_moves.kept = 7;
  CHECK(h.brief_report().find("interior moves: 7 kept") != std::string::npos);
}

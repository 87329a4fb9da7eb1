#include "flow/hex_flow.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "flow/interior_relaxation.h"
#include "flow/smart_move.h"
#include "metrics/mesh_quality.h"

namespace hexflow {

void HexFlowOptions::validate() const {
  surface.validate();
  if (interior_steps < 0)
    throw OptionsError("hex flow: interior_steps must be >= 0, got " +
                       std::to_string(interior_steps));
  if (!(interior_step > 0 && interior_step <= 1))
    throw OptionsError("hex flow: interior_step must be in (0, 1], got " +
                       std::to_string(interior_step));
  if (!(tangent_step > 0 && tangent_step <= 1))
    throw OptionsError("hex flow: tangent_step must be in (0, 1], got " +
                       std::to_string(tangent_step));
  if (grading_passes < 0 || grading_passes > 1000)
    throw OptionsError("hex flow: grading_passes must be in [0, 1000], got " +
                       std::to_string(grading_passes));
  if (max_halvings < 0 || max_halvings > 30)
    throw OptionsError("hex flow: max_halvings must be in [0, 30], got " +
                       std::to_string(max_halvings));
}

nlohmann::json HexFlowReport::to_json() const { return data; }

namespace {

bool all_finite(const std::vector<Vec3>& pts, std::size_t* bad) {
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (!pts[i].allFinite()) {
      *bad = i;
      return false;
    }
  return true;
}

double boundary_volume(const HexMesh& mesh) { return enclosed_volume(mesh.boundary_surface()); }

}  // namespace

HexFlowReport flow_hex(HexMesh& mesh, const HexFlowOptions& options) {
  options.validate();
  const auto t0 = std::chrono::steady_clock::now();
  const HexTopology& topo = mesh.topology();
  const std::vector<Vec3> input = mesh.points();

  const QualitySummary before = summarize(hex_mesh_quality(mesh));
  const double volume_before = boundary_volume(mesh);

  SmartMoveOptions smart;
  smart.smart = options.smart && options.surface.smart;
  smart.max_halvings = options.max_halvings;

  const std::vector<int> interior = interior_vertices(mesh);
  const Csr interior_colours = colour_vertices(mesh, interior);

  MoveCounts normal_moves, tangent_moves, interior_moves;
  int normal_done = 0, tangent_done = 0, interior_done = 0;
  nlohmann::json features = {{"edges", 0}, {"corners", 0}};

  // Full steps: boundary tangent step, then interior step.
  InteriorRelaxationOptions relax;
  relax.step = options.interior_step;
  relax.smart = smart;
  std::vector<Vec3> offsets;
  if (options.keep_grading && options.interior_steps > 0) {
    offsets = grading_offsets(mesh, interior, options.grading_passes);
    relax.offsets = &offsets;
  }
  const int tangent_steps =
      (options.move_boundary && options.surface.tangent) ? options.surface.tangent_steps : 0;
  const int full_steps = std::max(tangent_steps, options.interior_steps);
  (void)tangent_done;
  for (int s = 0; s < full_steps; ++s) {
    if (s < options.interior_steps) {
      interior_moves += interior_relaxation_step(mesh, interior_colours, relax);
      ++interior_done;
    }
    if (options.progress) options.progress("flow", s + 1, full_steps);
  }

  // The guarantee: never NaN, never more inverted hexes than were read.
  const QualitySummary after = summarize(hex_mesh_quality(mesh));
  std::size_t bad = 0;
  const bool finite = all_finite(mesh.points(), &bad);
  if (!finite || after.inverted > before.inverted) {
    const std::string why =
        !finite ? "vertex " + std::to_string(bad) + " has a non-finite coordinate"
                : "inverted hexes rose from " + std::to_string(before.inverted) + " to " +
                      std::to_string(after.inverted);
    mesh.points() = input;
    throw FlowGuaranteeError("hex flow guarantee violated (" + why +
                             "); the mesh was restored to its input positions");
  }
  const double volume_after = boundary_volume(mesh);

  HexFlowReport r;
  auto& d = r.data;
  d["vertices"] = mesh.num_vertices();
  d["hexes"] = mesh.num_hexes();
  d["boundary_vertices"] = topo.boundary_vertices.size();
  d["interior_vertices"] = interior.size();
  d["colours"] = interior_colours.rows();
  d["features"] = features;
  d["steps"] = {{"normal", normal_done}, {"tangent", tangent_done}, {"interior", interior_done}};
  d["moves"] = {{"normal", normal_moves.to_json()},
                {"tangent", tangent_moves.to_json()},
                {"interior", interior_moves.to_json()}};
  d["volume_before"] = volume_before;
  d["volume_after"] = volume_after;
  d["volume_change"] = volume_before != 0 ? (volume_after - volume_before) / volume_before : 0.0;
  d["inverted_before"] = before.inverted;
  d["inverted_after"] = after.inverted;
  d["quality_before"] = before.to_json();
  d["quality_after"] = after.to_json();
  d["seconds"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace hexflow

#include "flow/hex_flow.h"

#include <algorithm>
#include <chrono>
#include <memory>
#include <cmath>
#include <string>
#include <vector>

#include "flow/interior_relaxation.h"
#include "flow/smart_move.h"
#include "flow/surface_diffusion.h"
#include "flow/tangent_relaxation.h"
#include "mesh/features.h"
#include "mesh/surface_projection.h"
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
  if (grading_passes < 0 || grading_passes > 1000)
    throw OptionsError("hex flow: grading_passes must be in [0, 1000], got " +
                       std::to_string(grading_passes));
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

// Grading offsets of the boundary (the surface counterpart of grading_offsets()): the tangent
// move each surface vertex would make at step 1 on the surface as it is, smoothed `passes` times
// over its edge neighbours of the same kind (free with free, curve vertices along the same
// curve); zero for corners. Tangent steps then aim at the target minus step times the offset.
std::vector<Vec3> tangent_grading_offsets(const QuadMesh& surface, const Features& features,
                                          const SurfaceProjector& projector, int passes) {
  const std::vector<Vec3> t = tangent_targets(surface, features, projector, 1.0);
  const int n = static_cast<int>(surface.num_vertices());
  std::vector<Vec3> r(n), next(n);
  for (int i = 0; i < n; ++i)
    r[i] = features.vertex_kind[i] == kCorner ? Vec3::Zero() : Vec3(t[i] - surface.point(i));
  const Csr& vv = surface.topology().vertex_vertices;
  auto same = [&](int a, int b) {
    const signed char k = features.vertex_kind[a];
    if (k != features.vertex_kind[b]) return false;
    return k != kCurve || features.vertex_curve[a] == features.vertex_curve[b];
  };
  for (int pass = 0; pass < passes; ++pass) {
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; ++i) {
      if (features.vertex_kind[i] == kCorner) {
        next[i] = Vec3::Zero();
        continue;
      }
      Vec3 sum = r[i];
      int count = 1;
      for (int u : vv.row(i))
        if (same(i, u)) {
          sum += r[u];
          ++count;
        }
      next[i] = sum / count;
    }
    r.swap(next);
  }
  return r;
}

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
  smart.max_halvings = options.surface.max_halvings;
  smart.check_condition = options.check_condition;
  smart.validate();

  const std::vector<int> interior = interior_vertices(mesh);
  const Csr interior_colours = colour_vertices(mesh, interior);
  const std::vector<int>& to_mesh = topo.surface_to_mesh;
  const std::vector<int>& to_surface = topo.mesh_to_surface;
  const bool move_boundary = options.move_boundary && !topo.boundary_vertices.empty();

  // The boundary surface (a copy: surface vertex i is mesh vertex to_mesh[i]) and its features,
  // detected on the input.
  QuadMesh surface = mesh.boundary_surface();
  auto sync_surface = [&] {
    for (std::size_t i = 0; i < to_mesh.size(); ++i) surface.points()[i] = mesh.point(to_mesh[i]);
  };
  FeatureOptions feature_options;
  feature_options.angle_deg = options.surface.feature_angle_deg;
  feature_options.corner_angle_deg = options.surface.corner_angle_deg;
  const Features features =
      surface.num_quads() > 0 ? detect_features(surface, feature_options) : Features{};
  const Csr boundary_colours =
      move_boundary ? colour_vertices(mesh, topo.boundary_vertices) : Csr{};
  std::unique_ptr<SurfaceProjector> input_projector;
  if (surface.num_quads() > 0) input_projector = std::make_unique<SurfaceProjector>(surface, features);

  MoveCounts normal_moves, tangent_moves, interior_moves;
  int normal_done = 0, tangent_done = 0, interior_done = 0;
  nlohmann::json normal_log = nlohmann::json::array(), tangent_log = nlohmann::json::array(),
                 interior_log = nlohmann::json::array();
  double dt = 0;

  // 1. Normal movement (denoise): surface diffusion of the boundary, feature vertices fixed;
  //    each step's new positions are proposals judged against the hexes.
  if (move_boundary && options.surface.denoise && options.surface.normal_steps > 0) {
    // Feature vertices stay, except on curves of fewer than 3 edges (noise makes those).
    std::vector<char> fixed = default_diffusion_fixed(surface);
    {
      const QuadTopology& st = surface.topology();
      std::vector<int> curve_edges(features.num_curves, 0);
      for (int c : features.edge_curve)
        if (c >= 0) ++curve_edges[c];
      for (std::size_t e = 0; e < st.edges.size(); ++e) {
        const int c = features.edge_curve[e];
        if (c >= 0 && curve_edges[c] >= 3) fixed[st.edges[e][0]] = fixed[st.edges[e][1]] = 1;
      }
    }
    SurfaceDiffusion diffusion(surface, fixed);
    dt = options.surface.dt > 0 ? options.surface.dt : default_diffusion_dt(surface);
    std::vector<Vec3> targets;
    for (int s = 0; s < options.surface.normal_steps; ++s) {
      sync_surface();
      SurfaceDiffusionStep info;
      targets = diffusion.targets(surface, dt, &info);
      const MoveCounts m = smart_sweep(
          mesh, boundary_colours,
          [&](int v, Vec3& t) {
            t = targets[to_surface[v]];
            return true;
          },
          smart);
      normal_moves += m;
      ++normal_done;
      nlohmann::json row = m.to_json();
      row["solver_iterations"] = info.solver_iterations;
      row["solver_converged"] = info.solver_converged;
      normal_log.push_back(row);
      if (options.progress) options.progress("normal", s + 1, options.surface.normal_steps);
    }
  }

  // 2. Full steps: boundary tangent step (on the boundary as it is after step 1, features kept),
  //    then an interior relaxation step.
  InteriorRelaxationOptions relax;
  relax.step = options.interior_step;
  relax.smart = smart;
  std::vector<Vec3> offsets;
  if (options.keep_grading && options.interior_steps > 0) {
    offsets = grading_offsets(mesh, interior, options.grading_passes);
    relax.offsets = &offsets;
  }
  const int tangent_steps =
      (move_boundary && options.surface.tangent) ? options.surface.tangent_steps : 0;
  std::unique_ptr<SurfaceProjector> denoised_projector;
  const SurfaceProjector* projector = input_projector.get();
  if (tangent_steps > 0 && normal_done > 0) {
    sync_surface();
    denoised_projector = std::make_unique<SurfaceProjector>(surface, features);
    projector = denoised_projector.get();
  }
  const CandidateMap onto_surface = [&](int v, const Vec3& c) {
    return projector->project(to_surface[v], c);
  };
  std::vector<Vec3> surface_offsets;
  if (tangent_steps > 0 && options.keep_grading) {
    sync_surface();
    surface.topology();
    surface_offsets = tangent_grading_offsets(surface, features, *projector, options.grading_passes);
  }
  const double tangent_step = options.surface.tangent_step;
  const int full_steps = std::max(tangent_steps, options.interior_steps);
  std::vector<Vec3> targets;
  for (int s = 0; s < full_steps; ++s) {
    if (s < tangent_steps) {
      sync_surface();
      targets = tangent_targets(surface, features, *projector, tangent_step);
      const MoveCounts m = smart_sweep(
          mesh, boundary_colours,
          [&](int v, Vec3& t) {
            const int i = to_surface[v];
            t = targets[i];
            if (!surface_offsets.empty()) t -= tangent_step * surface_offsets[i];
            return true;
          },
          smart, onto_surface);
      tangent_moves += m;
      tangent_log.push_back(m.to_json());
      ++tangent_done;
    }
    if (s < options.interior_steps) {
      const MoveCounts m = interior_relaxation_step(mesh, interior_colours, relax);
      interior_moves += m;
      interior_log.push_back(m.to_json());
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
  double max_distance = 0;
  if (input_projector)
    for (int v : topo.boundary_vertices)
      max_distance = std::max(max_distance, input_projector->distance(mesh.point(v)));

  HexFlowReport r;
  auto& d = r.data;
  d["vertices"] = mesh.num_vertices();
  d["hexes"] = mesh.num_hexes();
  d["boundary_vertices"] = topo.boundary_vertices.size();
  d["interior_vertices"] = interior.size();
  d["colours"] = interior_colours.rows();
  d["features"] = {{"feature_edges", features.num_feature_edges()},
                   {"curves", features.num_curves},
                   {"curve_vertices", features.count(kCurve)},
                   {"corner_vertices", features.count(kCorner)}};
  d["dt"] = dt;
  d["steps"] = {{"normal", normal_done}, {"tangent", tangent_done}, {"interior", interior_done}};
  d["normal_steps"] = normal_log;
  d["tangent_steps"] = tangent_log;
  d["interior_steps"] = interior_log;
  d["moves"] = {{"normal", normal_moves.to_json()},
                {"tangent", tangent_moves.to_json()},
                {"interior", interior_moves.to_json()}};
  d["volume_before"] = volume_before;
  d["volume_after"] = volume_after;
  d["volume_change_relative"] =
      volume_before != 0 ? (volume_after - volume_before) / volume_before : 0.0;
  d["max_distance_to_input"] = max_distance;
  d["bounding_box_diagonal"] = input_projector ? input_projector->diagonal() : 0.0;
  d["inverted_before"] = before.inverted;
  d["inverted_after"] = after.inverted;
  d["quality_before"] = before.to_json();
  d["quality_after"] = after.to_json();
  d["seconds"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace hexflow

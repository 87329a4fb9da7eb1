#include "flow/hex_flow.h"

#include <Eigen/Geometry>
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
  auto fail = [](const char* field, const std::string& problem, double got) {
    throw OptionsError("HexFlowOptions", field, problem + ", got " + option_value_text(got));
  };
  if (interior_steps < 0) fail("interior_steps", "must be >= 0", interior_steps);
  if (!(interior_step > 0 && interior_step <= 1)) fail("interior_step", "must be in (0, 1]", interior_step);
  if (grading_passes < 0 || grading_passes > 1000)
    fail("grading_passes", "must be in [0, 1000]", grading_passes);
  // With a domain the flow takes the domain's features: an angle of its own that differs would
  // be ignored, so it is an error.
  if (domain) {
    auto same = [](const char* field, double flow, const char* getter, double dom) {
      if (flow != dom)
        throw OptionsError("HexFlowOptions", field,
                           std::string("must equal the surface domain's ") + getter + " (" +
                               option_value_text(dom) +
                               ") when a domain is given (its features are used), got " +
                               option_value_text(flow));
    };
    same("surface.feature_angle_deg", surface.feature_angle_deg, "feature_angle_deg",
         domain->feature_angle_deg());
    same("surface.corner_angle_deg", surface.corner_angle_deg, "corner_angle_deg",
         domain->corner_angle_deg());
  }
}

std::string HexFlowReport::brief_report() const {
  auto moves = [](const char* name, const MoveCounts& m) {
    return std::string("  ") + name + " moves: " + std::to_string(m.kept) + " kept, " +
           std::to_string(m.shortened) + " shortened, " + std::to_string(m.dropped) + " dropped\n";
  };
  std::string s = "hex flow: " + std::to_string(hexes) + " hexes, " + std::to_string(vertices) +
                  " vertices (" + std::to_string(boundary_vertices) + " on the boundary)\n";
  s += "  steps: " + std::to_string(normal_steps_done) + " normal, " +
       std::to_string(tangent_steps_done) + " tangent, " + std::to_string(interior_steps_done) +
       " interior\n";
  s += moves("normal", normal_moves) + moves("tangent", tangent_moves) + moves("interior", interior_moves);
  s += "  inverted: " + std::to_string(inverted_before) + " -> " + std::to_string(inverted_after) + "\n";
  s += "  before: " + quality_before.brief_report() + "\n  after:  " + quality_after.brief_report() + "\n";
  return s;
}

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
#pragma omp parallel for schedule(static) if (n > 2048)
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

struct HexFlowRun::State {
  HexMesh& mesh;
  HexFlowOptions options;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  std::vector<Vec3> input;
  QualitySummary before;
  double volume_before = 0;
  SmartMoveOptions smart;
  SmartMoveOptions normal_smart;  // the normal steps': smart, with the input's worst as floors
  std::vector<char> normal_fixed;  // surface vertices the diffusion holds (features)
  std::vector<LocalQuality> ring_floors;  // the normal moves' floors per vertex (denoise)
  double volume_offset = 0;
  MoveCounts volume_moves;
  std::vector<int> interior;
  Csr interior_colours, boundary_colours;
  bool move_boundary = false;
  int tangent_steps = 0;
  QuadMesh surface;  // copy of the boundary: surface vertex i is mesh vertex surface_to_mesh[i]
  Features features;
  std::unique_ptr<SurfaceProjector> input_projector, denoised_projector;
  const SurfaceProjector* projector = nullptr;
  const SurfaceProjector* reference_projector = nullptr;  // the domain's or input_projector
  std::unique_ptr<SurfaceDiffusion> diffusion;
  double dt = 0;
  InteriorRelaxationOptions relax;
  std::vector<Vec3> interior_offsets, surface_offsets;
  bool tangent_ready = false;
  std::vector<Vec3> targets;
  MoveCounts normal_moves, tangent_moves, interior_moves;
  double step_dt = 0;  // time step of the next normal step
  int normal_done = 0, tangent_done = 0, interior_done = 0, full_done = 0;
  NormalStop normal_stop = NormalStop::off;  // steps once the diffusion is set up
  std::vector<HexNormalStep> normal_log;
  std::vector<MoveCounts> tangent_log, interior_log;

  State(HexMesh& m, const HexFlowOptions& o) : mesh(m), options(o) {}

  void sync_surface() {
    const std::vector<int>& to_mesh = mesh.topology().surface_to_mesh;
    for (std::size_t i = 0; i < to_mesh.size(); ++i) surface.points()[i] = mesh.point(to_mesh[i]);
  }
};

// At the end of a denoising run, on a closed boundary: the discrete normal steps change the
// enclosed volume a little (surface diffusion itself keeps it) and the tangent steps, which keep
// the boundary on the flat quads of the denoised surface, take some more inside a convex part
// (a sagitta per edge: 0.4 % on a ball of 12 quads per cube face), so the free boundary vertices
// move along their normals by one common offset that restores the input's volume (two passes,
// as the area changes), each move under the normal steps' acceptance (docs/METHOD.md §4).
void HexFlowRun::restore_volume() {
  State& s = *s_;
  if (!s.surface.topology().closed()) return;
  const std::vector<int>& to_surface = s.mesh.topology().mesh_to_surface;
  std::vector<char> free(s.normal_fixed.size());
  for (std::size_t i = 0; i < free.size(); ++i) free[i] = !s.normal_fixed[i];
  for (int pass = 0; pass < 2; ++pass) {
    s.sync_surface();
    const std::vector<Vec3> n = vertex_normals(s.surface);
    const double d = volume_restoring_offset(s.surface, s.volume_before, free);
    if (!std::isfinite(d) || d == 0) return;
    s.volume_moves += smart_sweep(
        s.mesh, s.boundary_colours,
        [&](int v, Vec3& t) {
          const auto i = static_cast<std::size_t>(to_surface[static_cast<std::size_t>(v)]);
          if (s.normal_fixed[i]) return false;
          t = s.mesh.point(v) + d * n[i];
          return true;
        },
        s.normal_smart);
    s.volume_offset += d;
  }
}

HexFlowRun::HexFlowRun(HexMesh& mesh, const HexFlowOptions& options)
    : s_(std::make_unique<State>(mesh, options)) {
  options.validate();
  State& s = *s_;
  const HexTopology& topo = mesh.topology();
  s.input = mesh.points();
  s.before = summarize(hex_mesh_quality(mesh));
  s.volume_before = boundary_volume(mesh);

  s.smart.smart = options.smart && options.surface.smart;
  s.smart.max_halvings = options.surface.max_halvings;
  s.smart.check_condition = options.check_condition;
  s.smart.validate();

  s.interior = interior_vertices(mesh);
  const SurfaceDomain* domain = options.domain;
  if (domain && (domain->pinned_flags().size() != mesh.num_vertices() ||
                 domain->surface_to_mesh() != topo.surface_to_mesh))
    throw MeshError("flow_hex: the surface domain was built for another mesh");
  auto unpinned = [&](std::vector<int> vs) {
    if (domain) vs.erase(std::remove_if(vs.begin(), vs.end(), [&](int v) { return domain->pinned(v); }), vs.end());
    return vs;
  };
  s.interior = unpinned(s.interior);
  s.interior_colours = colour_vertices(mesh, s.interior);
  s.move_boundary = options.move_boundary && !topo.boundary_vertices.empty();
  s.tangent_steps = (s.move_boundary && options.surface.tangent) ? options.surface.tangent_steps : 0;

  // The boundary surface and its features, detected on the input.
  s.surface = mesh.boundary_surface();
  if (s.surface.num_quads() > 0) {
    s.surface.topology();
    if (domain) {
      s.features = domain->features();
    } else {
      s.features = detect_features(s.surface, options.surface.feature_options());
      s.input_projector = std::make_unique<SurfaceProjector>(s.surface, s.features);
    }
  }
  s.reference_projector = domain ? &domain->projector() : s.input_projector.get();
  s.projector = s.reference_projector;
  if (s.move_boundary) s.boundary_colours = colour_vertices(mesh, unpinned(topo.boundary_vertices));

  // Normal movement set-up: feature vertices stay (those of a feature curve of two or more edges,
  // feature_diffusion_fixed(), and vertices with three or more feature edges or corners with two
  // or more); a lone feature edge is noise.
  if (s.move_boundary && options.surface.denoise && options.surface.normal_steps > 0) {
    std::vector<char> fixed = feature_diffusion_fixed(s.surface, s.features, 2);
    const QuadTopology& st = s.surface.topology();
    std::vector<int> vertex_edges(s.surface.num_vertices(), 0);
    for (std::size_t e = 0; e < st.edges.size(); ++e)
      if (s.features.edge_is_feature[e]) {
        ++vertex_edges[st.edges[e][0]];
        ++vertex_edges[st.edges[e][1]];
      }
    for (std::size_t i = 0; i < fixed.size(); ++i)
      if (vertex_edges[i] >= 3 || (vertex_edges[i] >= 2 && s.features.vertex_kind[i] == kCorner))
        fixed[i] = 1;
    s.diffusion = std::make_unique<SurfaceDiffusion>(s.surface, fixed);
    s.normal_fixed = fixed;
    s.dt = options.surface.dt > 0 ? options.surface.dt : default_diffusion_dt(s.surface);
    s.step_dt = s.dt;
    s.normal_stop = NormalStop::steps;
  }

  // Denoising must move the noisy vertices, whose rings the noise itself may have shaped: a
  // normal move may lower the worst of a ring without inverted hexes down to floors (docs/METHOD.md
  // §6.1): the acceptable limits of Verdict (scaled Jacobian 0.5, condition 8) or the ring's own
  // input values where those are worse, and never past the input's worst valid hex.
  s.normal_smart = s.smart;
  if (s.diffusion && s.before.inverted + s.before.degenerate < s.before.elements) {
    const MetricRange sj = acceptable_range("hex", Metric::scaled_jacobian);
    const MetricRange cond = acceptable_range("hex", Metric::condition);
    s.ring_floors.resize(mesh.num_vertices());
    for (int v : topo.boundary_vertices) {
      LocalQuality f = hex_vertex_quality(mesh, v);
      f.worst_scaled_jacobian =
          std::max(s.before.scaled_jacobian.worst_valid, std::min(f.worst_scaled_jacobian, sj.lo));
      f.worst_condition =
          std::min(s.before.condition.worst_valid, std::max(f.worst_condition, cond.hi));
      s.ring_floors[static_cast<std::size_t>(v)] = f;
    }
    s.normal_smart.ring_floors = &s.ring_floors;
  }

  s.relax.step = options.interior_step;
  s.relax.smart = s.smart;
  if (options.keep_grading && options.interior_steps > 0) {
    s.interior_offsets = grading_offsets(mesh, s.interior, options.grading_passes);
    s.relax.offsets = &s.interior_offsets;
  }
}

HexFlowRun::~HexFlowRun() = default;

int HexFlowRun::normal_steps_left() const {
  const State& s = *s_;
  if (!s.diffusion || s.normal_stop == NormalStop::shape) return 0;
  return s.options.surface.normal_steps - s.normal_done;
}

int HexFlowRun::full_steps_left() const {
  const State& s = *s_;
  return std::max(s.tangent_steps, s.options.interior_steps) - s.full_done;
}

void HexFlowRun::normal_step() {
  State& s = *s_;
  if (!s.diffusion || s.normal_stop == NormalStop::shape) return;
  const std::vector<int>& to_surface = s.mesh.topology().mesh_to_surface;
  s.sync_surface();
  const std::vector<Vec3> before = s.surface.points();
  SurfaceDiffusionStep info;
  s.targets = s.diffusion->targets(s.surface, s.step_dt, &info);
  const MoveCounts m = smart_sweep(
      s.mesh, s.boundary_colours,
      [&](int v, Vec3& t) {
        t = s.targets[to_surface[v]];
        return true;
      },
      s.normal_smart);
  HexNormalStep row;
  row.moves = m;
  row.dt = s.step_dt;
  row.solver_iterations = info.solver_iterations;
  row.solver_converged = info.solver_converged;
  s.sync_surface();
  row.shape = normal_step_shape(s.surface, before, s.surface.points(), s.normal_fixed);
  // The noise-level stopping rule (docs/METHOD.md §4.1): a step that moved the shape is undone.
  if (s.options.surface.stop_at_shape && !s.normal_log.empty() &&
      removes_shape(row.shape, s.normal_log.front().shape)) {
    const std::vector<int>& to_mesh = s.mesh.topology().surface_to_mesh;
    for (std::size_t i = 0; i < to_mesh.size(); ++i) s.mesh.points()[to_mesh[i]] = before[i];
    s.surface.points() = before;
    row.undone = true;
    s.normal_log.push_back(row);
    s.normal_stop = NormalStop::shape;
    return;
  }
  s.normal_moves += m;
  ++s.normal_done;
  // Adaptive time step (automatic dt only): doubled after each step, up to 4 dt; every move stays
  // under smart acceptance, so a larger step is shortened or dropped where the hexes refuse it.
  if (!(s.options.surface.dt > 0)) s.step_dt = std::min(4 * s.dt, 2 * s.step_dt);
  s.normal_log.push_back(row);
}

void HexFlowRun::full_step() {
  State& s = *s_;
  const std::vector<int>& to_surface = s.mesh.topology().mesh_to_surface;
  if (s.full_done < s.tangent_steps) {
    s.sync_surface();
    if (!s.tangent_ready) {
      // Tangent movement keeps the boundary as it is now (after any denoising).
      if (s.normal_done > 0) {
        s.denoised_projector = std::make_unique<SurfaceProjector>(s.surface, s.features);
        s.projector = s.denoised_projector.get();
      }
      if (s.options.keep_grading)
        s.surface_offsets =
            tangent_grading_offsets(s.surface, s.features, *s.projector, s.options.grading_passes);
      s.tangent_ready = true;
    }
    const double step = s.options.surface.tangent_step;
    s.targets = tangent_targets(s.surface, s.features, *s.projector, step);
    const SurfaceProjector& projector = *s.projector;
    const MoveCounts m = smart_sweep(
        s.mesh, s.boundary_colours,
        [&](int v, Vec3& t) {
          const int i = to_surface[v];
          t = s.targets[i];
          if (!s.surface_offsets.empty()) t -= step * s.surface_offsets[i];
          return true;
        },
        s.smart, [&](int v, const Vec3& c) { return projector.project(to_surface[v], c); });
    s.tangent_moves += m;
    s.tangent_log.push_back(m);
    ++s.tangent_done;
  }
  if (s.full_done < s.options.interior_steps) {
    const MoveCounts m = interior_relaxation_step(s.mesh, s.interior_colours, s.relax);
    s.interior_moves += m;
    s.interior_log.push_back(m);
    ++s.interior_done;
  }
  ++s.full_done;
}

HexFlowReport HexFlowRun::finish() {
  State& s = *s_;
  HexMesh& mesh = s.mesh;
  const HexTopology& topo = mesh.topology();
  if (s.normal_done > 0) restore_volume();
  // The guarantee: never NaN, never more inverted hexes than were read.
  const QualitySummary after = summarize(hex_mesh_quality(mesh));
  std::size_t bad = 0;
  const bool finite = all_finite(mesh.points(), &bad);
  if (!finite || after.inverted > s.before.inverted) {
    const std::string why =
        !finite ? "vertex " + std::to_string(bad) + " has a non-finite coordinate"
                : "inverted hexes rose from " + std::to_string(s.before.inverted) + " to " +
                      std::to_string(after.inverted);
    mesh.points() = s.input;
    throw FlowGuaranteeError("hex flow guarantee violated (" + why +
                             "); the mesh was restored to its input positions");
  }
  const double volume_after = boundary_volume(mesh);
  double max_distance = 0;
  if (s.reference_projector)
    for (int v : topo.boundary_vertices)
      max_distance = std::max(max_distance, s.reference_projector->distance(mesh.point(v)));

  HexFlowReport r;
  r.vertices = mesh.num_vertices();
  r.hexes = mesh.num_hexes();
  r.boundary_vertices = topo.boundary_vertices.size();
  r.interior_vertices = s.interior.size();
  r.colours = s.interior_colours.rows();
  r.features = feature_counts(s.features);
  r.dt = s.dt;
  r.normal_steps_done = s.normal_done;
  r.tangent_steps_done = s.tangent_done;
  r.interior_steps_done = s.interior_done;
  r.normal_steps = s.normal_log;
  r.normal_stop_reason = s.normal_stop;
  r.tangent_steps = s.tangent_log;
  r.interior_steps = s.interior_log;
  r.normal_moves = s.normal_moves;
  r.tangent_moves = s.tangent_moves;
  r.interior_moves = s.interior_moves;
  r.volume_offset = s.volume_offset;
  r.volume_moves = s.volume_moves;
  r.volume_before = s.volume_before;
  r.volume_after = volume_after;
  r.volume_change_relative =
      s.volume_before != 0 ? (volume_after - s.volume_before) / s.volume_before : 0.0;
  r.max_distance_to_input = max_distance;
  r.bounding_box_diagonal = s.reference_projector ? s.reference_projector->diagonal() : 0.0;
  r.inverted_before = s.before.inverted;
  r.inverted_after = after.inverted;
  r.quality_before = s.before;
  r.quality_after = after;
  r.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - s.t0).count();
  return r;
}

void HexFlowRun::restore_input() { s_->mesh.points() = s_->input; }

HexFlowReport flow_hex(HexMesh& mesh, const HexFlowOptions& options) {
  HexFlowRun run(mesh, options);
  try {
    const int normal = run.normal_steps_left();
    for (int k = 0; k < normal && run.normal_steps_left() > 0; ++k) {
      run.normal_step();
      if (options.progress) options.progress("normal", k + 1, normal);
    }
    const int full = run.full_steps_left();
    for (int k = 0; k < full; ++k) {
      run.full_step();
      if (options.progress) options.progress("flow", k + 1, full);
    }
  } catch (...) {
    run.restore_input();  // never hand back a half-done mesh
    throw;
  }
  return run.finish();
}

}  // namespace hexflow

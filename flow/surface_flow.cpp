#include "flow/surface_flow.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "flow/laplace_beltrami.h"
#include "flow/surface_diffusion.h"
#include "flow/tangent_relaxation.h"
#include "mesh/errors.h"
#include "mesh/features.h"
#include "mesh/surface_projection.h"
#include "metrics/mesh_quality.h"
#include "metrics/quad_quality.h"

namespace hexflow {

void SurfaceFlowOptions::validate() const {
  auto fail = [](const char* field, const std::string& problem, double got) {
    throw OptionsError("SurfaceFlowOptions", field, problem + ", got " + option_value_text(got));
  };
  if (normal_steps < 0) fail("normal_steps", "must be >= 0", normal_steps);
  if (tangent_steps < 0) fail("tangent_steps", "must be >= 0", tangent_steps);
  if (!(dt >= 0) || !std::isfinite(dt)) fail("dt", "must be >= 0 (0 = automatic)", dt);
  if (!(feature_angle_deg > 0 && feature_angle_deg <= 180))
    fail("feature_angle_deg", "must be in (0, 180] degrees", feature_angle_deg);
  if (!(corner_angle_deg > 0 && corner_angle_deg <= 180))
    fail("corner_angle_deg", "must be in (0, 180] degrees", corner_angle_deg);
  if (!(tangent_step > 0 && tangent_step <= 1)) fail("tangent_step", "must be in (0, 1]", tangent_step);
  if (denoise_min_feature_edges < 1)
    fail("denoise_min_feature_edges", "must be >= 1", denoise_min_feature_edges);
  if (max_halvings < 0) fail("max_halvings", "must be >= 0", max_halvings);
  if (!(stop_tolerance >= 0)) fail("stop_tolerance", "must be >= 0", stop_tolerance);
}

FeatureOptions SurfaceFlowOptions::feature_options() const {
  FeatureOptions fo;
  fo.feature_angle_deg = feature_angle_deg;
  fo.corner_angle_deg = corner_angle_deg;
  return fo;
}

const char* to_string(NormalStop stop) {
  switch (stop) {
    case NormalStop::off: return "off";
    case NormalStop::steps: return "steps";
    case NormalStop::converged: return "converged";
    case NormalStop::solver_failed: return "solver failed";
    case NormalStop::shape: return "shape";
  }
  return "off";
}

std::string SurfaceFlowReport::brief_report() const {
  std::size_t kept = moves.kept, shortened = moves.shortened, dropped = moves.dropped;
  std::string s = "surface flow: " + std::to_string(vertices) + " vertices, " +
                  std::to_string(quads) + " quads" + (closed ? " (closed)" : "") + "\n";
  s += "  normal steps: " + std::to_string(normal_steps.size()) + " (" + to_string(normal_stop_reason) +
       "), tangent sweeps: " + std::to_string(tangent_steps.size()) + " (" +
       to_string(tangent_stop_reason) + ")\n";
  s += "  tangent moves: " + std::to_string(kept) + " kept, " + std::to_string(shortened) +
       " shortened, " + std::to_string(dropped) + " dropped\n";
  s += "  folded quads: " + std::to_string(inverted_before) + " -> " + std::to_string(inverted_after) +
       ", relative volume change " + std::to_string(volume_change_relative) + "\n";
  s += "  before: " + quality_before.brief_report() + "\n  after:  " + quality_after.brief_report() + "\n";
  return s;
}

namespace {

// Quads folded against the orientation `ref` (one unit normal per quad).
std::size_t count_folded(const QuadMesh& m, const std::vector<Vec3>& ref) {
  std::size_t n = 0;
  const int nq = static_cast<int>(m.num_quads());
#pragma omp parallel for schedule(static) reduction(+ : n) if (nq > kParallelMin)
  for (int q = 0; q < nq; ++q) {
    const Quad& Q = m.quad(q);
    n += quad_quality({m.point(Q[0]), m.point(Q[1]), m.point(Q[2]), m.point(Q[3])}, ref[q]).inverted;
  }
  return n;
}

double max_distance(const QuadMesh& m, const SurfaceProjector& p) {
  double d = 0;
  const int nv = static_cast<int>(m.num_vertices());
#pragma omp parallel for schedule(static) reduction(max : d) if (nv > kParallelMin)
  for (int v = 0; v < nv; ++v) d = std::max(d, p.distance(m.point(v)));
  return d;
}

// One smoothing pass over the sharp feature curves (docs/METHOD.md §4, the curve counterpart of the
// surface diffusion): each curve vertex of `lines` that `movable` marks goes to the quadratic
// least-squares (Savitzky-Golay) fit of the curve points within three edges on each side, fewer
// near a curve's end corner: weights (-2 3 6 7 6 3 -2)/21, (-3 12 17 12 -3)/35, then (1 1 1)/3.
// A straight or circular (to O(h^4)) curve stays where it is; the zigzag that noise gives an
// edge is removed. End corners and unmarked vertices stay. Jacobi: all from the same positions.
std::vector<Vec3> smoothed_curve_positions(const QuadMesh& m, const std::vector<std::vector<int>>& lines,
                                           const std::vector<char>& movable) {
  static const double w3[7] = {-2 / 21.0, 3 / 21.0, 6 / 21.0, 7 / 21.0, 6 / 21.0, 3 / 21.0, -2 / 21.0};
  static const double w2[5] = {-3 / 35.0, 12 / 35.0, 17 / 35.0, 12 / 35.0, -3 / 35.0};
  static const double w1[3] = {1 / 3.0, 1 / 3.0, 1 / 3.0};
  static const double* w[4] = {nullptr, w1, w2, w3};
  std::vector<Vec3> to(m.points());
  for (const std::vector<int>& line : lines) {
    const bool closed = line.size() > 2 && line.front() == line.back();
    const int n = static_cast<int>(line.size()) - (closed ? 1 : 0);
    for (int i = 0; i < n; ++i) {
      const int v = line[i];
      if (!movable[v]) continue;
      int half = closed ? std::min(3, (n - 1) / 2) : std::min({3, i, n - 1 - i});
      if (half < 1) continue;
      Vec3 sum = Vec3::Zero();
      for (int k = -half; k <= half; ++k) sum += w[half][k + half] * m.point(line[((i + k) % n + n) % n]);
      to[v] = sum;
    }
  }
  return to;
}

}  // namespace

SurfaceFlowReport flow_surface(QuadMesh& mesh, const SurfaceFlowOptions& options) {
  options.validate();
  if (mesh.num_quads() == 0) throw MeshError("surface flow: the mesh has no quads");
  const QuadTopology& topo = mesh.topology();
  if (options.denoise && options.normal_steps > 0 && !topo.misoriented_edges.empty()) {
    const auto& e = topo.edges[topo.misoriented_edges.front()];
    throw MeshError("surface flow (--denoise): the quads are not consistently oriented (" +
                    std::to_string(topo.misoriented_edges.size()) + " edges, e.g. the edge of vertices " +
                    std::to_string(e[0]) + " and " + std::to_string(e[1]) +
                    " is traversed the same way by both its quads); the normal flow needs one orientation");
  }
  const QuadMesh input(mesh.points(), mesh.quads());
  const std::vector<Vec3> input_normals = quad_reference_normals(input);
  SurfaceFlowReport report;
  report.vertices = mesh.num_vertices();
  report.quads = mesh.num_quads();
  report.closed = topo.closed();
  report.quality_before = summarize(quad_mesh_quality(mesh));
  const double volume_before = enclosed_volume(mesh);
  report.volume_before = volume_before;
  report.area_before = surface_area(mesh);
  report.inverted_before = count_folded(mesh, input_normals);
  const double h = mean_edge_length(mesh);
  const double dt = options.dt > 0 ? options.dt : 0.5 * h * h * h * h;
  report.mean_edge_length = h;
  report.dt = dt;

  // 1. Surface diffusion (docs/METHOD.md §4), only when asked.
  std::vector<SurfaceNormalStep>& normal_steps = report.normal_steps;
  NormalStop normal_stop = NormalStop::off;
  std::size_t denoise_fixed = 0;
  Features input_features;  // detected on the input when the diffusion runs, reused below
  const FeatureOptions fo = options.feature_options();
  if (options.denoise && options.normal_steps > 0) {
    normal_stop = NormalStop::steps;
    // Features stay sharp: the input's feature curves of >= denoise_min_feature_edges edges and
    // their end corners (with the boundary) are held, and their curvature is kept out of the
    // smooth parts' flow (insulate_fixed); without the insulation a held cube edge bends the
    // faces next to it.
    input_features = detect_features(input, fo);
    const std::vector<char> fixed =
        feature_diffusion_fixed(input, input_features, options.denoise_min_feature_edges);
    denoise_fixed = static_cast<std::size_t>(std::count(fixed.begin(), fixed.end(), 1));
    SurfaceDiffusionSolverOptions solver;
    solver.insulate_fixed = true;
    SurfaceDiffusion diffusion(mesh, fixed, solver);
    // The held sharp curves (all their edges between two quads; an open surface's boundary stays
    // as it is) are smoothed along themselves after each diffusion step.
    const std::vector<std::vector<int>> lines = feature_polylines(input, input_features);
    std::vector<char> curve_movable(mesh.num_vertices(), 0);
    std::vector<std::vector<int>> sharp_lines;
    {
      std::vector<char> open_curve(input_features.num_curves, 0);
      for (std::size_t e = 0; e < topo.edges.size(); ++e)
        if (input_features.edge_curve[e] >= 0 && topo.edge_quad_count[e] != 2)
          open_curve[input_features.edge_curve[e]] = 1;
      for (int c = 0; c < input_features.num_curves; ++c) {
        if (open_curve[c]) continue;
        bool held = true;
        for (int v : lines[c]) held = held && fixed[v];
        if (!held) continue;
        sharp_lines.push_back(lines[c]);
        for (int v : lines[c])
          if (input_features.vertex_kind[v] == kCurve) curve_movable[v] = 1;
      }
    }
    FoldRepair repairs, curve_repairs;
    // Adaptive time step (automatic dt only): doubled after a step whose fold repairs touched at
    // most 1 % of the vertices, up to 4 dt; halved after one that touched more, down to dt / 8.
    double step_dt = dt;
    const bool adaptive = !(options.dt > 0);
    std::vector<Vec3> saved;
    for (int s = 0; s < options.normal_steps; ++s) {
      saved = mesh.points();
      FoldRepair r;
      const SurfaceDiffusionStep info =
          diffusion.step_guarded(mesh, step_dt, input_normals, options.max_halvings, &r);
      if (!info.solver_converged && info.largest_move == 0) {
        mesh.points() = saved;
        normal_stop = NormalStop::solver_failed;
        break;
      }
      if (adaptive)
        step_dt = 100 * (r.halved + r.held) <= mesh.num_vertices() ? std::min(4 * dt, 2 * step_dt)
                                                                   : std::max(dt / 8, step_dt / 2);
      SurfaceNormalStep row;
      row.diffusion = info;
      row.repair = r;
      FoldRepair curve_r;
      if (!sharp_lines.empty()) {
        const std::vector<Vec3> x0 = mesh.points();
        const std::vector<Vec3> to = smoothed_curve_positions(mesh, sharp_lines, curve_movable);
        curve_r = apply_moves_guarded(mesh, to, input_normals, options.max_halvings);
        double moved = 0;
        for (std::size_t v = 0; v < x0.size(); ++v)
          moved = std::max(moved, (mesh.point(static_cast<int>(v)) - x0[v]).norm());
        row.largest_curve_move = moved;
      }
      row.shape = normal_step_shape(mesh, saved, mesh.points(), fixed);
      if (options.stop_at_shape && !normal_steps.empty() &&
          removes_shape(row.shape, normal_steps.front().shape)) {
        mesh.points() = saved;  // the step and its curve smoothing
        row.undone = true;
        normal_steps.push_back(row);
        normal_stop = NormalStop::shape;
        break;  // its repairs are undone with it: they do not count in normal_repair
      }
      repairs += r;
      curve_repairs += curve_r;
      normal_steps.push_back(row);
      if (options.progress) options.progress("denoise", s + 1, options.normal_steps);
      if (info.largest_move <= options.stop_tolerance * h) {
        normal_stop = NormalStop::converged;
        break;
      }
    }
    report.normal_ran = true;
    report.normal_repair = repairs;
    report.curve_repair = curve_repairs;
    report.smoothed_curves = sharp_lines.size();
  }
  report.normal_stop_reason = normal_stop;
  report.denoise_fixed_vertices = denoise_fixed;

  // 2. Tangent movement (docs/METHOD.md §5) on the (denoised) surface, which becomes the reference.
  const bool denoised = !normal_steps.empty();
  const QuadMesh reference = denoised ? QuadMesh(mesh.points(), mesh.quads()) : input;
  const Features features = detect_features(reference, fo);
  const SurfaceProjector projector(reference, features);
  report.features = feature_counts(features);
  TangentRelaxationReport tr;
  tr.stop_reason = TangentStop::off;
  if (options.tangent && options.tangent_steps > 0) {
    TangentRelaxationOptions to;
    to.steps = options.tangent_steps;
    to.step = options.tangent_step;
    to.smart = options.smart;
    to.max_halvings = options.max_halvings;
    to.stop_tolerance = options.stop_tolerance;
    if (options.progress) to.progress = [&](int s, int n) { options.progress("tangent", s, n); };
    tr = relax_tangent(mesh, features, projector, to);
  }
  // Surface diffusion keeps the enclosed volume (docs/METHOD.md §4), its discrete steps only to
  // about 3e-4 of it, and the tangent movement keeps the vertices on the flat triangles of the
  // denoised reference, inside a convex smooth surface (on a sphere another -3e-4). With denoise
  // on a closed surface the input volume is restored at the end by moving the free vertices along
  // their normals by one common offset (twice, as the area changes; fold-guarded).
  double volume_offset = 0;
  if (denoised && topo.closed()) {
    const double target = volume_before;
    std::vector<char> free(mesh.num_vertices());
    for (std::size_t v = 0; v < free.size(); ++v) free[v] = features.vertex_kind[v] == kFree;
    for (int pass = 0; pass < 2; ++pass) {
      const std::vector<Vec3> n = vertex_normals(mesh);
      const double d = volume_restoring_offset(mesh, target, free);
      if (d == 0) break;
      std::vector<Vec3> to(mesh.points());
      for (std::size_t v = 0; v < n.size(); ++v)
        if (features.vertex_kind[v] == kFree) to[v] += d * n[v];
      apply_moves_guarded(mesh, to, input_normals, options.max_halvings);
      volume_offset += d;
    }
  }
  report.volume_offset = volume_offset;
  for (const auto& s : tr.sweeps) report.tangent_steps.push_back(s.moves);
  report.tangent_stop_reason = tr.stop_reason;
  report.moves = tr.moves;

  // 3. What changed.
  report.quality_after = summarize(quad_mesh_quality(mesh));
  const double volume_after = enclosed_volume(mesh);
  report.volume_after = volume_after;
  report.volume_change_relative =
      volume_before != 0 ? (volume_after - volume_before) / std::abs(volume_before) : 0.0;
  report.area_after = surface_area(mesh);
  report.inverted_after = count_folded(mesh, input_normals);
  double dist;
  if (denoised) {
    const SurfaceProjector input_projector(input, input_features);
    dist = max_distance(mesh, input_projector);
  } else {
    dist = max_distance(mesh, projector);
  }
  Vec3 lo, hi;
  bounding_box(input.points(), lo, hi);
  const double diag = (hi - lo).norm();
  report.max_distance_to_input = dist;
  report.bounding_box_diagonal = diag;
  report.max_distance_to_input_relative = diag > 0 ? dist / diag : 0.0;
  return report;
}

}  // namespace hexflow

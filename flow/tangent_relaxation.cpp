#include "flow/tangent_relaxation.h"

#include <algorithm>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "flow/laplace_beltrami.h"
#include "mesh/colouring.h"
#include "mesh/errors.h"
#include "metrics/local_quality.h"
#include "metrics/mesh_quality.h"
#include "metrics/quad_quality.h"

namespace hexflow {

namespace {

bool finite(const Vec3& x) { return std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]); }

std::array<Vec3, 4> quad_points(const QuadMesh& s, int q) {
  const Quad& Q = s.quad(q);
  return {s.point(Q[0]), s.point(Q[1]), s.point(Q[2]), s.point(Q[3])};
}

// The two neighbours of v along its feature curve (false if v has not exactly two).
bool curve_neighbours(const QuadMesh& s, const Features& f, int v, int& a, int& b) {
  const QuadTopology& t = s.topology();
  a = b = -1;
  for (int q : t.vertex_quads.row(v))
    for (int k = 0; k < 4; ++k) {
      const int e = t.quad_edges[q][k];
      if (!f.edge_is_feature[e] || (t.edges[e][0] != v && t.edges[e][1] != v)) continue;
      const int u = t.edges[e][0] == v ? t.edges[e][1] : t.edges[e][0];
      if (a < 0)
        a = u;
      else if (u != a && b < 0)
        b = u;
    }
  return a >= 0 && b >= 0;
}

// The Verdict side of the acceptance: no more folded quads in the ring, and its worst Verdict
// scaled Jacobian / condition number not below / above both its value before and the mesh's
// worst at the start (`floor`); so the mesh's worst Verdict values never get worse.
bool verdict_floor_holds(const LocalQuality& before, const LocalQuality& after, const LocalQuality& floor) {
  if (after.inverted > before.inverted) return false;
  if (!(after.worst_scaled_jacobian >= std::min(before.worst_scaled_jacobian, floor.worst_scaled_jacobian)))
    return false;
  if (before.inverted == 0 && after.inverted == 0 &&
      !(after.worst_condition <= std::max(before.worst_condition, floor.worst_condition)))
    return false;
  return true;
}

}  // namespace

LocalQuality surface_vertex_quality(const QuadMesh& s, int v, const Vec3& x,
                                    const std::vector<Vec3>& quad_normals) {
  LocalQuality lq;
  constexpr double kHuge = 5e29;  // Verdict's condition of a corner without area (kVerdictMax / 2)
  for (int q : s.topology().vertex_quads.row(v)) {
    std::array<Vec3, 4> p = quad_points(s, q);
    const Quad& Q = s.quad(q);
    for (int k = 0; k < 4; ++k)
      if (Q[k] == v) p[k] = x;
    lq.inverted += quad_quality(p, quad_normals[q]).inverted;
    for (int k = 0; k < 4; ++k) {
      const Vec3 a = p[(k + 1) % 4] - p[k], b = p[(k + 3) % 4] - p[k];
      const Vec3 c = a.cross(b);
      const double la = a.norm(), lb = b.norm();
      const double area = c.dot(quad_normals[q]) >= 0 ? c.norm() : -c.norm();
      const double sj = la > 0 && lb > 0 ? area / (la * lb) : 0.0;
      const double cond = area > 1e-30 ? (la * la + lb * lb) / (2 * area) : kHuge;
      lq.worst_scaled_jacobian = std::min(lq.worst_scaled_jacobian, sj);
      lq.worst_condition = std::max(lq.worst_condition, std::isfinite(cond) ? cond : kHuge);
    }
  }
  return lq;
}

Vec3 ring_mass_centre(const QuadMesh& s, int v) {
  const QuadTopology& t = s.topology();
  Vec3 sum = Vec3::Zero();
  double area = 0;
  for (int q : t.vertex_quads.row(v)) {
    const auto p = quad_points(s, q);
    const double a = quad_area(p);
    sum += a * 0.25 * (p[0] + p[1] + p[2] + p[3]);
    area += a;
  }
  return area > 0 ? Vec3(sum / area) : s.point(v);
}

Vec3 vertex_normal(const QuadMesh& s, int v) {
  const QuadTopology& t = s.topology();
  Vec3 n = Vec3::Zero();
  const Vec3& x = s.point(v);
  for (int q : t.vertex_quads.row(v)) {
    const Quad& Q = s.quad(q);
    int k = 0;
    while (Q[k] != v) ++k;
    n += (s.point(Q[(k + 1) % 4]) - x).cross(s.point(Q[(k + 3) % 4]) - x);
  }
  const double l = n.norm();
  return l > 0 ? Vec3(n / l) : n;
}

Vec3 tangent_target(const QuadMesh& s, const Features& f, const SurfaceProjector& projector,
                    double step, int v) {
  const Vec3& x = s.point(v);
  if (s.topology().vertex_quads.size(v) == 0) return x;  // unused vertex: not on the surface
  switch (f.vertex_kind[v]) {
    case kCorner:
      return x;
    case kCurve: {
      int a, b;
      if (!curve_neighbours(s, f, v, a, b)) return x;
      Vec3 t = s.point(b) - s.point(a);
      const double l = t.norm();
      if (!(l > 0)) return x;
      t /= l;
      const Vec3 d = ring_mass_centre(s, v) - x;
      return projector.project(v, x + step * d.dot(t) * t);
    }
    default: {
      const Vec3 n = vertex_normal(s, v);
      const Vec3 d = ring_mass_centre(s, v) - x;
      return projector.project(v, x + step * (d - d.dot(n) * n));
    }
  }
}

std::vector<Vec3> tangent_targets(const QuadMesh& s, const Features& f,
                                  const SurfaceProjector& projector, double step) {
  s.topology();
  const int nv = static_cast<int>(s.num_vertices());
  std::vector<Vec3> out(nv);
#pragma omp parallel for schedule(static) if (nv > kParallelMin)
  for (int v = 0; v < nv; ++v) out[v] = tangent_target(s, f, projector, step, v);
  return out;
}

FeatureCounts feature_counts(const Features& f) {
  FeatureCounts c;
  c.feature_edges = f.num_feature_edges();
  c.curves = f.num_curves;
  c.curve_vertices = f.count(kCurve);
  c.corner_vertices = f.count(kCorner);
  return c;
}

const char* to_string(TangentStop stop) {
  switch (stop) {
    case TangentStop::steps: return "steps";
    case TangentStop::converged: return "converged";
    case TangentStop::no_steps: return "no steps";
    case TangentStop::off: return "off";
  }
  return "steps";
}

Csr colour_quad_vertices(const QuadMesh& s) {
  std::vector<int> all(s.num_vertices());
  for (std::size_t v = 0; v < all.size(); ++v) all[v] = static_cast<int>(v);
  return colour_vertices_by_elements(s.num_vertices(), s.topology().vertex_quads, s.quads(), all);
}

void TangentRelaxationOptions::validate() const {
  if (steps < 0) throw OptionsError("tangent steps must be >= 0, got " + std::to_string(steps));
  if (!(step > 0 && step <= 1))
    throw OptionsError("tangent step must be in (0, 1], got " + std::to_string(step));
  if (max_halvings < 0)
    throw OptionsError("max halvings must be >= 0, got " + std::to_string(max_halvings));
  if (!(stop_tolerance >= 0))
    throw OptionsError("tangent stop tolerance must be >= 0, got " + std::to_string(stop_tolerance));
}

TangentRelaxationReport relax_tangent(QuadMesh& s, const Features& f, const SurfaceProjector& projector,
                                      const TangentRelaxationOptions& options) {
  options.validate();
  if (f.vertex_kind.size() != s.num_vertices())
    throw MeshError("tangent relaxation: features of " + std::to_string(f.vertex_kind.size()) +
                    " vertices for a surface of " + std::to_string(s.num_vertices()));
  TangentRelaxationReport report;
  report.stop_reason = options.steps == 0 ? TangentStop::no_steps : TangentStop::steps;
  s.topology();
  const Csr colours = colour_quad_vertices(s);
  // Inversion is judged against the input surface's orientation.
  const std::vector<Vec3> ref_normals = quad_reference_normals(projector.reference());
  const double h = mean_edge_length(s);
  auto& P = s.points();
  // The mesh's worst Verdict values at the start: no accepted move takes a ring below them.
  LocalQuality floor;
  if (options.smart) {
    floor.worst_scaled_jacobian = std::numeric_limits<double>::infinity();
    floor.worst_condition = 1;
    for (std::size_t q = 0; q < s.num_quads(); ++q) {
      const QuadQuality qq = quad_quality(quad_points(s, static_cast<int>(q)), ref_normals[q]);
      floor.worst_scaled_jacobian = std::min(floor.worst_scaled_jacobian,
                                             qq.degenerate ? std::min(qq.scaled_jacobian, 0.0) : qq.scaled_jacobian);
      floor.worst_condition = std::max(floor.worst_condition, qq.condition);
    }
  }
  for (int sweep = 0; sweep < options.steps; ++sweep) {
    std::size_t kept = 0, shortened = 0, dropped = 0;
    double largest = 0;
    for (std::size_t c = 0; c < colours.rows(); ++c) {
      const int b = colours.offsets[c], e = colours.offsets[c + 1];
#pragma omp parallel for schedule(dynamic, 256) reduction(+ : kept, shortened, dropped) if (e - b > 1024) \
    reduction(max : largest)
      for (int i = b; i < e; ++i) {
        const int v = colours.indices[i];
        if (f.vertex_kind[v] == kCorner || s.topology().vertex_quads.size(v) == 0) continue;
        const Vec3 x = P[v];
        Vec3 target;
        if (options.tangent_only) {
          target = tangent_target(s, f, projector, options.step, v);
        } else {
          target = x + options.step * (ring_mass_centre(s, v) - x);
        }
        const Vec3 d = target - x;
        if (!finite(target) || d.norm() <= 1e-14 * std::max(1.0, x.norm())) continue;
        if (!options.smart) {
          P[v] = target;
          ++kept;
          largest = std::max(largest, d.norm());
          continue;
        }
        const LocalQuality before = surface_vertex_quality(s, v, x, ref_normals);
        const LocalQuality verdict_before = quad_vertex_quality(s, v, x, ref_normals);
        double scale = 1;
        bool done = false;
        for (int k = 0; k <= options.max_halvings && !done; ++k, scale *= 0.5) {
          Vec3 cand = target;
          if (k > 0) cand = options.tangent_only ? projector.project(v, x + scale * d) : Vec3(x + scale * d);
          if (!finite(cand)) continue;
          if (smart_accepts(before, surface_vertex_quality(s, v, cand, ref_normals)) &&
              verdict_floor_holds(verdict_before, quad_vertex_quality(s, v, cand, ref_normals), floor)) {
            P[v] = cand;
            largest = std::max(largest, (cand - x).norm());
            if (k == 0)
              ++kept;
            else
              ++shortened;
            done = true;
          }
        }
        if (!done) ++dropped;
      }
    }
    TangentSweep ts;
    ts.moves.kept = kept;
    ts.moves.shortened = shortened;
    ts.moves.dropped = dropped;
    ts.moves.largest_move = largest;
    report.moves += ts.moves;
    report.sweeps.push_back(ts);
    if (options.progress) options.progress(sweep + 1, options.steps);
    if (largest <= options.stop_tolerance * h) {
      report.stop_reason = TangentStop::converged;
      break;
    }
  }
  return report;
}

}  // namespace hexflow

#include "optimize/optimize_patches.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include "metrics/hex_quality.h"
#include "metrics/quad_quality.h"
#include "optimize/condition_cost.h"
#include "optimize/untangle_cost.h"

namespace hexflow {
namespace {

using Clock = std::chrono::steady_clock;
using optimize_detail::det3;

// Ceres manifold for a point that may only move in span(a) or span(a, b) (a, b orthonormal):
// x + B delta.
class SubspaceManifold : public ceres::Manifold {
 public:
  SubspaceManifold(int dofs, const Vec3& a, const Vec3& b) : k_(dofs) {
    basis_[0] = a;
    basis_[1] = b;
  }
  int AmbientSize() const override { return 3; }
  int TangentSize() const override { return k_; }
  bool Plus(const double* x, const double* delta, double* y) const override {
    for (int i = 0; i < 3; ++i) {
      y[i] = x[i];
      for (int j = 0; j < k_; ++j) y[i] += basis_[j][i] * delta[j];
    }
    return true;
  }
  bool PlusJacobian(const double*, double* jacobian) const override {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < k_; ++j) jacobian[i * k_ + j] = basis_[j][i];
    return true;
  }
  bool Minus(const double* y, const double* x, double* delta) const override {
    for (int j = 0; j < k_; ++j) {
      delta[j] = 0;
      for (int i = 0; i < 3; ++i) delta[j] += basis_[j][i] * (y[i] - x[i]);
    }
    return true;
  }
  bool MinusJacobian(const double*, double* jacobian) const override {
    for (int j = 0; j < k_; ++j)
      for (int i = 0; i < 3; ++i) jacobian[j * 3 + i] = basis_[j][i];
    return true;
  }

 private:
  int k_;
  Vec3 basis_[2];
};

ElementJudgement judge_points(const ElementMeshView& view, int e, const Vec3* p) {
  ElementJudgement j;
  if (view.nodes == 8) {
    std::array<Vec3, 8> h;
    for (int k = 0; k < 8; ++k) h[k] = p[k];
    const HexQuality q = hex_quality(h);
    j.broken = q.inverted || q.degenerate || q.scaled_jacobian <= 0;
    j.sj = q.degenerate ? std::min(q.scaled_jacobian, 0.0) : q.scaled_jacobian;
    j.cond = q.condition;
  } else {
    std::array<Vec3, 4> h;
    for (int k = 0; k < 4; ++k) h[k] = p[k];
    const QuadQuality q = quad_quality(h, (*view.quad_normals)[e]);
    j.broken = q.inverted || q.degenerate || q.scaled_jacobian <= 0;
    j.sj = q.degenerate ? std::min(q.scaled_jacobian, 0.0) : q.scaled_jacobian;
    j.cond = q.condition;
  }
  return j;
}

struct PatchStats {
  int broken = 0;
  double sj = std::numeric_limits<double>::infinity();
  double cond = 0;  // over elements that are not broken
};

// Local problem data of one patch, in normalised coordinates.
struct LocalPatch {
  int nodes = 8;
  std::vector<int> elems;    // element ids that have a free vertex
  std::vector<int> conn;     // local vertex ids, nodes per element
  std::vector<double> size;  // target size of each element (normalised units)
  std::vector<const double*> normal;  // quads: the element's reference normal
  std::vector<double> x;     // 3 per local vertex
  std::vector<char> is_free;
};

// Smallest frame determinant of the patch relative to each element's size (dimensionless).
double min_relative_det(const LocalPatch& lp) {
  double dmin = std::numeric_limits<double>::infinity();
  const int n = lp.nodes;
  for (std::size_t i = 0; i < lp.elems.size(); ++i) {
    const double* x[8];
    for (int k = 0; k < n; ++k) x[k] = lp.x.data() + 3 * lp.conn[i * n + k];
    const double s = lp.size[i];
    if (n == 8) {
      double f[81];
      optimize_detail::hex_frames(x, f);
      for (int fr = 0; fr < 9; ++fr)
        dmin = std::min(dmin, det3(f + 9 * fr, f + 9 * fr + 3, f + 9 * fr + 6) / (s * s * s));
    } else {
      const double* nn = lp.normal[i];
      for (int k = 0; k < 4; ++k) {
        double e1[3], e2[3], c[3];
        for (int d = 0; d < 3; ++d) {
          e1[d] = x[(k + 1) % 4][d] - x[k][d];
          e2[d] = x[(k + 3) % 4][d] - x[k][d];
        }
        optimize_detail::cross3(e1, e2, c);
        dmin = std::min(dmin, optimize_detail::dot3(nn, c) / (s * s));
      }
    }
  }
  return dmin;
}

// Worst corner condition number of the patch (hex: 8 corners; quad: 4 against the normal).
double max_corner_condition(const LocalPatch& lp) {
  double kmax = 1;
  const int n = lp.nodes;
  for (std::size_t i = 0; i < lp.elems.size(); ++i) {
    const double* x[8];
    for (int k = 0; k < n; ++k) x[k] = lp.x.data() + 3 * lp.conn[i * n + k];
    double r[8];
    bool ok;
    const double one = 1.0;
    if (n == 8) {
      optimize_detail::HexConditionCost c(1.0, &one);
      ok = c(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], r);
    } else {
      optimize_detail::QuadConditionCost c(1.0, lp.normal[i], &one);
      ok = c(x[0], x[1], x[2], x[3], r);
    }
    if (!ok) return std::numeric_limits<double>::infinity();
    for (int k = 0; k < n; ++k) kmax = std::max(kmax, r[k]);
  }
  return kmax;
}

void add_parameter_blocks(ceres::Problem& problem, LocalPatch& lp, const ElementMeshView& view,
                          const std::vector<int>& verts) {
  for (std::size_t l = 0; l < verts.size(); ++l) {
    double* p = lp.x.data() + 3 * l;
    if (!problem.HasParameterBlock(p)) continue;
    if (!lp.is_free[l]) {
      problem.SetParameterBlockConstant(p);
      continue;
    }
    const VertexFreedom& f = (*view.freedom)[verts[l]];
    if (f.dofs < 3) problem.SetManifold(p, new SubspaceManifold(f.dofs, f.a, f.b));
  }
}

void add_untangle_residuals(ceres::Problem& problem, LocalPatch& lp, const double* eps,
                            double theta) {
  const int n = lp.nodes;
  for (std::size_t i = 0; i < lp.elems.size(); ++i) {
    double* x[8];
    for (int k = 0; k < n; ++k) x[k] = lp.x.data() + 3 * lp.conn[i * n + k];
    if (n == 8)
      problem.AddResidualBlock(
          optimize_detail::HexUntangleCost::create(1.0 / lp.size[i], eps, theta), nullptr, x[0],
          x[1], x[2], x[3], x[4], x[5], x[6], x[7]);
    else
      problem.AddResidualBlock(
          optimize_detail::QuadUntangleCost::create(1.0 / lp.size[i], lp.normal[i], eps, theta),
          nullptr, x[0], x[1], x[2], x[3]);
  }
}

void add_condition_residuals(ceres::Problem& problem, LocalPatch& lp, double inv_ref,
                             const double* half_p) {
  const int n = lp.nodes;
  for (std::size_t i = 0; i < lp.elems.size(); ++i) {
    double* x[8];
    for (int k = 0; k < n; ++k) x[k] = lp.x.data() + 3 * lp.conn[i * n + k];
    if (n == 8)
      problem.AddResidualBlock(optimize_detail::HexConditionCost::create(inv_ref, half_p), nullptr,
                               x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7]);
    else
      problem.AddResidualBlock(
          optimize_detail::QuadConditionCost::create(inv_ref, lp.normal[i], half_p), nullptr,
          x[0], x[1], x[2], x[3]);
  }
}

ceres::Solver::Options solver_options(int free_count, const PatchSettings& settings,
                                      double seconds_left) {
  ceres::Solver::Options o;
  o.max_num_iterations = settings.iterations;
  o.linear_solver_type =
      free_count * 3 <= 180 ? ceres::DENSE_QR : ceres::SPARSE_NORMAL_CHOLESKY;
  o.num_threads = std::max(1, settings.ceres_threads);
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  o.max_solver_time_in_seconds = std::max(0.01, seconds_left);
  o.function_tolerance = 1e-9;
  o.gradient_tolerance = 1e-12;
  o.parameter_tolerance = 1e-10;
  return o;
}

double chi(double d, double eps) { return 0.5 * (d + std::sqrt(eps * eps + d * d)); }

// Untangling: the barrier with eps lowered after each solve, so that the worst frame's chi
// shrinks by (1 - sigma), sigma the solve's relative decrease of the energy (at least 0.1)
// (the update rule of Garanzha et al. 2021). Stops when every frame is positive and the energy
// no longer decreases.
void untangle(LocalPatch& lp, const ElementMeshView& view, const std::vector<int>& verts,
              int free_count, const PatchSettings& settings, Clock::time_point deadline) {
  double eps = 1.0;
  const double theta = 0.5;
  ceres::Problem problem;
  add_untangle_residuals(problem, lp, &eps, theta);
  add_parameter_blocks(problem, lp, view, verts);
  double dmin = min_relative_det(lp);
  if (dmin < 0) eps = std::max(1.0, 2.0 * std::sqrt(-dmin * (1.0 - dmin)));
  for (int outer = 0; outer < 60; ++outer) {
    const double left = std::chrono::duration<double>(deadline - Clock::now()).count();
    if (left <= 0) break;
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options(free_count, settings, left), &problem, &summary);
    dmin = min_relative_det(lp);
    const double e0 = summary.initial_cost, e1 = summary.final_cost;
    const double decrease = e0 > 0 ? (e0 - e1) / e0 : 0;
    if (dmin > 0 && (decrease < 1e-3 || dmin > 0.05) && outer > 0) break;
    const double sigma = std::max(decrease, 0.1);
    const double mu = (1 - sigma) * chi(dmin, eps);
    eps = dmin < mu ? 2 * std::sqrt(mu * (mu - dmin)) : 1e-12;
    eps = std::max(eps, 1e-12);
  }
}

// Shape: smooth maximum of the corner condition numbers, p continued 4, 8, 16, 32.
void improve_shape(LocalPatch& lp, const ElementMeshView& view, const std::vector<int>& verts,
                   int free_count, const PatchSettings& settings, Clock::time_point deadline) {
  const double kref = max_corner_condition(lp);
  if (!std::isfinite(kref)) return;
  double half_p = 2;
  ceres::Problem problem;
  add_condition_residuals(problem, lp, 1.0 / kref, &half_p);
  add_parameter_blocks(problem, lp, view, verts);
  for (double hp : {2.0, 4.0, 8.0, 16.0}) {
    const double left = std::chrono::duration<double>(deadline - Clock::now()).count();
    if (left <= 0) break;
    half_p = hp;
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options(free_count, settings, left), &problem, &summary);
  }
}

}  // namespace

ElementJudgement judge_element(const ElementMeshView& view, const std::vector<Vec3>& points,
                               int e) {
  Vec3 p[8];
  const int n = view.nodes;
  for (int k = 0; k < n; ++k) p[k] = points[(*view.element_vertices)[e * n + k]];
  return judge_points(view, e, p);
}

PatchOutcome solve_patch(const ElementMeshView& view, const Patch& patch,
                         std::vector<Vec3>& points, const std::vector<char>& skip,
                         const PatchSettings& settings) {
  PatchOutcome out;
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(std::max(0.0, settings.seconds)));
  const int n = view.nodes;
  const std::vector<int>& ev = *view.element_vertices;
  const std::vector<int>& verts = patch.vertices;
  auto local = [&](int v) {
    return static_cast<int>(std::lower_bound(verts.begin(), verts.end(), v) - verts.begin());
  };
  LocalPatch lp;
  lp.nodes = n;
  lp.is_free.assign(verts.size(), 0);
  for (int v : patch.free_vertices) lp.is_free[local(v)] = 1;
  const int free_count = static_cast<int>(patch.free_vertices.size());
  if (free_count == 0) return out;
  for (int e : patch.elements) {
    bool any = false;
    for (int k = 0; k < n; ++k) any = any || lp.is_free[local(ev[e * n + k])];
    if (!any) continue;
    lp.elems.push_back(e);
    for (int k = 0; k < n; ++k) lp.conn.push_back(local(ev[e * n + k]));
    if (view.quad_normals) lp.normal.push_back((*view.quad_normals)[e].data());
  }

  // Judge the patch at given positions of its local vertices.
  auto stats_of = [&](const std::vector<Vec3>& pos) {
    PatchStats s;
    Vec3 p[8];
    for (std::size_t i = 0; i < lp.elems.size(); ++i) {
      const int e = lp.elems[i];
      if (skip[e]) continue;
      for (int k = 0; k < n; ++k) p[k] = pos[lp.conn[i * n + k]];
      const ElementJudgement j = judge_points(view, e, p);
      s.broken += j.broken;
      s.sj = std::min(s.sj, j.sj);
      if (!j.broken) s.cond = std::max(s.cond, j.cond);
    }
    return s;
  };
  std::vector<Vec3> start(verts.size());
  for (std::size_t l = 0; l < verts.size(); ++l) start[l] = points[verts[l]];
  const PatchStats before = stats_of(start);

  // Normalise: centroid at the origin, mean edge length 1.
  Vec3 c = Vec3::Zero();
  for (const Vec3& p : start) c += p;
  c /= static_cast<double>(start.size());
  double hsum = 0;
  long hcount = 0;
  std::vector<double> elem_edge(lp.elems.size(), 0.0);
  for (std::size_t i = 0; i < lp.elems.size(); ++i) {
    double sum = 0;
    const int ne = n == 8 ? 12 : 4;
    for (int k = 0; k < ne; ++k) {
      const int a = n == 8 ? kHexEdges[k][0] : k, b = n == 8 ? kHexEdges[k][1] : (k + 1) % 4;
      sum += (start[lp.conn[i * n + a]] - start[lp.conn[i * n + b]]).norm();
    }
    elem_edge[i] = sum / ne;
    hsum += sum;
    hcount += ne;
  }
  const double h = hcount ? hsum / hcount : 0;
  if (!(h > 0) || !std::isfinite(h)) return out;
  lp.x.resize(3 * verts.size());
  for (std::size_t l = 0; l < verts.size(); ++l)
    for (int d = 0; d < 3; ++d) lp.x[3 * l + d] = (start[l][d] - c[d]) / h;
  lp.size.resize(lp.elems.size());
  for (std::size_t i = 0; i < lp.elems.size(); ++i) lp.size[i] = std::max(elem_edge[i] / h, 0.1);

  if (settings.untangle && min_relative_det(lp) <= 0)
    untangle(lp, view, verts, free_count, settings, deadline);
  if (settings.shape && min_relative_det(lp) > 0)
    improve_shape(lp, view, verts, free_count, settings, deadline);

  // Back to mesh units; vertices on the surface go back onto it.
  std::vector<Vec3> result = start;
  for (std::size_t l = 0; l < verts.size(); ++l) {
    if (!lp.is_free[l]) continue;
    Vec3 x(lp.x[3 * l], lp.x[3 * l + 1], lp.x[3 * l + 2]);
    x = c + h * x;
    const int v = verts[l];
    const VertexFreedom& f = (*view.freedom)[v];
    if (f.dofs < 3 && view.surface) x = view.surface->project((*view.surface_index)[v], x);
    result[l] = x;
  }

  auto better = [&](const PatchStats& a, const PatchStats& b) {  // is a better than b?
    if (a.broken != b.broken) return a.broken < b.broken;
    if (a.broken > 0) return a.sj > b.sj + 1e-9;
    const bool sj_up = a.sj > b.sj + 1e-9, sj_ok = a.sj >= b.sj - 1e-12;
    const bool k_down = a.cond < b.cond * (1 - 1e-9), k_ok = a.cond <= b.cond * (1 + 1e-12);
    return (sj_up && k_ok) || (k_down && sj_ok);
  };
  PatchStats after = stats_of(result);
  if (!better(after, before) && after.broken == before.broken) {
    // Shorter steps toward the optimiser's point.
    std::vector<Vec3> trial(verts.size());
    for (double t : {0.5, 0.25}) {
      for (std::size_t l = 0; l < verts.size(); ++l) {
        trial[l] = start[l] + t * (result[l] - start[l]);
        const int v = verts[l];
        if (lp.is_free[l] && (*view.freedom)[v].dofs < 3 && view.surface)
          trial[l] = view.surface->project((*view.surface_index)[v], trial[l]);
      }
      const PatchStats s = stats_of(trial);
      if (better(s, before)) {
        result = trial;
        after = s;
        break;
      }
    }
  }
  out.broken_before = before.broken;
  out.sj_before = before.sj;
  out.cond_before = before.cond;
  out.accepted = better(after, before);
  if (!out.accepted) {
    out.broken_after = before.broken;
    out.sj_after = before.sj;
    out.cond_after = before.cond;
    return out;
  }
  out.broken_after = after.broken;
  out.sj_after = after.sj;
  out.cond_after = after.cond;
  out.small_gain = after.broken == before.broken && after.sj < before.sj + 1e-4 &&
                   after.cond > before.cond * (1 - 1e-3);
  for (std::size_t l = 0; l < verts.size(); ++l)
    if (lp.is_free[l] && result[l] != start[l]) {
      points[verts[l]] = result[l];
      ++out.moved;
    }
  return out;
}

}  // namespace hexflow

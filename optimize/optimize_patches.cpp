#include "optimize/optimize_patches.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include "metrics/hex_quality.h"
#include "metrics/quad_quality.h"
#include "optimize/condition_cost.h"
#include "optimize/untangle_cost.h"

// Developer trace of the solves (off unless compiled with -DHEXFLOW_OPTIMIZE_TRACE; the library
// never prints otherwise).
#ifdef HEXFLOW_OPTIMIZE_TRACE
#include <cstdio>
#define OPT_TRACE(...) std::fprintf(stderr, __VA_ARGS__)
#else
#define OPT_TRACE(...) ((void)0)
#endif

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
  int skipped_bad_corners = 0;  // non-positive corners of the elements left out of the comparison
  double sj = std::numeric_limits<double>::infinity();
  double cond = 0;  // over elements that are not broken
  std::vector<double> conds;  // condition number of each element that is not broken
};

// Smooth measure of the condition numbers relative to a reference worst value k:
// sum (kappa_e / k)^8 (dominated by the worst elements, but it still sees a gain when the worst
// element itself cannot change).
double condition_measure(const PatchStats& s, double k) {
  double sum = 0;
  for (double c : s.conds) {
    const double r = c / k;
    const double r2 = r * r, r4 = r2 * r2;
    sum += r4 * r4;
  }
  return sum;
}

// Local problem data of one patch, in normalised coordinates.
struct LocalPatch {
  int nodes = 8;
  std::vector<int> elems;    // element ids that have a free vertex
  std::vector<int> conn;     // local vertex ids, nodes per element
  std::vector<double> size;  // target size of each element (normalised units)
  std::vector<const double*> normal;  // quads: the element's reference normal
  std::vector<double> x;     // 3 per local vertex
  std::vector<char> is_free;
  std::vector<unsigned> frame_var;  // bit f set: frame f of the element has a free vertex
  Vec3 centre = Vec3::Zero();        // normalisation: x_local = (x - centre) / h
  double h = 1;
};

// Vertices (local ids) of frame f of element i: hex corner f < 8: the corner and its edge
// neighbours; hex f = 8: the centre frame (all 8); quad corner f: p_f, p_{f+1}, p_{f-1}.
int frame_vertices(const LocalPatch& lp, std::size_t i, int f, int* out) {
  const int n = lp.nodes;
  const int* c = lp.conn.data() + i * n;
  if (n == 8) {
    if (f == 8) {
      for (int k = 0; k < 8; ++k) out[k] = c[k];
      return 8;
    }
    out[0] = c[f];
    for (int k = 0; k < 3; ++k) out[k + 1] = c[kHexCornerNeighbors[f][k]];
    return 4;
  }
  out[0] = c[f];
  out[1] = c[(f + 1) % 4];
  out[2] = c[(f + 3) % 4];
  return 3;
}

int num_frames(int nodes) { return nodes == 8 ? 9 : 4; }

// Determinant of frame f of element i (normalised coordinates; quad: against its normal).
double frame_det(const LocalPatch& lp, std::size_t i, int f) {
  int v[8];
  const int m = frame_vertices(lp, i, f, v);
  auto X = [&](int k) { return lp.x.data() + 3 * v[k]; };
  if (m == 8) {
    const double* x[8];
    for (int k = 0; k < 8; ++k) x[k] = X(k);
    double J[9];
    optimize_detail::hex_centre_frame(x, J);
    return det3(J, J + 3, J + 6);
  }
  double e[3][3];
  for (int k = 1; k < m; ++k)
    for (int d = 0; d < 3; ++d) e[k - 1][d] = X(k)[d] - X(0)[d];
  if (m == 4) return det3(e[0], e[1], e[2]);
  double c[3];
  optimize_detail::cross3(e[0], e[1], c);
  return optimize_detail::dot3(lp.normal[i], c);
}

// Smallest frame determinant over the frames that can change, relative to each element's size
// (dimensionless).
double min_relative_det(const LocalPatch& lp) {
  double dmin = std::numeric_limits<double>::infinity();
  const int nf = num_frames(lp.nodes);
  for (std::size_t i = 0; i < lp.elems.size(); ++i) {
    const double s = lp.size[i];
    const double scale = lp.nodes == 8 ? s * s * s : s * s;
    for (int f = 0; f < nf; ++f)
      if (lp.frame_var[i] >> f & 1u) dmin = std::min(dmin, frame_det(lp, i, f) / scale);
  }
  return dmin;
}

// Frames with a positive determinant, per element (bit f: frame f).
std::vector<unsigned> positive_frames(const LocalPatch& lp) {
  std::vector<unsigned> mask(lp.elems.size(), 0);
  const int nf = num_frames(lp.nodes);
  for (std::size_t i = 0; i < lp.elems.size(); ++i)
    for (int f = 0; f < nf; ++f)
      if (frame_det(lp, i, f) > 0) mask[i] |= 1u << f;
  return mask;
}

// Worst corner condition number over the corners in `mask` that can change.
double max_corner_condition(const LocalPatch& lp, const std::vector<unsigned>& mask) {
  double kmax = 1;
  const double one = 1.0;
  const int corners = lp.nodes;
  for (std::size_t i = 0; i < lp.elems.size(); ++i)
    for (int f = 0; f < corners; ++f) {
      if (!((mask[i] & lp.frame_var[i]) >> f & 1u)) continue;
      int v[4];
      frame_vertices(lp, i, f, v);
      auto X = [&](int k) { return lp.x.data() + 3 * v[k]; };
      double r[2] = {0, 0};
      bool ok;
      if (lp.nodes == 8) {
        optimize_detail::HexCornerConditionCost c(&one, &one);
        ok = c(X(0), X(1), X(2), X(3), r);
      } else {
        optimize_detail::QuadCornerConditionCost c(&one, lp.normal[i], &one);
        ok = c(X(0), X(1), X(2), r);
      }
      if (!ok) return std::numeric_limits<double>::infinity();
      kmax = std::max(kmax, r[0]);
    }
  return kmax;
}

void add_parameter_blocks(ceres::Problem& problem, LocalPatch& lp, const ElementMeshView& view,
                          const std::vector<int>& verts, bool soft,
                          std::vector<double>* normals = nullptr, std::vector<double>* x0 = nullptr,
                          double surface_weight = 30.0) {
  if (soft) {
    normals->assign(3 * verts.size(), 0.0);
    *x0 = lp.x;
  }
  for (std::size_t l = 0; l < verts.size(); ++l) {
    double* p = lp.x.data() + 3 * l;
    if (!problem.HasParameterBlock(p)) continue;
    if (!lp.is_free[l]) {
      problem.SetParameterBlockConstant(p);
      continue;
    }
    const VertexFreedom& f = (*view.freedom)[verts[l]];
    if (soft && f.dofs == 2) {
      // Anchor: the closest point of the input surface, so the offset never accumulates.
      const Vec3 n = f.a.cross(f.b).normalized();
      for (int d = 0; d < 3; ++d) (*normals)[3 * l + d] = n[d];
      if (view.surface) {
        const Vec3 x(p[0], p[1], p[2]);
        const Vec3 on = (view.surface->project((*view.surface_index)[verts[l]], lp.centre + lp.h * x) -
                         lp.centre) / lp.h;
        for (int d = 0; d < 3; ++d) (*x0)[3 * l + d] = on[d];
      }
      problem.AddResidualBlock(optimize_detail::NormalOffsetCost::create(
                                   normals->data() + 3 * l, x0->data() + 3 * l, surface_weight),
                               nullptr, p);
      continue;
    }
    if (f.dofs < 3) problem.SetManifold(p, new SubspaceManifold(f.dofs, f.a, f.b));
  }
}

// One residual block per frame that can change.
void add_untangle_residuals(ceres::Problem& problem, LocalPatch& lp, const double* eps,
                            double theta) {
  const int nf = num_frames(lp.nodes);
  int v[8];
  for (std::size_t i = 0; i < lp.elems.size(); ++i) {
    const double inv = 1.0 / lp.size[i];
    for (int f = 0; f < nf; ++f) {
      if (!(lp.frame_var[i] >> f & 1u)) continue;
      const int m = frame_vertices(lp, i, f, v);
      auto X = [&](int k) { return lp.x.data() + 3 * v[k]; };
      if (m == 8)
        problem.AddResidualBlock(optimize_detail::HexCentreUntangleCost::create(inv, eps, theta),
                                 nullptr, X(0), X(1), X(2), X(3), X(4), X(5), X(6), X(7));
      else if (m == 4)
        problem.AddResidualBlock(optimize_detail::HexCornerUntangleCost::create(inv, eps, theta),
                                 nullptr, X(0), X(1), X(2), X(3));
      else
        problem.AddResidualBlock(
            optimize_detail::QuadCornerUntangleCost::create(inv, lp.normal[i], eps, theta),
            nullptr, X(0), X(1), X(2));
    }
  }
}

void add_condition_residuals(ceres::Problem& problem, LocalPatch& lp, const double* inv_ref,
                             const double* half_p, const std::vector<unsigned>& mask,
                             double sj_floor) {
  const int nf = num_frames(lp.nodes);
  int v[8];
  for (std::size_t i = 0; i < lp.elems.size(); ++i)
    for (int f = 0; f < nf; ++f) {
      if (!((mask[i] & lp.frame_var[i]) >> f & 1u)) continue;
      const int m = frame_vertices(lp, i, f, v);
      auto X = [&](int k) { return lp.x.data() + 3 * v[k]; };
      if (m == 8)
        problem.AddResidualBlock(optimize_detail::HexCentreGuard::create(sj_floor), nullptr, X(0), X(1),
                                 X(2), X(3), X(4), X(5), X(6), X(7));
      else if (m == 4)
        problem.AddResidualBlock(optimize_detail::HexCornerConditionCost::create(inv_ref, half_p, sj_floor),
                                 nullptr, X(0), X(1), X(2), X(3));
      else
        problem.AddResidualBlock(
            optimize_detail::QuadCornerConditionCost::create(inv_ref, lp.normal[i], half_p, sj_floor),
            nullptr, X(0), X(1), X(2));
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
  o.function_tolerance = 1e-4;
  o.gradient_tolerance = 1e-12;
  o.parameter_tolerance = 1e-10;
  return o;
}

double chi(double d, double eps) {
  const double root = std::sqrt(eps * eps + d * d);
  return d >= 0 ? 0.5 * (d + root) : 0.5 * eps * eps / (root - d);
}

// Untangling: the barrier with eps lowered after each solve, so that the worst frame's chi
// shrinks by (1 - sigma), sigma the solve's relative decrease of the energy (at least 0.1)
// (the update rule of Garanzha et al. 2021). Stops when every frame is positive and the energy
// no longer decreases.
void untangle(LocalPatch& lp, const ElementMeshView& view, const std::vector<int>& verts,
              int free_count, const PatchSettings& settings, Clock::time_point deadline,
              double surface_weight) {
  double eps = 1.0;
  const double theta = 0.5;
  ceres::Problem problem;
  add_untangle_residuals(problem, lp, &eps, theta);
  std::vector<double> normals, x0;
  add_parameter_blocks(problem, lp, view, verts, view.soft_surface, &normals, &x0, surface_weight);
  double dmin = min_relative_det(lp);
  // Start so that the worst frame's chi is 0.1 (of the target's 1).
  if (dmin < 0.1) eps = 2.0 * std::sqrt(0.1 * (0.1 - dmin));
  double best = dmin;
  int since_best = 0;
  for (int outer = 0; outer < 60 && since_best < 8; ++outer) {
    const double left = std::chrono::duration<double>(deadline - Clock::now()).count();
    if (left <= 0) break;
    ceres::Solver::Summary summary;
    ceres::Solver::Options so = solver_options(free_count, settings, left);
    so.max_num_iterations = std::min(so.max_num_iterations, 15);
    ceres::Solve(so, &problem, &summary);
    dmin = min_relative_det(lp);
    OPT_TRACE("TRACE  untangle outer %d eps %.3g iters %zu dmin %.3g cost %.4g -> %.4g %.3fs\n", outer, eps, summary.iterations.size(), dmin, summary.initial_cost, summary.final_cost, summary.total_time_in_seconds);
    const double e0 = summary.initial_cost, e1 = summary.final_cost;
    const double decrease = e0 > 0 ? (e0 - e1) / e0 : 0;
    if (dmin > 0 && (decrease < 1e-3 || dmin > 0.05) && outer > 0) break;
    if (dmin > best + 1e-9) {
      best = dmin;
      since_best = 0;
    } else {
      ++since_best;
    }
    const double sigma = std::max(decrease, 0.2);
    const double mu = (1 - sigma) * chi(dmin, eps);
    eps = dmin < mu ? 2 * std::sqrt(mu * (mu - dmin)) : 1e-8;
    eps = std::max(eps, 1e-8);
  }
}

// Shape: smooth maximum of the corner condition numbers, p continued 4, 8, 16, 32.
void improve_shape(LocalPatch& lp, const ElementMeshView& view, const std::vector<int>& verts,
                   int free_count, const PatchSettings& settings, Clock::time_point deadline,
                   double sj_floor) {
  const std::vector<unsigned> mask = positive_frames(lp);
  double kref = max_corner_condition(lp, mask);
  if (!std::isfinite(kref)) return;
  double half_p = 2, inv_ref = 1.0 / kref;
  ceres::Problem problem;
  add_condition_residuals(problem, lp, &inv_ref, &half_p, mask, sj_floor);
  add_parameter_blocks(problem, lp, view, verts, false);
  for (double hp : {2.0, 4.0, 8.0}) {
    const double left = std::chrono::duration<double>(deadline - Clock::now()).count();
    if (left <= 0) break;
    half_p = hp;
    kref = max_corner_condition(lp, mask);
    if (!std::isfinite(kref)) break;
    inv_ref = 1.0 / kref;
    ceres::Solver::Summary summary;
    ceres::Solver::Options so = solver_options(free_count, settings, left);
    so.max_num_iterations = std::min(so.max_num_iterations, 25);
    ceres::Solve(so, &problem, &summary);
    OPT_TRACE("TRACE  shape p %.0f iters %zu cost %.4g -> %.4g %.3fs %s\n", 2*hp, summary.iterations.size(), summary.initial_cost, summary.final_cost, summary.total_time_in_seconds, summary.message.c_str());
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
    unsigned mask = 0;
    for (int c = 0; c < n; ++c) {
      bool var = lp.is_free[local(ev[e * n + c])];
      for (int k = 0; k < (n == 8 ? 3 : 2); ++k) {
        const int w = n == 8 ? kHexCornerNeighbors[c][k] : (k == 0 ? (c + 1) % 4 : (c + 3) % 4);
        var = var || lp.is_free[local(ev[e * n + w])];
      }
      if (var) mask |= 1u << c;
    }
    if (n == 8) mask |= 1u << 8;  // the centre frame has every vertex
    lp.frame_var.push_back(mask);
    for (int k = 0; k < n; ++k) lp.conn.push_back(local(ev[e * n + k]));
    if (view.quad_normals) lp.normal.push_back((*view.quad_normals)[e].data());
  }

  // Judge the patch at given positions of its local vertices.
  auto stats_of = [&](const std::vector<Vec3>& pos) {
    PatchStats s;
    Vec3 p[8];
    for (std::size_t i = 0; i < lp.elems.size(); ++i) {
      const int e = lp.elems[i];
      for (int k = 0; k < n; ++k) p[k] = pos[lp.conn[i * n + k]];
      if (skip[e]) {
        for (int cn = 0; cn < n; ++cn) {
          const Vec3& o = p[cn];
          if (n == 8) {
            Eigen::Matrix3d J;
            for (int k = 0; k < 3; ++k) J.col(k) = p[kHexCornerNeighbors[cn][k]] - o;
            s.skipped_bad_corners += J.determinant() <= 0;
          } else {
            const Vec3 nn = (*view.quad_normals)[e];
            s.skipped_bad_corners += nn.dot((p[(cn + 1) % 4] - o).cross(p[(cn + 3) % 4] - o)) <= 0;
          }
        }
        continue;
      }
      const ElementJudgement j = judge_points(view, e, p);
      s.broken += j.broken;
      s.sj = std::min(s.sj, j.sj);
      if (!j.broken) {
        s.cond = std::max(s.cond, j.cond);
        s.conds.push_back(j.cond);
      }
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
  lp.centre = c;
  lp.h = h;
  lp.x.resize(3 * verts.size());
  for (std::size_t l = 0; l < verts.size(); ++l)
    for (int d = 0; d < 3; ++d) lp.x[3 * l + d] = (start[l][d] - c[d]) / h;
  lp.size.resize(lp.elems.size());
  for (std::size_t i = 0; i < lp.elems.size(); ++i) lp.size[i] = std::max(elem_edge[i] / h, 0.1);

  const auto tt0 = Clock::now();
  if (settings.untangle && min_relative_det(lp) <= 0)
    untangle(lp, view, verts, free_count, settings, deadline, settings.surface_weight);
  const auto tt1 = Clock::now();
  if (settings.shape && min_relative_det(lp) > 0)
    improve_shape(lp, view, verts, free_count, settings, deadline,
                  before.broken == 0 ? std::min(before.sj, 1.0) : -1.0);
  const auto tt2 = Clock::now();
  (void)tt0, (void)tt1, (void)tt2;
  OPT_TRACE("TRACE patch elems %zu free %d untangle %.3f shape %.3f\n", lp.elems.size(), free_count, std::chrono::duration<double>(tt1-tt0).count(), std::chrono::duration<double>(tt2-tt1).count());

  // Back to mesh units; vertices on the surface go back onto it (with a soft surface, the
  // unprojected result is kept when it is better).
  std::vector<Vec3> result = start, unprojected = start;
  for (std::size_t l = 0; l < verts.size(); ++l) {
    if (!lp.is_free[l]) continue;
    Vec3 x(lp.x[3 * l], lp.x[3 * l + 1], lp.x[3 * l + 2]);
    x = c + h * x;
    unprojected[l] = x;
    const int v = verts[l];
    const VertexFreedom& f = (*view.freedom)[v];
    if (f.dofs < 3 && view.surface) x = view.surface->project((*view.surface_index)[v], x);
    result[l] = x;
  }

  auto better = [&](const PatchStats& a, const PatchStats& b) {  // is a better than b?
    if (a.skipped_bad_corners > b.skipped_bad_corners) return false;
    if (a.broken != b.broken) return a.broken < b.broken;
    if (a.broken > 0) return a.sj > b.sj + 1e-9;
    // Neither worst value gets worse, and one of them, or the smooth measure of all condition
    // numbers, gets better.
    const bool sj_up = a.sj > b.sj + 1e-9, sj_ok = a.sj >= b.sj - 1e-12;
    const bool k_down = a.cond < b.cond * (1 - 1e-9), k_ok = a.cond <= b.cond * (1 + 1e-12);
    if (!sj_ok || !k_ok) return false;
    if (sj_up || k_down) return true;
    const double k = std::max(b.cond, 1.0);
    return condition_measure(a, k) < condition_measure(b, k) * (1 - 1e-6);
  };
  PatchStats after = stats_of(result);
  if (view.soft_surface && before.broken > 0) {
    const PatchStats u = stats_of(unprojected);
    if (better(u, after)) {
      after = u;
      result = unprojected;
    }
  }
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
  OPT_TRACE("TRACE outcome acc %d broken %d->%d sj %.4f->%.4f cond %.3f->%.3f skipbad %d->%d\n", (int)out.accepted, before.broken, after.broken, before.sj, after.sj, before.cond, after.cond, before.skipped_bad_corners, after.skipped_bad_corners);
  if (!out.accepted) {
    out.broken_after = before.broken;
    out.sj_after = before.sj;
    out.cond_after = before.cond;
    return out;
  }
  out.broken_after = after.broken;
  out.sj_after = after.sj;
  out.cond_after = after.cond;
  {
    const double k = std::max(before.cond, 1.0);
    out.small_gain = after.broken == before.broken && after.sj < before.sj + 1e-4 &&
                     after.cond > before.cond * (1 - 1e-3) &&
                     condition_measure(after, k) > condition_measure(before, k) * (1 - 1e-2);
  }
  for (std::size_t l = 0; l < verts.size(); ++l)
    if (lp.is_free[l] && result[l] != start[l]) {
      points[verts[l]] = result[l];
      ++out.moved;
    }
  return out;
}

}  // namespace hexflow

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
#include "optimize/frame_energy.h"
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

ElementJudgement judge_points(const ElementMeshView& view, int e, const Vec3* p) {
  ElementJudgement j;
  if (view.elements.nodes == 8) {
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
// (With `nonpositive`: also counts those frames with a determinant <= 0.)
double min_relative_det(const LocalPatch& lp, long* nonpositive = nullptr, int threads = 1) {
  double dmin = std::numeric_limits<double>::infinity();
  long count = 0;
  const int nf = num_frames(lp.nodes);
  const long ne = static_cast<long>(lp.elems.size());
#pragma omp parallel for schedule(static) reduction(min : dmin) reduction(+ : count) num_threads(threads) if (threads > 1 && ne >= 2048)
  for (long i = 0; i < ne; ++i) {
    const double s = lp.size[i];
    const double scale = lp.nodes == 8 ? s * s * s : s * s;
    for (int f = 0; f < nf; ++f)
      if (lp.frame_var[i] >> f & 1u) {
        const double d = frame_det(lp, i, f) / scale;
        dmin = std::min(dmin, d);
        count += d <= 0;
      }
  }
  if (nonpositive) *nonpositive = count;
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

// The energies of a patch as first-order functions of the free vertices' tangent coordinates
// (optimize/frame_energy.h, analytic gradients): x_l = base_l + B_l t_l with B_l the vertex's
// allowed directions (identity for a free interior vertex).
//   untangle: 1/2 sum E over the frames that can change, plus, for a soft surface vertex,
//             1/2 w^2 |x - x0|^2 with x0 its closest point on the input surface: a spring to
//             x0, re-anchored to the new closest point between solves, so that over the solves
//             it follows the squared distance to the surface (within one solve it also resists
//             sliding; penalising only the offset across the starting tangent plane let
//             vertices drift off a curved surface: the bunny's boundary went 2.3 mean edge
//             lengths away instead of 0.5);
//   shape:    sum over the frames in the shape mask of 1/2 (kappa / kappa_ref)^p plus the
//             scaled-Jacobian guard; not defined (Evaluate returns false, so the line search
//             steps back) where a frame of the mask has D <= 0.
// Elements are evaluated in parallel when the patch is large; each element's gradient goes into
// its own slots, then is gathered per vertex.
class PatchEnergy final : public ceres::FirstOrderFunction {
 public:
  struct Var {
    int local = 0;        // local vertex id
    int offset = 0;       // first parameter
    int dofs = 3;
    double base[3] = {0, 0, 0};
    double basis[2][3] = {{0, 0, 0}, {0, 0, 0}};  // dofs 1, 2 (unused for 3)
    double anchor[3] = {0, 0, 0};  // soft surface vertex: its closest point on the surface
    bool soft = false;
  };

  PatchEnergy(LocalPatch& lp, std::vector<Var> vars, const double* eps, double theta,
              double weight, int threads)
      : lp_(lp), vars_(std::move(vars)), eps_(eps), theta_(theta), w2_(weight * weight),
        threads_(threads) {
    for (const Var& v : vars_) nparams_ = std::max(nparams_, v.offset + v.dofs);
    const std::size_t ne = lp_.elems.size();
    const int n = lp_.nodes;
    elem_grad_.assign(ne * n * 3, 0.0);
    elem_energy_.assign(ne, 0.0);
    // Slots of each variable's vertex in the elements' gradients.
    std::vector<int> var_of(lp_.x.size() / 3, -1);
    for (std::size_t k = 0; k < vars_.size(); ++k) var_of[vars_[k].local] = static_cast<int>(k);
    slot_start_.assign(vars_.size() + 1, 0);
    for (std::size_t i = 0; i < ne; ++i)
      for (int k = 0; k < n; ++k) {
        const int v = var_of[lp_.conn[i * n + k]];
        if (v >= 0) ++slot_start_[v + 1];
      }
    for (std::size_t k = 0; k < vars_.size(); ++k) slot_start_[k + 1] += slot_start_[k];
    slots_.resize(slot_start_.back());
    std::vector<int> fill(slot_start_.begin(), slot_start_.end() - 1);
    for (std::size_t i = 0; i < ne; ++i)
      for (int k = 0; k < n; ++k) {
        const int v = var_of[lp_.conn[i * n + k]];
        if (v >= 0) slots_[fill[v]++] = static_cast<int>(i * n + k);
      }
  }

  int NumParameters() const override { return nparams_; }

  // Soft surface vertices: the anchor becomes closest(local id, current position) (normalised
  // units), so the penalty 1/2 w^2 |x - anchor|^2 follows the distance to the surface.
  template <typename Closest>
  void update_anchors(const Closest& closest) {
    for (Var& v : vars_) {
      if (!v.soft) continue;
      const double* x = lp_.x.data() + 3 * v.local;
      const Vec3 a = closest(v.local, Vec3(x[0], x[1], x[2]));
      for (int i = 0; i < 3; ++i) v.anchor[i] = a[i];
    }
  }

  // Switches to the shape objective: frames in mask[i] of element i, reference and exponent read
  // through pointers, scaled-Jacobian floor `floor`. The elements i with signed_elems[i] != 0
  // (none when it is empty) take the guard alone, on frames of any sign; the others' frames may
  // not invert (docs/METHOD.md §8.7).
  void set_shape(std::vector<unsigned> mask, const double* inv_ref, const double* p,
                 double floor, std::vector<char> signed_elems = {}) {
    shape_ = true;
    signed_elems_ = std::move(signed_elems);
    shape_mask_ = std::move(mask);
    inv_ref_ = inv_ref;
    p_ = p;
    floor_ = floor;
  }

  // Writes the positions of parameters t into the patch.
  void apply(const double* t) const {
    const long nvar = static_cast<long>(vars_.size());
#pragma omp parallel for schedule(static) num_threads(threads_) if (threads_ > 1 && nvar >= 2048)
    for (long k = 0; k < nvar; ++k) {
      const Var& v = vars_[k];
      double* x = lp_.x.data() + 3 * v.local;
      if (v.dofs == 3) {
        for (int i = 0; i < 3; ++i) x[i] = v.base[i] + t[v.offset + i];
      } else {
        for (int i = 0; i < 3; ++i) {
          x[i] = v.base[i];
          for (int k = 0; k < v.dofs; ++k) x[i] += v.basis[k][i] * t[v.offset + k];
        }
      }
    }
  }

  bool Evaluate(const double* t, double* cost, double* gradient) const override {
    apply(t);
    const long ne = static_cast<long>(lp_.elems.size());
    const int n = lp_.nodes;
    const double eps = eps_ ? *eps_ : 1.0, theta = theta_;
    const double inv_ref = inv_ref_ ? *inv_ref_ : 1.0, p = p_ ? *p_ : 2.0;
    int failed = 0;
    const bool parallel = threads_ > 1 && ne >= 512;
    // Each element's energy goes into its own slot and the slots are summed in element order
    // afterwards, so that the cost (and with it every line-search decision) is the same bits
    // on any number of threads.
#pragma omp parallel for schedule(static) reduction(+ : failed) num_threads(threads_) if (parallel)
    for (long i = 0; i < ne; ++i) {
      double x[8][3], g[8][3];
      const int* c = lp_.conn.data() + i * n;
      for (int k = 0; k < n; ++k)
        for (int d = 0; d < 3; ++d) {
          x[k][d] = lp_.x[3 * c[k] + d];
          g[k][d] = 0;
        }
      double e = 0;
      if (shape_) {
        const unsigned m = shape_mask_[i];
        const bool signed_guard = !signed_elems_.empty() && signed_elems_[i];
        const bool ok =
            !m || (n == 8 ? optimize_detail::hex_shape_energy(x, m, inv_ref, p, floor_,
                                                             optimize_detail::kSjGuardWeight, &e, g,
                                                             signed_guard)
                          : optimize_detail::quad_shape_energy(x, lp_.normal[i], m, inv_ref, p,
                                                               floor_,
                                                               optimize_detail::kSjGuardWeight,
                                                               &e, g, signed_guard));
        if (!ok) ++failed;
        else elem_energy_[i] = 2 * e;  // halved below with the untangling energy
      } else {
        const double inv = 1.0 / lp_.size[i];
        e = n == 8 ? optimize_detail::hex_untangle_energy(x, inv, lp_.frame_var[i], eps, theta, g)
                   : optimize_detail::quad_untangle_energy(x, lp_.normal[i], inv,
                                                           lp_.frame_var[i], eps, theta, g);
        elem_energy_[i] = e;
      }
      double* out = elem_grad_.data() + i * n * 3;
      for (int k = 0; k < n; ++k)
        for (int d = 0; d < 3; ++d) out[3 * k + d] = g[k][d];
    }
    if (failed) return false;
    double total = 0;
    for (long i = 0; i < ne; ++i) total += elem_energy_[i];
    if (shape_) {  // the gradients of the shape kernels are of the halved terms already
      *cost = 0.5 * total;
      if (!gradient) return true;
      gather(gradient, 1.0);
      return true;
    }
    total *= 0.5;
    for (const Var& v : vars_) {
      if (!v.soft) continue;
      const double* x = lp_.x.data() + 3 * v.local;
      for (int i = 0; i < 3; ++i) total += 0.5 * w2_ * (x[i] - v.anchor[i]) * (x[i] - v.anchor[i]);
    }
    *cost = total;
    if (!std::isfinite(total)) return false;
    if (!gradient) return true;
    gather(gradient, 0.5);
    return true;
  }

 private:
  // gradient = B^T (scale * sum of the element slots + soft-surface penalty) per variable.
  void gather(double* gradient, double scale) const {
    const long nvar = static_cast<long>(vars_.size());
#pragma omp parallel for schedule(static) num_threads(threads_) if (threads_ > 1 && nvar >= 2048)
    for (long k = 0; k < nvar; ++k) {
      const Var& v = vars_[k];
      double g[3] = {0, 0, 0};
      for (int s = slot_start_[k]; s < slot_start_[k + 1]; ++s)
        for (int d = 0; d < 3; ++d) g[d] += scale * elem_grad_[3 * slots_[s] + d];
      if (v.soft && !shape_) {
        const double* x = lp_.x.data() + 3 * v.local;
        for (int d = 0; d < 3; ++d) g[d] += w2_ * (x[d] - v.anchor[d]);
      }
      if (v.dofs == 3) {
        for (int d = 0; d < 3; ++d) gradient[v.offset + d] = g[d];
      } else {
        for (int j = 0; j < v.dofs; ++j)
          gradient[v.offset + j] =
              v.basis[j][0] * g[0] + v.basis[j][1] * g[1] + v.basis[j][2] * g[2];
      }
    }
  }

 private:
  LocalPatch& lp_;
  std::vector<Var> vars_;
  const double* eps_;
  double theta_, w2_;
  int threads_;
  int nparams_ = 0;
  mutable std::vector<double> elem_grad_, elem_energy_;
  std::vector<int> slot_start_, slots_;
  bool shape_ = false;
  std::vector<char> signed_elems_;
  std::vector<unsigned> shape_mask_;
  const double* inv_ref_ = nullptr;
  const double* p_ = nullptr;
  double floor_ = -1;
};

double chi(double d, double eps) {
  const double root = std::sqrt(eps * eps + d * d);
  return d >= 0 ? 0.5 * (d + root) : 0.5 * eps * eps / (root - d);
}

// The variables of a patch: its free vertices with their freedom (soft: surface vertices of a
// soft surface move in 3D, held by the offset penalty); returns the number of parameters.
int make_vars(const LocalPatch& lp, const ElementMeshView& view, const std::vector<int>& verts,
              bool soft, std::vector<PatchEnergy::Var>& vars) {
  int offset = 0;
  for (std::size_t l = 0; l < verts.size(); ++l) {
    if (!lp.is_free[l]) continue;
    const VertexFreedom& f = (*view.freedom)[verts[l]];
    if (f.dofs <= 0) continue;
    PatchEnergy::Var v;
    v.local = static_cast<int>(l);
    v.offset = offset;
    for (int i = 0; i < 3; ++i) v.base[i] = lp.x[3 * l + i];
    if (soft && (f.dofs == 2 || f.dofs == 1)) {
      v.dofs = 3;
      v.soft = true;
      Vec3 on(v.base[0], v.base[1], v.base[2]);
      if (view.surface)
        on = (view.surface->project((*view.surface_index)[verts[l]], lp.centre + lp.h * on) -
              lp.centre) / lp.h;
      for (int i = 0; i < 3; ++i) v.anchor[i] = on[i];
    } else {
      // The directions where the vertex is now (its tangent plane or curve there; with a soft
      // surface, whose vertices may be off it, those of the input).
      const VertexFreedom g =
          view.surface && !view.soft_surface && f.dofs < 3
              ? view.surface->freedom_at((*view.surface_index)[verts[l]],
                                         lp.centre + lp.h * Vec3(v.base[0], v.base[1], v.base[2]))
              : f;
      v.dofs = g.dofs;
      for (int i = 0; i < 3; ++i) {
        v.basis[0][i] = g.a[i];
        v.basis[1][i] = g.b[i];
      }
    }
    offset += v.dofs;
    vars.push_back(v);
  }
  return offset;
}

// The local ids of the variables that slide on the surface (a plane or a line).
std::vector<int> sliding_vertices(const std::vector<PatchEnergy::Var>& vars) {
  std::vector<int> out;
  for (const PatchEnergy::Var& v : vars)
    if (v.dofs < 3) out.push_back(v.local);
  return out;
}

// Puts the patch's sliding vertices (local ids) back onto the surface (normalised coordinates).
void project_sliding(LocalPatch& lp, const ElementMeshView& view, const std::vector<int>& verts,
                     const std::vector<int>& sliding) {
  for (int l : sliding) {
    double* x = lp.x.data() + 3 * l;
    const Vec3 on = (view.surface->project((*view.surface_index)[verts[l]],
                                           lp.centre + lp.h * Vec3(x[0], x[1], x[2])) -
                     lp.centre) / lp.h;
    for (int i = 0; i < 3; ++i) x[i] = on[i];
  }
}

// The L-BFGS memory of one solve: 2 * rank vectors of nparams doubles. Above
// kLbfgsHistoryBytes the rank is lowered, to no less than 5 (docs/METHOD.md §9.5): a patch of
// 150,000 parameters or fewer (about 50,000 free vertices) keeps the rank it asks for.
constexpr double kLbfgsHistoryBytes = 48.0 * (1 << 20);
int bounded_rank(int rank, int nparams) {
  const double fit = kLbfgsHistoryBytes / (16.0 * std::max(1, nparams));
  return fit >= rank ? rank : std::max(std::min(rank, 5), static_cast<int>(fit));
}

ceres::GradientProblemSolver::Options lbfgs_options(int iterations, double seconds_left,
                                                    double function_tolerance, int nparams,
                                                    int rank = 20) {
  ceres::GradientProblemSolver::Options so;
  so.line_search_direction_type = ceres::LBFGS;
  so.max_num_iterations = iterations;
  so.function_tolerance = function_tolerance;
  so.gradient_tolerance = 1e-10;
  so.parameter_tolerance = 1e-12;
  so.max_solver_time_in_seconds = std::isfinite(seconds_left) ? std::max(0.01, seconds_left) : 1e12;
  so.logging_type = ceres::SILENT;
  // Scales the initial inverse Hessian of each L-BFGS update by the curvature seen along the
  // last step: about a third fewer iterations on the untangling and shape problems.
  so.use_approximate_eigenvalue_bfgs_scaling = true;
  so.max_lbfgs_rank = bounded_rank(rank, nparams);
  return so;
}

// Untangling: the barrier minimised with L-BFGS (Ceres' GradientProblemSolver), its eps lowered
// after each solve so that the worst frame's chi shrinks by (1 - sigma), sigma the solve's
// relative decrease of the energy (at least 0.4, 0.5 for a patch of more than 2000 elements;
// Garanzha et al. 2021 use this rule with 0.1, for meshes untangled as a whole; on our patches
// 0.4 needs about half the solves).
// Stops when every frame is positive and either the energy no longer decreases (relative
// decrease < 1e-3) or the worst frame is clearly positive (relative determinant > 0.05).
void untangle(LocalPatch& lp, const ElementMeshView& view, const std::vector<int>& verts,
              const PatchSettings& settings, Clock::time_point deadline) {
  double eps = 1.0;
  const double theta = 0.5;
  std::vector<PatchEnergy::Var> vars;
  int nparams = make_vars(lp, view, verts, view.soft_surface, vars);
  if (vars.empty()) return;
  // Surface vertices that slide (not soft): after each solve they are put back onto the
  // surface and the problem is set up again in the tangent planes (curves) where they now are,
  // so that a vertex can travel far on a curved surface (docs/METHOD.md §8.4).
  const std::vector<int> sliding =
      view.surface && !view.soft_surface ? sliding_vertices(vars) : std::vector<int>();
  auto* fn = new PatchEnergy(lp, std::move(vars), &eps, theta, settings.surface_weight,
                             std::max(1, settings.ceres_threads));
  auto problem = std::make_unique<ceres::GradientProblem>(fn);  // owns fn
  std::vector<double> t(nparams, 0.0);
  auto relinearise = [&] {
    project_sliding(lp, view, verts, sliding);
    std::vector<PatchEnergy::Var> fresh;
    nparams = make_vars(lp, view, verts, view.soft_surface, fresh);
    fn = new PatchEnergy(lp, std::move(fresh), &eps, theta, settings.surface_weight,
                         std::max(1, settings.ceres_threads));
    problem = std::make_unique<ceres::GradientProblem>(fn);
    t.assign(nparams, 0.0);
  };
  long count = 0;
  double dmin = min_relative_det(lp, &count, std::max(1, settings.ceres_threads));
  // Start so that the worst frame's chi is 0.1 (of the target's 1).
  if (dmin < 0.1) eps = 2.0 * std::sqrt(0.1 * (0.1 - dmin));
  // Stops after 10 solves without a larger worst determinant (a patch that cannot be
  // untangled: the later solves, eps -> 0, only push vertices further without unfolding
  // anything). A large patch (a whole tangled region) also stops when its count of
  // non-positive frames has not fallen for 6 solves: its last folds are then left to small
  // patches of their own, whose eps schedule starts afresh and converges far faster than the
  // region's (where the bulk of good frames hides their progress). A patient solve (docs/
  // METHOD.md §8.4) counts the 10 solves from the best solve's determinant, not the start's,
  // and does not stop for the count of a large patch. The state returned when the
  // patch is not untangled: the fewest non-positive frames, then the largest worst
  // determinant, of all the solves.
  double best = settings.patient ? -std::numeric_limits<double>::infinity() : dmin;
  long count_mark = count;
  long keep_count = count;
  double keep_dmin = dmin;
  std::vector<double> keep_x = lp.x;
  int since_count = 0;
  const bool large = lp.elems.size() > 2000 && !settings.whole_mesh;
  int since_best = 0;
  bool untangled = false;
  for (int outer = 0; outer < 100 && since_best < 10; ++outer) {
    const double left = std::chrono::duration<double>(deadline - Clock::now()).count();
    if (left <= 0) break;
    ceres::GradientProblemSolver::Summary summary;
    // Each solve only needs to bring the folds closer to positive before eps is lowered again:
    // a loose tolerance (1e-5 of the patch's energy; 3e-5 for a large patch, with a shorter
    // L-BFGS memory, 10) saves most of the iterations (measured on 32k-hex meshes with 7-24 %
    // of the hexes inverted: 25-35 % less time, the same result).
    ceres::GradientProblemSolver::Options so =
        lbfgs_options(settings.untangle_iterations, left, large ? 3e-5 : 1e-5, nparams,
                      large ? 10 : 20);
    if (large) so.line_search_sufficient_curvature_decrease = 0.95;  // fewer line-search steps
    ceres::Solve(so, *problem, t.data(), &summary);
    fn->apply(t.data());
    if (!sliding.empty()) relinearise();
    if (view.soft_surface && view.surface)
      fn->update_anchors([&](int l, const Vec3& x) {
        return Vec3((view.surface->project((*view.surface_index)[verts[l]], lp.centre + lp.h * x) -
                     lp.centre) / lp.h);
      });
    dmin = min_relative_det(lp, &count, std::max(1, settings.ceres_threads));
    OPT_TRACE("TRACE  untangle outer %d eps %.3g iters %zu dmin %.3g cost %.4g -> %.4g %.3fs\n", outer, eps, summary.iterations.size(), dmin, summary.initial_cost, summary.final_cost, summary.total_time_in_seconds);
    const double e0 = summary.initial_cost, e1 = summary.final_cost;
    const double decrease = e0 > 0 ? (e0 - e1) / e0 : 0;
    // Sliding vertices: every frame positive on the surface is the goal; a further solve's
    // projection may fold it again.
    if (dmin > 0 && (decrease < 1e-3 || dmin > 0.05 || !sliding.empty()) && outer > 0) {
      untangled = true;
      break;
    }
    if (dmin > best + 1e-9) {
      best = dmin;
      since_best = 0;
    } else {
      ++since_best;
    }
    if (count < keep_count || (count == keep_count && dmin > keep_dmin)) {
      keep_count = count;
      keep_dmin = dmin;
      keep_x = lp.x;
    }
    if (count < count_mark) {
      count_mark = count;
      since_count = 0;
    } else if (large && !settings.patient && ++since_count >= 6 && outer >= 8) {
      break;
    }
    const double sigma = std::max(decrease, large ? 0.5 : 0.4);  // large: fewer, longer solves
    const double mu = (1 - sigma) * chi(dmin, eps);
    eps = dmin < mu ? 2 * std::sqrt(mu * (mu - dmin)) : 1e-8;
    eps = std::max(eps, 1e-8);
  }
  if (!untangled && (keep_count < count || (keep_count == count && keep_dmin > dmin)))
    lp.x = keep_x;
}

// Shape: smooth maximum of the corner condition numbers, p continued 4, 8, 16, minimised with
// L-BFGS; the objective is undefined where a frame inverts, so the line search never goes there
// (but for the folded elements of the scaled-Jacobian untangling, docs/METHOD.md §8.7, whose
// guard is defined there).
void improve_shape(LocalPatch& lp, const ElementMeshView& view, const std::vector<int>& verts,
                   const PatchSettings& settings, Clock::time_point deadline, double sj_floor) {
  // Scaled-Jacobian untangling (docs/METHOD.md §8.7): every frame that can change is in the
  // objective, inverted ones included; an element with an inverted frame takes the guard alone
  // for any sign, the others the guard and their condition numbers (which grow without bound as
  // a frame flattens or an edge shrinks to nothing).
  const bool signed_guard = settings.sj_untangle;
  std::vector<unsigned> mask = signed_guard ? lp.frame_var : positive_frames(lp);
  if (!signed_guard)
    for (std::size_t i = 0; i < mask.size(); ++i) mask[i] &= lp.frame_var[i];
  // Scaled-Jacobian untangling: the elements with a frame of the objective not positive at the
  // current positions (they take the signed guard).
  std::vector<char> signed_elems;
  auto find_signed = [&] {
    const std::vector<unsigned> positive = positive_frames(lp);
    signed_elems.assign(mask.size(), 0);
    for (std::size_t i = 0; i < mask.size(); ++i) signed_elems[i] = (mask[i] & ~positive[i]) != 0;
  };
  if (signed_guard) find_signed();
  // The reference of the condition numbers: the largest over the frames that have them (with
  // the signed guard, those of the other elements).
  auto reference_condition = [&] {
    if (!signed_guard) return max_corner_condition(lp, mask);
    std::vector<unsigned> valid = mask;
    for (std::size_t i = 0; i < valid.size(); ++i)
      if (signed_elems[i]) valid[i] = 0;
    return max_corner_condition(lp, valid);
  };
  double kref = reference_condition();
  if (!std::isfinite(kref)) return;
  // Max-min with guard_only: the guard alone (inv_ref 0 removes the condition term): the sum of
  // the squared shortfalls of the frames' scaled Jacobians below the raised floor, a smooth
  // soft-min. The scaled-Jacobian untangling follows the same schedule of solves.
  const bool guard_only = settings.sj_raise > 0 && settings.guard_only;
  const bool guard_steps = guard_only || signed_guard;
  double p = 4, inv_ref = guard_only ? 0.0 : 1.0 / kref;
  // Max-min on a sliding boundary (docs/METHOD.md §9.3): after each solve the sliding
  // vertices go back onto the surface and the next solve starts in the tangent planes there,
  // as in untangle(); the guard alone gets up to four such solves. A projection that inverts a
  // frame of the objective is undone and ends the solves (solve_patch then projects with
  // shorter steps); the scaled-Jacobian untangling keeps it, its guard being defined there.
  const bool project_steps = (settings.sj_raise > 0 || settings.average || signed_guard) &&
                             view.surface && !view.soft_surface;
  PatchEnergy* fn = nullptr;
  std::unique_ptr<ceres::GradientProblem> problem;
  std::vector<double> t;
  std::vector<int> sliding;
  auto build = [&] {
    std::vector<PatchEnergy::Var> vars;
    const int nparams = make_vars(lp, view, verts, false, vars);
    if (vars.empty()) return false;
    sliding = project_steps ? sliding_vertices(vars) : std::vector<int>();
    fn = new PatchEnergy(lp, std::move(vars), nullptr, 0.5, 0.0,
                         std::max(1, settings.ceres_threads));
    // No valid element is traded for a fold: only the folded ones take the signed guard.
    fn->set_shape(mask, &inv_ref, &p, sj_floor, signed_elems);
    problem = std::make_unique<ceres::GradientProblem>(fn);  // owns fn
    t.assign(nparams, 0.0);
    return true;
  };
  if (!build()) return;
  const std::vector<double> powers =
      settings.average ? std::vector<double>(project_steps ? 4 : 2, settings.average_p)
      : guard_steps    ? std::vector<double>(project_steps ? 4 : 1, 4.0)
                       : std::vector<double>{4.0, 8.0, 16.0};
  for (std::size_t step = 0; step < powers.size(); ++step) {
    const double pp = powers[step];
    const double left = std::chrono::duration<double>(deadline - Clock::now()).count();
    if (left <= 0) break;
    p = pp;
    if (step > 0 && !guard_only) {  // positions moved in the previous solve
      kref = reference_condition();
      if (!std::isfinite(kref)) break;
    }
    inv_ref = guard_only ? 0.0 : 1.0 / kref;
    if (settings.average && pp == optimize_detail::kSjAverageP) {
      // Nothing left to gain (docs/METHOD.md §9.4): with C = sum of 1/2 (1 - sj)^2 over the m
      // elements' frames, no move raises their average scaled Jacobian by more than
      // sqrt(2 C / m) (each element gains at most 1 - its worst frame's sj <= sqrt(2 C_e), then
      // Cauchy-Schwarz); below kNegligibleAverageGain the solve is not worth its time.
      double cost = 0;
      const double m = static_cast<double>(std::max<std::size_t>(1, lp.elems.size()));
      if (problem->Evaluate(t.data(), &cost, nullptr) && std::sqrt(2 * cost / m) < optimize_detail::kNegligibleAverageGain)
        break;
    }
    ceres::GradientProblemSolver::Summary summary;
    std::vector<double> keep = t;
    ceres::Solve(lbfgs_options(settings.shape_iterations, left, 1e-6, static_cast<int>(t.size())),
                 *problem, t.data(), &summary);
    const bool gained = summary.final_cost <= summary.initial_cost && std::isfinite(summary.final_cost);
    if (!gained) t = keep;
    fn->apply(t.data());
    OPT_TRACE("TRACE  shape p %.0f iters %zu cost %.4g -> %.4g %.3fs %s\n", pp, summary.iterations.size(), summary.initial_cost, summary.final_cost, summary.total_time_in_seconds, summary.message.c_str());
    if ((guard_steps || settings.average) &&
        !(summary.final_cost < summary.initial_cost * (1 - 1e-3)))
      break;
    if (sliding.empty() || step + 1 == powers.size()) continue;
    const std::vector<double> unprojected = lp.x;
    project_sliding(lp, view, verts, sliding);
    if (signed_guard) {  // frames of any sign are in the objective: the projection is kept
      find_signed();
      if (!build()) break;
      continue;
    }
    const std::vector<unsigned> now_positive = positive_frames(lp);
    bool positive = true;
    for (std::size_t i = 0; i < mask.size(); ++i) positive = positive && !(mask[i] & ~now_positive[i]);
    if (!positive) {
      lp.x = unprojected;
      break;
    }
    if (!build()) break;
  }
}

}  // namespace

double condition_measure(const PatchStats& s, double k) {
  double sum = 0;
  for (double c : s.conds) {
    const double r = c / k;
    const double r2 = r * r, r4 = r2 * r2;
    sum += r4 * r4;
  }
  return sum;
}

bool patch_improves(const PatchStats& a, const PatchStats& b, const AcceptanceRule& rule) {
  if (a.skipped_bad_corners > b.skipped_bad_corners) return false;
  if (a.broken != b.broken) return a.broken < b.broken;
  // As many broken elements: none of b's valid elements may break (a trade of one fold for
  // another is no gain), the worst broken one may not get worse, and neither worst value of
  // the valid elements may get worse; then a better worst broken element, a better worst
  // valid value, or a smaller smooth measure of all condition numbers is a gain.
  bool broken_up = false;
  if (a.broken > 0) {
    for (std::size_t i = 0; i < a.broken_flags.size(); ++i)
      if (a.broken_flags[i] && !b.broken_flags[i]) return false;
    if (a.sj < b.sj - 1e-12) return false;
    broken_up = a.sj > b.sj + 1e-9;
  }
  const bool sj_up = a.sj_valid > b.sj_valid + 1e-9, sj_ok = a.sj_valid >= b.sj_valid - 1e-12;
  if (a.sj_sum < b.sj_sum - rule.sj_sum_loss - 1e-12 * (1 + std::abs(b.sj_sum))) return false;
  if (rule.average) {
    if (!sj_ok || a.sj < b.sj - 1e-12) return false;
    if (!(a.cond <= std::max(b.cond * (1 + 1e-12), rule.condition_cap))) return false;
    return a.sj_sum > b.sj_sum + 1e-9 * (1 + std::abs(b.sj_sum));
  }
  if (rule.max_min) {
    // The worst valid scaled Jacobian must rise; the worst condition number may rise up to
    // the cap (or stay where it was when it was above the cap already).
    if (!sj_up && !broken_up) return false;
    return sj_ok && a.cond <= std::max(b.cond * (1 + 1e-12), rule.condition_cap);
  }
  const bool k_down = a.cond < b.cond * (1 - 1e-9), k_ok = a.cond <= b.cond * (1 + 1e-12);
  if (!sj_ok || !k_ok) return false;
  if (broken_up || sj_up || k_down) return true;
  const double k = std::max(b.cond, 1.0);
  return condition_measure(a, k) < condition_measure(b, k) * (1 - 1e-6);
}

double corner_jacobian(const ElementMeshView& view, int e, const Vec3* p, int c) {
  const Vec3& o = p[c];
  if (view.elements.nodes == 8) {
    Eigen::Matrix3d J;
    for (int k = 0; k < 3; ++k) J.col(k) = p[kHexCornerNeighbors[c][k]] - o;
    return J.determinant();
  }
  return (*view.quad_normals)[e].dot((p[(c + 1) % 4] - o).cross(p[(c + 3) % 4] - o));
}

ElementJudgement judge_element(const ElementMeshView& view, const std::vector<Vec3>& points,
                               int e) {
  Vec3 p[8];
  const int n = view.elements.nodes;
  for (int k = 0; k < n; ++k) p[k] = points[view.elements(e, k)];
  return judge_points(view, e, p);
}

PatchOutcome solve_patch(const ElementMeshView& view, const Patch& patch,
                         std::vector<Vec3>& points, const std::vector<char>& skip,
                         const PatchSettings& settings) {
  PatchOutcome out;
  out.solved = true;
  // No budget (infinite seconds, the default): no deadline, so nothing depends on the clock.
  const auto deadline =
      std::isfinite(settings.seconds)
          ? Clock::now() + std::chrono::duration_cast<Clock::duration>(
                               std::chrono::duration<double>(std::max(0.0, settings.seconds)))
          : Clock::time_point::max();
  const int n = view.elements.nodes;
  const ElementList& ev = view.elements;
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
    for (int k = 0; k < n; ++k) any = any || lp.is_free[local(ev(e, k))];
    if (!any) continue;
    lp.elems.push_back(e);
    unsigned mask = 0;
    for (int c = 0; c < n; ++c) {
      bool var = lp.is_free[local(ev(e, c))];
      for (int k = 0; k < (n == 8 ? 3 : 2); ++k) {
        const int w = n == 8 ? kHexCornerNeighbors[c][k] : (k == 0 ? (c + 1) % 4 : (c + 3) % 4);
        var = var || lp.is_free[local(ev(e, w))];
      }
      if (var) mask |= 1u << c;
    }
    if (n == 8) mask |= 1u << 8;  // the centre frame has every vertex
    lp.frame_var.push_back(mask);
    for (int k = 0; k < n; ++k) lp.conn.push_back(local(ev(e, k)));
    if (view.quad_normals) lp.normal.push_back((*view.quad_normals)[e].data());
  }
  // Judge the patch at given positions of its local vertices.
  auto stats_of = [&](const std::vector<Vec3>& pos) {
    PatchStats s;
    s.broken_flags.assign(lp.elems.size(), 0);
    Vec3 p[8];
    for (std::size_t i = 0; i < lp.elems.size(); ++i) {
      const int e = lp.elems[i];
      for (int k = 0; k < n; ++k) p[k] = pos[lp.conn[i * n + k]];
      if (skip[e]) {
        for (int cn = 0; cn < n; ++cn) s.skipped_bad_corners += corner_jacobian(view, e, p, cn) <= 0;
        continue;
      }
      const ElementJudgement j = judge_points(view, e, p);
      s.broken += j.broken;
      s.broken_flags[i] = j.broken;
      s.sj = std::min(s.sj, j.sj);
      s.sj_sum += j.sj;
      if (!j.broken) {
        s.sj_valid = std::min(s.sj_valid, j.sj);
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
  // Elements known to be unfixable: their non-positive frames are left out of the energies
  // (a fold that cannot be undone would otherwise pull its neighbours towards degeneracy);
  // the judge still makes sure their count of bad corners does not grow.
  for (std::size_t i = 0; i < lp.elems.size(); ++i) {
    if (!skip[lp.elems[i]]) continue;
    for (int f = 0; f < num_frames(n); ++f)
      if ((lp.frame_var[i] >> f & 1u) && !(frame_det(lp, i, f) > 0)) lp.frame_var[i] &= ~(1u << f);
  }

  const auto tt0 = Clock::now();
  if (settings.untangle && min_relative_det(lp) <= 0) {  // (off with sj_untangle)
    // A large hex region is untangled on its corner frames only (the centre frame costs a
    // sixth of the energy's time and is positive whenever the corners are, but for rare
    // twisted hexes, which the small patches after it then fix).
    std::vector<unsigned> all_frames;
    if (n == 8 && lp.elems.size() > 2000) {
      all_frames = lp.frame_var;
      for (unsigned& m : lp.frame_var) m &= ~(1u << 8);
    }
    untangle(lp, view, verts, settings, deadline);
    if (!all_frames.empty()) lp.frame_var.swap(all_frames);
  }
  const auto tt1 = Clock::now();
  // Shape: also when folds are left (then on the frames that are positive, the others kept
  // out of the objective), so that the elements around a fold that cannot be undone still
  // improve; the guard keeps every frame above the patch's worst valid scaled Jacobian.
  // The guard is a penalty, which settles slightly below its floor: the floor is put a little
  // (2e-3) above the worst valid value, so that the result keeps that value.
  // Max-min (settings.sj_raise > 0, docs/METHOD.md §9): the floor is raised above the patch's
  // worst, so the guard lifts the worst frames towards it.
  if (settings.sj_untangle)
    improve_shape(lp, view, verts, settings, deadline, settings.sj_untangle_floor);
  else if (settings.shape)
    improve_shape(lp, view, verts, settings, deadline,
                  std::isfinite(before.sj_valid)
                      ? std::min(before.sj_valid + std::max(2e-3, settings.sj_raise), 1.0)
                      : -1.0);
  const auto tt2 = Clock::now();
  (void)tt0, (void)tt1, (void)tt2;
  OPT_TRACE("TRACE seeds %zu: %d %d %d sj_untangle %d\n", patch.seeds.size(),
            patch.seeds.size() > 0 ? patch.seeds[0] : -1, patch.seeds.size() > 1 ? patch.seeds[1] : -1,
            patch.seeds.size() > 2 ? patch.seeds[2] : -1, static_cast<int>(settings.sj_untangle));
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

  // Soft surface: the optimiser's surface vertices, off the surface, are put back onto it (or
  // a half or a quarter of the way) one at a time wherever that neither adds a broken element
  // around the vertex nor lowers the worst scaled Jacobian around it below min(its value, 0.1);
  // up to eight sweeps. Only the
  // vertices that a fold of the boundary really needs stay off the surface.
  auto settle_onto_surface = [&](std::vector<Vec3>& pos, const std::vector<Vec3>& on) {
    std::vector<std::vector<int>> around(verts.size());
    for (std::size_t i = 0; i < lp.elems.size(); ++i)
      for (int k = 0; k < n; ++k) around[lp.conn[i * n + k]].push_back(static_cast<int>(i));
    auto local = [&](std::size_t l, int& broken, double& sj) {
      broken = 0;
      sj = std::numeric_limits<double>::infinity();
      Vec3 p[8];
      for (int i : around[l]) {
        for (int k = 0; k < n; ++k) p[k] = pos[lp.conn[i * n + k]];
        const ElementJudgement j = judge_points(view, lp.elems[i], p);
        broken += j.broken;
        sj = std::min(sj, j.sj);
      }
    };
    for (int sweep = 0; sweep < 8; ++sweep) {
      bool changed = false;
      for (std::size_t l = 0; l < verts.size(); ++l) {
        if (!lp.is_free[l] || view.freedom->dofs(verts[l]) == 3 || pos[l] == on[l]) continue;
        int b0, b1;
        double s0, s1;
        local(l, b0, s0);
        const Vec3 old = pos[l];
        for (double t : {1.0, 0.5, 0.25}) {
          pos[l] = t == 1.0 ? on[l] : old + t * (on[l] - old);
          local(l, b1, s1);
          if (b1 <= b0 && s1 >= std::min(s0, 0.1)) {
            changed = true;
            break;
          }
          pos[l] = old;
        }
      }
      if (!changed) break;
    }
  };

  const AcceptanceRule rule{settings.sj_raise > 0 && !settings.average, settings.condition_cap,
                            settings.sj_average_loss * static_cast<double>(lp.elems.size()),
                            settings.average};
  auto better = [&](const PatchStats& a, const PatchStats& b) { return patch_improves(a, b, rule); };
  PatchStats after = stats_of(result);
  if (view.soft_surface && before.broken > 0) {
    std::vector<Vec3> kept = unprojected;
    settle_onto_surface(kept, result);
    const PatchStats u = stats_of(kept);
    if (better(u, after)) {
      after = u;
      result = std::move(kept);
    }
  }
  if (!better(after, before) && view.surface) {
    // The surface vertices' projection may have spoilt it: the interior moves alone.
    std::vector<Vec3> trial = result;
    bool any = false;
    for (std::size_t l = 0; l < verts.size(); ++l)
      if (lp.is_free[l] && view.freedom->dofs(verts[l]) < 3 && trial[l] != start[l]) {
        trial[l] = start[l];
        any = true;
      }
    if (any) {
      const PatchStats s = stats_of(trial);
      if (better(s, after)) {
        result = std::move(trial);
        after = s;
      }
    }
  }
  if (!better(after, before) && settings.average) {
    // The average stage: the elements that fell below the patch's worst valid scaled Jacobian
    // (the guard is a penalty and settles slightly below its floor), broke, passed the
    // condition cap, or (broken ones) got worse get their free vertices back where they
    // started, until none is left, so that the rest of the patch keeps its gain
    // (docs/METHOD.md §9.4).
    const double kcap = std::max(before.cond, settings.condition_cap);
    std::vector<Vec3> trial = result;
    Vec3 p[8];
    auto judge_local = [&](std::size_t i, const std::vector<Vec3>& pos) {
      for (int k = 0; k < n; ++k) p[k] = pos[lp.conn[i * n + k]];
      return judge_points(view, lp.elems[i], p);
    };
    std::vector<ElementJudgement> was(lp.elems.size());
    for (std::size_t i = 0; i < lp.elems.size(); ++i) was[i] = judge_local(i, start);
    std::vector<std::vector<int>> around(verts.size());
    for (std::size_t i = 0; i < lp.elems.size(); ++i)
      for (int k = 0; k < n; ++k) around[lp.conn[i * n + k]].push_back(static_cast<int>(i));
    // Every element is judged once; after that only those around the vertices just put back.
    std::vector<int> check(lp.elems.size());
    for (std::size_t i = 0; i < check.size(); ++i) check[i] = static_cast<int>(i);
    std::vector<char> queued(lp.elems.size(), 0);
    while (!check.empty()) {
      std::vector<int> back;
      for (int i : check) {
        queued[i] = 0;
        if (skip[lp.elems[i]]) continue;
        const ElementJudgement j = judge_local(i, trial);
        const bool worse = was[i].broken ? j.broken && j.sj < was[i].sj
                                         : j.broken || j.sj < before.sj_valid || j.cond > kcap;
        if (worse)
          for (int k = 0; k < n; ++k) back.push_back(lp.conn[i * n + k]);
      }
      check.clear();
      for (int l : back) {
        if (trial[l] == start[l]) continue;
        trial[l] = start[l];
        for (int i : around[l])
          if (!queued[i]) queued[i] = 1, check.push_back(i);
      }
      std::sort(check.begin(), check.end());
    }
    const PatchStats s = stats_of(trial);
    OPT_TRACE("TRACE average revert sum %.4f sj %.4f cond %.3f broken %d skipbad %d\n", s.sj_sum, s.sj, s.cond, s.broken, s.skipped_bad_corners);
    if (better(s, before)) {
      result = std::move(trial);
      after = s;
    }
  }
  if (!better(after, before) &&
      (after.broken == before.broken || settings.sj_raise > 0 || settings.average ||
       settings.sj_untangle)) {
    // Shorter steps toward the optimiser's point (max-min: also when the projection onto the
    // surface broke an element, which a shorter tangent step may not).
    std::vector<Vec3> trial(verts.size());
    for (double t : {0.5, 0.25, 0.125}) {
      for (std::size_t l = 0; l < verts.size(); ++l) {
        trial[l] = start[l] + t * (result[l] - start[l]);
        const int v = verts[l];
        if (lp.is_free[l] && view.freedom->dofs(v) < 3 && view.surface)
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
  OPT_TRACE("TRACE outcome acc %d sum %.4f->%.4f loss %.4f broken %d->%d sj %.4f->%.4f sjv %.4g->%.4g cond %.3f->%.3f skipbad %d->%d\n", (int)out.accepted, before.sj_sum, after.sj_sum, rule.sj_sum_loss, before.broken, after.broken, before.sj, after.sj, before.sj_valid, after.sj_valid, before.cond, after.cond, before.skipped_bad_corners, after.skipped_bad_corners);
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
    out.small_gain = after.broken == before.broken && after.sj_valid < before.sj_valid + 1e-4 &&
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

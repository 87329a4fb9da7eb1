// Worst-condition-number objective of one element frame as a Ceres cost (templated for
// autodiff). Internal to optimize/ (included by .cpp files and tests only).
//
// Corner condition number (docs/METHOD.md §7, Verdict's hex condition):
//   hex corner  kappa = |A|_F |adj A|_F / (3 det A),  |adj A|_F^2 = |b x c|^2 + |c x a|^2 + |a x b|^2
//               for A = [a b c] the corner's edge triple;
//   quad corner kappa = (|e1|^2 + |e2|^2) / (2 n . (e1 x e2)), n the unit surface normal.
// Both are dimensionless (the same at every mesh unit) and 1 for a cube / square corner.
// Smooth maximum: the residual of corner c is (kappa_c / kappa_ref)^(p/2), so Ceres minimises
// 1/2 sum (kappa_c / kappa_ref)^p, whose p-th root tends to the worst kappa as p grows; kappa_ref
// (the patch's worst value at the start of each solve, read through a pointer) keeps the
// numbers near 1. The cost returns false where
// the corner determinant is <= 0, so Ceres rejects every step that would invert a corner; the
// HexCentreGuard does the same for a hex's centre frame. A feasible start stays feasible.
// Scaled-Jacobian guard: a second residual w max(0, t - sj) per frame, sj = det / (product of
// the column lengths), keeps every frame's scaled Jacobian above t (the patch's worst value at
// the start), so that lowering the condition numbers does not shear elements below the patch's
// worst scaled Jacobian (w = 100).
#pragma once
#include <ceres/ceres.h>

#include <cmath>

#include "optimize/untangle_cost.h"

namespace hexflow::optimize_detail {

// kappa of the frame [a b c]; false when det <= 0.
template <typename T>
inline bool hex_frame_condition(const T* a, const T* b, const T* c, T* kappa) {
  using std::sqrt;
  const T D = det3(a, b, c);
  if (!(D > T(0))) return false;
  T bc[3], ca[3], ab[3];
  cross3(b, c, bc);
  cross3(c, a, ca);
  cross3(a, b, ab);
  const T frob2 = dot3(a, a) + dot3(b, b) + dot3(c, c);
  const T adj2 = dot3(bc, bc) + dot3(ca, ca) + dot3(ab, ab);
  *kappa = sqrt(frob2 * adj2) / (3.0 * D);
  return true;
}

inline constexpr double kSjGuardWeight = 100.0;

template <typename T>
inline T sj_guard(const T& D, const T& len_product, double floor) {
  using std::sqrt;
  const T sj = D / len_product;
  return sj < T(floor) ? kSjGuardWeight * (T(floor) - sj) : T(0) * sj;
}

// Hex corner: 4 parameter blocks (the corner, then its edge neighbours kHexCornerNeighbors),
// 2 residuals (condition term, scaled-Jacobian guard).
struct HexCornerConditionCost {
  HexCornerConditionCost(const double* inv_kappa_ref, const double* half_p, double sj_floor = -1)
      : inv_ref_(inv_kappa_ref), half_p_(half_p), floor_(sj_floor) {}

  template <typename T>
  bool operator()(const T* c, const T* a, const T* b, const T* d, T* residual) const {
    using std::pow;
    T e1[3], e2[3], e3[3];
    for (int i = 0; i < 3; ++i) {
      e1[i] = a[i] - c[i];
      e2[i] = b[i] - c[i];
      e3[i] = d[i] - c[i];
    }
    T kappa;
    if (!hex_frame_condition(e1, e2, e3, &kappa)) return false;
    residual[0] = pow(kappa * *inv_ref_, *half_p_);
    using std::sqrt;
    residual[1] = sj_guard(det3(e1, e2, e3),
                           sqrt(dot3(e1, e1) * dot3(e2, e2) * dot3(e3, e3)), floor_);
    return true;
  }

  static ceres::CostFunction* create(const double* inv_kappa_ref, const double* half_p,
                                     double sj_floor = -1) {
    return new ceres::AutoDiffCostFunction<HexCornerConditionCost, 2, 3, 3, 3, 3>(
        new HexCornerConditionCost(inv_kappa_ref, half_p, sj_floor));
  }

  const double* inv_ref_;
  const double* half_p_;
  double floor_;
};

// Hex centre frame guard: 8 parameter blocks, 1 residual (the scaled-Jacobian guard of the
// centre frame); false when the centre frame's determinant is <= 0.
struct HexCentreGuard {
  explicit HexCentreGuard(double sj_floor = -1) : floor_(sj_floor) {}
  template <typename T>
  bool operator()(const T* x0, const T* x1, const T* x2, const T* x3, const T* x4, const T* x5,
                  const T* x6, const T* x7, T* residual) const {
    const T* x[8] = {x0, x1, x2, x3, x4, x5, x6, x7};
    T J[9];
    hex_centre_frame(x, J);
    const T D = det3(J, J + 3, J + 6);
    if (!(D > T(0))) return false;
    using std::sqrt;
    residual[0] = sj_guard(D, sqrt(dot3(J, J) * dot3(J + 3, J + 3) * dot3(J + 6, J + 6)), floor_);
    return true;
  }

  static ceres::CostFunction* create(double sj_floor = -1) {
    return new ceres::AutoDiffCostFunction<HexCentreGuard, 1, 3, 3, 3, 3, 3, 3, 3, 3>(
        new HexCentreGuard(sj_floor));
  }
  double floor_;
};

// Quad corner on a surface: 3 parameter blocks (p_k, p_{k+1}, p_{k-1}), 2 residuals (condition
// term, scaled-Jacobian guard); n the quad's unit surface normal.
struct QuadCornerConditionCost {
  QuadCornerConditionCost(const double* inv_kappa_ref, const double* normal, const double* half_p,
                          double sj_floor = -1)
      : inv_ref_(inv_kappa_ref), half_p_(half_p), floor_(sj_floor) {
    for (int i = 0; i < 3; ++i) n_[i] = normal[i];
  }

  template <typename T>
  bool operator()(const T* c, const T* next, const T* prev, T* residual) const {
    using std::pow;
    T e1[3], e2[3], x[3];
    for (int i = 0; i < 3; ++i) {
      e1[i] = next[i] - c[i];
      e2[i] = prev[i] - c[i];
    }
    cross3(e1, e2, x);
    const T D = n_[0] * x[0] + n_[1] * x[1] + n_[2] * x[2];
    if (!(D > T(0))) return false;
    const T kappa = (dot3(e1, e1) + dot3(e2, e2)) / (2.0 * D);
    residual[0] = pow(kappa * *inv_ref_, *half_p_);
    using std::sqrt;
    residual[1] = sj_guard(D, sqrt(dot3(e1, e1) * dot3(e2, e2)), floor_);
    return true;
  }

  static ceres::CostFunction* create(const double* inv_kappa_ref, const double* normal,
                                     const double* half_p, double sj_floor = -1) {
    return new ceres::AutoDiffCostFunction<QuadCornerConditionCost, 2, 3, 3, 3>(
        new QuadCornerConditionCost(inv_kappa_ref, normal, half_p, sj_floor));
  }

  const double* inv_ref_;
  double n_[3];
  const double* half_p_;
  double floor_;
};

}  // namespace hexflow::optimize_detail

// Worst-condition-number objective of one element as a Ceres cost (templated for autodiff).
// Internal to optimize/ (included by .cpp files and tests only).
//
// Corner condition number (MATH.md §7, Verdict's hex condition):
//   hex corner  kappa = |A|_F |adj A|_F / (3 det A),  |adj A|_F^2 = |b x c|^2 + |c x a|^2 + |a x b|^2
//               for A = [a b c] the corner's edge triple;
//   quad corner kappa = (|e1|^2 + |e2|^2) / (2 n . (e1 x e2)), n the unit surface normal.
// Both are dimensionless (the same at every mesh unit) and 1 for a cube / square corner.
// Smooth maximum: the residual of corner c is (kappa_c / kappa_ref)^(p/2), so Ceres minimises
// 1/2 sum (kappa_c / kappa_ref)^p, whose p-th root tends to the worst kappa as p grows; kappa_ref
// (the patch's worst value at the start) keeps the numbers near 1. The cost returns false where
// any corner determinant (hex: and the centre frame's) is <= 0, so Ceres rejects every step that
// would invert an element, and a feasible start stays feasible.
#pragma once
#include <ceres/ceres.h>

#include <cmath>

#include "optimize/untangle_cost.h"

namespace hexflow::optimize_detail {

template <typename T>
inline void cross3(const T* a, const T* b, T* c) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

template <typename T>
inline T dot3(const T* a, const T* b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// Hex: 8 parameter blocks (corner positions, VTK order), 8 residuals.
struct HexConditionCost {
  HexConditionCost(double inv_kappa_ref, const double* half_p) : inv_ref_(inv_kappa_ref), half_p_(half_p) {}

  template <typename T>
  bool operator()(const T* x0, const T* x1, const T* x2, const T* x3, const T* x4, const T* x5,
                  const T* x6, const T* x7, T* residual) const {
    using std::pow;
    using std::sqrt;
    const T* x[8] = {x0, x1, x2, x3, x4, x5, x6, x7};
    T f[81];
    hex_frames(x, f);
    if (det3(f + 72, f + 75, f + 78) <= T(0)) return false;
    for (int c = 0; c < 8; ++c) {
      const T* a = f + 9 * c;
      const T* b = a + 3;
      const T* cc = a + 6;
      const T D = det3(a, b, cc);
      if (D <= T(0)) return false;
      T bc[3], ca[3], ab[3];
      cross3(b, cc, bc);
      cross3(cc, a, ca);
      cross3(a, b, ab);
      const T frob2 = dot3(a, a) + dot3(b, b) + dot3(cc, cc);
      const T adj2 = dot3(bc, bc) + dot3(ca, ca) + dot3(ab, ab);
      const T kappa = sqrt(frob2 * adj2) / (3.0 * D);
      residual[c] = pow(kappa * inv_ref_, *half_p_);
    }
    return true;
  }

  static ceres::CostFunction* create(double inv_kappa_ref, const double* half_p) {
    return new ceres::AutoDiffCostFunction<HexConditionCost, 8, 3, 3, 3, 3, 3, 3, 3, 3>(
        new HexConditionCost(inv_kappa_ref, half_p));
  }

  double inv_ref_;
  const double* half_p_;
};

// Quad on a surface: 4 parameter blocks, 4 residuals; n the unit surface normal of the quad.
struct QuadConditionCost {
  QuadConditionCost(double inv_kappa_ref, const double* normal, const double* half_p)
      : inv_ref_(inv_kappa_ref), half_p_(half_p) {
    for (int i = 0; i < 3; ++i) n_[i] = normal[i];
  }

  template <typename T>
  bool operator()(const T* x0, const T* x1, const T* x2, const T* x3, T* residual) const {
    using std::pow;
    const T* x[4] = {x0, x1, x2, x3};
    for (int k = 0; k < 4; ++k) {
      T e1[3], e2[3], c[3];
      for (int i = 0; i < 3; ++i) {
        e1[i] = x[(k + 1) % 4][i] - x[k][i];
        e2[i] = x[(k + 3) % 4][i] - x[k][i];
      }
      cross3(e1, e2, c);
      const T D = n_[0] * c[0] + n_[1] * c[1] + n_[2] * c[2];
      if (D <= T(0)) return false;
      const T kappa = (dot3(e1, e1) + dot3(e2, e2)) / (2.0 * D);
      residual[k] = pow(kappa * inv_ref_, *half_p_);
    }
    return true;
  }

  static ceres::CostFunction* create(double inv_kappa_ref, const double* normal, const double* half_p) {
    return new ceres::AutoDiffCostFunction<QuadConditionCost, 4, 3, 3, 3, 3>(
        new QuadConditionCost(inv_kappa_ref, normal, half_p));
  }

  double inv_ref_;
  double n_[3];
  const double* half_p_;
};

}  // namespace hexflow::optimize_detail

// Untangling energy of one element frame as a Ceres cost (templated for autodiff). Internal to
// optimize/ (included by .cpp files and tests only; never by a public header).
//
// Formulation (our own, after the regularised foldover-free barrier of Garanzha, Kaporin,
// Kudryavtseva, Protais, Ray, Sokolov 2021, "Foldover-free maps in 50 lines of code"):
// for every frame J of an element (hex: the 8 corner frames of docs/METHOD.md §1 and the centre frame
// of the principal axes divided by 4; quad: the 4 corner frames measured against the surface
// normal), first divided by the element's target size s (J' = J / s, so everything below is
// dimensionless and the same at every mesh unit),
//   D   = det J'                       (quad: n . (e1 x e2) / s^2)
//   chi = (D + sqrt(eps^2 + D^2)) / 2  (> 0 for every D when eps > 0; -> max(D, 0) as eps -> 0)
//   E   = (1 - theta) |J'|_F^2 / (d chi^{2/d}) + theta (D^2 + 1) / (2 chi)     (d = 3 or 2)
// E > 0, and E = 1 for a frame that is a rotation of the target (cube corner / square corner of
// side s). As eps decreases, E grows without bound where D <= 0, so its minimisers have every
// frame determinant positive: an inverted frame is pushed up, past D = 0, towards D ~ 1.
// The residual is sqrt(E), so Ceres minimises 1/2 sum E. eps is read through a pointer so that
// the driver can lower it between solves without rebuilding the problem.
// One residual block per frame: a corner frame depends on 4 vertices (quad: 3), so autodiff
// works with 12 (9) derivative components instead of 24.
#pragma once
#include <ceres/ceres.h>

#include <cmath>

#include "optimize/frame_energy.h"  // det3, cross3, dot3

namespace hexflow::optimize_detail {

template <typename T>
inline T frame_energy(const T& frob2, const T& D, double eps, double theta, int dim) {
  using std::cbrt;
  using std::sqrt;
  // chi without cancellation for D < 0: D + sqrt(eps^2 + D^2) = eps^2 / (sqrt(eps^2 + D^2) - D).
  const T root = sqrt(T(eps * eps) + D * D);
  const T chi = D >= T(0) ? (D + root) * 0.5 : (eps * eps * 0.5) / (root - D);
  const T chi_2d = dim == 3 ? cbrt(chi * chi) : chi;  // chi^{2/d}
  const T shape = frob2 / (double(dim) * chi_2d);
  const T vol = (D * D + 1.0) / (2.0 * chi);
  return (1.0 - theta) * shape + theta * vol;
}

// Hex corner c with edge neighbours n1 n2 n3 (kHexCornerNeighbors): 4 parameter blocks
// (positions of c, n1, n2, n3), 1 residual.
struct HexCornerUntangleCost {
  HexCornerUntangleCost(double inv_size, const double* eps, double theta)
      : inv_size_(inv_size), eps_(eps), theta_(theta) {}

  template <typename T>
  bool operator()(const T* c, const T* a, const T* b, const T* d, T* residual) const {
    T J[9];
    for (int i = 0; i < 3; ++i) {
      J[i] = (a[i] - c[i]) * inv_size_;
      J[3 + i] = (b[i] - c[i]) * inv_size_;
      J[6 + i] = (d[i] - c[i]) * inv_size_;
    }
    T frob2 = T(0);
    for (int j = 0; j < 9; ++j) frob2 += J[j] * J[j];
    residual[0] = sqrt(frame_energy(frob2, det3(J, J + 3, J + 6), *eps_, theta_, 3));
    return true;
  }

  static ceres::CostFunction* create(double inv_size, const double* eps, double theta) {
    return new ceres::AutoDiffCostFunction<HexCornerUntangleCost, 1, 3, 3, 3, 3>(
        new HexCornerUntangleCost(inv_size, eps, theta));
  }

  double inv_size_;
  const double* eps_;
  double theta_;
};

// Principal axes of a hex (each the mean of four parallel edges), column-major 3x3.
template <typename T>
inline void hex_centre_frame(const T* const* x, T* J) {
  for (int i = 0; i < 3; ++i) {
    J[i] = (x[1][i] - x[0][i] + x[2][i] - x[3][i] + x[5][i] - x[4][i] + x[6][i] - x[7][i]) * 0.25;
    J[3 + i] = (x[3][i] - x[0][i] + x[2][i] - x[1][i] + x[7][i] - x[4][i] + x[6][i] - x[5][i]) * 0.25;
    J[6 + i] = (x[4][i] - x[0][i] + x[5][i] - x[1][i] + x[6][i] - x[2][i] + x[7][i] - x[3][i]) * 0.25;
  }
}

// Hex centre frame: 8 parameter blocks (corner positions, VTK order), 1 residual.
struct HexCentreUntangleCost {
  HexCentreUntangleCost(double inv_size, const double* eps, double theta)
      : inv_size_(inv_size), eps_(eps), theta_(theta) {}

  template <typename T>
  bool operator()(const T* x0, const T* x1, const T* x2, const T* x3, const T* x4, const T* x5,
                  const T* x6, const T* x7, T* residual) const {
    const T* x[8] = {x0, x1, x2, x3, x4, x5, x6, x7};
    T J[9];
    hex_centre_frame(x, J);
    T frob2 = T(0);
    for (int j = 0; j < 9; ++j) {
      J[j] *= inv_size_;
      frob2 += J[j] * J[j];
    }
    residual[0] = sqrt(frame_energy(frob2, det3(J, J + 3, J + 6), *eps_, theta_, 3));
    return true;
  }

  static ceres::CostFunction* create(double inv_size, const double* eps, double theta) {
    return new ceres::AutoDiffCostFunction<HexCentreUntangleCost, 1, 3, 3, 3, 3, 3, 3, 3, 3>(
        new HexCentreUntangleCost(inv_size, eps, theta));
  }

  double inv_size_;
  const double* eps_;
  double theta_;
};

// Quad corner on a surface: 3 parameter blocks (the corner p_k, then p_{k+1} and p_{k-1}),
// 1 residual; frame (p_{k+1} - p_k, p_{k-1} - p_k), determinant n . (e1 x e2) with n the unit
// surface normal of the quad (the quad is counter-clockwise seen from the side n points to).
struct QuadCornerUntangleCost {
  QuadCornerUntangleCost(double inv_size, const double* normal, const double* eps, double theta)
      : inv_size_(inv_size), eps_(eps), theta_(theta) {
    for (int i = 0; i < 3; ++i) n_[i] = normal[i];
  }

  template <typename T>
  bool operator()(const T* c, const T* next, const T* prev, T* residual) const {
    T e1[3], e2[3];
    for (int i = 0; i < 3; ++i) {
      e1[i] = (next[i] - c[i]) * inv_size_;
      e2[i] = (prev[i] - c[i]) * inv_size_;
    }
    const T D = n_[0] * (e1[1] * e2[2] - e1[2] * e2[1]) + n_[1] * (e1[2] * e2[0] - e1[0] * e2[2]) +
                n_[2] * (e1[0] * e2[1] - e1[1] * e2[0]);
    T frob2 = T(0);
    for (int i = 0; i < 3; ++i) frob2 += e1[i] * e1[i] + e2[i] * e2[i];
    residual[0] = sqrt(frame_energy(frob2, D, *eps_, theta_, 2));
    return true;
  }

  static ceres::CostFunction* create(double inv_size, const double* normal, const double* eps,
                                     double theta) {
    return new ceres::AutoDiffCostFunction<QuadCornerUntangleCost, 1, 3, 3, 3>(
        new QuadCornerUntangleCost(inv_size, normal, eps, theta));
  }

  double inv_size_;
  double n_[3];
  const double* eps_;
  double theta_;
};

}  // namespace hexflow::optimize_detail

// Untangling energy of one element as a Ceres cost (templated for autodiff). Internal to
// optimize/ (included by .cpp files and tests only; never by a public header).
//
// Formulation (our own, after the regularised foldover-free barrier of Garanzha, Kaporin,
// Kudryavtseva, Protais, Ray, Sokolov 2021, "Foldover-free maps in 50 lines of code"):
// for every frame J of the element (hex: the 8 corner frames of MATH.md §1 and the centre frame
// of the principal axes divided by 4; quad: the 4 corner frames measured against the surface
// normal), with the frame first divided by the element's target size s (J' = J / s, so
// everything below is dimensionless and the same at every mesh unit),
//   D   = det J'                       (quad: n . (e1 x e2) / s^2)
//   chi = (D + sqrt(eps^2 + D^2)) / 2  (> 0 for every D when eps > 0; -> max(D, 0) as eps -> 0)
//   E   = (1 - theta) |J'|_F^2 / (d chi^{2/d}) + theta (D^2 + 1) / (2 chi)     (d = 3 or 2)
// E >= 0, and E = 1 for a frame that is a rotation of the target (cube corner / square corner of
// side s). As eps decreases, E grows without bound where D <= 0, so its minimisers have every
// frame determinant positive: an inverted frame is pushed up, past D = 0, towards D ~ 1.
// The residual is sqrt(E) per frame, so Ceres minimises 1/2 sum E.
// eps is read through a pointer so that the driver can lower it between solves without
// rebuilding the problem.
#pragma once
#include <ceres/ceres.h>

#include <cmath>

namespace hexflow::optimize_detail {

template <typename T>
inline T det3(const T* a, const T* b, const T* c) {
  return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
         a[2] * (b[0] * c[1] - b[1] * c[0]);
}

template <typename T>
inline T frame_energy(const T& frob2, const T& D, double eps, double theta, int dim) {
  using std::pow;
  using std::sqrt;
  const T chi = (D + sqrt(T(eps * eps) + D * D)) * 0.5;
  const T shape = frob2 / (double(dim) * pow(chi, 2.0 / dim));
  const T vol = (D * D + 1.0) / (2.0 * chi);
  return (1.0 - theta) * shape + theta * vol;
}

// Fills the 9 frames of a hex (8 corners, then the centre frame / 4), column-major 3x3 each:
// frames[f*9 + 3*k + i] = component i of column k.
template <typename T>
inline void hex_frames(const T* const* x, T* frames) {
  static constexpr int nb[8][3] = {{1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7},
                                   {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3}};
  for (int c = 0; c < 8; ++c)
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < 3; ++i) frames[c * 9 + 3 * k + i] = x[nb[c][k]][i] - x[c][i];
  for (int i = 0; i < 3; ++i) {
    frames[72 + i] = (x[1][i] - x[0][i] + x[2][i] - x[3][i] + x[5][i] - x[4][i] + x[6][i] -
                      x[7][i]) * 0.25;
    frames[75 + i] = (x[3][i] - x[0][i] + x[2][i] - x[1][i] + x[7][i] - x[4][i] + x[6][i] -
                      x[5][i]) * 0.25;
    frames[78 + i] = (x[4][i] - x[0][i] + x[5][i] - x[1][i] + x[6][i] - x[2][i] + x[7][i] -
                      x[3][i]) * 0.25;
  }
}

// Hex: 8 parameter blocks (the corner positions, 3 each, VTK order), 9 residuals.
struct HexUntangleCost {
  HexUntangleCost(double inv_size, const double* eps, double theta)
      : inv_size_(inv_size), eps_(eps), theta_(theta) {}

  template <typename T>
  bool operator()(const T* x0, const T* x1, const T* x2, const T* x3, const T* x4, const T* x5,
                  const T* x6, const T* x7, T* residual) const {
    const T* x[8] = {x0, x1, x2, x3, x4, x5, x6, x7};
    T f[81];
    hex_frames(x, f);
    for (int j = 0; j < 81; ++j) f[j] *= inv_size_;
    for (int fr = 0; fr < 9; ++fr) {
      const T* J = f + 9 * fr;
      T frob2 = T(0);
      for (int j = 0; j < 9; ++j) frob2 += J[j] * J[j];
      const T D = det3(J, J + 3, J + 6);
      residual[fr] = sqrt(frame_energy(frob2, D, *eps_, theta_, 3));
    }
    return true;
  }

  static ceres::CostFunction* create(double inv_size, const double* eps, double theta) {
    return new ceres::AutoDiffCostFunction<HexUntangleCost, 9, 3, 3, 3, 3, 3, 3, 3, 3>(
        new HexUntangleCost(inv_size, eps, theta));
  }

  double inv_size_;
  const double* eps_;
  double theta_;
};

// Quad on a surface: 4 parameter blocks (corner positions, VTK order), 4 residuals; corner k's
// frame is (p_{k+1} - p_k, p_{k-1} - p_k) and its determinant n . (e1 x e2), n the unit surface
// normal of the quad (counter-clockwise seen from the side n points to).
struct QuadUntangleCost {
  QuadUntangleCost(double inv_size, const double* normal, const double* eps, double theta)
      : inv_size_(inv_size), eps_(eps), theta_(theta) {
    for (int i = 0; i < 3; ++i) n_[i] = normal[i];
  }

  template <typename T>
  bool operator()(const T* x0, const T* x1, const T* x2, const T* x3, T* residual) const {
    const T* x[4] = {x0, x1, x2, x3};
    for (int k = 0; k < 4; ++k) {
      T e1[3], e2[3];
      for (int i = 0; i < 3; ++i) {
        e1[i] = (x[(k + 1) % 4][i] - x[k][i]) * inv_size_;
        e2[i] = (x[(k + 3) % 4][i] - x[k][i]) * inv_size_;
      }
      const T D = n_[0] * (e1[1] * e2[2] - e1[2] * e2[1]) + n_[1] * (e1[2] * e2[0] - e1[0] * e2[2]) +
                  n_[2] * (e1[0] * e2[1] - e1[1] * e2[0]);
      T frob2 = T(0);
      for (int i = 0; i < 3; ++i) frob2 += e1[i] * e1[i] + e2[i] * e2[i];
      residual[k] = sqrt(frame_energy(frob2, D, *eps_, theta_, 2));
    }
    return true;
  }

  static ceres::CostFunction* create(double inv_size, const double* normal, const double* eps,
                                     double theta) {
    return new ceres::AutoDiffCostFunction<QuadUntangleCost, 4, 3, 3, 3, 3>(
        new QuadUntangleCost(inv_size, normal, eps, theta));
  }

  double inv_size_;
  double n_[3];
  const double* eps_;
  double theta_;
};

}  // namespace hexflow::optimize_detail

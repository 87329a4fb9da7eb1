// The untangling and shape energies of optimize/untangle_cost.h and condition_cost.h with
// analytic gradients, for the first-order
// (L-BFGS) untangler: the same E per frame (equal to the square of the autodiff residual there),
// plain doubles, no Ceres. Internal to optimize/ (included by .cpp files and tests only).
//
// Frame J (3x3, columns j0 j1 j2, already divided by the element's target size), D = det J,
// f = |J|_F^2, chi = (D + sqrt(eps^2 + D^2)) / 2, chi' = dchi/dD = chi / sqrt(eps^2 + D^2):
//   E      = (1 - theta) f / (d chi^{2/d}) + theta (D^2 + 1) / (2 chi)
//   dE/dJ  = (1 - theta) 2 J / (d chi^{2/d}) + dE/dD cof(J)
//   dE/dD  = -(1 - theta) (2/d) shape chi'/chi + theta (D - vol chi') / chi
// with shape and vol the two quotients of E and cof(J) = [j1 x j2, j2 x j0, j0 x j1] (hex);
// a quad corner on a surface with unit normal n has D = n . (e1 x e2), dD/de1 = e2 x n,
// dD/de2 = n x e1 and d = 2.
#pragma once
#include <cmath>
#include <cstdint>
#include <cstring>

#include "mesh/types.h"

namespace hexflow::optimize_detail {

// 3-vector helpers shared with the autodiff costs (templated so that Ceres' Jets pass too).
template <typename T>
inline T det3(const T* a, const T* b, const T* c) {
  return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
         a[2] * (b[0] * c[1] - b[1] * c[0]);
}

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

// r^p, by repeated squaring for the exponents the shape stage uses (4, 8, 16; also 2 and 32).
inline double power_p(double r, double p) {
  const double r2 = r * r;
  if (p == 2) return r2;
  const double r4 = r2 * r2;
  if (p == 4) return r4;
  const double r8 = r4 * r4;
  if (p == 8) return r8;
  const double r16 = r8 * r8;
  if (p == 16) return r16;
  if (p == 32) return r16 * r16;
  return std::pow(r, p);
}

// x^(2/3) for x > 0: a bit-level first guess of the cube root refined by two Halley steps
// (relative error below 2e-14 from 1e-23 to 1e22, measured; faster than std::cbrt), then
// squared.
inline double pow_two_thirds(double x) {
  std::uint64_t i;
  std::memcpy(&i, &x, sizeof i);
  i = i / 3 + 0x2A9F7893782DA1CEull;
  double y;
  std::memcpy(&y, &i, sizeof y);
  for (int k = 0; k < 2; ++k) {
    const double y3 = y * y * y;
    y *= (y3 + 2 * x) / (2 * y3 + x);
  }
  return y * y;
}

struct FrameValue {
  double energy = 0;
  double dD = 0;       // dE/dD
  double dshape = 0;   // factor of dE/dJ along J: (1 - theta) 2 / (d chi^{2/d})
};

inline FrameValue frame_value(double frob2, double D, double eps, double theta, int dim) {
  const double root = std::sqrt(eps * eps + D * D);
  const double chi = D >= 0 ? 0.5 * (D + root) : 0.5 * eps * eps / (root - D);
  const double dchi = chi / root;
  const double chi_2d = dim == 3 ? pow_two_thirds(chi) : chi;
  const double shape = frob2 / (dim * chi_2d);
  const double vol = (D * D + 1.0) / (2.0 * chi);
  FrameValue v;
  v.energy = (1.0 - theta) * shape + theta * vol;
  v.dD = -(1.0 - theta) * (2.0 / dim) * shape * dchi / chi + theta * (D - vol * dchi) / chi;
  v.dshape = (1.0 - theta) * 2.0 / (dim * chi_2d);
  return v;
}

// Hex frame with columns j[0..8] (column-major); returns E and writes dE/dJ into g (same layout).
inline double hex_frame_energy(const double* j, double eps, double theta, double* g) {
  const double* a = j;
  const double* b = j + 3;
  const double* c = j + 6;
  double bc[3], ca[3], ab[3];
  cross3(b, c, bc);
  cross3(c, a, ca);
  cross3(a, b, ab);
  const double D = a[0] * bc[0] + a[1] * bc[1] + a[2] * bc[2];
  double f = 0;
  for (int k = 0; k < 9; ++k) f += j[k] * j[k];
  const FrameValue v = frame_value(f, D, eps, theta, 3);
  for (int i = 0; i < 3; ++i) {
    g[i] = v.dshape * a[i] + v.dD * bc[i];
    g[3 + i] = v.dshape * b[i] + v.dD * ca[i];
    g[6 + i] = v.dshape * c[i] + v.dD * ab[i];
  }
  return v.energy;
}

// Quad corner frame (e1, e2) against unit normal n; returns E, writes dE/de1, dE/de2.
inline double quad_frame_energy(const double* e1, const double* e2, const double* n, double eps,
                                double theta, double* g1, double* g2) {
  double e2n[3], ne1[3];
  cross3(e2, n, e2n);
  cross3(n, e1, ne1);
  const double D = e1[0] * e2n[0] + e1[1] * e2n[1] + e1[2] * e2n[2];
  double f = 0;
  for (int i = 0; i < 3; ++i) f += e1[i] * e1[i] + e2[i] * e2[i];
  const FrameValue v = frame_value(f, D, eps, theta, 2);
  for (int i = 0; i < 3; ++i) {
    g1[i] = v.dshape * e1[i] + v.dD * e2n[i];
    g2[i] = v.dshape * e2[i] + v.dD * ne1[i];
  }
  return v.energy;
}

// Coefficient of vertex k in column c of the hex centre frame (hex_centre_frame of
// optimize/untangle_cost.h): column c = sum_k kCentreCoeff[c][k] x_k.
inline constexpr double kCentreCoeff[3][8] = {
    {-0.25, 0.25, 0.25, -0.25, -0.25, 0.25, 0.25, -0.25},
    {-0.25, -0.25, 0.25, 0.25, -0.25, -0.25, 0.25, 0.25},
    {-0.25, -0.25, -0.25, -0.25, 0.25, 0.25, 0.25, 0.25}};

// Untangling energy of one hex (the 8 corner frames in `corner_mask` and, with bit 8, the
// centre frame), positions x[8][3] scaled by inv_size; adds dE/dx into g[8][3] (mesh units of
// x, so multiplied by inv_size). Returns the sum of the frames' E.
inline double hex_untangle_energy(const double (*x)[3], double inv_size, unsigned mask,
                                  double eps, double theta, double (*g)[3]) {
  const auto& nb = kHexCornerNeighbors;
  double total = 0, J[9], G[9];
  for (int c = 0; c < 8; ++c) {
    if (!(mask >> c & 1u)) continue;
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < 3; ++i) J[3 * k + i] = (x[nb[c][k]][i] - x[c][i]) * inv_size;
    total += hex_frame_energy(J, eps, theta, G);
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < 3; ++i) {
        const double gi = G[3 * k + i] * inv_size;
        g[nb[c][k]][i] += gi;
        g[c][i] -= gi;
      }
  }
  if (mask >> 8 & 1u) {
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < 3; ++i) {
        double s = 0;
        for (int v = 0; v < 8; ++v) s += kCentreCoeff[k][v] * x[v][i];
        J[3 * k + i] = s * inv_size;
      }
    total += hex_frame_energy(J, eps, theta, G);
    for (int v = 0; v < 8; ++v)
      for (int i = 0; i < 3; ++i)
        g[v][i] += inv_size * (kCentreCoeff[0][v] * G[i] + kCentreCoeff[1][v] * G[3 + i] +
                               kCentreCoeff[2][v] * G[6 + i]);
  }
  return total;
}

// Untangling energy of one quad on a surface (corners in `mask`), positions x[4][3], unit
// normal n; adds dE/dx into g[4][3].
inline double quad_untangle_energy(const double (*x)[3], const double* n, double inv_size,
                                   unsigned mask, double eps, double theta, double (*g)[3]) {
  double total = 0, e1[3], e2[3], g1[3], g2[3];
  for (int c = 0; c < 4; ++c) {
    if (!(mask >> c & 1u)) continue;
    const int a = (c + 1) % 4, b = (c + 3) % 4;
    for (int i = 0; i < 3; ++i) {
      e1[i] = (x[a][i] - x[c][i]) * inv_size;
      e2[i] = (x[b][i] - x[c][i]) * inv_size;
    }
    total += quad_frame_energy(e1, e2, n, eps, theta, g1, g2);
    for (int i = 0; i < 3; ++i) {
      g[a][i] += g1[i] * inv_size;
      g[b][i] += g2[i] * inv_size;
      g[c][i] -= (g1[i] + g2[i]) * inv_size;
    }
  }
  return total;
}


// p = kSjAverageP selects the average stage's objective (docs/METHOD.md §9.4) in place of the
// condition term: 1/2 (1 - sj)^2 per frame (the centre frame too), plus the same guard.
inline constexpr double kSjAverageP = 0;
// A gain of the average scaled Jacobian below this is not worth a solve of the average stage
// (the pipeline's final pass treats a change of 1e-4 of the average as nothing, too).
inline constexpr double kNegligibleAverageGain = 1e-4;

// Shape objective of one corner frame (columns a b c), with gradient, for the first-order shape
// stage: 1/2 (kappa / kappa_ref)^p + 1/2 (w max(0, t - sj))^2 with kappa the corner condition
// number of optimize/condition_cost.h, sj = D / (|a| |b| |c|), w = kSjGuardWeight (100) and t the
// scaled-Jacobian floor. Derivatives, with F = |A|_F^2, G = |adj A|_F^2, D = det A:
//   dF/da = 2a, dG/da = 2 a (|b|^2 + |c|^2) - 2 (a.b) b - 2 (a.c) c, dD/da = b x c,
//   dkappa/da = kappa (dF/da / (2F) + dG/da / (2G) - dD/da / D)   (cyclic for b, c);
//   dsj/da = (b x c) / (|a| |b| |c|) - sj a / |a|^2.
// Returns false when D <= 0 (the corner is inverted or flat). condition = false: the guard only
// (the hex centre frame). signed_guard: the guard alone for any sign of D (scaled-Jacobian
// untangling, docs/METHOD.md §8.7: sj is smooth through D = 0 while no edge is zero); false
// only when an edge has length 0.
inline bool hex_corner_shape(const double* a, const double* b, const double* c, double inv_ref,
                             double p, double floor, double w, double* value, double* ga,
                             double* gb, double* gc, bool condition = true,
                             bool signed_guard = false) {
  double bc[3], ca[3], ab[3];
  cross3(b, c, bc);
  cross3(c, a, ca);
  cross3(a, b, ab);
  const double D = dot3(a, bc);
  if (!(D > 0) && !signed_guard) return false;
  const double aa = dot3(a, a), bb = dot3(b, b), cc = dot3(c, c);
  const double ab_ = dot3(a, b), bc_ = dot3(b, c), ca_ = dot3(c, a);
  double v = 0;
  for (int i = 0; i < 3; ++i) ga[i] = gb[i] = gc[i] = 0;
  if (signed_guard) condition = false;
  if (condition && p != kSjAverageP) {
    const double F = aa + bb + cc;
    const double G = dot3(bc, bc) + dot3(ca, ca) + dot3(ab, ab);
    const double kappa = std::sqrt(F * G) / (3.0 * D);
    const double r = kappa * inv_ref;
    const double rp = power_p(r, p);
    v += 0.5 * rp;
    // d(1/2 r^p)/dkappa = 1/2 p r^(p-1) inv_ref = 1/2 p rp / kappa
    const double s = 0.5 * p * rp;  // times dkappa/kappa
    for (int i = 0; i < 3; ++i) {
      const double dGa = 2 * a[i] * (bb + cc) - 2 * ab_ * b[i] - 2 * ca_ * c[i];
      const double dGb = 2 * b[i] * (cc + aa) - 2 * bc_ * c[i] - 2 * ab_ * a[i];
      const double dGc = 2 * c[i] * (aa + bb) - 2 * ca_ * a[i] - 2 * bc_ * b[i];
      ga[i] += s * (a[i] / F + 0.5 * dGa / G - bc[i] / D);
      gb[i] += s * (b[i] / F + 0.5 * dGb / G - ca[i] / D);
      gc[i] += s * (c[i] / F + 0.5 * dGc / G - ab[i] / D);
    }
  }
  const double L = std::sqrt(aa * bb * cc);
  if (!(L > 0) || !std::isfinite(L)) return false;
  const double sj = D / L;
  double s = 0;  // d/dsj
  if (p == kSjAverageP && !signed_guard) {
    v += 0.5 * (1 - sj) * (1 - sj);
    s -= 1 - sj;
  }
  if (sj < floor) {
    const double gap = floor - sj;
    v += 0.5 * w * w * gap * gap;
    s -= w * w * gap;
  }
  if (s != 0)
    for (int i = 0; i < 3; ++i) {
      ga[i] += s * (bc[i] / L - sj * a[i] / aa);
      gb[i] += s * (ca[i] / L - sj * b[i] / bb);
      gc[i] += s * (ab[i] / L - sj * c[i] / cc);
    }
  *value = v;
  return true;
}

// Quad corner (e1, e2) on a surface with unit normal n: kappa = (|e1|^2 + |e2|^2) / (2 D),
// D = n . (e1 x e2), sj = D / (|e1| |e2|); same objective as hex_corner_shape.
inline bool quad_corner_shape(const double* e1, const double* e2, const double* n, double inv_ref,
                              double p, double floor, double w, double* value, double* g1,
                              double* g2, bool signed_guard = false) {
  double e2n[3], ne1[3];
  cross3(e2, n, e2n);
  cross3(n, e1, ne1);
  const double D = e1[0] * e2n[0] + e1[1] * e2n[1] + e1[2] * e2n[2];
  if (!(D > 0) && !signed_guard) return false;
  const double l1 = e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2];
  const double l2 = e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2];
  double v = 0;
  for (int i = 0; i < 3; ++i) g1[i] = g2[i] = 0;
  if (p != kSjAverageP && !signed_guard) {
    const double kappa = (l1 + l2) / (2 * D);
    const double rp = power_p(kappa * inv_ref, p);
    v += 0.5 * rp;
    const double s = 0.5 * p * rp / kappa;  // d/dkappa
    for (int i = 0; i < 3; ++i) {
      g1[i] = s * (e1[i] / D - kappa * e2n[i] / D);
      g2[i] = s * (e2[i] / D - kappa * ne1[i] / D);
    }
  }
  const double L = std::sqrt(l1 * l2);
  if (!(L > 0) || !std::isfinite(L)) return false;
  const double sj = D / L;
  double t = 0;  // d/dsj
  if (p == kSjAverageP && !signed_guard) {
    v += 0.5 * (1 - sj) * (1 - sj);
    t -= 1 - sj;
  }
  if (sj < floor) {
    const double gap = floor - sj;
    v += 0.5 * w * w * gap * gap;
    t -= w * w * gap;
  }
  if (t != 0)
    for (int i = 0; i < 3; ++i) {
      g1[i] += t * (e2n[i] / L - sj * e1[i] / l1);
      g2[i] += t * (ne1[i] / L - sj * e2[i] / l2);
    }
  *value = v;
  return true;
}


// Shape objective of one hex (corner frames and, with bit 8, the centre frame's guard, for the
// frames in `mask`), positions x[8][3]; adds the gradient into g[8][3]. False when a frame in
// the mask has D <= 0 (signed_guard: the guard alone, for frames of any sign; false when an
// edge of a frame has length 0).
inline bool hex_shape_energy(const double (*x)[3], unsigned mask, double inv_ref, double p,
                             double floor, double w, double* value, double (*g)[3],
                             bool signed_guard = false) {
  const auto& nb = kHexCornerNeighbors;
  double total = 0, J[9], G[9], v;
  for (int c = 0; c < 8; ++c) {
    if (!(mask >> c & 1u)) continue;
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < 3; ++i) J[3 * k + i] = x[nb[c][k]][i] - x[c][i];
    if (!hex_corner_shape(J, J + 3, J + 6, inv_ref, p, floor, w, &v, G, G + 3, G + 6, true,
                          signed_guard))
      return false;
    total += v;
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < 3; ++i) {
        g[nb[c][k]][i] += G[3 * k + i];
        g[c][i] -= G[3 * k + i];
      }
  }
  if (mask >> 8 & 1u) {
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < 3; ++i) {
        double s = 0;
        for (int q = 0; q < 8; ++q) s += kCentreCoeff[k][q] * x[q][i];
        J[3 * k + i] = s;
      }
    if (!hex_corner_shape(J, J + 3, J + 6, inv_ref, p, floor, w, &v, G, G + 3, G + 6, false,
                          signed_guard))
      return false;
    total += v;
    for (int q = 0; q < 8; ++q)
      for (int i = 0; i < 3; ++i)
        g[q][i] += kCentreCoeff[0][q] * G[i] + kCentreCoeff[1][q] * G[3 + i] +
                   kCentreCoeff[2][q] * G[6 + i];
  }
  *value = total;
  return true;
}

// Shape objective of one quad on a surface (corners in `mask`), normal n; adds into g[4][3].
inline bool quad_shape_energy(const double (*x)[3], const double* n, unsigned mask,
                              double inv_ref, double p, double floor, double w, double* value,
                              double (*g)[3], bool signed_guard = false) {
  double total = 0, e1[3], e2[3], g1[3], g2[3], v;
  for (int c = 0; c < 4; ++c) {
    if (!(mask >> c & 1u)) continue;
    const int a = (c + 1) % 4, b = (c + 3) % 4;
    for (int i = 0; i < 3; ++i) {
      e1[i] = x[a][i] - x[c][i];
      e2[i] = x[b][i] - x[c][i];
    }
    if (!quad_corner_shape(e1, e2, n, inv_ref, p, floor, w, &v, g1, g2, signed_guard)) return false;
    total += v;
    for (int i = 0; i < 3; ++i) {
      g[a][i] += g1[i];
      g[b][i] += g2[i];
      g[c][i] -= g1[i] + g2[i];
    }
  }
  *value = total;
  return true;
}

}  // namespace hexflow::optimize_detail

// Verdict-exact hex metrics (see hex_quality.h, MATH.md §7). Written from the definitions; the
// degenerate conventions follow Verdict's as observed in VTK 9.1 (data/verdict-reference/hex.csv).
#include "metrics/hex_quality.h"

#include <algorithm>
#include <cmath>

namespace hexflow {
namespace {

struct V {
  double x, y, z;
};
inline V sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline double dot(const V& a, const V& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V cross(const V& a, const V& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double det3(const V& a, const V& b, const V& c) { return dot(a, cross(b, c)); }

// Principal axes: sums of the four parallel edges in each reference direction.
inline void principal_axes(const std::array<Vec3, 8>& p, V& a, V& b, V& c) {
  double r[3][3];
  for (int k = 0; k < 3; ++k) {
    r[0][k] = (p[1][k] - p[0][k]) + (p[2][k] - p[3][k]) + (p[5][k] - p[4][k]) + (p[6][k] - p[7][k]);
    r[1][k] = (p[3][k] - p[0][k]) + (p[2][k] - p[1][k]) + (p[7][k] - p[4][k]) + (p[6][k] - p[5][k]);
    r[2][k] = (p[4][k] - p[0][k]) + (p[5][k] - p[1][k]) + (p[6][k] - p[2][k]) + (p[7][k] - p[3][k]);
  }
  a = {r[0][0], r[0][1], r[0][2]};
  b = {r[1][0], r[1][1], r[1][2]};
  c = {r[2][0], r[2][1], r[2][2]};
}

inline void corner_frame(const std::array<Vec3, 8>& p, int i, V& a, V& b, V& c) {
  a = sub(p[kHexCornerNeighbors[i][0]], p[i]);
  b = sub(p[kHexCornerNeighbors[i][1]], p[i]);
  c = sub(p[kHexCornerNeighbors[i][2]], p[i]);
}

// Verdict's Oddy of one frame.
inline double frame_oddy(const V& a, const V& b, const V& c, double det) {
  if (det <= kVerdictMin) return kVerdictMax;
  const double g11 = dot(a, a), g12 = dot(a, b), g13 = dot(a, c);
  const double g22 = dot(b, b), g23 = dot(b, c), g33 = dot(c, c);
  const double G2 = g11 * g11 + 2 * g12 * g12 + 2 * g13 * g13 + g22 * g22 + 2 * g23 * g23 +
                    g33 * g33;
  const double J2 = g11 + g22 + g33;
  return (G2 - J2 * J2 / 3.0) / std::pow(det, 4.0 / 3.0);
}

// Verdict's condition of one corner, before the division by 3.
inline double frame_condition(const V& a, const V& b, const V& c, double det) {
  if (det <= kVerdictMin) return kVerdictMax;
  const double t1 = dot(a, a) + dot(b, b) + dot(c, c);
  const V ab = cross(a, b), bc = cross(b, c), ca = cross(c, a);
  const double t2 = dot(ab, ab) + dot(bc, bc) + dot(ca, ca);
  return std::sqrt(t1 * t2) / det;
}

inline double clamp_verdict(double v) {
  return v > 0 ? std::min(v, kVerdictMax) : std::max(v, -kVerdictMax);
}

constexpr double kDegenerateRel = 1e-12;

}  // namespace

HexQuality hex_quality(const std::array<Vec3, 8>& p) {
  HexQuality q;
  double min_sj = kVerdictMax, max_cond = 0, max_oddy = 0, min_det = kVerdictMax * kVerdictMax;
  double min_abs_sj = 1;
  bool zero_length = false;
  double max_len2 = 0;
  V a, b, c;
  for (int f = 0; f < 9; ++f) {
    if (f < 8)
      corner_frame(p, f, a, b, c);
    else
      principal_axes(p, a, b, c);
    const double det = det3(a, b, c);
    const double la = dot(a, a), lb = dot(b, b), lc = dot(c, c);
    if (la <= kVerdictMin || lb <= kVerdictMin || lc <= kVerdictMin) {
      zero_length = true;
    } else {
      const double sj = det / std::sqrt(la * lb * lc);
      min_sj = std::min(min_sj, sj);
      min_abs_sj = std::min(min_abs_sj, std::abs(sj));
    }
    max_len2 = std::max({max_len2, la, lb, lc});
    max_oddy = std::max(max_oddy, frame_oddy(a, b, c, det));
    if (f < 8) {
      max_cond = std::max(max_cond, frame_condition(a, b, c, det));
      min_det = std::min(min_det, det);
    }
  }
  // Relative zero-length edges (a scaled copy of a collapsed hex is still collapsed).
  for (const auto& e : kHexEdges) {
    const V d = sub(p[e[1]], p[e[0]]);
    if (dot(d, d) <= kDegenerateRel * kDegenerateRel * max_len2) zero_length = true;
  }
  q.scaled_jacobian = zero_length ? kVerdictMax : clamp_verdict(min_sj);
  q.condition = clamp_verdict(max_cond / 3.0);
  q.oddy = clamp_verdict(max_oddy);
  q.min_corner_jacobian = min_det;
  q.inverted = min_det <= 0;
  q.degenerate = zero_length || min_abs_sj <= kDegenerateRel;
  return q;
}

double hex_scaled_jacobian(const std::array<Vec3, 8>& p) {
  double min_sj = kVerdictMax;
  V a, b, c;
  for (int f = 0; f < 9; ++f) {
    if (f < 8)
      corner_frame(p, f, a, b, c);
    else
      principal_axes(p, a, b, c);
    const double la = dot(a, a), lb = dot(b, b), lc = dot(c, c);
    if (la <= kVerdictMin || lb <= kVerdictMin || lc <= kVerdictMin) return kVerdictMax;
    min_sj = std::min(min_sj, det3(a, b, c) / std::sqrt(la * lb * lc));
  }
  return clamp_verdict(min_sj);
}

double hex_condition(const std::array<Vec3, 8>& p) {
  double max_cond = 0;
  V a, b, c;
  for (int f = 0; f < 8; ++f) {
    corner_frame(p, f, a, b, c);
    max_cond = std::max(max_cond, frame_condition(a, b, c, det3(a, b, c)));
  }
  return clamp_verdict(max_cond / 3.0);
}

double hex_oddy(const std::array<Vec3, 8>& p) {
  double max_oddy = 0;
  V a, b, c;
  for (int f = 0; f < 9; ++f) {
    if (f < 8)
      corner_frame(p, f, a, b, c);
    else
      principal_axes(p, a, b, c);
    max_oddy = std::max(max_oddy, frame_oddy(a, b, c, det3(a, b, c)));
  }
  return clamp_verdict(max_oddy);
}

double hex_min_corner_jacobian(const std::array<Vec3, 8>& p) {
  double m = 0;
  V a, b, c;
  for (int f = 0; f < 8; ++f) {
    corner_frame(p, f, a, b, c);
    const double d = det3(a, b, c);
    m = f == 0 ? d : std::min(m, d);
  }
  return m;
}

}  // namespace hexflow

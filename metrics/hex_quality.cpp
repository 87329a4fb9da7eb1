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

// The per-frame quantities every metric needs: det[a b c], |a|^2 |b|^2 |c|^2, the Oddy numerator
// |A^T A|^2 - |A|^4 / 3 and the condition product (|A|^2)(|adj A|^2).
struct FrameTerms {
  double det, prod, oddy_num, cond_prod, lmin, lmax;
};

inline FrameTerms frame_terms(const V& a, const V& b, const V& c) {
  FrameTerms t;
  const V bc = cross(b, c), ca = cross(c, a), ab = cross(a, b);
  t.det = dot(a, bc);
  const double g11 = dot(a, a), g12 = dot(a, b), g13 = dot(a, c);
  const double g22 = dot(b, b), g23 = dot(b, c), g33 = dot(c, c);
  t.prod = g11 * g22 * g33;
  const double G2 = g11 * g11 + 2 * g12 * g12 + 2 * g13 * g13 + g22 * g22 + 2 * g23 * g23 +
                    g33 * g33;
  const double J2 = g11 + g22 + g33;
  t.oddy_num = G2 - J2 * J2 / 3.0;
  t.cond_prod = J2 * (dot(ab, ab) + dot(bc, bc) + dot(ca, ca));
  t.lmin = std::min({g11, g22, g33});
  t.lmax = std::max({g11, g22, g33});
  return t;
}

// Oddy of a frame with det > kVerdictMin, as Verdict computes it.
inline double oddy_value(const FrameTerms& t) { return t.oddy_num / std::pow(t.det, 4.0 / 3.0); }

inline double clamp_verdict(double v) {
  return v > 0 ? std::min(v, kVerdictMax) : std::max(v, -kVerdictMax);
}

constexpr double kDegenerateRel = 1e-12;

// All nine frames: the 8 corners (0..7) and the centre (8).
inline void all_frames(const std::array<Vec3, 8>& p, FrameTerms (&t)[9]) {
  V a, b, c;
#pragma GCC unroll 8
  for (int f = 0; f < 8; ++f) {
    corner_frame(p, f, a, b, c);
    t[f] = frame_terms(a, b, c);
  }
  principal_axes(p, a, b, c);
  t[8] = frame_terms(a, b, c);
}

// Element values from the frame terms. Frames are compared by keys that order them as the
// metric does without a square or cube root per frame; the chosen frame's value is then
// computed exactly as Verdict writes it.
inline void element_values(const FrameTerms (&t)[9], HexQuality& q) {
  bool zero_length = false;
  double lmin = t[0].lmin, lmax = t[0].lmax;
  for (const auto& f : t) {
    zero_length |= f.lmin <= kVerdictMin;
    lmin = std::min(lmin, f.lmin);
    lmax = std::max(lmax, f.lmax);
  }
  // Scaled Jacobian: min det / sqrt(prod); key det |det| / prod has the same order.
  int fs = 0;
  double best_key = 0, min_abs_key = 0;
  for (int f = 0; f < 9; ++f) {
    const double key = t[f].prod > 0 ? t[f].det * std::abs(t[f].det) / t[f].prod : 0.0;
    if (f == 0 || key < best_key) best_key = key, fs = f;
    if (f == 0 || std::abs(key) < min_abs_key) min_abs_key = std::abs(key);
  }
  q.scaled_jacobian = zero_length ? kVerdictMax : clamp_verdict(t[fs].det / std::sqrt(t[fs].prod));
  // Condition: corners only; any det <= 1e-30 gives Verdict's 1e30 (then divided by 3).
  bool bad_corner = false;
  int fc = 0;
  double cond_key = -1, min_det = t[0].det;
  for (int f = 0; f < 8; ++f) {
    min_det = std::min(min_det, t[f].det);
    if (t[f].det <= kVerdictMin) {
      bad_corner = true;
      continue;
    }
    const double key = t[f].cond_prod / (t[f].det * t[f].det);
    if (key > cond_key) cond_key = key, fc = f;
  }
  q.condition = bad_corner ? kVerdictMax / 3.0
                           : clamp_verdict(std::sqrt(t[fc].cond_prod) / t[fc].det / 3.0);
  // Oddy: all nine frames; key (num / det)^3 / det orders like num / det^(4/3).
  const bool bad_frame = bad_corner || t[8].det <= kVerdictMin;
  if (bad_frame) {
    q.oddy = kVerdictMax;
  } else {
    int fo = 0;
    double oddy_key = 0;
    for (int f = 0; f < 9; ++f) {
      const double r = t[f].oddy_num / t[f].det;
      const double key = r * r * r / t[f].det;
      if (f == 0 || key > oddy_key) oddy_key = key, fo = f;
    }
    q.oddy = clamp_verdict(std::max(0.0, oddy_value(t[fo])));  // Verdict's max starts at 0
  }
  q.min_corner_jacobian = min_det;
  q.inverted = min_det <= 0;
  q.degenerate = zero_length || lmin <= kDegenerateRel * kDegenerateRel * lmax ||
                 min_abs_key <= kDegenerateRel * kDegenerateRel;
}

}  // namespace

HexQuality hex_quality(const std::array<Vec3, 8>& p) {
  FrameTerms t[9];
  all_frames(p, t);
  HexQuality q;
  element_values(t, q);
  return q;
}

double hex_scaled_jacobian(const std::array<Vec3, 8>& p) { return hex_quality(p).scaled_jacobian; }

double hex_condition(const std::array<Vec3, 8>& p) {
  double cond_key = -1, num = 0, den = 1;
  V a, b, c;
  for (int f = 0; f < 8; ++f) {
    corner_frame(p, f, a, b, c);
    const FrameTerms t = frame_terms(a, b, c);
    if (t.det <= kVerdictMin) return kVerdictMax / 3.0;
    const double key = t.cond_prod / (t.det * t.det);
    if (key > cond_key) cond_key = key, num = t.cond_prod, den = t.det;
  }
  return clamp_verdict(std::sqrt(num) / den / 3.0);
}

double hex_oddy(const std::array<Vec3, 8>& p) { return hex_quality(p).oddy; }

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

// Internal to metrics/: the small 3-vector arithmetic of the Verdict kernels (plain structs, no
// Eigen, so that the compiler keeps the exact operation order Verdict uses) and Verdict's clamp
// of results to +-kVerdictMax. Not installed.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>

#include "metrics/hex_quality.h"
#include "mesh/types.h"

namespace hexflow::verdict_detail {

struct V {
  double x, y, z;
};
inline V sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline double dot(const V& a, const V& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V cross(const V& a, const V& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline V scale(const V& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline double det3(const V& a, const V& b, const V& c) { return dot(a, cross(b, c)); }
// Elements far from unit size are measured scaled by a power of two (exact, so the values are
// those of the same element at unit size): Verdict's absolute thresholds (1e-30) would call
// every element smaller than about 1e-10 degenerate, and its products under- or overflow below
// 1e-50 and above 1e50. Extent = the largest coordinate difference from corner 0; inside
// [kUnitLo, kUnitHi] the element is measured as given, exactly as Verdict does.
inline constexpr double kUnitLo = 0x1p-16, kUnitHi = 0x1p16;

// The exponent e such that extent * 2^e lies in [1, 2) (0 inside [kUnitLo, kUnitHi], or when all
// corners coincide). Differences that overflow (extent inf) give the smallest scale.
inline int unit_exponent(double extent) {
  if (!(extent > 0) || (extent >= kUnitLo && extent <= kUnitHi)) return 0;
  if (!std::isfinite(extent)) return -1022;
  return std::clamp(-std::ilogb(extent), -1022, 1023);
}

// Scales the corners p by 2^e when the element is far from unit size; returns e.
template <std::size_t N>
int to_unit(std::array<Vec3, N>& p) {
  double extent = 0;
  for (std::size_t k = 1; k < N; ++k)
    for (int c = 0; c < 3; ++c) extent = std::max(extent, std::abs(p[k][c] - p[0][c]));
  const int e = unit_exponent(extent);
  if (e != 0)
    for (Vec3& x : p) x *= std::ldexp(1.0, e);
  return e;
}

inline double clamp_verdict(double v) {
  return v > 0 ? std::min(v, kVerdictMax) : std::max(v, -kVerdictMax);
}

}  // namespace hexflow::verdict_detail

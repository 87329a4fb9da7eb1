// Internal to metrics/: the small 3-vector arithmetic of the Verdict kernels (plain structs, no
// Eigen, so that the compiler keeps the exact operation order Verdict uses) and Verdict's clamp
// of results to +-kVerdictMax. Not installed.
#pragma once
#include <algorithm>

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
inline double clamp_verdict(double v) {
  return v > 0 ? std::min(v, kVerdictMax) : std::max(v, -kVerdictMax);
}

}  // namespace hexflow::verdict_detail

// Verdict-exact quad metrics (see quad_quality.h, docs/METHOD.md §7). Written from the definitions; the
// degenerate conventions follow Verdict's as observed in VTK 9.1 (data/verdict-reference/quad.csv).
#include "metrics/quad_quality.h"
#include "metrics/verdict_detail.h"

#include <algorithm>
#include <cmath>

namespace hexflow {
namespace {
using namespace verdict_detail;

constexpr double kDegenerateRel = 1e-12;

// Verdict's triangle scaled Jacobian and condition (used for a quad with p2 == p3).
void triangle_values(const std::array<Vec3, 4>& p, double& sj, double& cond) {
  const V e1 = sub(p[1], p[0]), e2 = sub(p[2], p[0]), e3 = sub(p[2], p[1]);
  const double l1 = dot(e1, e1), l2 = dot(e2, e2), l3 = dot(e3, e3);
  const V cr = cross(e1, e2);
  const double jac = std::sqrt(dot(cr, cr));
  if (l1 == 0 || l2 == 0 || l3 == 0) {
    sj = 0;
  } else {
    const double lp = std::sqrt(std::max({l1 * l2, l2 * l3, l1 * l3}));
    sj = lp < kVerdictMin ? 0 : jac / lp * (2.0 / std::sqrt(3.0));
  }
  if (jac == 0)
    cond = kVerdictMax;
  else
    cond = (l1 + l2 - dot(e1, e2)) / (jac * std::sqrt(3.0));
  sj = clamp_verdict(sj);
  cond = clamp_verdict(cond);
}

// Everything, with the corner areas measured against `nref` (unit or zero); `ncheck` (unit or
// zero) is the normal the min_corner_jacobian is measured against.
QuadQuality evaluate(std::array<Vec3, 4> p, const V* surface) {
  QuadQuality q;
  const int e = to_unit(p);  // far from unit size: measured scaled (verdict_detail.h)
  V L[4];
  double len2[4];
  for (int i = 0; i < 4; ++i) {
    L[i] = sub(p[(i + 1) & 3], p[i]);
    len2[i] = dot(L[i], L[i]);
  }
  const V a0 = {L[0].x - L[2].x, L[0].y - L[2].y, L[0].z - L[2].z};
  const V a1 = {L[1].x - L[3].x, L[1].y - L[3].y, L[1].z - L[3].z};
  V nc = cross(a0, a1);
  const double ncl = std::sqrt(dot(nc, nc));
  if (ncl != 0) nc = scale(nc, 1.0 / ncl);

  V nref = nc;       // frame of the metric values
  V ncheck = nc;     // frame of the inversion test
  bool flipped = false;
  if (surface) {
    const double sl = std::sqrt(dot(*surface, *surface));
    ncheck = sl > 0 ? scale(*surface, 1.0 / sl) : nc;
    if (ncl == 0) {
      nref = ncheck;
    } else if (dot(nc, ncheck) < 0) {
      nref = scale(nc, -1.0);
      flipped = true;
    }
  }

  double min_sj = kVerdictMax, max_cond = 0, max_oddy = 0, min_area = kVerdictMax * kVerdictMax;
  double min_abs_sj = 1;
  bool zero_edge = false;
  const double max_len2 = std::max({len2[0], len2[1], len2[2], len2[3]});
  for (int k = 0; k < 4; ++k) {
    const int km = (k + 3) & 3;
    const V cn = cross(L[km], L[k]);
    const double area = dot(nref, cn);
    if (len2[k] < kVerdictMin || len2[k] <= kDegenerateRel * kDegenerateRel * max_len2)
      zero_edge = true;
    const double lp = std::sqrt(len2[km]) * std::sqrt(len2[k]);
    if (lp > 0) {
      const double sj = area / lp;
      min_sj = std::min(min_sj, sj);
      min_abs_sj = std::min(min_abs_sj, std::abs(sj));
    }
    max_cond = std::max(max_cond, area < kVerdictMin ? kVerdictMax : (len2[km] + len2[k]) / area);
    // Oddy from the corner's Gram matrix of the edges to both neighbours (unsigned).
    const double g11 = len2[k], g22 = len2[km], g12 = -dot(L[k], L[km]);
    const double g = g11 * g22 - g12 * g12;
    const double oddy =
        g < kVerdictMin ? kVerdictMax : ((g11 - g22) * (g11 - g22) + 4.0 * g12 * g12) / 2.0 / g;
    max_oddy = std::max(max_oddy, oddy);
    min_area = std::min(min_area, dot(ncheck, cn));
  }
  const bool collapsed = p[2][0] == p[3][0] && p[2][1] == p[3][1] && p[2][2] == p[3][2];
  if (collapsed) {
    triangle_values(p, q.scaled_jacobian, q.condition);
    if (flipped) q.scaled_jacobian = -q.scaled_jacobian;
  } else {
    bool tiny_edge = false;  // Verdict's test: an edge length (not squared) below 1e-30
    for (double l2 : len2) tiny_edge = tiny_edge || std::sqrt(l2) < kVerdictMin;
    q.scaled_jacobian = tiny_edge ? 0.0 : clamp_verdict(min_sj);
    // VTK 9.1 divides Verdict's 1e30 by 2 as well (later Verdict versions do not).
    q.condition = clamp_verdict(max_cond / 2.0);
  }
  q.oddy = clamp_verdict(max_oddy);
  q.min_corner_jacobian = e == 0 ? min_area : std::ldexp(min_area, -2 * e);
  q.inverted = min_area <= 0 || flipped;
  q.degenerate = zero_edge || ncl == 0 || min_abs_sj <= kDegenerateRel;
  return q;
}

}  // namespace

QuadQuality quad_quality(const std::array<Vec3, 4>& p) { return evaluate(p, nullptr); }

QuadQuality quad_quality(const std::array<Vec3, 4>& p, const Vec3& surface_normal) {
  const V n = {surface_normal[0], surface_normal[1], surface_normal[2]};
  return evaluate(p, &n);
}

}  // namespace hexflow

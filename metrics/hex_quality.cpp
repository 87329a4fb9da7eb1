// Verdict-exact hex metrics (see hex_quality.h, docs/METHOD.md §7). Written from the definitions; the
// degenerate conventions follow Verdict's as observed in VTK 9.1 (data/verdict-reference/hex.csv).
#include "metrics/hex_quality.h"
#include "metrics/verdict_detail.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hexflow {
namespace {
using namespace verdict_detail;

// Principal axes: sums of the four parallel edges in each reference direction; component k of
// each from the corners' coordinate k, c[0..7].
inline void axis_components(const double (&c)[8], double& a, double& b, double& d) {
  a = (c[1] - c[0]) + (c[2] - c[3]) + (c[5] - c[4]) + (c[6] - c[7]);
  b = (c[3] - c[0]) + (c[2] - c[1]) + (c[7] - c[4]) + (c[6] - c[5]);
  d = (c[4] - c[0]) + (c[5] - c[1]) + (c[6] - c[2]) + (c[7] - c[3]);
}

inline void principal_axes(const std::array<Vec3, 8>& p, V& a, V& b, V& c) {
  double r[3][3];
  for (int k = 0; k < 3; ++k) {
    const double ck[8] = {p[0][k], p[1][k], p[2][k], p[3][k], p[4][k], p[5][k], p[6][k], p[7][k]};
    axis_components(ck, r[0][k], r[1][k], r[2][k]);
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


constexpr double kDegenerateRel = 1e-12;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Running state of one element over its frames. Frames are compared by keys that order them as
// the metric does, without a root per frame; the chosen frame's value is computed at the end
// exactly as Verdict writes it. Flags are doubles (0/1) so that the lane loops vectorise.
#define HEXFLOW_ACC_FIELDS(X)                                                          \
  X(sj_key, kInf) X(sj_det, 0) X(sj_prod, 1) X(min_abs_key, kInf) X(lmin, kInf)       \
  X(lmax, 0) X(cond_key, -1) X(cond_num, 1) X(cond_det, 1) X(bad_corner, 0)            \
  X(oddy_key, -kInf) X(oddy_num, 0) X(oddy_det, 1) X(bad_frame, 0) X(min_det, kInf)

struct Acc {
#define HEXFLOW_DECL(name, init) double name = init;
  HEXFLOW_ACC_FIELDS(HEXFLOW_DECL)
#undef HEXFLOW_DECL
};

// One frame [a b c] (a corner when `corner`, else the centre frame) folded into the state.
// Branch-free, so that the same code serves one element and, in lane loops, blocks of them.
template <bool corner>
inline __attribute__((always_inline)) void fold_frame(
    double ax, double ay, double az, double bx, double by, double bz, double cx, double cy,
    double cz, double& sj_key, double& sj_det, double& sj_prod, double& min_abs_key,
    double& lmin, double& lmax, double& cond_key, double& cond_num, double& cond_det,
    double& bad_corner, double& oddy_key, double& oddy_num, double& oddy_det, double& bad_frame,
    double& min_det) {
  const double bcx = by * cz - bz * cy, bcy = bz * cx - bx * cz, bcz = bx * cy - by * cx;
  const double det = ax * bcx + ay * bcy + az * bcz;
  const double g11 = ax * ax + ay * ay + az * az, g22 = bx * bx + by * by + bz * bz,
               g33 = cx * cx + cy * cy + cz * cz;
  const double g12 = ax * bx + ay * by + az * bz, g13 = ax * cx + ay * cy + az * cz,
               g23 = bx * cx + by * cy + bz * cz;
  const double prod = g11 * g22 * g33;
  const double l_lo = std::min(std::min(g11, g22), g33), l_hi = std::max(std::max(g11, g22), g33);
  lmin = std::min(lmin, l_lo);
  lmax = std::max(lmax, l_hi);
  // Scaled Jacobian det / sqrt(prod), ordered by det |det| / prod.
  const double key = prod > 0 ? det * std::abs(det) / prod : 0.0;
  const bool take = key < sj_key;
  sj_key = take ? key : sj_key;
  sj_det = take ? det : sj_det;
  sj_prod = take ? prod : sj_prod;
  min_abs_key = std::min(min_abs_key, std::abs(key));
  // Oddy (|A^T A|^2 - |A|^4/3) / det^(4/3), ordered by (num / det)^3 / det.
  const double G2 = g11 * g11 + 2 * g12 * g12 + 2 * g13 * g13 + g22 * g22 + 2 * g23 * g23 +
                    g33 * g33;
  const double J2 = g11 + g22 + g33;
  const double onum = G2 - J2 * J2 / 3.0;
  const bool bad = det <= kVerdictMin;
  const double r = onum / det;
  const double okey = bad ? -kInf : r * r * r / det;
  const bool otake = okey > oddy_key;
  oddy_key = otake ? okey : oddy_key;
  oddy_num = otake ? onum : oddy_num;
  oddy_det = otake ? det : oddy_det;
  bad_frame = bad ? 1.0 : bad_frame;
  if (corner) {
    // Condition |A| |adj A| / det, ordered by |A|^2 |adj A|^2 / det^2.
    const double abx = ay * bz - az * by, aby = az * bx - ax * bz, abz = ax * by - ay * bx;
    const double cax = cy * az - cz * ay, cay = cz * ax - cx * az, caz = cx * ay - cy * ax;
    const double adj2 = (abx * abx + aby * aby + abz * abz) + (bcx * bcx + bcy * bcy + bcz * bcz) +
                        (cax * cax + cay * cay + caz * caz);
    const double cprod = J2 * adj2;
    const double ckey = bad ? -kInf : cprod / (det * det);
    const bool ctake = ckey > cond_key;
    cond_key = ctake ? ckey : cond_key;
    cond_num = ctake ? cprod : cond_num;
    cond_det = ctake ? det : cond_det;
    bad_corner = bad ? 1.0 : bad_corner;
    min_det = std::min(min_det, det);
  }
}

// The chosen frames' values, as Verdict writes them.
inline double scaled_jacobian_of(const Acc& s) {
  return s.lmin <= kVerdictMin ? kVerdictMax : clamp_verdict(s.sj_det / std::sqrt(s.sj_prod));
}
inline double condition_of(const Acc& s) {
  return s.bad_corner != 0 ? kVerdictMax / 3.0
                           : clamp_verdict(std::sqrt(s.cond_num) / s.cond_det / 3.0);
}
// Verdict's maximum starts at 0.
inline double oddy_of(const Acc& s) {
  return s.bad_frame != 0
             ? kVerdictMax
             : clamp_verdict(std::max(0.0, s.oddy_num / std::pow(s.oddy_det, 4.0 / 3.0)));
}

// `e`: the element was measured scaled by 2^e (unit_exponent).
inline void finish(const Acc& s, int e, HexQuality& q) {
  const bool zero_length = s.lmin <= kVerdictMin;
  q.scaled_jacobian = scaled_jacobian_of(s);
  q.condition = condition_of(s);
  q.oddy = oddy_of(s);
  q.min_corner_jacobian = e == 0 ? s.min_det : std::ldexp(s.min_det, -3 * e);
  q.inverted = s.min_det <= 0;
  q.degenerate = zero_length || s.lmin <= kDegenerateRel * kDegenerateRel * s.lmax ||
                 s.min_abs_key <= kDegenerateRel * kDegenerateRel;
}

#define HEXFLOW_ACC_ARGS(a) a.sj_key, a.sj_det, a.sj_prod, a.min_abs_key, a.lmin, a.lmax, \
  a.cond_key, a.cond_num, a.cond_det, a.bad_corner, a.oddy_key, a.oddy_num, a.oddy_det,  \
  a.bad_frame, a.min_det

// The frames of one element; `e` as to_unit (the element far from unit size is measured scaled).
inline __attribute__((always_inline)) Acc scalar_frames(std::array<Vec3, 8> p, int& e) {
  e = to_unit(p);
  Acc s;
  for (int f = 0; f < 8; ++f) {
    const Vec3& o = p[f];
    const Vec3 &A = p[kHexCornerNeighbors[f][0]], &B = p[kHexCornerNeighbors[f][1]],
               &C = p[kHexCornerNeighbors[f][2]];
    fold_frame<true>(A[0] - o[0], A[1] - o[1], A[2] - o[2], B[0] - o[0], B[1] - o[1],
                     B[2] - o[2], C[0] - o[0], C[1] - o[1], C[2] - o[2], HEXFLOW_ACC_ARGS(s));
  }
  V a, b, c;
  principal_axes(p, a, b, c);
  fold_frame<false>(a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z, HEXFLOW_ACC_ARGS(s));
  return s;
}

// Blocks of kLanes hexes in structure-of-arrays form: every step is a loop over the lanes,
// which the compiler vectorises (AVX2 or AVX-512 clones chosen at run time, SSE2 otherwise).
constexpr int kLanes = 8;
struct Block {
  double x[8][kLanes], y[8][kLanes], z[8][kLanes];
};

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define HEXFLOW_CLONES __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
#else
#define HEXFLOW_CLONES
#endif

HEXFLOW_CLONES __attribute__((noinline)) void block_frames(const Block& b, Acc* out) {
  struct {
#define HEXFLOW_DECL(name, init) alignas(64) double name[kLanes];
    HEXFLOW_ACC_FIELDS(HEXFLOW_DECL)
#undef HEXFLOW_DECL
  } s;
  for (int l = 0; l < kLanes; ++l) {
#define HEXFLOW_INIT(name, init) s.name[l] = init;
    HEXFLOW_ACC_FIELDS(HEXFLOW_INIT)
#undef HEXFLOW_INIT
  }
#define HEXFLOW_LANE_ARGS s.sj_key[l], s.sj_det[l], s.sj_prod[l], s.min_abs_key[l], s.lmin[l], \
  s.lmax[l], s.cond_key[l], s.cond_num[l], s.cond_det[l], s.bad_corner[l], s.oddy_key[l],     \
  s.oddy_num[l], s.oddy_det[l], s.bad_frame[l], s.min_det[l]
  for (int f = 0; f < 8; ++f) {
    const int i0 = kHexCornerNeighbors[f][0], i1 = kHexCornerNeighbors[f][1],
              i2 = kHexCornerNeighbors[f][2];
    for (int l = 0; l < kLanes; ++l)
      fold_frame<true>(b.x[i0][l] - b.x[f][l], b.y[i0][l] - b.y[f][l], b.z[i0][l] - b.z[f][l],
                       b.x[i1][l] - b.x[f][l], b.y[i1][l] - b.y[f][l], b.z[i1][l] - b.z[f][l],
                       b.x[i2][l] - b.x[f][l], b.y[i2][l] - b.y[f][l], b.z[i2][l] - b.z[f][l],
                       HEXFLOW_LANE_ARGS);
  }
  for (int l = 0; l < kLanes; ++l) {
    double r[3][3];
    const double px[8] = {b.x[0][l], b.x[1][l], b.x[2][l], b.x[3][l],
                          b.x[4][l], b.x[5][l], b.x[6][l], b.x[7][l]};
    const double py[8] = {b.y[0][l], b.y[1][l], b.y[2][l], b.y[3][l],
                          b.y[4][l], b.y[5][l], b.y[6][l], b.y[7][l]};
    const double pz[8] = {b.z[0][l], b.z[1][l], b.z[2][l], b.z[3][l],
                          b.z[4][l], b.z[5][l], b.z[6][l], b.z[7][l]};
    axis_components(px, r[0][0], r[1][0], r[2][0]);
    axis_components(py, r[0][1], r[1][1], r[2][1]);
    axis_components(pz, r[0][2], r[1][2], r[2][2]);
    fold_frame<false>(r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1],
                      r[2][2], HEXFLOW_LANE_ARGS);
  }
#undef HEXFLOW_LANE_ARGS
  for (int l = 0; l < kLanes; ++l) {
#define HEXFLOW_COPY(name, init) out[l].name = s.name[l];
    HEXFLOW_ACC_FIELDS(HEXFLOW_COPY)
#undef HEXFLOW_COPY
  }
}

// Scales the lanes of `b` whose hex is far from unit size; e[l] as unit_exponent (the same
// extent and exponent as to_unit). The extents
// are one vectorised pass; lanes are rescaled only when some hex needs it.
inline void block_to_unit(Block& b, int (&e)[kLanes]) {
  double extent[kLanes];
  for (int l = 0; l < kLanes; ++l) extent[l] = 0;
  for (int k = 1; k < 8; ++k)
    for (int l = 0; l < kLanes; ++l) {
      const double dx = std::abs(b.x[k][l] - b.x[0][l]), dy = std::abs(b.y[k][l] - b.y[0][l]),
                   dz = std::abs(b.z[k][l] - b.z[0][l]);
      extent[l] = std::max(extent[l], std::max(dx, std::max(dy, dz)));
    }
  bool any = false;
  for (int l = 0; l < kLanes; ++l) any |= !(extent[l] >= kUnitLo && extent[l] <= kUnitHi);
  for (int l = 0; l < kLanes; ++l) e[l] = 0;
  if (!any) return;
  for (int l = 0; l < kLanes; ++l) {
    e[l] = unit_exponent(extent[l]);
    if (e[l] == 0) continue;
    const double s = std::ldexp(1.0, e[l]);
    for (int k = 0; k < 8; ++k) {
      b.x[k][l] *= s;
      b.y[k][l] *= s;
      b.z[k][l] *= s;
    }
  }
}

// Evaluates hexes get(i) -> Hex for i in [0, n) with point(vertex) -> const Vec3&.
template <class GetHex, class GetPoint>
void evaluate_many(std::size_t n, GetHex get_hex, GetPoint point, HexQuality* out) {
  Block b;
  Acc acc[kLanes];
  for (std::size_t start = 0; start < n; start += kLanes) {
    const int m = static_cast<int>(std::min<std::size_t>(kLanes, n - start));
    for (int l = 0; l < kLanes; ++l) {
      const auto& H = get_hex(start + std::min(l, m - 1));  // pad with the last hex
      for (int k = 0; k < 8; ++k) {
        const Vec3& v = point(H[k]);
        b.x[k][l] = v[0];
        b.y[k][l] = v[1];
        b.z[k][l] = v[2];
      }
    }
    int e[kLanes];
    block_to_unit(b, e);
    block_frames(b, acc);
    for (int l = 0; l < m; ++l) finish(acc[l], e[l], out[start + l]);
  }
}

}  // namespace

HexQuality hex_quality(const std::array<Vec3, 8>& p) {
  HexQuality q;
  int e = 0;
  finish(scalar_frames(p, e), e, q);
  return q;
}

void hex_quality_range(const Vec3* points, const Hex* hexes, std::size_t n, HexQuality* out) {
  evaluate_many(
      n, [&](std::size_t i) -> const Hex& { return hexes[i]; },
      [&](int v) -> const Vec3& { return points[v]; }, out);
}

void hex_quality_range(const Vec3* points, const std::int64_t* hexes, std::size_t n,
                       HexQuality* out) {
  evaluate_many(
      n, [&](std::size_t i) { return hexes + 8 * i; },
      [&](std::int64_t v) -> const Vec3& { return points[v]; }, out);
}

void hex_quality_range(const HexMesh& mesh, std::size_t begin, std::size_t end, HexQuality* out) {
  hex_quality_range(mesh.points().data(), mesh.hexes().data() + begin, end - begin, out);
}

void hex_quality_of(const HexMesh& mesh, const int* ids, std::size_t n, int moved_vertex,
                    const Vec3& moved_to, HexQuality* out) {
  const auto& hexes = mesh.hexes();
  const auto& pts = mesh.points();
  evaluate_many(
      n, [&](std::size_t i) -> const Hex& { return hexes[ids[i]]; },
      [&](int v) -> const Vec3& { return v == moved_vertex ? moved_to : pts[v]; }, out);
}

// The single-metric forms inline the same frame code; the compiler drops what they do not use.
double hex_scaled_jacobian(const std::array<Vec3, 8>& p) {
  int e = 0;
  return scaled_jacobian_of(scalar_frames(p, e));
}

double hex_condition(const std::array<Vec3, 8>& p) {
  int e = 0;
  return condition_of(scalar_frames(p, e));
}

double hex_oddy(const std::array<Vec3, 8>& p) {
  int e = 0;
  return oddy_of(scalar_frames(p, e));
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

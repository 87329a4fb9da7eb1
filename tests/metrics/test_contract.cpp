// Contract every metric passes (after Mesquite's QualityMetricTester): its value on the ideal
// element, invariance under translation, rotation and uniform scaling, a mirrored element is
// inverted, degenerate elements are flagged. Six metric/element pairs: scaled Jacobian, condition
// and Oddy, each for hexes and for quads.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <string>

#include "metrics/hex_quality.h"
#include "metrics/quad_quality.h"

using namespace hexflow;

namespace {

using HexPts = std::array<Vec3, 8>;
using QuadPts = std::array<Vec3, 4>;

HexPts unit_cube() {
  return {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0),
          Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(1, 1, 1), Vec3(0, 1, 1)};
}
QuadPts unit_square() { return {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)}; }

// A valid but clearly distorted hex and quad (every metric away from its ideal value).
HexPts distorted_hex() {
  HexPts p = unit_cube();
  p[1] += Vec3(0.3, 0.1, -0.05);
  p[2] += Vec3(0.2, 0.4, 0.1);
  p[6] += Vec3(-0.1, 0.2, 0.35);
  p[7] += Vec3(0.15, -0.2, 0.1);
  return p;
}
QuadPts distorted_quad() {
  return {Vec3(0, 0, 0), Vec3(2, 0, 0.05), Vec3(1.5, 1, -0.1), Vec3(0.3, 0.9, 0.02)};
}

template <class P>
P transformed(const P& p, const Eigen::Matrix3d& R, double s, const Vec3& t) {
  P q;
  for (std::size_t k = 0; k < p.size(); ++k) q[k] = s * (R * p[k]) + t;
  return q;
}

struct HexMetric {
  std::string name;
  std::function<double(const HexQuality&)> value;
  std::function<double(const HexPts&)> cheap;
  double ideal;
};
struct QuadMetric {
  std::string name;
  std::function<double(const QuadQuality&)> value;
  double ideal;
};

const HexMetric kHexMetrics[] = {
    {"scaled_jacobian", [](const HexQuality& q) { return q.scaled_jacobian; },
     [](const HexPts& p) { return hex_scaled_jacobian(p); }, 1.0},
    {"condition", [](const HexQuality& q) { return q.condition; },
     [](const HexPts& p) { return hex_condition(p); }, 1.0},
    {"oddy", [](const HexQuality& q) { return q.oddy; },
     [](const HexPts& p) { return hex_oddy(p); }, 0.0}};
const QuadMetric kQuadMetrics[] = {
    {"scaled_jacobian", [](const QuadQuality& q) { return q.scaled_jacobian; }, 1.0},
    {"condition", [](const QuadQuality& q) { return q.condition; }, 1.0},
    {"oddy", [](const QuadQuality& q) { return q.oddy; }, 0.0}};

std::vector<Eigen::Matrix3d> rotations() {
  using Eigen::AngleAxisd;
  return {Eigen::Matrix3d::Identity(),
          AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix(),
          AngleAxisd(2.9, Vec3(-1, 0.5, 0.2).normalized()).toRotationMatrix(),
          AngleAxisd(M_PI / 2, Vec3::UnitZ()).toRotationMatrix()};
}
const double kScales[] = {1e-3, 0.37, 1.0, 42.0, 1e3};
const Vec3 kShifts[] = {Vec3(0, 0, 0), Vec3(1e3, -2e3, 5e2), Vec3(-0.3, 0.7, 11)};

}  // namespace

TEST_CASE("every hex metric has its ideal value (SJ 1, condition 1, Oddy 0) on the unit cube within 1e-14",
          "[contract][hex]") {
  const HexPts p = unit_cube();
  const HexQuality q = hex_quality(p);
  for (const auto& m : kHexMetrics) {
    INFO(m.name);
    CHECK(std::abs(m.value(q) - m.ideal) <= 1e-14);
    CHECK(std::abs(m.cheap(p) - m.ideal) <= 1e-14);
  }
  CHECK_FALSE(q.inverted);
  CHECK_FALSE(q.degenerate);
  CHECK(q.min_corner_jacobian == Approx(1.0).epsilon(1e-14));
  CHECK(hex_min_corner_jacobian(p) == Approx(1.0).epsilon(1e-14));
}

TEST_CASE("every quad metric has its ideal value (SJ 1, condition 1, Oddy 0) on the unit square within 1e-14",
          "[contract][quad]") {
  const QuadQuality q = quad_quality(unit_square());
  const QuadQuality qs = quad_quality(unit_square(), Vec3(0, 0, 1));
  for (const auto& m : kQuadMetrics) {
    INFO(m.name);
    CHECK(std::abs(m.value(q) - m.ideal) <= 1e-14);
    CHECK(std::abs(m.value(qs) - m.ideal) <= 1e-14);
  }
  CHECK_FALSE(q.inverted);
  CHECK_FALSE(q.degenerate);
  CHECK_FALSE(qs.inverted);
}

TEST_CASE("hex metrics change by < 1e-9 relative under translation, rotation and scaling 1e-3..1e3",
          "[contract][hex]") {
  const HexPts p = distorted_hex();
  const HexQuality q0 = hex_quality(p);
  // The distorted hex really is away from the ideal element.
  CHECK(q0.scaled_jacobian < 0.95);
  CHECK(q0.condition > 1.05);
  CHECK(q0.oddy > 0.05);
  for (const auto& R : rotations())
    for (double s : kScales)
      for (const Vec3& t : kShifts) {
        const HexPts pt = transformed(p, R, s, t);
        const HexQuality q = hex_quality(pt);
        for (const auto& m : kHexMetrics) {
          INFO(m.name << " scale " << s);
          CHECK(std::abs(m.value(q) - m.value(q0)) <= 1e-9 * std::abs(m.value(q0)));
          CHECK(std::abs(m.cheap(pt) - m.value(q0)) <= 1e-9 * std::abs(m.value(q0)));
        }
        CHECK_FALSE(q.inverted);
        CHECK_FALSE(q.degenerate);
        // The corner Jacobian is a volume: it scales with s^3.
        CHECK(q.min_corner_jacobian == Approx(q0.min_corner_jacobian * s * s * s).epsilon(1e-9));
      }
}

TEST_CASE("quad metrics change by < 1e-9 relative under translation, rotation and scaling 1e-3..1e3",
          "[contract][quad]") {
  const QuadPts p = distorted_quad();
  const QuadQuality q0 = quad_quality(p);
  CHECK(q0.scaled_jacobian < 0.95);
  CHECK(q0.condition > 1.05);
  CHECK(q0.oddy > 0.05);
  for (const auto& R : rotations())
    for (double s : kScales)
      for (const Vec3& t : kShifts) {
        const QuadPts pt = transformed(p, R, s, t);
        const QuadQuality q = quad_quality(pt);
        // The surface normal rotates with the element.
        const QuadQuality qs = quad_quality(pt, R * Vec3(0, 0, 1));
        for (const auto& m : kQuadMetrics) {
          INFO(m.name << " scale " << s);
          CHECK(std::abs(m.value(q) - m.value(q0)) <= 1e-9 * std::abs(m.value(q0)));
          CHECK(std::abs(m.value(qs) - m.value(q0)) <= 1e-9 * std::abs(m.value(q0)));
        }
        CHECK_FALSE(q.inverted);
        CHECK_FALSE(qs.inverted);
        CHECK_FALSE(q.degenerate);
      }
}

TEST_CASE("a mirrored hex is inverted: SJ = -(SJ of the original), condition 1e30/3, Oddy 1e30",
          "[contract][hex]") {
  for (const HexPts& p : {unit_cube(), distorted_hex()}) {
    HexPts m = p;
    for (auto& x : m) x[0] = -x[0];
    const HexQuality q = hex_quality(m);
    CHECK(q.inverted);
    CHECK_FALSE(q.degenerate);
    CHECK(q.min_corner_jacobian < 0);
    CHECK(hex_min_corner_jacobian(m) < 0);
    // Every frame of the mirror image has the opposite determinant.
    CHECK(q.scaled_jacobian < 0);
    CHECK(q.condition == kVerdictMax / 3.0);  // Verdict's convention for a corner det <= 0
    CHECK(q.oddy == kVerdictMax);
  }
}

TEST_CASE("a mirrored quad is inverted against the surface normal, which Verdict's centre normal cannot see",
          "[contract][quad]") {
  for (const QuadPts& p : {unit_square(), distorted_quad()}) {
    QuadPts m = p;
    for (auto& x : m) x[0] = -x[0];
    const QuadQuality verdict = quad_quality(m);
    const QuadQuality orig = quad_quality(p);
    // Verdict: the centre normal flips with the quad, so the values are those of the original.
    CHECK(verdict.scaled_jacobian == Approx(orig.scaled_jacobian).epsilon(1e-12));
    CHECK_FALSE(verdict.inverted);
    // Against the surface (+z, the original's side) the mirrored quad is inverted.
    const QuadQuality s = quad_quality(m, Vec3(0, 0, 1));
    CHECK(s.inverted);
    CHECK(s.scaled_jacobian < 0);
    // Its corner areas all change sign: the worst corner is now minus the best original one.
    CHECK(s.scaled_jacobian <= -orig.scaled_jacobian + 1e-12);
    CHECK(s.condition == kVerdictMax / 2.0);  // VTK 9.1's value for a corner area <= 0
    CHECK(s.min_corner_jacobian < 0);
    CHECK(s.oddy == Approx(orig.oddy).epsilon(1e-12));  // Oddy is unsigned
  }
}

TEST_CASE("degenerate hexes (collapsed edge, flat, collapsed face) are flagged degenerate, never good",
          "[contract][hex]") {
  std::vector<std::pair<std::string, HexPts>> cases;
  HexPts collapsed_edge = unit_cube();
  collapsed_edge[1] = collapsed_edge[0];
  cases.push_back({"collapsed edge", collapsed_edge});
  HexPts flat = unit_cube();
  for (int k = 4; k < 8; ++k) flat[k][2] = 0;  // top face on the bottom face
  cases.push_back({"flat", flat});
  HexPts wedge = unit_cube();
  wedge[5] = wedge[4];
  wedge[6] = wedge[7];  // top face collapsed to an edge
  cases.push_back({"collapsed face", wedge});
  for (double s : kScales)
    for (auto& [name, p] : cases) {
      const HexPts ps = transformed(p, rotations()[1], s, Vec3(3, 4, 5));
      const HexQuality q = hex_quality(ps);
      INFO(name << " scale " << s);
      CHECK(q.degenerate);
      // Whatever Verdict's number (1e30 for a zero-length edge), it is not a good condition /
      // Oddy, and a scaled Jacobian of 1e30 is only Verdict's marker.
      CHECK((q.scaled_jacobian <= 1e-12 || q.scaled_jacobian == kVerdictMax));
      CHECK(q.condition >= kVerdictMax / 3.0);
      CHECK(q.oddy >= 1e29);
    }
  // Verdict's quirk, reported as is: a zero-length edge gives scaled Jacobian 1e30.
  CHECK(hex_quality(collapsed_edge).scaled_jacobian == kVerdictMax);
  CHECK(hex_scaled_jacobian(collapsed_edge) == kVerdictMax);
}

TEST_CASE("degenerate quads (collapsed edge, collinear corner, all points on a line) are flagged degenerate",
          "[contract][quad]") {
  std::vector<std::pair<std::string, QuadPts>> cases;
  QuadPts collapsed = unit_square();
  collapsed[3] = collapsed[2];  // Verdict treats it as a triangle
  cases.push_back({"collapsed edge 2-3", collapsed});
  QuadPts collapsed01 = unit_square();
  collapsed01[1] = collapsed01[0];
  cases.push_back({"collapsed edge 0-1", collapsed01});
  QuadPts line = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0), Vec3(3, 0, 0)};
  cases.push_back({"on a line", line});
  QuadPts straight = unit_square();
  straight[1] = Vec3(0.5, 0.5, 0);  // corner 1 on the diagonal 0-2: angle of 180 degrees
  cases.push_back({"straight corner", straight});
  for (double s : kScales)
    for (auto& [name, p] : cases) {
      const QuadPts ps = transformed(p, rotations()[2], s, Vec3(-3, 4, 1));
      INFO(name << " scale " << s);
      CHECK(quad_quality(ps).degenerate);
      CHECK(quad_quality(ps, rotations()[2] * Vec3(0, 0, 1)).degenerate);
    }
}

TEST_CASE("hex and quad metrics at 1e-200 and 1e200 scale equal the unit-scale element's within 1e-13, not inverted or degenerate",
          "[contract][scale]") {
  const HexPts p = distorted_hex();
  const HexQuality q0 = hex_quality(p);
  const QuadPts pq = distorted_quad();
  const QuadQuality r0 = quad_quality(pq);
  for (double s : {1e-200, 1e-100, 1e-12, 1e12, 1e100, 1e200}) {
    const HexPts pt = transformed(p, Eigen::Matrix3d::Identity(), s, Vec3(s, -2 * s, 0.5 * s));
    const HexQuality q = hex_quality(pt);
    for (const auto& m : kHexMetrics) {
      INFO(m.name << " scale " << s);
      CHECK(std::abs(m.value(q) - m.value(q0)) <= 1e-13 * std::abs(m.value(q0)));
      CHECK(std::abs(m.cheap(pt) - m.value(q0)) <= 1e-13 * std::abs(m.value(q0)));
    }
    CHECK_FALSE(q.inverted);
    CHECK_FALSE(q.degenerate);
    const QuadPts qt = transformed(pq, Eigen::Matrix3d::Identity(), s, Vec3(0, s, 0));
    const QuadQuality r = quad_quality(qt);
    const QuadQuality rs = quad_quality(qt, Vec3(0, 0, 1));
    for (const auto& m : kQuadMetrics) {
      INFO(m.name << " scale " << s);
      CHECK(std::abs(m.value(r) - m.value(r0)) <= 1e-13 * std::abs(m.value(r0)));
      CHECK(std::abs(m.value(rs) - m.value(r0)) <= 1e-13 * std::abs(m.value(r0)));
    }
    CHECK_FALSE(r.inverted);
    CHECK_FALSE(r.degenerate);
  }
  // The mirrored element stays inverted at any scale.
  HexPts mirrored = p;
  for (Vec3& x : mirrored) x = Vec3(-1e-200 * x[0], 1e-200 * x[1], 1e-200 * x[2]);
  const HexQuality qm = hex_quality(mirrored);
  CHECK(qm.inverted);
  CHECK(qm.scaled_jacobian < 0);
}

TEST_CASE("Verdict's 1e-30 thresholds hold as given up to extent 2^-16: a flat hex of extent 2^-15 has condition 1e30/3, a cube of 1e-11 condition 1",
          "[contract][scale]") {
  // Inside [2^-16, 2^16] an element is measured as given, so values stay VTK's bit for bit;
  // below, it is measured at unit size (a perfect cube of 1e-11 has corner determinants 1e-33).
  HexPts flat = unit_cube();
  for (Vec3& x : flat) x = Vec3(0x1p-15 * x[0], 0x1p-15 * x[1], 1e-22 * x[2]);
  const HexQuality qf = hex_quality(flat);
  CHECK(qf.condition == kVerdictMax / 3);
  CHECK(qf.degenerate);
  HexPts t = unit_cube();
  for (Vec3& x : t) x *= 1e-11;
  const HexQuality qt = hex_quality(t);
  CHECK(std::abs(qt.condition - 1.0) < 1e-13);
  CHECK(std::abs(qt.scaled_jacobian - 1.0) < 1e-13);
  CHECK_FALSE(qt.degenerate);
}

// Mesh-level quality: the summary row, quads judged against the surface orientation, and the
// worst quality around a vertex (what smart acceptance calls).
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>

#include <omp.h>

#include "mesh/generators.h"
#include "mesh/io/mesh_io.h"
#include "metrics/local_quality.h"
#include "metrics/mesh_quality.h"

using namespace hexflow;

namespace {

// Planar 4x4 grid of unit quads in z = 0, counter-clockwise seen from +z.
QuadMesh planar_grid(int n) {
  std::vector<Vec3> pts;
  std::vector<Quad> quads;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) pts.emplace_back(i, j, 0);
  auto id = [n](int i, int j) { return i + (n + 1) * j; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) quads.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  return QuadMesh(pts, quads);
}

std::size_t count_inverted(const std::vector<QuadQuality>& q) {
  std::size_t c = 0;
  for (const auto& x : q) c += x.inverted;
  return c;
}

}  // namespace

TEST_CASE("a perfect 3x3x3 grid summarises to SJ 1, condition 1, Oddy 0 everywhere, all acceptable",
          "[summary]") {
  const HexMesh mesh = make_grid(3, 3, 3, Vec3(0, 0, 0), Vec3(3, 3, 3));
  const QualitySummary s = summarize(hex_mesh_quality(mesh));
  CHECK(s.elements == 27);
  CHECK(s.inverted == 0);
  CHECK(s.degenerate == 0);
  for (const MetricStats* m : {&s.scaled_jacobian, &s.condition}) {
    CHECK(std::abs(m->best - 1) < 1e-14);
    CHECK(std::abs(m->average - 1) < 1e-14);
    CHECK(std::abs(m->worst - 1) < 1e-14);
  }
  CHECK(std::abs(s.oddy.worst) < 1e-14);
  CHECK(s.scaled_jacobian.acceptable == 1.0);
  CHECK(s.condition.acceptable == 1.0);
  CHECK(s.oddy.acceptable == 1.0);
  // Scaled Jacobian 1 falls into the last of the 20 bins over [-1, 1].
  REQUIRE(s.scaled_jacobian.histogram.size() == 20);
  CHECK(s.scaled_jacobian.histogram.back() == 27);
  CHECK(s.elements == 27);
  CHECK(s.condition.best == Approx(1.0));
}

TEST_CASE("moving the centre vertex of a 2x2x2 grid past a corner inverts exactly the hexes whose corner determinant turns negative",
          "[summary]") {
  HexMesh mesh = make_grid(2, 2, 2, Vec3(0, 0, 0), Vec3(2, 2, 2));
  const int centre = 1 + 3 * (1 + 3 * 1);
  mesh.points()[centre] = Vec3(1.9, 1.9, 1.9);  // beyond the far hex's diagonal
  std::size_t expected = 0;
  for (int h = 0; h < 8; ++h) expected += hex_min_corner_jacobian(hex_points(mesh, h)) <= 0;
  REQUIRE(expected > 0);
  REQUIRE(expected < 8);
  const auto q = hex_mesh_quality(mesh);
  const QualitySummary s = summarize(q);
  CHECK(s.inverted == expected);
  CHECK(s.scaled_jacobian.worst < 0);
  CHECK(s.condition.worst == kVerdictMax / 3.0);
  // worst_valid: the worst over the hexes that are not inverted, all finite.
  CHECK(s.condition.worst_valid < 1e3);
  CHECK(s.scaled_jacobian.worst_valid > 0);
  CHECK(s.scaled_jacobian.acceptable <= 1.0 - static_cast<double>(expected) / 8.0);
}

TEST_CASE("a degenerate hex is counted, left out of the average, and makes the worst SJ <= 0 despite Verdict's 1e30",
          "[summary]") {
  HexMesh mesh = make_grid(2, 1, 1, Vec3(0, 0, 0), Vec3(2, 1, 1));
  // Collapse the edge 0-1 of hex 0 (vertices 0 and 1 at the same place).
  mesh.points()[1] = mesh.points()[0];
  const auto q = hex_mesh_quality(mesh);
  REQUIRE(q[0].degenerate);
  CHECK(q[0].scaled_jacobian == kVerdictMax);  // Verdict's value, reported as is per element
  const QualitySummary s = summarize(q);
  CHECK(s.degenerate == 1);
  CHECK(s.scaled_jacobian.worst <= 0);
  // The average is the other hex's value alone.
  CHECK(s.scaled_jacobian.average == Approx(q[1].scaled_jacobian).epsilon(1e-14));
  CHECK(s.scaled_jacobian.best == Approx(q[1].scaled_jacobian).epsilon(1e-14));
  CHECK(s.scaled_jacobian.acceptable <= 0.5);
}

TEST_CASE("a convex quad folded over a planar mesh is inverted against the plane though Verdict's value calls it ideal",
          "[quad][surface]") {
  // q0 the unit square; q1 shares edge 1-2 and lies folded back over q0 (clockwise from +z).
  const std::vector<Vec3> pts = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0),
                                 Vec3(0.5, 0, 0), Vec3(0.5, 1, 0)};
  const QuadMesh mesh(pts, {{0, 1, 2, 3}, {1, 4, 5, 2}});
  std::array<Vec3, 4> p1 = {pts[1], pts[4], pts[5], pts[2]};
  CHECK_FALSE(quad_quality(p1).inverted);  // Verdict: its own centre normal
  CHECK(quad_quality(p1).scaled_jacobian == Approx(1.0));
  const auto q = quad_mesh_quality(mesh);
  CHECK_FALSE(q[0].inverted);
  CHECK(q[1].inverted);
  CHECK(q[1].scaled_jacobian == Approx(-1.0));
  const auto n = quad_reference_normals(mesh);
  CHECK(n[0].isApprox(Vec3(0, 0, 1)));
}

TEST_CASE("the plane normal follows the mesh orientation: a clockwise planar grid with one quad flipped has that one inverted",
          "[quad][surface]") {
  QuadMesh mesh = planar_grid(4);
  std::vector<Quad> quads = mesh.quads();
  for (Quad& q : quads) std::swap(q[1], q[3]);  // whole mesh clockwise from +z (normal -z)
  std::swap(quads[5][1], quads[5][3]);          // quad 5 back to counter-clockwise: folded
  mesh.set_quads(quads);
  const auto q = quad_mesh_quality(mesh);
  CHECK(count_inverted(q) == 1);
  CHECK(q[5].inverted);
  CHECK(quad_reference_normals(mesh)[0].isApprox(Vec3(0, 0, -1)));
}

TEST_CASE("on a cube-sphere one reversed quad is the only inverted one, and an inward-oriented sphere has none",
          "[quad][surface]") {
  QuadMesh sphere = make_cube_sphere(8, 2.0);
  CHECK(count_inverted(quad_mesh_quality(sphere)) == 0);
  std::vector<Quad> quads = sphere.quads();
  std::swap(quads[100][1], quads[100][3]);
  QuadMesh one = sphere;
  one.set_quads(quads);
  const auto q = quad_mesh_quality(one);
  CHECK(count_inverted(q) == 1);
  CHECK(q[100].inverted);
  // Verdict alone sees nothing.
  std::array<Vec3, 4> p;
  for (int k = 0; k < 4; ++k) p[k] = one.point(quads[100][k]);
  CHECK_FALSE(quad_quality(p).inverted);
  // All quads reversed: a consistent (inward) orientation, nothing folded.
  for (Quad& x : quads) std::swap(x[1], x[3]);
  std::swap(quads[100][1], quads[100][3]);  // undo the double flip of quad 100
  QuadMesh inward = sphere;
  inward.set_quads(quads);
  CHECK(count_inverted(quad_mesh_quality(inward)) == 0);
}

TEST_CASE("Mesquite's inverted-hole-1 (z = 0): the quads inverted against the plane are exactly those with a corner area <= 0 seen from +z",
          "[quad][surface][data]") {
  const QuadMesh mesh = read_quad_mesh(std::string(HEXFLOW_DATA_DIR) + "/inverted-hole-1.vtk");
  const auto q = quad_mesh_quality(mesh);
  std::size_t direct = 0, verdict = 0, mismatch = 0;
  for (std::size_t i = 0; i < mesh.num_quads(); ++i) {
    std::array<Vec3, 4> p;
    for (int k = 0; k < 4; ++k) p[k] = mesh.point(mesh.quad(i)[k]);
    bool folded = false;
    for (int k = 0; k < 4; ++k) {
      const Vec3 a = p[k] - p[(k + 3) % 4], b = p[(k + 1) % 4] - p[k];
      folded |= a.cross(b).z() <= 0;
    }
    direct += folded;
    verdict += quad_quality(p).inverted;
    mismatch += folded != q[i].inverted;
  }
  CHECK(mismatch == 0);
  CHECK(direct == 28);
  CHECK(verdict == 4);  // Verdict's centre normal misses 24 of the 28 folded quads
}

TEST_CASE("hex_vertex_quality equals the worst of hex_quality over the ring, with and without moving the vertex, and leaves the mesh alone",
          "[local]") {
  HexMesh mesh = make_grid(3, 3, 3, Vec3(0, 0, 0), Vec3(3, 3, 3));
  perturb_interior(mesh, 0.2, 7);
  const int v = 1 + 4 * (2 + 4 * 1);  // interior vertex (1,2,1)
  const std::vector<Vec3> before = mesh.points();
  for (const Vec3& x : {mesh.point(v), Vec3(mesh.point(v) + Vec3(0.3, -0.2, 0.1)),
                        Vec3(mesh.point(v) + Vec3(1.5, 1.5, 1.5))}) {
    HexMesh moved = mesh;
    moved.points()[v] = x;
    double sj = 1, cond = 1;
    int inv = 0;
    for (int h : mesh.topology().vertex_hexes.row(v)) {
      const HexQuality q = hex_quality(hex_points(moved, h));
      sj = std::min(sj, q.scaled_jacobian);
      cond = std::max(cond, q.condition);
      inv += q.inverted;
    }
    const LocalQuality lq = hex_vertex_quality(mesh, v, x);
    CHECK(lq.worst_scaled_jacobian == sj);
    CHECK(lq.worst_condition == cond);
    CHECK(lq.inverted == inv);
    const LocalQuality lm = hex_vertex_quality(moved, v);
    CHECK(lm.worst_scaled_jacobian == sj);
    CHECK(lm.inverted == inv);
  }
  CHECK(mesh.points() == before);
  // The last move (1.5 spacings) inverts some of the eight hexes.
  CHECK(hex_vertex_quality(mesh, v, mesh.point(v) + Vec3(1.5, 1.5, 1.5)).inverted > 0);
}

TEST_CASE("quad_vertex_quality judges the ring against the given normals: pushing a vertex across its ring inverts quads",
          "[local][quad]") {
  const QuadMesh mesh = planar_grid(4);
  const std::vector<Vec3> normals(mesh.num_quads(), Vec3(0, 0, 1));
  const int v = 1 + 5 * 1;  // interior vertex (1,1)
  const LocalQuality here = quad_vertex_quality(mesh, v, mesh.point(v), normals);
  CHECK(here.worst_scaled_jacobian == Approx(1.0));
  CHECK(here.worst_condition == Approx(1.0));
  CHECK(here.inverted == 0);
  const LocalQuality far = quad_vertex_quality(mesh, v, Vec3(2.5, 2.5, 0), normals);
  CHECK(far.inverted > 0);
  CHECK(far.worst_scaled_jacobian < 0);
}

TEST_CASE("the summary of 75,000 hexes is identical on 1 and 2 threads and its averages match a plain loop to 1e-12",
          "[summary][threads]") {
  HexMesh mesh = make_grid(50, 50, 30, Vec3(0, 0, 0), Vec3(5, 5, 3));
  perturb_interior(mesh, 0.45, 3);  // some inverted hexes
  const auto q = hex_mesh_quality(mesh);
  omp_set_num_threads(1);
  const QualitySummary a = summarize(q);
  omp_set_num_threads(2);
  const QualitySummary b = summarize(q);
  CHECK(a.elements == b.elements);
  CHECK(a.inverted == b.inverted);
  CHECK(a.degenerate == b.degenerate);
  for (auto m : {&QualitySummary::scaled_jacobian, &QualitySummary::condition, &QualitySummary::oddy}) {
    const MetricStats &x = a.*m, &y = b.*m;
    CHECK(x.best == y.best);
    CHECK(x.average == y.average);
    CHECK(x.worst == y.worst);
    CHECK(x.worst_valid == y.worst_valid);
    CHECK(x.average_valid == y.average_valid);
    CHECK(x.stddev == y.stddev);
    CHECK(x.stddev_valid == y.stddev_valid);
    CHECK(x.acceptable == y.acceptable);
    CHECK(x.histogram == y.histogram);
  }
  double sum = 0, worst = 1;
  std::size_t n = 0, inv = 0;
  for (const auto& x : q) {
    inv += x.inverted;
    worst = std::min(worst, x.degenerate ? std::min(x.scaled_jacobian, 0.0) : x.scaled_jacobian);
    if (!x.degenerate) sum += x.scaled_jacobian, ++n;
  }
  CHECK(a.inverted == inv);
  CHECK(a.scaled_jacobian.worst == worst);
  CHECK(std::abs(a.scaled_jacobian.average - sum / static_cast<double>(n)) < 1e-12);
  std::size_t in_hist = 0;
  for (auto c : a.scaled_jacobian.histogram) in_hist += c;
  CHECK(in_hist == n);
}

TEST_CASE("histogram_bin puts 1e30, 1e30/3 and inf in the last of 20 bins and -1e30 and NaN in the first",
          "[summary][histogram]") {
  for (double v : {kVerdictMax, kVerdictMax / 3, 2e31, 1e300, HUGE_VAL, 5.0, 7.5})
    CHECK(histogram_bin(v, 1.0, 5.0, 20) == 19);
  for (double v : {-kVerdictMax, -HUGE_VAL, 1.0, 0.5, std::nan("")})
    CHECK(histogram_bin(v, 1.0, 5.0, 20) == 0);
  CHECK(histogram_bin(1.1, 1.0, 5.0, 20) == 0);
  CHECK(histogram_bin(1.3, 1.0, 5.0, 20) == 1);
  CHECK(histogram_bin(4.99, 1.0, 5.0, 20) == 19);
}

TEST_CASE("an inverted hex (condition 1e30/3, Oddy 1e30) is counted in the last condition and Oddy bin of 20, and its SJ -1 in the first",
          "[summary][histogram]") {
  const ReadResult r =
      read_mesh(std::string(HEXFLOW_DATA_DIR) + "/bad-inputs/inverted_hex_lands_in_best_histogram_bin.vtk");
  const std::vector<HexQuality> q = hex_mesh_quality(r.hex);
  REQUIRE(q.size() == 1);
  REQUIRE(q[0].inverted);
  CHECK(q[0].condition == kVerdictMax / 3);
  CHECK(q[0].oddy == kVerdictMax);
  const QualitySummary s = summarize(q);
  REQUIRE(s.condition.histogram.size() == 20);
  CHECK(s.condition.histogram.back() == 1);
  CHECK(s.oddy.histogram.back() == 1);
  CHECK(s.scaled_jacobian.histogram.front() == 1);
}

TEST_CASE("64 valid 1e6:1 hexes (Oddy 6.7e15) are all counted in the last Oddy bin of 20, not the best",
          "[summary][histogram]") {
  const ReadResult r =
      read_mesh(std::string(HEXFLOW_DATA_DIR) + "/bad-inputs/aniso_1e6_oddy_in_best_histogram_bin.vtk");
  const QualitySummary s = summarize(hex_mesh_quality(r.hex));
  REQUIRE(s.elements == 64);
  CHECK(s.inverted == 0);
  CHECK(s.degenerate == 0);
  CHECK(s.oddy.worst > 1e15);
  CHECK(s.oddy.histogram.back() == 64);
  CHECK(s.oddy.histogram.front() == 0);
  CHECK(s.condition.histogram.back() == 64);
}

TEST_CASE("a 3x3x3 grid at 1e-200 and 1e200 spacing has the unit grid's values within 1e-13 and 0 inverted or degenerate",
          "[summary][scale]") {
  const ReadResult r =
      read_mesh(std::string(HEXFLOW_DATA_DIR) + "/bad-inputs/perfect_grid_1e-200_reported_inverted.vtk");
  const QualitySummary tiny = summarize(hex_mesh_quality(r.hex));
  CHECK(tiny.elements == 27);
  CHECK(tiny.inverted == 0);
  CHECK(tiny.degenerate == 0);
  CHECK(std::abs(tiny.scaled_jacobian.worst - 1) < 1e-13);
  CHECK(std::abs(tiny.condition.worst - 1) < 1e-13);
  CHECK(std::abs(tiny.oddy.worst) < 1e-13);

  // A perturbed grid: every element's values, through the vectorised pass and one at a time.
  HexMesh unit = make_grid(6, 6, 6, Vec3(0, 0, 0), Vec3(1, 1, 1));
  perturb_interior(unit, 0.3, 7);
  const std::vector<HexQuality> q0 = hex_mesh_quality(unit);
  for (double s : {1e-200, 1e200}) {
    std::vector<Vec3> pts = unit.points();
    for (Vec3& p : pts) p *= s;
    const HexMesh scaled(pts, unit.hexes());
    const std::vector<HexQuality> q = hex_mesh_quality(scaled);
    REQUIRE(q.size() == q0.size());
    int differ = 0;
    for (std::size_t h = 0; h < q.size(); ++h) {
      const HexQuality one = hex_quality(hex_points(scaled, static_cast<int>(h)));
      for (const HexQuality* x : {&q[h], &one}) {
        const bool same =
            std::abs(x->scaled_jacobian - q0[h].scaled_jacobian) <= 1e-13 * std::abs(q0[h].scaled_jacobian) &&
            std::abs(x->condition - q0[h].condition) <= 1e-13 * q0[h].condition &&
            std::abs(x->oddy - q0[h].oddy) <= 1e-13 * q0[h].oddy + 1e-300 &&
            x->inverted == q0[h].inverted && x->degenerate == q0[h].degenerate;
        differ += !same;
      }
    }
    INFO("scale " << s);
    CHECK(differ == 0);
    const QualitySummary sum = summarize(q);
    CHECK(sum.inverted == summarize(q0).inverted);
    CHECK(sum.degenerate == 0);
  }
}

TEST_CASE("the hex condition number's acceptable range is Verdict's 1 to 8: a 1x1x10 box (condition 4.77) is acceptable, a 1x1x20 box (9.46) is not",
          "[summary]") {
  const QualitySummary a = summarize(hex_mesh_quality(make_grid(1, 1, 1, Vec3(0, 0, 0), Vec3(1, 1, 10))));
  CHECK(a.condition.worst == Approx(std::sqrt(102.0) * std::sqrt(2.01) / 3).epsilon(1e-12));
  CHECK(a.condition.acceptable == 1.0);
  const QualitySummary b = summarize(hex_mesh_quality(make_grid(1, 1, 1, Vec3(0, 0, 0), Vec3(1, 1, 20))));
  CHECK(b.condition.worst > 8);
  CHECK(b.condition.acceptable == 0.0);
  CHECK(acceptable_range(b.element, Metric::condition).hi == 8.0);
}

TEST_CASE("the raw-array quality pass gives every hex of a perturbed grid the same bits from int and from 64-bit vertex ids",
          "[mesh_quality][raw]") {
  HexMesh mesh = make_grid(30, 20, 10, Vec3(0, 0, 0), Vec3(3, 2, 1));
  perturb_interior(mesh, 0.45, 5);  // some inverted hexes
  const std::vector<HexQuality> ref = hex_mesh_quality(mesh);
  std::vector<std::int64_t> ids;
  for (const Hex& h : mesh.hexes())
    for (int v : h) ids.push_back(v);
  std::vector<HexQuality> q32, q64;
  hex_mesh_quality(mesh.points().data(), mesh.hexes().data(), mesh.num_hexes(), q32);
  hex_mesh_quality(mesh.points().data(), ids.data(), mesh.num_hexes(), q64);
  REQUIRE(q64.size() == 6000);
  std::size_t same = 0, inverted = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const bool eq = [](const HexQuality& a, const HexQuality& b) {
      return a.scaled_jacobian == b.scaled_jacobian && a.condition == b.condition &&
             a.oddy == b.oddy && a.inverted == b.inverted && a.degenerate == b.degenerate;
    }(ref[i], q64[i]);
    same += eq && q32[i].scaled_jacobian == ref[i].scaled_jacobian;
    inverted += q64[i].inverted;
  }
  CHECK(same == 6000);
  CHECK(inverted > 0);
  // The checked pass: the same bits with every id in range; false for one id out of range, in
  // the last hex as in the first, for either id type.
  const std::size_t np = mesh.points().size();
  std::vector<HexQuality> c32, c64;
  CHECK(hex_mesh_quality_checked(mesh.points().data(), np, mesh.hexes().data(), 6000, c32));
  CHECK(hex_mesh_quality_checked(mesh.points().data(), np, ids.data(), 6000, c64));
  std::size_t same_checked = 0;
  for (std::size_t i = 0; i < ref.size(); ++i)
    same_checked += c32[i].scaled_jacobian == ref[i].scaled_jacobian &&
                    c64[i].condition == ref[i].condition && c64[i].oddy == ref[i].oddy;
  CHECK(same_checked == 6000);
  std::vector<Hex> bad = mesh.hexes();
  bad.back()[7] = static_cast<int>(np);
  CHECK_FALSE(hex_mesh_quality_checked(mesh.points().data(), np, bad.data(), 6000, c32));
  bad = mesh.hexes();
  bad.front()[0] = -1;
  CHECK_FALSE(hex_mesh_quality_checked(mesh.points().data(), np, bad.data(), 6000, c32));
  ids[3] = std::int64_t(1) << 40;
  CHECK_FALSE(hex_mesh_quality_checked(mesh.points().data(), np, ids.data(), 6000, c64));
}

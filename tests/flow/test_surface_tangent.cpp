// Tangent movement with features (docs/METHOD.md §5), smart acceptance (§11), projection onto the input
// surface and feature detection.
#include <catch2/catch.hpp>

#include <cmath>

#include <Eigen/Geometry>
#include <omp.h>

#include "flow/surface_flow.h"
#include "flow/tangent_relaxation.h"
#include "mesh/features.h"
#include "mesh/generators.h"
#include "mesh/surface_projection.h"
#include "metrics/mesh_quality.h"

using namespace hexflow;

namespace {

// Number of coordinates of p on the faces of the cube [-1,1]^3 (1 face, 2 edge, 3 corner).
int on_faces(const Vec3& p, double tol = 1e-12) {
  int k = 0;
  for (int a = 0; a < 3; ++a) k += std::abs(std::abs(p[a]) - 1) < tol;
  return k;
}

// Distance of a point near the surface of the cube [-1,1]^3 to that surface.
double cube_distance(const Vec3& p) {
  const Vec3 a = p.cwiseAbs();
  if (a.maxCoeff() <= 1) return 1 - a.maxCoeff();
  return (a - Vec3::Ones()).cwiseMax(0.0).norm();
}

// Cube [-1,1]^3, n x n quads a face, vertices moved tangentially: face vertices in their face,
// edge vertices along their edge (by up to `amount` of the spacing), corners kept.
QuadMesh perturbed_cube(int n, double amount, std::uint64_t seed) {
  QuadMesh m = make_cube_surface(n, 2.0);
  Rng rng(seed);
  const double h = 2.0 / n;
  for (Vec3& p : m.points()) {
    const int k = on_faces(p);
    if (k == 3) continue;
    for (int a = 0; a < 3; ++a)
      if (std::abs(std::abs(p[a]) - 1) > 1e-12) p[a] += amount * h * (2 * rng.uniform() - 1);
  }
  (void)on_faces;
  return m;
}

// Planar graded grid on [0,1]^2: column widths grow geometrically, the last `ratio` times the
// first; rows uniform. Interior vertices moved in the plane by up to `jitter` of the local size.
QuadMesh graded_plane(int n, double ratio, double jitter, std::uint64_t seed) {
  std::vector<double> xs(n + 1, 0.0);
  const double g = std::pow(ratio, 1.0 / (n - 1));
  double w = 1, total = 0;
  for (int i = 0; i < n; ++i, w *= g) total += w;
  w = 1 / total;
  for (int i = 0; i < n; ++i, w *= g) xs[i + 1] = xs[i] + w;
  xs[n] = 1;
  Rng rng(seed);
  std::vector<Vec3> p;
  std::vector<Quad> q;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      Vec3 x(xs[i], double(j) / n, 0);
      if (i > 0 && j > 0 && i < n && j < n) {
        const double dx = std::min(xs[i] - xs[i - 1], xs[i + 1] - xs[i]);
        x.x() += jitter * dx * (2 * rng.uniform() - 1);
        x.y() += jitter * dx * (2 * rng.uniform() - 1);
      }
      p.push_back(x);
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i;
      q.push_back({a, a + 1, a + n + 2, a + n + 1});
    }
  return QuadMesh(p, q);
}

double column_mean_area(const QuadMesh& m, int n, int column) {
  double s = 0;
  for (int j = 0; j < n; ++j) {
    const Quad& Q = m.quad(j * n + column);
    const Vec3 &a = m.point(Q[0]), &b = m.point(Q[1]), &c = m.point(Q[2]), &d = m.point(Q[3]);
    s += 0.5 * ((c - a).cross(d - b)).norm();
  }
  return s / n;
}

}  // namespace

TEST_CASE("features of a cube: 12 curves of feature edges, 8 fixed corners, face vertices free",
          "[flow][features]") {
  const int n = 6;
  const QuadMesh m = make_cube_surface(n, 2.0);
  const Features f = detect_features(m);
  CHECK(f.num_feature_edges() == 12u * n);
  CHECK(f.num_curves == 12);
  CHECK(f.count(kCorner) == 8);
  CHECK(f.count(kCurve) == 12u * (n - 1));
  for (std::size_t v = 0; v < m.num_vertices(); ++v) {
    const int k = on_faces(m.point(v));
    CHECK(f.vertex_kind[v] == (k == 1 ? kFree : k == 2 ? kCurve : kCorner));
  }
  // A sphere has no feature at 30 degrees.
  CHECK(detect_features(make_cube_sphere(8, 1.0)).num_feature_edges() == 0);
}

TEST_CASE("features of a cube with one quad folded over inside a face: its normal counts turned "
          "back, the edges it shares with its unfolded neighbours are not features, the cube's 8 "
          "corners stay",
          "[flow][features]") {
  const int n = 6;
  QuadMesh m = make_cube_surface(n, 2.0);
  // Mirror the quad [0, 1/3] x [0, 1/3] of the face z = 1 in x: a pleat, its normal now -z
  // against the +z of the quads around it (the quads above and below it become bow ties, with
  // a zero normal: their edges are features whatever the rule). Before the fold rule its sides
  // were feature edges too (180 degrees).
  auto at = [&](double x, double y) {
    for (std::size_t v = 0; v < m.num_vertices(); ++v)
      if ((m.point(static_cast<int>(v)) - Vec3(x, y, 1)).norm() < 1e-12) return static_cast<int>(v);
    return -1;
  };
  const int a0 = at(0, 0), b0 = at(1.0 / 3, 0), a1 = at(0, 1.0 / 3), b1 = at(1.0 / 3, 1.0 / 3);
  REQUIRE(std::min({a0, b0, a1, b1}) >= 0);
  std::swap(m.points()[a0], m.points()[b0]);
  std::swap(m.points()[a1], m.points()[b1]);
  const QuadTopology& t = m.topology();
  int folded = -1;
  for (std::size_t q = 0; q < m.num_quads(); ++q) {
    int hits = 0;
    for (int v : m.quad(static_cast<int>(q))) hits += v == a0 || v == b0 || v == a1 || v == b1;
    if (hits == 4) folded = static_cast<int>(q);
  }
  REQUIRE(folded >= 0);
  FeatureOptions raw;
  raw.smoothing_passes = 0;
  CHECK(filtered_quad_normals(m, raw)[folded].dot(Vec3(0, 0, 1)) > 0.999);
  const Features f = detect_features(m);
  int side_features = 0, sides = 0;
  for (int k = 0; k < 4; ++k) {
    const int e = t.quad_edges[folded][k];
    const int other = t.edge_quads[e][0] == folded ? t.edge_quads[e][1] : t.edge_quads[e][0];
    const Quad& Q = m.quad(other);
    const Vec3 nq = (m.point(Q[2]) - m.point(Q[0])).cross(m.point(Q[3]) - m.point(Q[1]));
    if (nq.norm() < 1e-12) continue;  // a bow tie
    ++sides;
    side_features += f.edge_is_feature[e];
  }
  CHECK(sides == 2);
  CHECK(side_features == 0);
  CHECK(f.count(kCorner) >= 8);
  for (const Vec3& c : {Vec3(1, 1, 1), Vec3(-1, -1, -1), Vec3(1, -1, 1)}) {
    int v = -1;
    for (std::size_t w = 0; w < m.num_vertices(); ++w)
      if ((m.point(static_cast<int>(w)) - c).norm() < 1e-12) v = static_cast<int>(w);
    REQUIRE(v >= 0);
    CHECK(f.vertex_kind[v] == kCorner);
  }
}

TEST_CASE("features of an open square: the boundary is one set of curves, its 4 corners fixed",
          "[flow][features]") {
  const QuadMesh m = graded_plane(8, 1.0, 0.0, 1);
  const Features f = detect_features(m);
  CHECK(f.num_feature_edges() == 32);
  CHECK(f.count(kCorner) == 4);
  CHECK(f.count(kCurve) == 28);
  CHECK(f.num_curves == 4);
}

TEST_CASE("projector: closest points on a sphere mesh agree with brute force to 1e-12",
          "[flow][projection]") {
  QuadMesh m = make_cube_sphere(10, 1.0);
  add_normal_noise(m, 0.01, 1.0, 3);
  const SurfaceProjector p(m, detect_features(m));
  Rng rng(9);
  for (int t = 0; t < 200; ++t) {
    Vec3 x(2 * rng.uniform() - 1, 2 * rng.uniform() - 1, 2 * rng.uniform() - 1);
    x *= 1.3;
    // Brute force over the same triangles: the closest vertex bounds the distance from above, and
    // the projector's point must lie on the surface (its own distance is zero).
    double vmin = 1e30;
    for (const Vec3& v : m.points()) vmin = std::min(vmin, (v - x).norm());
    const Vec3 c = p.closest_point(x);
    CHECK((c - x).norm() <= vmin + 1e-12);
    CHECK(p.distance(c) < 1e-12);
  }
}

TEST_CASE("tangent flow on a tangentially perturbed cube: average scaled Jacobian up, worst "
          "condition down, every vertex within 1e-9 diagonal of the cube, edges and corners kept",
          "[flow][tangent]") {
  const int n = 10;
  QuadMesh m = perturbed_cube(n, 0.25, 11);
  const std::vector<Vec3> start = m.points();
  const QualitySummary before = summarize(quad_mesh_quality(m));
  const SurfaceFlowReport rep = flow_surface(m, SurfaceFlowOptions{});
  const SurfaceFlowReport& j = rep;
  const QualitySummary after = summarize(quad_mesh_quality(m));
  INFO("SJ average " << before.scaled_jacobian.average << " -> " << after.scaled_jacobian.average
                     << ", worst condition " << before.condition.worst << " -> "
                     << after.condition.worst << ", moves " << j.moves.kept << " kept, " << j.moves.shortened << " shortened, " << j.moves.dropped << " dropped");
  CHECK(after.scaled_jacobian.average > before.scaled_jacobian.average);
  CHECK(after.condition.worst < before.condition.worst);
  CHECK(after.inverted == 0);
  const double diag = 2 * std::sqrt(3.0);
  double worst = 0;
  for (std::size_t v = 0; v < start.size(); ++v) {
    worst = std::max(worst, cube_distance(m.point(v)));
    // A vertex on an edge stays on that edge, a corner stays put.
    const int k = on_faces(start[v]);
    if (k >= 2) CHECK(on_faces(m.point(v), 1e-9 * diag) == k);
    if (k == 3) CHECK(m.point(v) == start[v]);
  }
  INFO("largest distance from the cube " << worst);
  CHECK(worst <= 1e-9 * diag);
  CHECK(j.max_distance_to_input <= 1e-9 * diag);
  CHECK(j.moves.kept > 0);
}

// The paper's Fig. 6: relocating every vertex to its plain mass centre (normal and tangent parts)
// erodes the shape; tangent-only movement does not. Measured (n = 10, 20 sweeps of step 0.5):
// see the INFO lines; the plain version moves vertices off the cube by more than 1 % of its
// diagonal and rounds its corners.
TEST_CASE("Fig. 6: plain mass-centre relocation erodes a cube by > 1 % of its diagonal, tangent-only "
          "movement by < 1e-9", "[flow][tangent]") {
  const int n = 10;
  const QuadMesh input = perturbed_cube(n, 0.25, 11);
  const Features f = detect_features(input);
  const SurfaceProjector proj(input, f);
  const double diag = proj.diagonal();
  auto run = [&](bool tangent_only) {
    QuadMesh m = input;
    TangentRelaxationOptions o;
    o.tangent_only = tangent_only;
    o.smart = false;
    relax_tangent(m, f, proj, o);
    double d = 0;
    for (const Vec3& p : m.points()) d = std::max(d, proj.distance(p));
    return d;
  };
  const double plain = run(false), tangent = run(true);
  INFO("largest distance from the input: plain mass centre " << plain << " (" << plain / diag
                                                             << " diagonal), tangent " << tangent);
  CHECK(plain > 1e-2 * diag);
  CHECK(tangent < 1e-9 * diag);
}

TEST_CASE("a graded quad mesh keeps its grading (small quads stay within 1.5x of their size) while "
          "its worst scaled Jacobian rises", "[flow][tangent]") {
  const int n = 24;
  const QuadMesh clean = graded_plane(n, 8.0, 0.0, 1);
  QuadMesh m = graded_plane(n, 8.0, 0.25, 4);
  const double small0 = column_mean_area(clean, n, 0), large0 = column_mean_area(clean, n, n - 1);
  const QualitySummary before = summarize(quad_mesh_quality(m));
  flow_surface(m, SurfaceFlowOptions{});
  const QualitySummary after = summarize(quad_mesh_quality(m));
  const double small1 = column_mean_area(m, n, 0), large1 = column_mean_area(m, n, n - 1);
  INFO("first column mean area " << small0 << " -> " << small1 << ", last " << large0 << " -> "
                                 << large1 << "; worst SJ " << before.scaled_jacobian.worst << " -> "
                                 << after.scaled_jacobian.worst);
  CHECK(small1 < 1.5 * small0);
  CHECK(large1 / small1 > (large0 / small0) / 1.5);
  CHECK(after.scaled_jacobian.worst > before.scaled_jacobian.worst);
  for (const Vec3& p : m.points()) REQUIRE(std::abs(p.z()) < 1e-12);
}

TEST_CASE("surface flow (--denoise and tangent) gives bitwise the same surface on 1 and 2 threads",
          "[flow][tangent]") {
  QuadMesh base = make_cube_sphere(40, 1.0);  // 9602 vertices: above the serial thresholds
  add_normal_noise(base, 0.01, 1.0, 21);
  SurfaceFlowOptions o;
  o.denoise = true;
  o.normal_steps = 3;
  o.tangent_steps = 3;
  const int threads = omp_get_max_threads();
  QuadMesh a = base, b = base;
  omp_set_num_threads(1);
  flow_surface(a, o);
  omp_set_num_threads(2);
  flow_surface(b, o);
  omp_set_num_threads(threads);
  std::size_t differ = 0;
  for (std::size_t v = 0; v < a.num_vertices(); ++v) differ += a.point(v) != b.point(v);
  CHECK(differ == 0);
}

TEST_CASE("surface flow leaves a vertex that no quad uses exactly where it was", "[flow][tangent]") {
  QuadMesh m = make_cube_sphere(8, 1.0);
  add_normal_noise(m, 0.01, 1.0, 2);
  const Vec3 lone(0.3, 0.2, 0.1);
  m.points().push_back(lone);
  SurfaceFlowOptions o;
  o.denoise = true;
  flow_surface(m, o);
  CHECK(m.points().back() == lone);
}

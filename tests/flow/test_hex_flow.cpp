// Geometric flow on hex meshes (flow/hex_flow.h).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "flow/hex_flow.h"
#include "flow/interior_relaxation.h"
#include "flow/smart_move.h"
#include "mesh/features.h"
#include "mesh/generators.h"
#include "mesh/io/mesh_io.h"
#include "mesh/surface_projection.h"
#include "metrics/local_quality.h"
#include "metrics/mesh_quality.h"

using namespace hexflow;

namespace {

QualitySummary quality(const HexMesh& m) { return summarize(hex_mesh_quality(m)); }

// Largest distance of a boundary vertex of the unit-box grid from the faces it started on.
double box_drift(const HexMesh& before, const HexMesh& after, const Vec3& lo, const Vec3& hi) {
  double worst = 0;
  for (int v : before.topology().boundary_vertices)
    for (int a = 0; a < 3; ++a) {
      const double x0 = before.point(v)[a], x1 = after.point(v)[a];
      if (std::abs(x0 - lo[a]) < 1e-12) worst = std::max(worst, std::abs(x1 - lo[a]));
      if (std::abs(x0 - hi[a]) < 1e-12) worst = std::max(worst, std::abs(x1 - hi[a]));
    }
  return worst;
}

// Mean hex volume of the first and last `k` columns in x of a graded n^3 grid: last / first.
double grading_ratio(const HexMesh& m, int n, int k) {
  double first = 0, last = 0;
  for (int h = 0; h < static_cast<int>(m.num_hexes()); ++h) {
    const int i = h % n;
    const double v = hex_volume(hex_points(m, h));
    if (i < k) first += v;
    if (i >= n - k) last += v;
  }
  return last / first;
}

// Standard deviation of the distance of the boundary vertices from the origin.
double radius_spread(const HexMesh& m) {
  double s = 0, s2 = 0;
  const auto& b = m.topology().boundary_vertices;
  for (int v : b) {
    const double r = m.point(v).norm();
    s += r;
    s2 += r * r;
  }
  const double mean = s / b.size();
  return std::sqrt(std::max(0.0, s2 / b.size() - mean * mean));
}

}  // namespace

TEST_CASE("hex flow (test 1): a 20^3 grid with interior moved by 30% of the spacing gets a higher "
          "average scaled Jacobian, a lower worst condition, no inverted hex, and stays the box "
          "within 1e-9",
          "[flow][hex]") {
  const Vec3 lo(0, 0, 0), hi(1, 1, 1);
  HexMesh mesh = make_grid(20, 20, 20, lo, hi);
  perturb_interior(mesh, 0.3, 7);
  const HexMesh input = mesh;
  const QualitySummary before = quality(mesh);

  const HexFlowReport report = flow_hex(mesh, HexFlowOptions{});
  const QualitySummary after = quality(mesh);

  CHECK(after.scaled_jacobian.average > before.scaled_jacobian.average + 0.1);
  CHECK(after.condition.worst < before.condition.worst);
  CHECK(after.condition.worst < 1.1);
  CHECK(after.inverted == 0);
  CHECK(box_drift(input, mesh, lo, hi) < 1e-9);
  CHECK(report.inverted_after == 0);
  CHECK(report.interior_moves.kept > 0);
}

TEST_CASE("hex flow (test 2): an O-grid ball with 1% boundary normal noise, --denoise: volume "
          "within 0.5%, boundary radius spread down at least 3x, no new inverted hex",
          "[flow][hex]") {
  HexMesh mesh = make_ogrid_ball(12, 4, 1.0);
  add_boundary_normal_noise(mesh, 0.01, 1.0, 3);
  const double spread = radius_spread(mesh);
  const std::size_t inverted = quality(mesh).inverted;
  const double volume = enclosed_volume(mesh.boundary_surface());

  HexFlowOptions o;
  o.surface.denoise = true;
  const HexFlowReport report = flow_hex(mesh, o);

  CHECK(std::abs(enclosed_volume(mesh.boundary_surface()) / volume - 1) < 0.005);
  CHECK(radius_spread(mesh) < spread / 3);  // measured: 9.6x
  CHECK(quality(mesh).inverted <= inverted);
  CHECK(report.normal_steps_done == 20);
  CHECK(report.normal_moves.kept > 0);
}

TEST_CASE("hex flow (test 3): a box with boundary noise keeps its feature edges and corners "
          "(curve vertices on the input curves within 1e-9, corners unmoved) and gains quality",
          "[flow][hex]") {
  const Vec3 lo(0, 0, 0), hi(1, 1, 1);
  HexMesh mesh = make_grid(10, 10, 10, lo, hi);
  perturb_interior(mesh, 0.3, 2);
  add_boundary_normal_noise(mesh, 0.1, 0.1, 4);  // 10% of the spacing
  const HexMesh input = mesh;
  const QualitySummary before = quality(mesh);

  const QuadMesh surface = input.boundary_surface();
  const Features features = detect_features(surface);
  const SurfaceProjector projector(surface, features);
  REQUIRE(features.count(kCorner) >= 8);
  REQUIRE(features.count(kCurve) >= 12 * 7);

  const HexFlowReport report = flow_hex(mesh, HexFlowOptions{});
  const QualitySummary after = quality(mesh);

  const auto& to_mesh = input.topology().surface_to_mesh;
  double curve_distance = 0, corner_move = 0, surface_distance = 0;
  for (std::size_t i = 0; i < to_mesh.size(); ++i) {
    const Vec3& x = mesh.point(to_mesh[i]);
    surface_distance = std::max(surface_distance, projector.distance(x));
    if (features.vertex_kind[i] == kCurve)
      curve_distance = std::max(
          curve_distance, (projector.closest_point_on_curve(features.vertex_curve[i], x) - x).norm());
    if (features.vertex_kind[i] == kCorner)
      corner_move = std::max(corner_move, (x - input.point(to_mesh[i])).norm());
  }
  CHECK(curve_distance < 1e-9);
  CHECK(corner_move == 0.0);
  CHECK(surface_distance < 1e-9);
  CHECK(after.scaled_jacobian.average > before.scaled_jacobian.average);
  CHECK(after.scaled_jacobian.worst >= before.scaled_jacobian.worst);
  CHECK(after.inverted <= before.inverted);
  CHECK(report.tangent_moves.kept > 0);
}

TEST_CASE("hex flow: smart acceptance never raises a vertex's inverted count and lowers its worst "
          "scaled Jacobian only when the inverted count falls (every interior vertex of a tangled "
          "grid, one move each)",
          "[flow][hex]") {
  HexMesh mesh = make_grid(8, 8, 8, Vec3(0, 0, 0), Vec3(1, 1, 1));
  perturb_interior(mesh, 0.45, 3);
  const std::vector<int> interior = interior_vertices(mesh);
  std::vector<LocalQuality> before;
  for (int v : interior) before.push_back(hex_vertex_quality(mesh, v));
  // One colour per vertex: each move judged alone against the ring as it was.
  for (std::size_t i = 0; i < interior.size(); ++i) {
    HexMesh m = mesh;
    const int v = interior[i];
    const Vec3 target = hex_ring_mass_centre(m, v);
    smart_move(m, v, target, SmartMoveOptions{});
    const LocalQuality after = hex_vertex_quality(m, v);
    REQUIRE(after.inverted <= before[i].inverted);
    if (after.inverted == before[i].inverted)
      REQUIRE(after.worst_scaled_jacobian >= before[i].worst_scaled_jacobian);
  }
}

TEST_CASE("hex flow: the vertex colouring gives different colours to any two vertices sharing a "
          "hex, with at most 8 colours on a structured grid",
          "[flow][hex]") {
  HexMesh mesh = make_grid(6, 5, 4, Vec3(0, 0, 0), Vec3(1, 1, 1));
  std::vector<int> all(mesh.num_vertices());
  for (std::size_t v = 0; v < all.size(); ++v) all[v] = static_cast<int>(v);
  const Csr colours = colour_vertices(mesh, all);
  CHECK(colours.rows() <= 8);
  std::vector<int> colour(mesh.num_vertices(), -1);
  for (std::size_t c = 0; c < colours.rows(); ++c)
    for (int v : colours.row(c)) colour[v] = static_cast<int>(c);
  CHECK(std::count(colour.begin(), colour.end(), -1) == 0);
  int clashes = 0;
  for (const Hex& h : mesh.hexes())
    for (int a = 0; a < 8; ++a)
      for (int b = a + 1; b < 8; ++b) clashes += colour[h[a]] == colour[h[b]];
  CHECK(clashes == 0);
}

TEST_CASE("hex flow: the result does not depend on the thread count (bitwise, 1 vs 2 threads)",
          "[flow][hex]") {
  HexMesh a = make_grid(10, 10, 10, Vec3(0, 0, 0), Vec3(1, 1, 1));
  perturb_interior(a, 0.3, 11);
  HexMesh b = a;
  HexFlowOptions o;
  o.interior_steps = 5;
  o.surface.tangent_steps = 5;
#ifdef _OPENMP
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  flow_hex(a, o);
  omp_set_num_threads(2);
  flow_hex(b, o);
  omp_set_num_threads(threads);
#else
  flow_hex(a, o);
  flow_hex(b, o);
#endif
  double diff = 0;
  for (std::size_t v = 0; v < a.num_vertices(); ++v)
    diff = std::max(diff, (a.point(v) - b.point(v)).norm());
  CHECK(diff == 0.0);
}

TEST_CASE("hex flow (test 4): a graded grid (ratio 8) keeps its grading: exactly (1e-9) when "
          "unperturbed, within 3% when its interior is moved by 30% of the spacing",
          "[flow][hex]") {
  const int n = 12;
  HexMesh graded = make_graded_grid(n, 8.0);
  const double r0 = grading_ratio(graded, n, 2);
  flow_hex(graded, HexFlowOptions{});
  CHECK(std::abs(grading_ratio(graded, n, 2) - r0) < 1e-9 * r0);

  HexMesh noisy = make_graded_grid(n, 8.0);
  perturb_interior(noisy, 0.3, 5);
  const QualitySummary before = quality(noisy);
  HexMesh plain = noisy;
  flow_hex(noisy, HexFlowOptions{});
  const QualitySummary after = quality(noisy);
  CHECK(std::abs(grading_ratio(noisy, n, 2) / r0 - 1) < 0.03);
  CHECK(after.inverted == 0);
  CHECK(after.scaled_jacobian.worst > 0.9);
  CHECK(after.scaled_jacobian.worst > before.scaled_jacobian.worst);

  // Without the grading offsets (the paper's plain mass centre) the sizes even out: the
  // ratio falls by more than 15% (measured: 77% of it is left).
  HexFlowOptions paper;
  paper.keep_grading = false;
  flow_hex(plain, paper);
  CHECK(grading_ratio(plain, n, 2) < 0.85 * r0);
}

TEST_CASE("hex flow: the end-of-run guarantee throws FlowGuaranteeError and restores the input "
          "when plain (non-smart) flow inverts hexes, and smart flow on the same mesh adds none",
          "[flow][hex]") {
  // A strongly graded 4^3 grid with heavy boundary noise: plain relaxation with step 1 tangles
  // more hexes (measured: 22 -> 25 inverted).
  HexMesh mesh = make_graded_grid(4, 30.0);
  add_boundary_normal_noise(mesh, 0.5, 0.25, 1);
  const HexMesh input = mesh;
  const std::size_t inverted = quality(mesh).inverted;
  REQUIRE(inverted > 0);

  HexFlowOptions plain;
  plain.smart = false;
  plain.interior_step = 1.0;
  plain.interior_steps = 5;
  plain.move_boundary = false;
  CHECK_THROWS_AS(flow_hex(mesh, plain), FlowGuaranteeError);
  double diff = 0;
  for (std::size_t v = 0; v < mesh.num_vertices(); ++v)
    diff = std::max(diff, (mesh.point(v) - input.point(v)).norm());
  CHECK(diff == 0.0);

  HexFlowOptions smart = plain;
  smart.smart = true;
  flow_hex(mesh, smart);
  CHECK(quality(mesh).inverted <= inverted);
}

TEST_CASE("hex flow: Mesquite's hex_5_tangled-like grid (5^3, interior scrambled by 45% of the "
          "spacing) comes out with no inverted hex and a worst scaled Jacobian above 0.5",
          "[flow][hex]") {
  HexMesh mesh = make_grid(5, 5, 5, Vec3(0, 0, 0), Vec3(1, 1, 1));
  perturb_interior(mesh, 0.45, 9);
  REQUIRE(quality(mesh).inverted > 0);
  flow_hex(mesh, HexFlowOptions{});
  const QualitySummary after = quality(mesh);
  CHECK(after.inverted == 0);
  CHECK(after.scaled_jacobian.worst > 0.5);
}

TEST_CASE("hex flow (test 5): the data meshes without inverted hexes keep none, and neither their "
          "worst scaled Jacobian nor their worst condition number gets worse",
          "[flow][hex]") {
  for (const char* name : {"single_hex.vtk", "cube_hex_2.vtk", "hexes_4by2by2.vtk",
                           "1000hex-block-internal-bias.vtk"}) {
    INFO(name);
    HexMesh mesh = read_hex_mesh(std::string(HEXFLOW_DATA_DIR) + "/" + name);
    const QualitySummary before = quality(mesh);
    REQUIRE(before.inverted == 0);
    flow_hex(mesh, HexFlowOptions{});
    const QualitySummary after = quality(mesh);
    CHECK(after.inverted == 0);
    CHECK(after.scaled_jacobian.worst >= before.scaled_jacobian.worst);
    CHECK(after.condition.worst <= before.condition.worst);
  }
  // The biased block: measured min scaled Jacobian 0.126 -> 0.507, worst condition 8.45 -> 1.82.
  HexMesh block = read_hex_mesh(std::string(HEXFLOW_DATA_DIR) + "/1000hex-block-internal-bias.vtk");
  flow_hex(block, HexFlowOptions{});
  CHECK(quality(block).scaled_jacobian.worst > 0.45);
  CHECK(quality(block).condition.worst < 2.5);
}

TEST_CASE("hex flow: Mesquite's hex_5_tangled.vtk (36 inverted hexes) comes out untangled",
          "[flow][hex]") {
  HexMesh mesh = read_hex_mesh(std::string(HEXFLOW_DATA_DIR) + "/hex_5_tangled.vtk");
  REQUIRE(quality(mesh).inverted == 36);
  flow_hex(mesh, HexFlowOptions{});
  const QualitySummary after = quality(mesh);
  CHECK(after.inverted == 0);
  CHECK(after.scaled_jacobian.worst > 0.9);  // measured 0.960
}

TEST_CASE("hex flow: invalid options throw OptionsError naming the field", "[flow][hex]") {
  HexMesh mesh = make_grid(2, 2, 2, Vec3(0, 0, 0), Vec3(1, 1, 1));
  HexFlowOptions o;
  o.interior_steps = -1;
  CHECK_THROWS_WITH(flow_hex(mesh, o), Catch::Contains("interior_steps"));
  o = HexFlowOptions{};
  o.interior_step = 1.5;
  CHECK_THROWS_WITH(flow_hex(mesh, o), Catch::Contains("interior_step"));
  o = HexFlowOptions{};
  o.surface.max_halvings = -2;
  CHECK_THROWS_AS(flow_hex(mesh, o), OptionsError);
}

TEST_CASE("hex flow with a surface domain: surface.feature_angle_deg and surface.corner_angle_deg "
          "that differ from the domain's are an OptionsError naming the field, not ignored, and "
          "equal ones run",
          "[flow][hex]") {
  // The domain's features replace the flow's own, so the flow's angles would have no effect:
  // flow_hex, HexFlowRun and validate() refuse them, and the mesh is not touched.
  HexMesh mesh = make_grid(4, 4, 4, Vec3(0, 0, 0), Vec3(1, 1, 1));
  perturb_interior(mesh, 0.2, 7);
  const std::vector<Vec3> input = mesh.points();
  SurfaceDomainOptions d;
  d.feature_angle_deg = 40;
  d.corner_angle_deg = 60;
  const SurfaceDomain domain(mesh, d);
  REQUIRE(domain.feature_angle_deg() == 40);
  REQUIRE(domain.corner_angle_deg() == 60);

  auto field_of = [&](const HexFlowOptions& o) {
    try {
      flow_hex(mesh, o);
    } catch (const OptionsError& e) {
      CHECK(e.owner() == "HexFlowOptions");
      return e.field();
    }
    return std::string("(no error)");
  };
  HexFlowOptions o;
  o.domain = &domain;  // the surface's own angles are the defaults, 30 and 45
  o.surface.corner_angle_deg = 60;
  CHECK(field_of(o) == "surface.feature_angle_deg");
  CHECK_THROWS_WITH(o.validate(), Catch::Contains("surface.feature_angle_deg") &&
                                      Catch::Contains("(40)") && Catch::Contains("got 30"));
  CHECK_THROWS_AS(HexFlowRun(mesh, o), OptionsError);
  o.surface.feature_angle_deg = 40;
  o.surface.corner_angle_deg = 45;
  CHECK(field_of(o) == "surface.corner_angle_deg");
  CHECK(mesh.points() == input);

  // Equal angles: the run goes ahead. Without a domain the flow's own angles are used, whatever
  // they are.
  o.surface.corner_angle_deg = 60;
  o.surface.tangent_steps = o.interior_steps = 2;
  CHECK_NOTHROW(flow_hex(mesh, o));
  CHECK(mesh.points() != input);
  mesh.points() = input;
  HexFlowOptions own = o;
  own.domain = nullptr;
  own.surface.feature_angle_deg = 35;
  CHECK_NOTHROW(flow_hex(mesh, own));
}

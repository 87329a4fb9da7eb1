// Untangling and worst-condition minimisation on the sample meshes of data/ (Mesquite's tangled
// hexes and quads, the SOS-hex bunny, Mesquite's untangled blocks), boundary fixed unless stated.
#include <catch2/catch.hpp>

#include <string>

#include "mesh/io/mesh_io.h"
#include "metrics/mesh_quality.h"
#include "optimize/optimize_mesh.h"

using namespace hexflow;

namespace {

std::string data(const std::string& name) { return std::string(HEXFLOW_DATA_DIR) + "/" + name; }

std::size_t inverted_hexes(const HexMesh& m) {
  std::size_t n = 0;
  for (const HexQuality& q : hex_mesh_quality(m)) n += q.inverted || q.scaled_jacobian <= 0;
  return n;
}

std::size_t folded_quads(const QuadMesh& m, const std::vector<Vec3>& normals) {
  std::size_t n = 0;
  for (std::size_t q = 0; q < m.num_quads(); ++q) {
    std::array<Vec3, 4> p;
    for (int k = 0; k < 4; ++k) p[k] = m.point(m.quad(static_cast<int>(q))[k]);
    const QuadQuality qq = quad_quality(p, normals[q]);
    n += qq.inverted || qq.scaled_jacobian <= 0;
  }
  return n;
}

void check_boundary_fixed(const HexMesh& before, const HexMesh& after) {
  for (int v : before.topology().boundary_vertices) REQUIRE(after.point(v) == before.point(v));
}

// The average stage's stopping rule (docs/METHOD.md §9.4): runs come in pairs numbered 1, 2,
// ... (condition, then scaled Jacobian; an objective refused in two pairs in a row is left out
// of the later ones); every pair but the last raised the average scaled Jacobian by more than
// 5e-4, the last by at most that (or it was the 10th); no run lowers it.
void check_average_pairs(const std::vector<AverageRun>& runs, double start) {
  REQUIRE(!runs.empty());
  CHECK(runs.front().pair == 1);
  const int pairs = runs.back().pair;
  CHECK(pairs <= 10);
  double before = start, pair_start = start;
  int refused[2] = {0, 0};
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const AverageRun& r = runs[i];
    const int o = r.objective == AverageRun::Objective::condition ? 0 : 1;
    if (i > 0) {
      const AverageRun& q = runs[i - 1];
      // consecutive pairs; within a pair the condition solve first
      CHECK((r.pair == q.pair ? (o == 1 && q.objective == AverageRun::Objective::condition)
                              : r.pair == q.pair + 1));
      if (r.pair != q.pair) {
        CHECK(q.average_scaled_jacobian > pair_start + 5e-4);  // a pair that went on gained
        pair_start = q.average_scaled_jacobian;
      }
    }
    CHECK(refused[o] < 2);  // left out after two refusals in a row
    refused[o] = r.accepted ? 0 : refused[o] + 1;
    CHECK(r.average_scaled_jacobian >= before - 1e-12);
    if (!r.accepted) CHECK(r.average_scaled_jacobian == Approx(before).margin(1e-12));
    before = r.average_scaled_jacobian;
  }
  if (pairs < 10) CHECK(before <= pair_start + 5e-4);
}

}  // namespace

// The optimiser with the boundary held (--fixed-boundary).
static OptimizeOptions held_boundary() {
  OptimizeOptions o;
  o.fixed_boundary = true;
  return o;
}

TEST_CASE("hex_5_tangled: 36 inverted hexes -> 0 with the boundary fixed", "[optimize][data]") {
  HexMesh m = read_hex_mesh(data("hex_5_tangled.vtk"));
  const HexMesh input = m;
  REQUIRE(inverted_hexes(m) == 36);
  const OptimizeReport r = optimize_hex(m, held_boundary());
  CHECK(r.inverted_before == 36);
  CHECK(r.inverted_after == 0);
  CHECK(inverted_hexes(m) == 0);
  CHECK(r.worst_scaled_jacobian_after > 0.5);
  check_boundary_fixed(input, m);
}

TEST_CASE("pave2.e: 4 inverted hexes -> 0 with the boundary fixed, worst condition 65.8 falls below 10",
          "[optimize][data]") {
  HexMesh m = read_hex_mesh(data("pave2.e.vtk"));
  const HexMesh input = m;
  REQUIRE(inverted_hexes(m) == 4);
  const OptimizeReport r = optimize_hex(m, held_boundary());
  CHECK(r.inverted_after == 0);
  CHECK(inverted_hexes(m) == 0);
  CHECK(r.worst_scaled_jacobian_after > 0.2);
  CHECK(r.worst_condition_after < 10);
  check_boundary_fixed(input, m);
}

TEST_CASE("tangled planar quads (tangled_quad, inverted-hole-1, hole_in_square): 0 folded after",
          "[optimize][data]") {
  for (const char* name : {"tangled_quad.vtk", "inverted-hole-1.vtk", "hole_in_square.vtk"}) {
    INFO(name);
    QuadMesh m = read_quad_mesh(data(name));
    const std::vector<Vec3> normals = quad_reference_normals(m);
    const QuadMesh input = m;
    const OptimizeReport r = optimize_quads(m, held_boundary());
    CHECK(folded_quads(m, normals) == 0);
    CHECK(r.inverted_after == 0);
    CHECK(r.worst_scaled_jacobian_after > 0.2);
    // Still in the input's plane, boundary curve fixed.
    for (std::size_t v = 0; v < m.num_vertices(); ++v)
      CHECK(std::abs(normals[0].dot(m.point(static_cast<int>(v)) - input.point(0))) < 1e-9);
    for (const auto& loop : input.topology().boundary_loops)
      for (int v : loop) CHECK(m.point(v) == input.point(v));
  }
}

TEST_CASE("bunny, boundary fixed: the 44 inverted hexes with an all-boundary inverted corner are "
          "reported as unfixable, the 45th is fixed, and the run stops after <= 3 rounds (no "
          "improvement, max-min rounds aside) instead of spending its budget",
          "[optimize][data]") {
  HexMesh m = read_hex_mesh(data("bunny.vtk"));
  REQUIRE(inverted_hexes(m) == 45);
  OptimizeOptions o;
  o.fixed_boundary = true;
  o.max_seconds = 1e6;  // stops by itself: the result must not depend on the machine's speed
  const OptimizeReport r = optimize_hex(m, o);
  CHECK(r.inverted_before == 45);
  REQUIRE(r.unfixable.size() == 44);
  for (const UnfixableElement& u : r.unfixable) {
    CHECK(u.reason.find("fixed on the boundary") != std::string::npos);
    CHECK(u.reason.find("without --fixed-boundary") != std::string::npos);
  }
  CHECK(r.inverted_after == 44);
  CHECK(r.unfixable.size() == 44);
  // Measured: 2 rounds before the max-min stage, stop_reason no_improvement (the unfixable
  // seeds are never solved).
  CHECK(r.stop_reason == OptimizeStop::no_improvement);
  CHECK(r.rounds - r.max_min_rounds.value_or(0) <= 3);
}

TEST_CASE("1000hex-block-internal-bias: worst condition 8.45 falls below 7.5, no hex inverts",
          "[optimize][data]") {
  HexMesh m = read_hex_mesh(data("1000hex-block-internal-bias.vtk"));
  const OptimizeReport r = optimize_hex(m, OptimizeOptions{});
  CHECK(r.worst_condition_before == Approx(8.448).margin(0.01));
  CHECK(r.worst_condition_after < 7.5);
  CHECK(r.worst_scaled_jacobian_after >= r.worst_scaled_jacobian_before);
  CHECK(inverted_hexes(m) == 0);
}

TEST_CASE("pave2.e, whole boundary sliding: the average stage raises the average scaled Jacobian "
          "by > 0.015 to > 0.945 and keeps the worst scaled Jacobian and the worst condition number",
          "[optimize][data][average]") {
  const HexMesh input = read_hex_mesh(data("pave2.e.vtk"));
  HexMesh plain = input, averaged = input;
  OptimizeOptions o;
  o.average = false;
  const OptimizeReport a = optimize_hex(plain, o);
  o.average = true;
  const OptimizeReport b = optimize_hex(averaged, o);
  REQUIRE(a.inverted_after == 0);
  CHECK(b.inverted_after == 0);
  const double avg_a = a.after.scaled_jacobian.average;
  const double avg_b = b.after.scaled_jacobian.average;
  CHECK(avg_b > avg_a + 0.015);
  CHECK(avg_b > 0.945);  // 0.9484 measured
  CHECK(b.worst_scaled_jacobian_after >= a.worst_scaled_jacobian_after);
  CHECK(b.worst_condition_after <= a.worst_condition_after);
  REQUIRE(b.average_stage);
  check_average_pairs(*b.average_stage, a.after.scaled_jacobian.average);
  // Everything before the stage is the same run: the stage alone moved the vertices.
  CHECK(b.rounds == a.rounds);
}

TEST_CASE("cub_fru: worst condition 224.9 not higher, worst scaled Jacobian not lower, average "
          "scaled Jacobian at most 0.005 lower, no hex inverts",
          "[optimize][data]") {
  HexMesh m = read_hex_mesh(data("cub_fru.vtk"));
  OptimizeOptions o;
  o.max_seconds = 20;
  const OptimizeReport r = optimize_hex(m, o);
  CHECK(r.worst_condition_before == Approx(224.9).margin(0.1));
  CHECK(r.worst_condition_after <= r.worst_condition_before);
  CHECK(r.after.scaled_jacobian.average >=
        r.before.scaled_jacobian.average - 0.005);
  CHECK(r.worst_scaled_jacobian_after >= r.worst_scaled_jacobian_before);
  CHECK(inverted_hexes(m) == 0);
}

TEST_CASE("bunny --surface-tolerance 1 --feature-angle 40: 45 inverted -> 0, boundary within 0.6 "
          "mean edge lengths of the input surface, at most 60 boundary vertices off it",
          "[optimize][data]") {
  // Measured: 0 inverted, worst SJ 0.0043, surface distance 0.52 mean edge lengths (a face
  // centre), 50 of the 449 moved boundary vertices farther than 1 % of h from the input surface.
  HexMesh m = read_hex_mesh(data("bunny.vtk"));
  OptimizeOptions o;
  o.surface_tolerance = 1;  // lifting off the surface allowed (the mesh is a few units wide)
  // At 30 degrees the noisy scan has feature corners around 3 inverted hexes whose vertices are
  // all corners (unfixable); 40 degrees leaves them free.
  o.feature_angle_deg = 40;
  o.max_seconds = 1e6;  // stops by itself: the result must not depend on the machine's speed
  const OptimizeReport r = optimize_hex(m, o);
  CHECK(r.inverted_before == 45);
  CHECK(r.unfixable.empty());
  CHECK(r.inverted_after == 0);
  CHECK(inverted_hexes(m) == 0);
  CHECK(r.worst_scaled_jacobian_after > 0);
  CHECK(r.max_surface_distance_relative < 0.6);
  REQUIRE(r.boundary_vertices_off_surface);
  CHECK(*r.boundary_vertices_off_surface <= 60);
}

TEST_CASE("bunny --surface-tolerance 1 with features at 70 degrees: 45 inverted -> 0, boundary within 0.8 "
          "mean edge lengths of the input surface",
          "[optimize][data]") {
  // Fewer features (measured: 0 inverted, surface distance 0.72 mean edge lengths; 0.39 while
  // the ends of fading curves were fixed corners, docs/METHOD.md §10.1).
  HexMesh m = read_hex_mesh(data("bunny.vtk"));
  OptimizeOptions o;
  o.surface_tolerance = 1;  // lifting off the surface allowed (the mesh is a few units wide)
  o.feature_angle_deg = 70;
  o.max_seconds = 1e6;  // stops by itself: the result must not depend on the machine's speed
  const OptimizeReport r = optimize_hex(m, o);
  CHECK(r.inverted_before == 45);
  CHECK(r.inverted_after == 0);
  CHECK(inverted_hexes(m) == 0);
  CHECK(r.worst_scaled_jacobian_after > 0);
  CHECK(r.max_surface_distance_relative < 0.8);
}

TEST_CASE("molecule, boundary fixed: 89 inverted -> at most 2, and every hex left is listed as "
          "unfixable with its reason",
          "[optimize][data]") {
  // Measured: 2 left (hexes 9551 and 10463), each with a corner whose boundary face is not
  // convex there, so its Jacobian is positive only if an interior vertex leaves the domain.
  HexMesh m = read_hex_mesh(data("molecule.vtk"));
  OptimizeOptions o;
  o.fixed_boundary = true;
  o.max_seconds = 1e6;  // stops by itself
  const OptimizeReport r = optimize_hex(m, o);
  CHECK(r.inverted_before == 89);
  CHECK(r.inverted_after <= 2);
  CHECK(r.stop_reason == OptimizeStop::no_improvement);
  const auto q = hex_mesh_quality(m);
  std::size_t listed = 0;
  for (const UnfixableElement& u : r.unfixable) {
    CHECK(q[u.element].inverted);
    CHECK(u.reason.find("not convex") != std::string::npos);
    CHECK(u.reason.find("without --fixed-boundary") != std::string::npos);
    ++listed;
  }
  CHECK(listed == r.inverted_after);
}

TEST_CASE("molecule, no budget, boundary exactly on its own surface: its folded boundary quads "
          "are unfolded first, 89 inverted -> 0, worst scaled Jacobian >= 0.5, every boundary "
          "vertex within 1e-9 of the diagonal, no feature found on its smooth isosurface",
          "[optimize][data]") {
  // Measured: 0 inverted, worst 0.674, average 0.886, 1 round of the boundary stage; before the
  // fold rule of detect_features and the boundary stage, 2 hexes stayed inverted (-0.248) with
  // 10 "corners" and 10 "curve vertices" that were folds of the isosurface.
  const HexMesh input = read_hex_mesh(data("molecule.vtk"));
  HexMesh m = input;
  OptimizeOptions o;
  const OptimizeReport r = optimize_hex(m, o);
  CHECK(r.inverted_before == 89);
  REQUIRE(r.boundary_unfold_rounds);
  CHECK(*r.boundary_unfold_rounds >= 1);
  CHECK(r.inverted_after == 0);
  CHECK(inverted_hexes(m) == 0);
  CHECK(r.worst_scaled_jacobian_after >= 0.5);
  REQUIRE(r.surface_domain);
  CHECK(r.surface_domain->corners == 0);
  CHECK(r.surface_domain->curve_vertices == 0);
  REQUIRE(r.max_surface_distance_diagonal);
  CHECK(*r.max_surface_distance_diagonal <= 1e-9);
}

TEST_CASE("molecule --surface-tolerance 1: 89 inverted -> 0, boundary within 0.3 mean edge lengths of "
          "the input surface, at most 30 boundary vertices off it",
          "[optimize][data]") {
  // Measured: 0 inverted, worst SJ 0.0010, distance 0.16 mean edge lengths, 16 of the 2,627
  // moved boundary vertices farther than 1 % of h from the input surface.
  HexMesh m = read_hex_mesh(data("molecule.vtk"));
  OptimizeOptions o;
  o.surface_tolerance = 1;  // lifting off the surface allowed (the mesh is a few units wide)
  o.max_seconds = 1e6;
  const OptimizeReport r = optimize_hex(m, o);
  CHECK(r.inverted_after == 0);
  CHECK(r.worst_scaled_jacobian_after > 0);
  CHECK(r.max_surface_distance_relative < 0.3);
  REQUIRE(r.boundary_vertices_off_surface);
  CHECK(*r.boundary_vertices_off_surface <= 30);
}

// Untangling and shape optimisation on generated grids: one inverted hex, mesh-unit
// independence, never worse.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "improve/pipeline.h"
#include "mesh/generators.h"
#include "mesh/surface_domain.h"
#include "metrics/hex_quality.h"
#include "metrics/mesh_quality.h"
#include "optimize/optimize_mesh.h"

using namespace hexflow;

namespace {

int count_inverted(const HexMesh& m) {
  int n = 0;
  for (const HexQuality& q : hex_mesh_quality(m)) n += q.inverted || q.scaled_jacobian <= 0;
  return n;
}

double worst_sj(const HexMesh& m) {
  double w = 1;
  for (const HexQuality& q : hex_mesh_quality(m)) w = std::min(w, q.scaled_jacobian);
  return w;
}

// 6x6x6 unit grid whose centre vertex is pushed through the far corner of one of its hexes:
// exactly one hex is inverted.
HexMesh grid_with_one_inverted_hex() {
  HexMesh m = make_grid(6, 6, 6, Vec3(0, 0, 0), Vec3(6, 6, 6));
  int centre = -1;
  for (std::size_t v = 0; v < m.num_vertices(); ++v)
    if ((m.point(static_cast<int>(v)) - Vec3(3, 3, 3)).norm() < 1e-9) centre = static_cast<int>(v);
  REQUIRE(centre >= 0);
  m.points()[centre] = Vec3(3.55, 3.55, 3.55) + Vec3(0.5, 0.5, 0.5);
  return m;
}

}  // namespace

TEST_CASE("one inverted hex in a grid is fixed with the boundary held, no hex ends below 0.5",
          "[optimize]") {
  HexMesh m = grid_with_one_inverted_hex();
  REQUIRE(count_inverted(m) >= 1);
  INFO("inverted at the start: " << count_inverted(m));
  const std::vector<Vec3> before = m.points();
  OptimizeOptions o;
  o.fixed_boundary = true;
  const OptimizeReport r = optimize_hex(m, o);
  CHECK(r.inverted_before >= 1);
  CHECK(count_inverted(m) == 0);
  CHECK(r.inverted_after == 0);
  CHECK(worst_sj(m) > 0.5);
  // Boundary vertices did not move.
  const HexTopology& t = m.topology();
  for (int v : t.boundary_vertices) CHECK(m.point(v) == before[v]);
}

TEST_CASE("start_points: the caller's copy of the start gives the same bytes and the same "
          "vertices_moved as the run's own copy, and a copy that differs by one coordinate is "
          "refused with MeshError before anything moves",
          "[optimize]") {
  const HexMesh start = grid_with_one_inverted_hex();
  HexMesh a = start, b = start;
  OptimizeOptions o;
  const OptimizeReport ra = optimize_hex(a, o);
  const std::vector<Vec3> held = start.points();
  o.start_points = &held;
  const OptimizeReport rb = optimize_hex(b, o);
  CHECK(a.points() == b.points());
  CHECK(ra.vertices_moved == rb.vertices_moved);
  CHECK(ra.vertices_moved > 0);
  CHECK(ra.boundary_vertices_moved == rb.boundary_vertices_moved);
  std::vector<Vec3> wrong = start.points();
  wrong[7].x() += 1e-12;
  o.start_points = &wrong;
  HexMesh c = start;
  CHECK_THROWS_AS(optimize_hex(c, o), MeshError);
  CHECK(c.points() == start.points());
}

TEST_CASE("mesh-unit independence: a perturbed grid scaled by 1e-3, 0.03 and 1e3 is untangled "
          "like the unit one (0 inverted, worst scaled Jacobian within 1e-3, worst condition "
          "within 1 %, positions within 5 % of the mean edge length)",
          "[optimize]") {
  HexMesh base = make_grid(6, 6, 6, Vec3(0, 0, 0), Vec3(1, 1, 1));
  perturb_interior(base, 0.45, 11);
  REQUIRE(count_inverted(base) > 0);
  OptimizeOptions o;
  o.fixed_boundary = true;
  o.max_seconds = 1e6;  // no time limit: the result must not depend on the machine's speed
  HexMesh ref = base;
  const OptimizeReport rr = optimize_hex(ref, o);
  REQUIRE(rr.inverted_after == 0);
  for (double scale : {1e-3, 0.03, 1e3}) {
    INFO("scale " << scale);
    HexMesh m = base;
    for (Vec3& p : m.points()) p *= scale;
    const OptimizeReport r = optimize_hex(m, o);
    CHECK(r.inverted_after == 0);
    // Every bound is relative to the local size, so the solves are the same up to rounding;
    // rounding differences steer the non-convex solves to nearby (not identical) points.
    CHECK(r.worst_scaled_jacobian_after == Approx(rr.worst_scaled_jacobian_after).margin(1e-3));
    CHECK(r.worst_condition_after == Approx(rr.worst_condition_after).epsilon(1e-2));
    CHECK(r.patches_accepted > 0);
    // Positions: the same up to the scale within 5 % of the mean edge length (0.2 here;
    // measured: at most 0.0074, i.e. 3.7 %; exact at power-of-two scales, see below).
    double worst = 0;
    for (std::size_t v = 0; v < m.num_vertices(); ++v)
      worst = std::max(worst, (m.points()[v] / scale - ref.points()[v]).norm());
    CHECK(worst < 0.05 * 0.2);
  }
}

TEST_CASE("mesh-unit independence: scaled by 2^10, 2^-10 and 1/8 (exact in floating point), the "
          "result is the unit result scaled, bit for bit",
          "[optimize]") {
  // A power-of-two scale changes no rounding anywhere, so any difference would be a constant
  // in mesh units somewhere in the optimiser.
  HexMesh base = make_grid(6, 6, 6, Vec3(0, 0, 0), Vec3(1, 1, 1));
  perturb_interior(base, 0.45, 11);
  OptimizeOptions o;
  o.max_seconds = 1e6;
  HexMesh ref = base;
  optimize_hex(ref, o);
  for (double scale : {1024.0, 1.0 / 1024, 0.125}) {
    INFO("scale " << scale);
    HexMesh m = base;
    for (Vec3& p : m.points()) p *= scale;
    const OptimizeReport r = optimize_hex(m, o);
    CHECK(r.inverted_after == 0);
    std::size_t differ = 0;
    for (std::size_t v = 0; v < m.num_vertices(); ++v) differ += m.points()[v] != ref.points()[v] * scale;
    CHECK(differ == 0);
  }
}

TEST_CASE("optimize with a surface domain: a feature_angle_deg that differs from the domain's is an "
          "OptionsError naming the field, not ignored, and so is a pipeline whose flow or "
          "optimiser angle differs from surface_domain's",
          "[optimize]") {
  HexMesh m = grid_with_one_inverted_hex();
  const std::vector<Vec3> input = m.points();
  SurfaceDomainOptions d;
  d.feature_angle_deg = 40;
  const SurfaceDomain domain(m, d);
  OptimizeOptions o;
  o.domain = &domain;  // feature_angle_deg stays at its default, 30
  bool thrown = false;
  try {
    optimize_hex(m, o);
  } catch (const OptionsError& e) {
    thrown = true;
    CHECK(e.owner() == "OptimizeOptions");
    CHECK(e.field() == "feature_angle_deg");
    CHECK_THAT(e.problem(), Catch::Contains("(40)") && Catch::Contains("got 30"));
  }
  CHECK(thrown);
  CHECK(m.points() == input);
  o.feature_angle_deg = 40;
  const OptimizeReport r = optimize_hex(m, o);
  CHECK(r.inverted_after == 0);

  // The pipeline builds the domain from surface_domain and hands it to both stages: angles of
  // theirs that differ are not dropped either (the CLI and Python set all three alike).
  m.points() = input;
  PipelineOptions p;
  p.mode = PipelineMode::optimize;
  p.surface_domain.feature_angle_deg = 40;
  CHECK_THROWS_WITH(run_pipeline(m, p), Catch::Contains("OptimizeOptions: feature_angle_deg"));
  p.mode = PipelineMode::flow;
  CHECK_THROWS_WITH(run_pipeline(m, p), Catch::Contains("HexFlowOptions: surface.feature_angle_deg"));
  CHECK(m.points() == input);
  p.flow.surface.feature_angle_deg = p.optimize.feature_angle_deg = 40;
  p.mode = PipelineMode::combined;
  CHECK(run_pipeline(m, p).after.inverted == 0);
}

TEST_CASE("an almost perfect mesh costs little: a perturbed 12^3 grid reaches a worst scaled "
          "Jacobian above 0.9999 with fewer than 200 patches solved",
          "[optimize]") {
  // Near the optimum the max-min band narrows with 1 - worst, and the average stage stops
  // when its energy bounds the gain below 1e-4 (docs/METHOD.md §9). With a fixed band of 0.02
  // every element of the grid becomes a seed once the worst passes 0.98.
  HexMesh m = make_grid(12, 12, 12, Vec3(0, 0, 0), Vec3(1, 1, 1));
  perturb_interior(m, 0.35, 1);
  OptimizeOptions o;
  o.fixed_boundary = true;
  o.max_seconds = 1e6;
  const OptimizeReport r = optimize_hex(m, o);
  INFO("patches solved " << r.patches_solved << ", worst " << r.worst_scaled_jacobian_after);
  CHECK(r.inverted_after == 0);
  CHECK(worst_sj(m) > 0.9999);
  CHECK(r.patches_solved < 200);
}

TEST_CASE("folds that cannot be undone (every vertex pinned): the patient attempt runs, fixes "
          "nothing and is undone, leaving the first attempt's report (each fold listed once)",
          "[optimize]") {
  HexMesh m = grid_with_one_inverted_hex();
  const int inverted = count_inverted(m);
  REQUIRE(inverted >= 1);
  SurfaceDomainOptions so;
  so.pinned.assign(m.num_vertices(), 0);
  const auto q = hex_mesh_quality(m);
  for (std::size_t h = 0; h < m.num_hexes(); ++h)
    if (q[h].inverted || q[h].scaled_jacobian <= 0)
      for (int v : m.hex(static_cast<int>(h))) so.pinned[v] = 1;
  const SurfaceDomain domain(m, so);
  const std::vector<Vec3> before = m.points();
  OptimizeOptions o;
  o.domain = &domain;
  const OptimizeReport r = optimize_hex(m, o);
  CHECK(r.inverted_before == static_cast<std::size_t>(inverted));
  CHECK(r.inverted_after == static_cast<std::size_t>(inverted));
  REQUIRE(r.patient_attempt);
  CHECK(*r.patient_attempt == "undone");
  CHECK(r.unfixable.size() == static_cast<std::size_t>(inverted));
  for (std::size_t v = 0; v < m.num_vertices(); ++v)
    if (so.pinned[v]) CHECK(m.point(static_cast<int>(v)) == before[v]);
  // The valid hexes around the folds are improved all the same.
  double worst_valid = 1;
  for (const HexQuality& hq : hex_mesh_quality(m))
    if (!hq.inverted && hq.scaled_jacobian > 0) worst_valid = std::min(worst_valid, hq.scaled_jacobian);
  CHECK(worst_valid > 0.2);
}

// The named parts of the optimiser, tested directly: patch selection (disjoint patches), the
// acceptance rule of a patch, and the stopping rules of the rounds.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <set>
#include <string>

#include "mesh/generators.h"
#include "mesh/io/mesh_io.h"
#include "mesh/surface_domain.h"
#include "metrics/mesh_quality.h"
#include "optimize/optimize_mesh.h"
#include "optimize/optimize_patches.h"
#include "optimize/patches.h"
#include "optimize/surface_constraint.h"

using namespace hexflow;

namespace {

std::string data(const std::string& name) { return std::string(HEXFLOW_DATA_DIR) + "/" + name; }

PatchStats stats(int broken, double sj, double sj_valid, double cond) {
  PatchStats s;
  s.broken = broken;
  s.sj = sj;
  s.sj_valid = sj_valid;
  s.cond = cond;
  s.conds = {cond};
  s.broken_flags.assign(4, 0);
  for (int i = 0; i < broken; ++i) s.broken_flags[i] = 1;
  return s;
}

}  // namespace

TEST_CASE("build_patches on pave2.e's 300 worst hexes at 1-3 rings: 0 elements in two patches, "
          "0 free vertices with an element outside their patch, 0 elements seeing another "
          "patch's free vertex",
          "[optimize][parts]") {
  const HexMesh m = read_hex_mesh(data("pave2.e.vtk"));
  const HexTopology& topo = m.topology();
  std::vector<int> ev;
  for (std::size_t h = 0; h < m.num_hexes(); ++h)
    for (int k = 0; k < 8; ++k) ev.push_back(m.hex(static_cast<int>(h))[k]);
  std::vector<char> movable(m.num_vertices(), 0);
  for (std::size_t v = 0; v < m.num_vertices(); ++v) movable[v] = !topo.is_boundary_vertex[v];
  const auto q = hex_mesh_quality(m);
  std::vector<int> seeds(m.num_hexes());
  for (std::size_t h = 0; h < seeds.size(); ++h) seeds[h] = static_cast<int>(h);
  std::stable_sort(seeds.begin(), seeds.end(),
                   [&](int a, int b) { return q[a].scaled_jacobian < q[b].scaled_jacobian; });
  seeds.resize(300);
  for (int rings = 1; rings <= 3; ++rings) {
    const PatchSelection sel = build_patches(element_list(m.hexes()), topo.vertex_hexes, movable, seeds, rings, 200);
    REQUIRE(!sel.patches.empty());
    std::vector<int> owner(m.num_hexes(), -1), free_owner(m.num_vertices(), -1);
    long shared = 0, outside = 0, sees_other = 0;
    for (std::size_t p = 0; p < sel.patches.size(); ++p) {
      for (int e : sel.patches[p].elements) {
        shared += owner[e] >= 0;
        owner[e] = static_cast<int>(p);
      }
      for (int v : sel.patches[p].free_vertices) free_owner[v] = static_cast<int>(p);
    }
    for (std::size_t p = 0; p < sel.patches.size(); ++p) {
      for (int v : sel.patches[p].free_vertices)
        for (int e : topo.vertex_hexes.row(v)) outside += owner[e] != static_cast<int>(p);
      for (int e : sel.patches[p].elements)
        for (int k = 0; k < 8; ++k) {
          const int w = free_owner[ev[e * 8 + k]];
          sees_other += w >= 0 && w != static_cast<int>(p);
        }
    }
    INFO("rings " << rings);
    CHECK(shared == 0);
    CHECK(outside == 0);
    CHECK(sees_other == 0);
    // Every seed is in a patch or deferred.
    std::set<int> covered(sel.deferred.begin(), sel.deferred.end());
    for (const Patch& p : sel.patches) covered.insert(p.seeds.begin(), p.seeds.end());
    CHECK(covered.size() == seeds.size());
  }
}

TEST_CASE("FreedomTable: every vertex of a new table is fixed, a sliding vertex gives back its "
          "directions bit for bit, a vertex set free (3) or fixed (0) has zero directions, and "
          "re-setting a sliding vertex reuses its slot",
          "[optimize][parts]") {
  FreedomTable t(5);
  REQUIRE(t.size() == 5);
  for (std::size_t v = 0; v < 5; ++v) CHECK(t.dofs(v) == 0);
  VertexFreedom plane;
  plane.dofs = 2;
  plane.a = Vec3(0.6, 0.8, 0);
  plane.b = Vec3(0, 0, 1);
  VertexFreedom line;
  line.dofs = 1;
  line.a = Vec3(1, 0, 0);
  t.set(1, plane);
  t.set(3, line);
  t.set_dofs(2, 3);
  CHECK(t[1].dofs == 2);
  CHECK(t[1].a == plane.a);
  CHECK(t[1].b == plane.b);
  CHECK(t[3].dofs == 1);
  CHECK(t[3].a == line.a);
  CHECK(t[2].dofs == 3);
  CHECK(t[2].a == Vec3::Zero());
  CHECK(t[0].a == Vec3::Zero());
  t.set(1, line);  // the same slot, new directions
  CHECK(t[1].dofs == 1);
  CHECK(t[1].a == line.a);
  t.set_dofs(1, 0);  // held: no directions any more
  CHECK(t.dofs(1) == 0);
  CHECK(t[1].a == Vec3::Zero());
}

TEST_CASE("split_patch cuts a 20x20x20 grid into blocks of at most 1,000 hexes: every hex in "
          "exactly one block, 0 free vertices with a hex outside their block, and the two "
          "shifts together free at least 95 % of the patch's free vertices",
          "[optimize][parts]") {
  HexMesh m = make_grid(20, 20, 20, Vec3(0, 0, 0), Vec3(1, 1, 1));
  const HexTopology& topo = m.topology();
  Patch whole;
  for (std::size_t h = 0; h < m.num_hexes(); ++h) whole.elements.push_back(static_cast<int>(h));
  for (std::size_t v = 0; v < m.num_vertices(); ++v) {
    whole.vertices.push_back(static_cast<int>(v));
    if (!topo.is_boundary_vertex[v]) whole.free_vertices.push_back(static_cast<int>(v));
  }
  std::vector<char> freed(m.num_vertices(), 0);
  for (int shift = 0; shift < 2; ++shift) {
    const std::vector<Patch> blocks = split_patch(element_list(m.hexes()), m.points(), whole, 1000, shift);
    INFO("shift " << shift);
    CHECK(blocks.size() == 8);
    std::vector<int> owner(m.num_hexes(), -1);
    long shared = 0, outside = 0, largest = 0, free_total = 0;
    for (std::size_t b = 0; b < blocks.size(); ++b) {
      CHECK(std::is_sorted(blocks[b].elements.begin(), blocks[b].elements.end()));
      largest = std::max<long>(largest, static_cast<long>(blocks[b].elements.size()));
      for (int e : blocks[b].elements) {
        shared += owner[e] >= 0;
        owner[e] = static_cast<int>(b);
      }
    }
    for (std::size_t b = 0; b < blocks.size(); ++b)
      for (int v : blocks[b].free_vertices) {
        ++free_total;
        freed[v] = 1;
        CHECK(!topo.is_boundary_vertex[v]);
        for (int e : topo.vertex_hexes.row(v)) outside += owner[e] != static_cast<int>(b);
      }
    CHECK(shared == 0);
    CHECK(std::count(owner.begin(), owner.end(), -1) == 0);
    CHECK(largest <= 1000);
    CHECK(outside == 0);
    // One cut alone holds the vertices on its cuts: well below all of them are free.
    CHECK(free_total < static_cast<long>(whole.free_vertices.size()));
  }
  long freed_count = 0;
  for (int v : whole.free_vertices) freed_count += freed[v];
  // 96.6 % measured; the rest lie where a cut of one shift crosses a cut of the other.
  CHECK(freed_count >= 0.95 * static_cast<double>(whole.free_vertices.size()));
  // A patch that fits is returned whole.
  const std::vector<Patch> one = split_patch(element_list(m.hexes()), m.points(), whole, 8000, 0);
  REQUIRE(one.size() == 1);
  CHECK(one[0].free_vertices == whole.free_vertices);
}

TEST_CASE("acceptance rule: 1 fewer broken is a gain, a fold traded for another, a worst 0.01 "
          "lower or a condition 1 % higher is not, max-min takes a worst 0.05 higher with the "
          "condition up to its cap, not 1 % above it",
          "[optimize][parts]") {
  const AcceptanceRule classic{false, 0}, maxmin{true, 10};
  CHECK(patch_improves(stats(1, -0.2, 0.3, 5), stats(2, -0.5, 0.4, 4), classic));
  PatchStats traded = stats(1, -0.1, 0.4, 4), before = stats(1, -0.2, 0.4, 4);
  traded.broken_flags = {0, 1, 0, 0};
  CHECK_FALSE(patch_improves(traded, before, classic));
  CHECK(patch_improves(stats(1, -0.1, 0.4, 4), before, classic));  // the same fold, less bad
  CHECK_FALSE(patch_improves(stats(0, 0.29, 0.29, 3), stats(0, 0.3, 0.3, 4), classic));
  CHECK_FALSE(patch_improves(stats(0, 0.35, 0.35, 4.04), stats(0, 0.3, 0.3, 4), classic));
  CHECK(patch_improves(stats(0, 0.3, 0.3, 3.9), stats(0, 0.3, 0.3, 4), classic));
  CHECK(patch_improves(stats(0, 0.35, 0.35, 9.9), stats(0, 0.3, 0.3, 4), maxmin));
  CHECK_FALSE(patch_improves(stats(0, 0.35, 0.35, 10.1), stats(0, 0.3, 0.3, 4), maxmin));
  CHECK_FALSE(patch_improves(stats(0, 0.3, 0.3, 3), stats(0, 0.3, 0.3, 4), maxmin));
  PatchStats skipped = stats(0, 0.4, 0.4, 3);
  skipped.skipped_bad_corners = 1;
  CHECK_FALSE(patch_improves(skipped, stats(0, 0.3, 0.3, 4), classic));
}

TEST_CASE("stopping rules: a grid of cubes takes 0 rounds, pave2.e with a target of 0.3 ends "
          "the max-min stage at 'target' with the worst >= 0.3, without it the max-min stage "
          "ends by itself, the worst no lower",
          "[optimize][parts]") {
  HexMesh grid = make_grid(4, 4, 4, Vec3(0, 0, 0), Vec3(4, 4, 4));
  const OptimizeReport g = optimize_hex(grid, OptimizeOptions{});
  CHECK(g.rounds == 0);
  CHECK(g.stop_reason == OptimizeStop::nothing_to_do);

  HexMesh a = read_hex_mesh(data("pave2.e.vtk"));
  HexMesh b = a;
  OptimizeOptions o;
  o.target_scaled_jacobian = 0.3;
  const OptimizeReport ra = optimize_hex(a, o);
  CHECK(ra.inverted_after == 0);
  CHECK(ra.max_min_stop == MaxMinStop::target);
  CHECK(ra.worst_scaled_jacobian_after >= 0.3);
  const OptimizeReport rb = optimize_hex(b, OptimizeOptions{});
  CHECK(rb.inverted_after == 0);
  CHECK(rb.max_min_stop == MaxMinStop::no_improvement);
  CHECK(rb.worst_scaled_jacobian_after >= ra.worst_scaled_jacobian_after);
}

TEST_CASE("clamp_to_surface: a face vertex 0.1 off a box ends 0.01 (the tolerance) from its "
          "closest point, on the segment to it, and a vertex within the tolerance and an interior "
          "vertex do not move",
          "[optimize][parts]") {
  HexMesh m = make_grid(3, 3, 3, Vec3(0, 0, 0), Vec3(1, 1, 1));
  const HexTopology& topo = m.topology();
  const SurfaceDomain domain(m, {});
  const SurfaceConstraint surface(domain);
  FreedomTable freedom(m.num_vertices());
  for (std::size_t v = 0; v < m.num_vertices(); ++v)
    if (!topo.is_boundary_vertex[v]) freedom.set_dofs(v, 3);
  for (std::size_t s = 0; s < topo.surface_to_mesh.size(); ++s)
    freedom.set(topo.surface_to_mesh[s], surface.freedom(static_cast<int>(s)));
  ElementMeshView view;
  view.elements = element_list(m.hexes());
  view.freedom = &freedom;
  view.surface = &surface;
  view.surface_index = &topo.mesh_to_surface;
  auto vertex_at = [&](const Vec3& x) {
    for (std::size_t v = 0; v < m.num_vertices(); ++v)
      if ((m.point(static_cast<int>(v)) - x).norm() < 1e-12) return static_cast<int>(v);
    return -1;
  };
  const Vec3 a_on(1.0 / 3, 1.0 / 3, 0), b_on(2.0 / 3, 1.0 / 3, 0), c(1.0 / 3, 1.0 / 3, 1.0 / 3);
  const int a = vertex_at(a_on), b = vertex_at(b_on), i = vertex_at(c);
  REQUIRE(a >= 0);
  REQUIRE(b >= 0);
  REQUIRE(i >= 0);
  REQUIRE(freedom.dofs(a) == 2);
  REQUIRE(freedom.dofs(i) == 3);
  std::vector<Vec3> p = m.points();
  p[a] = a_on + Vec3(0, 0, -0.1);  // 0.1 from its closest point a_on, outside the box
  p[b] = b_on + Vec3(0, 0, -0.005);    // within the tolerance
  p[i] = c + Vec3(0.05, 0.05, 0.05);
  const std::vector<Vec3> before = p;
  CHECK(clamp_to_surface(view, p, 0.01) == 1);
  CHECK((p[a] - a_on).norm() <= 0.01);
  CHECK((p[a] - a_on).norm() >= 0.01 * (1 - 1e-6));
  CHECK((p[a] - a_on).cross(before[a] - a_on).norm() <= 1e-12);  // on the segment
  CHECK(domain.distance(p[a]) <= 0.01);
  CHECK(p[b] == before[b]);
  CHECK(p[i] == before[i]);
  // A tolerance of 0 clamps nothing (exactly on the surface is the exact run's business).
  CHECK(clamp_to_surface(view, p, 0.0) == 0);
}

TEST_CASE("bunny, no budget, --surface-tolerance 1e-4: no boundary vertex ends farther than "
          "1e-4 from the surface, and where the soft run cannot do that without breaking hexes the "
          "result is the exact run's, bit for bit",
          "[optimize][data]") {
  // Measured: the soft run left 60 vertices up to 0.01 off the surface (100 times the
  // tolerance) before the clamp; put at the tolerance they broke 9 hexes, so the run is redone
  // with the boundary on the surface (1 hex left inverted, as the exact run).
  const HexMesh input = read_hex_mesh(data("bunny.vtk"));
  HexMesh exact = input, soft = input;
  OptimizeOptions o;
  const OptimizeReport re = optimize_hex(exact, o);
  o.surface_tolerance = 1e-4;
  const OptimizeReport rs = optimize_hex(soft, o);
  REQUIRE(rs.exact_surface_rerun);
  CHECK(*rs.exact_surface_rerun);
  CHECK(!re.exact_surface_rerun);
  const SurfaceDomain domain(input, {});
  double dmax = 0;
  for (int v : input.topology().boundary_vertices) dmax = std::max(dmax, domain.distance(soft.point(v)));
  CHECK(dmax <= 1e-4);
  REQUIRE(rs.boundary_vertices_off_surface);
  CHECK(*rs.boundary_vertices_off_surface == 0);
  CHECK(soft.points() == exact.points());
  CHECK(rs.inverted_after == re.inverted_after);
}

// The named parts of the optimiser, tested directly: patch selection (disjoint patches), the
// acceptance rule of a patch, and the stopping rules of the rounds.
#include <catch2/catch.hpp>

#include <algorithm>
#include <set>
#include <string>

#include "mesh/generators.h"
#include "mesh/io/mesh_io.h"
#include "metrics/mesh_quality.h"
#include "optimize/optimize_mesh.h"
#include "optimize/optimize_patches.h"
#include "optimize/patches.h"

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
    const PatchSelection sel = build_patches(ev, 8, topo.vertex_hexes, movable, seeds, rings, 200);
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

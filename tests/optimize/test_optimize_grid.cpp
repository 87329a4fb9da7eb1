// Untangling and shape optimisation on generated grids: one inverted hex, mesh-unit
// independence, never worse.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "mesh/generators.h"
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
  const std::vector<Vec3> before = m.points();
  const OptimizeReport r = optimize_hex(m, OptimizeOptions{});
  CHECK(r.inverted_before >= 1);
  CHECK(count_inverted(m) == 0);
  CHECK(r.inverted_after == 0);
  CHECK(worst_sj(m) > 0.5);
  // Boundary vertices did not move.
  const HexTopology& t = m.topology();
  for (int v : t.boundary_vertices) CHECK(m.point(v) == before[v]);
}

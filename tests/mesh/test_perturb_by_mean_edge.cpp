// perturb_interior_by_mean_edge: the step length of every vertex and the spread of directions.
#include <catch2/catch.hpp>

#include <cmath>

#include "mesh/errors.h"
#include "mesh/generators.h"

using namespace hexflow;

namespace {

// Mean length of the edges at each vertex (0 for a vertex without edges).
std::vector<double> mean_edge(const HexMesh& mesh) {
  const HexTopology& t = mesh.topology();
  std::vector<double> h(mesh.num_vertices(), 0.0);
  for (std::size_t v = 0; v < mesh.num_vertices(); ++v) {
    double sum = 0;
    for (int w : t.vertex_vertices.row(v)) sum += (mesh.point(w) - mesh.point(static_cast<int>(v))).norm();
    if (t.vertex_vertices.size(v) > 0) h[v] = sum / static_cast<double>(t.vertex_vertices.size(v));
  }
  return h;
}

}  // namespace

TEST_CASE("perturb_interior_by_mean_edge moves every interior vertex by fraction x mean edge within 1e-12, boundary by 0",
          "[generators]") {
  HexMesh mesh = make_graded_grid(9, 4.0);  // edge lengths vary by 4x across the box
  twist_about_z(mesh, 30);
  const HexMesh input = mesh;
  const std::vector<double> h = mean_edge(input);
  const double fraction = 0.4;
  perturb_interior_by_mean_edge(mesh, fraction, 5);
  const HexTopology& t = input.topology();
  int interior = 0;
  double worst = 0;
  for (std::size_t v = 0; v < mesh.num_vertices(); ++v) {
    const double moved = (mesh.points()[v] - input.points()[v]).norm();
    if (t.is_boundary_vertex[v]) {
      REQUIRE(moved == 0.0);
      continue;
    }
    ++interior;
    worst = std::max(worst, std::abs(moved - fraction * h[v]) / h[v]);
  }
  CHECK(interior == 8 * 8 * 8);
  CHECK(worst < 1e-12);
}

TEST_CASE("perturb_interior_by_mean_edge directions: mean unit step below 0.1 over 1331 vertices, same seed same mesh",
          "[generators]") {
  HexMesh a = make_grid(12, 12, 12, Vec3(0, 0, 0), Vec3(1, 1, 1));
  const HexMesh input = a;
  HexMesh b = a, c = a;
  perturb_interior_by_mean_edge(a, 0.25, 9);
  perturb_interior_by_mean_edge(b, 0.25, 9);
  perturb_interior_by_mean_edge(c, 0.25, 10);
  const HexTopology& t = input.topology();
  Vec3 mean = Vec3::Zero();
  int n = 0, differ = 0;
  for (std::size_t v = 0; v < a.num_vertices(); ++v) {
    REQUIRE(a.points()[v] == b.points()[v]);
    if (t.is_boundary_vertex[v]) continue;
    mean += (a.points()[v] - input.points()[v]).normalized();
    differ += a.points()[v] != c.points()[v];
    ++n;
  }
  CHECK(n == 11 * 11 * 11);
  CHECK((mean / n).norm() < 0.1);
  CHECK(differ == n);
}

TEST_CASE("perturb_interior_by_mean_edge rejects a negative fraction", "[generators]") {
  HexMesh mesh = make_grid(2, 2, 2, Vec3(0, 0, 0), Vec3(1, 1, 1));
  CHECK_THROWS_AS(perturb_interior_by_mean_edge(mesh, -0.1, 1), OptionsError);
}

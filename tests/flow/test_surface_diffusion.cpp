// Surface diffusion flow (docs/METHOD.md §4): a clean sphere stays, a noisy sphere is denoised with its
// volume kept, a bump on a plane flattens.
#include <catch2/catch.hpp>

#include <cmath>

#include "flow/laplace_beltrami.h"
#include "flow/surface_diffusion.h"
#include "flow/surface_flow.h"
#include "mesh/errors.h"
#include "mesh/generators.h"
#include "metrics/mesh_quality.h"

using namespace hexflow;

namespace {

struct RadiusStats {
  double mean = 0, sd = 0;
};

RadiusStats radius_stats(const QuadMesh& m) {
  RadiusStats s;
  for (const Vec3& p : m.points()) s.mean += p.norm();
  s.mean /= m.num_vertices();
  for (const Vec3& p : m.points()) s.sd += (p.norm() - s.mean) * (p.norm() - s.mean);
  s.sd = std::sqrt(s.sd / m.num_vertices());
  return s;
}

// Planar grid [-1,1]^2 with a Gaussian bump of height `height` and width `w` at the centre.
QuadMesh bump_plane(int n, double height, double w) {
  std::vector<Vec3> p;
  std::vector<Quad> q;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = -1 + 2.0 * i / n, y = -1 + 2.0 * j / n;
      p.emplace_back(x, y, height * std::exp(-(x * x + y * y) / (w * w)));
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i;
      q.push_back({a, a + 1, a + n + 2, a + n + 1});
    }
  return QuadMesh(p, q);
}

}  // namespace

// The discrete steady state of the cube-sphere is not exactly the sphere (docs/METHOD.md §4): the mesh
// settles within a distance of order h^2 and then stops. Measured largest total move over 100
// default steps: 1.1e-3 r (1538 vertices), 5.0e-4 r (3458), 2.8e-4 r (6146), 1.3e-4 r (13826),
// 7.3e-5 r (24578, used here); the largest move at the 100th step is below 1e-7 r.
TEST_CASE("surface diffusion keeps a clean sphere (24578 vertices): 100 default steps move no vertex "
          "by more than 1e-4 r", "[flow][diffusion]") {
  const double r = 1;
  QuadMesh m = make_cube_sphere(64, r);
  const std::vector<Vec3> start = m.points();
  const double dt = default_diffusion_dt(m);
  SurfaceDiffusion flow(m);
  SurfaceDiffusionStep last;
  for (int s = 0; s < 100; ++s) last = flow.step(m, dt);
  double worst = 0;
  for (std::size_t i = 0; i < start.size(); ++i) worst = std::max(worst, (m.point(i) - start[i]).norm());
  INFO("largest total move " << worst << ", last step " << last.largest_move);
  CHECK(worst < 1e-4 * r);
  CHECK(last.largest_move < 1e-6 * r);
}

TEST_CASE("surface flow --denoise on a noisy sphere (r = 1, 2 % noise): radius spread falls >= 4x, volume within "
          "0.1 %, mean radius within 0.5 %, no quad folds", "[flow][diffusion]") {
  QuadMesh m = make_cube_sphere(24, 1.0);
  add_normal_noise(m, 0.02, 1.0, 42);
  const RadiusStats before = radius_stats(m);
  const double v0 = enclosed_volume(m);
  SurfaceFlowOptions o;
  o.denoise = true;
  const SurfaceFlowReport rep = flow_surface(m, o);
  const SurfaceFlowReport& j = rep;
  const RadiusStats after = radius_stats(m);
  INFO("radius sd " << before.sd << " -> " << after.sd << ", mean " << after.mean);
  CHECK(before.sd / after.sd >= 4);
  CHECK(std::abs(enclosed_volume(m) - v0) < 1e-3 * std::abs(v0));
  CHECK(std::abs(after.mean - 1) < 5e-3);
  CHECK(j.inverted_after == 0);
  CHECK(j.quality_after.inverted == 0);
  CHECK(j.normal_steps.size() == 20);
  CHECK(std::abs(j.volume_change_relative) < 1e-3);
}

// A smooth bump (width 6 h) decays slowly at the default step h^4/2 (fourth-order flow: the rate
// falls with the fourth power of the feature size; measured 0.1 -> 0.091 in 20 default steps);
// the semi-implicit step is stable far beyond it (measured up to 1000x), so this uses 100x.
TEST_CASE("a bump on a plane flattens: its height falls by >= 2x in 20 steps of 100 h^4/2, the "
          "boundary stays", "[flow][diffusion]") {
  QuadMesh m = bump_plane(40, 0.1, 0.3);
  const std::vector<Vec3> start = m.points();
  const double h0 = m.point(20 * 41 + 20).z();
  SurfaceDiffusion flow(m);
  const double dt = 100 * default_diffusion_dt(m);
  for (int s = 0; s < 20; ++s) flow.step(m, dt);
  double top = 0;
  for (const Vec3& p : m.points()) top = std::max(top, p.z());
  INFO("bump height " << h0 << " -> " << top);
  CHECK(top < 0.5 * h0);
  const auto& bnd = m.topology().is_boundary_vertex;
  for (std::size_t i = 0; i < start.size(); ++i)
    if (bnd[i]) REQUIRE(m.point(i) == start[i]);
}

TEST_CASE("surface diffusion lowers a noisy surface's largest curvature by >= 3x", "[flow][diffusion]") {
  QuadMesh m = make_cube_sphere(16, 1.0);
  add_normal_noise(m, 0.02, 1.0, 5);
  auto largest_h = [](const QuadMesh& s) {
    LaplaceBeltrami lb(s);
    double hmax = 0;
    for (const Vec3& hn : lb.mean_curvature_normals()) hmax = std::max(hmax, hn.norm());
    return hmax;
  };
  const double before = largest_h(m);
  SurfaceDiffusion flow(m);
  const double dt = default_diffusion_dt(m);
  for (int s = 0; s < 20; ++s) flow.step(m, dt);
  const double after = largest_h(m);
  INFO("largest |H| " << before << " -> " << after);
  CHECK(before / after >= 3);
}

TEST_CASE("surface flow --denoise refuses a surface whose quads are not consistently oriented (MeshError naming "
          "an edge), and invalid options throw OptionsError", "[flow][diffusion]") {
  QuadMesh m = make_cube_sphere(4, 1.0);
  std::vector<Quad> q = m.quads();
  std::swap(q[0][1], q[0][3]);  // flip one quad
  m.set_quads(q);
  SurfaceFlowOptions o;
  o.denoise = true;
  CHECK_THROWS_AS(flow_surface(m, o), MeshError);
  CHECK_THROWS_WITH(flow_surface(m, o), Catch::Contains("edge of vertices"));
  QuadMesh s = make_cube_sphere(4, 1.0);
  SurfaceFlowOptions bad;
  bad.dt = -1;
  CHECK_THROWS_AS(flow_surface(s, bad), OptionsError);
  bad = {};
  bad.tangent_step = 0;
  CHECK_THROWS_AS(flow_surface(s, bad), OptionsError);
  bad = {};
  bad.feature_angle_deg = 0;
  CHECK_THROWS_AS(flow_surface(s, bad), OptionsError);
}

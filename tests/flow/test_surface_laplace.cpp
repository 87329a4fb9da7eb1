// Laplace–Beltrami operator on quads (docs/METHOD.md §2-3): area gradient, exactness on a plane,
// convergence of the mean-curvature normal on cube-spheres.
#include <catch2/catch.hpp>

#include <cmath>

#include "flow/laplace_beltrami.h"
#include "mesh/generators.h"

using namespace hexflow;

namespace {

// Planar grid on [0,1]^2 (z = 0) with interior vertices moved in the plane.
QuadMesh irregular_plane(int n, double jitter, std::uint64_t seed) {
  std::vector<Vec3> p;
  std::vector<Quad> q;
  Rng rng(seed);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      Vec3 x(double(i) / n, double(j) / n, 0);
      if (i > 0 && j > 0 && i < n && j < n)
        x += jitter / n * Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, 0);
      p.push_back(x);
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i;
      q.push_back({a, a + 1, a + n + 2, a + n + 1});
    }
  return QuadMesh(p, q);
}

}  // namespace

TEST_CASE("quad area gradient matches finite differences to 1e-7 relative", "[flow][laplace]") {
  Rng rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    std::array<Vec3, 4> p = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};
    for (auto& x : p) x += 0.3 * Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
    const QuadAreaGradient g = quad_area_gradient(p);
    REQUIRE(g.area == Approx(quad_area(p)).epsilon(1e-14));
    for (int c = 0; c < 4; ++c) {
      Vec3 grad = Vec3::Zero();
      for (int k = 0; k < 4; ++k) grad += g.w[c][k] * (p[k] - p[c]);
      Vec3 fd;
      const double eps = 1e-6;
      for (int a = 0; a < 3; ++a) {
        auto pp = p, pm = p;
        pp[c][a] += eps;
        pm[c][a] -= eps;
        fd[a] = (quad_area(pp) - quad_area(pm)) / (2 * eps);
      }
      CHECK((grad - fd).norm() <= 1e-7 * fd.norm());
    }
  }
}

TEST_CASE("Laplace-Beltrami is exact (zero to 1e-12) for linear functions on an irregular plane",
          "[flow][laplace]") {
  const QuadMesh m = irregular_plane(12, 0.5, 3);
  LaplaceBeltrami lb(m);
  std::vector<double> f(m.num_vertices());
  for (std::size_t i = 0; i < f.size(); ++i) f[i] = 2.0 * m.point(i).x() - 3.0 * m.point(i).y() + 0.7;
  const std::vector<double> lf = lb.apply(f);
  const auto& bnd = m.topology().is_boundary_vertex;
  double worst = 0;
  for (std::size_t i = 0; i < f.size(); ++i)
    if (!bnd[i]) worst = std::max(worst, std::abs(lf[i]));
  CHECK(worst < 1e-12);
  // The sparse matrix is the same operator.
  Eigen::VectorXd fv = Eigen::Map<Eigen::VectorXd>(f.data(), f.size());
  const Eigen::VectorXd mf = lb.scalar_matrix() * fv;
  double diff = 0;
  for (std::size_t i = 0; i < f.size(); ++i) diff = std::max(diff, std::abs(mf[i] - lf[i]));
  CHECK(diff < 1e-12);
}

// Measured: 0.00224 (1538 vertices), 0.000615 (6146), 0.000161 (24578), 4.12e-05 (98306); the
// coarsest levels (n = 4, 8) are not yet in the asymptotic range (ratios 2.5 and 3.3).
TEST_CASE("mean-curvature normal on cube-spheres of radius 2: error falls >= 3.5x per halving of h, "
          "< 1e-3 at 6146 vertices", "[flow][laplace]") {
  const double r = 2;
  std::vector<double> err;
  for (int n : {16, 32, 64, 128}) {
    const QuadMesh m = make_cube_sphere(n, r);
    LaplaceBeltrami lb(m);
    const std::vector<Vec3> hn = lb.mean_curvature_normals();
    double s = 0;
    for (std::size_t i = 0; i < hn.size(); ++i) s += (hn[i] - m.point(i).normalized() / r).norm();
    err.push_back(s / hn.size());
    INFO("n = " << n << " vertices " << m.num_vertices() << " mean error " << err.back());
    CHECK(err.back() < 1.0);
  }
  for (std::size_t k = 1; k < err.size(); ++k) {
    INFO("ratio " << err[k - 1] / err[k]);
    CHECK(err[k - 1] / err[k] >= 3.5);
  }
  CHECK(err[1] < 1e-3);  // n = 32: 6146 vertices
}

// Ceres cost functions of optimize/: analytic (autodiff) Jacobians against finite differences
// (ceres::GradientChecker), and their values on reference elements.
// Ceres (glog) defines CHECK too: include it first and let Catch's CHECK win.
#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#undef CHECK
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <vector>

#include "optimize/condition_cost.h"
#include "optimize/untangle_cost.h"

using namespace hexflow::optimize_detail;

namespace {

// Probes `cost` at the given blocks (3 doubles each) with ceres::GradientChecker; returns the
// error of the autodiff Jacobian against the numeric (Ridders) one, |J - J_fd|_F / |J_fd|_F over
// all blocks (entry-wise relative errors are meaningless for entries that are ~0).
double gradient_error(ceres::CostFunction* cost, std::vector<std::vector<double>> blocks) {
  std::unique_ptr<ceres::CostFunction> owned(cost);
  // GradientChecker differentiates with Ridders' extrapolation; its default first step (about a
  // third of the coordinates) would fold these elements, so it starts at 1e-6.
  ceres::NumericDiffOptions nd;
  nd.ridders_relative_initial_step_size = 1e-6;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(cost, no_manifolds, nd);
  std::vector<const double*> ptrs;
  for (auto& b : blocks) ptrs.push_back(b.data());
  ceres::GradientChecker::ProbeResults results;
  checker.Probe(ptrs.data(), 1e-5, &results);
  REQUIRE(results.return_value);
  double diff = 0, ref = 0;
  for (std::size_t k = 0; k < results.jacobians.size(); ++k) {
    diff += (results.jacobians[k] - results.numeric_jacobians[k]).squaredNorm();
    ref += results.numeric_jacobians[k].squaredNorm();
  }
  const double err = ref > 0 ? std::sqrt(diff / ref) : std::sqrt(diff);
  UNSCOPED_INFO("GradientChecker (Ridders) Jacobian error " << err);
  // Central differences (step 1e-6), entry by entry against the largest derivative.
  const int nr = cost->num_residuals();
  std::vector<double> r(nr), rp(nr), rm(nr);
  std::vector<std::vector<double>> J(blocks.size(), std::vector<double>(3 * nr));
  std::vector<double*> Jp;
  for (auto& j : J) Jp.push_back(j.data());
  REQUIRE(cost->Evaluate(ptrs.data(), r.data(), Jp.data()));
  double worst = 0, scale = 0;
  for (std::size_t k = 0; k < blocks.size(); ++k)
    for (int d = 0; d < 3; ++d) {
      const double h = 1e-6, x = blocks[k][d];
      blocks[k][d] = x + h;
      REQUIRE(cost->Evaluate(ptrs.data(), rp.data(), nullptr));
      blocks[k][d] = x - h;
      REQUIRE(cost->Evaluate(ptrs.data(), rm.data(), nullptr));
      blocks[k][d] = x;
      for (int i = 0; i < nr; ++i) {
        const double fd = (rp[i] - rm[i]) / (2 * h);
        worst = std::max(worst, std::abs(fd - J[k][3 * i + d]));
        scale = std::max(scale, std::abs(fd));
      }
    }
  UNSCOPED_INFO("central differences: max error " << worst << " of max derivative " << scale);
  CHECK(worst <= 1e-6 * std::max(scale, 1.0));
  return err;
}

// A distorted hex corner (corner, then its three edge neighbours), positive and inverted.
std::vector<std::vector<double>> corner(bool inverted) {
  if (inverted) return {{0.1, 0.2, 0.05}, {1.1, 0.3, -0.1}, {0.2, 0.9, 0.2}, {0.3, 0.1, -0.7}};
  return {{0.1, 0.2, 0.05}, {1.1, 0.3, -0.1}, {0.2, 0.9, 0.2}, {0.3, 0.1, 1.2}};
}

std::vector<std::vector<double>> hex(double twist) {
  const double ref[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                            {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  std::vector<std::vector<double>> b;
  for (int k = 0; k < 8; ++k)
    b.push_back({ref[k][0] + twist * ref[k][2] * (ref[k][1] - 0.5) + 0.03 * k,
                 ref[k][1] - twist * ref[k][2] * (ref[k][0] - 0.5), ref[k][2] + 0.02 * k * k});
  return b;
}

}  // namespace

TEST_CASE("untangle costs: autodiff gradients match finite differences (GradientChecker within 1e-6, central differences within 1e-6)",
          "[optimize][costs]") {
  const double eps_values[] = {1.0, 0.05, 1e-4};
  for (double eps : eps_values) {
    INFO("eps " << eps);
    CHECK(gradient_error(HexCornerUntangleCost::create(1.3, &eps, 0.5), corner(false)) < 1e-6);
    CHECK(gradient_error(HexCornerUntangleCost::create(1.3, &eps, 0.5), corner(true)) < 1e-6);
    CHECK(gradient_error(HexCentreUntangleCost::create(0.8, &eps, 0.5), hex(0.3)) < 1e-6);
    const double n[3] = {0, 0, 1};
    CHECK(gradient_error(QuadCornerUntangleCost::create(1.0, n, &eps, 0.5),
                         {{0, 0, 0}, {1, 0.1, 0}, {-0.2, 1, 0}}) < 1e-6);
    CHECK(gradient_error(QuadCornerUntangleCost::create(1.0, n, &eps, 0.5),
                         {{0, 0, 0}, {-0.2, 1, 0}, {1, 0.1, 0}}) < 1e-6);
  }
}

TEST_CASE("condition costs: autodiff gradients match finite differences (GradientChecker within 1e-6, central differences within 1e-6)",
          "[optimize][costs]") {
  const double inv_ref = 1 / 3.0;
  for (double half_p : {1.0, 4.0, 8.0}) {
    INFO("p " << 2 * half_p);
    // Scaled-Jacobian guard inactive (floor 0.2) and active (floor 0.999; the corners' scaled
    // Jacobians are about 0.8 and 0.86, away from the hinge).
    for (double floor : {0.2, 0.999}) {
      INFO("floor " << floor);
      CHECK(gradient_error(HexCornerConditionCost::create(&inv_ref, &half_p, floor),
                           corner(false)) < 1e-6);
      CHECK(gradient_error(HexCentreGuard::create(floor), hex(0.3)) < 1e-6);
      const double n[3] = {0, 0, 1};
      CHECK(gradient_error(QuadCornerConditionCost::create(&inv_ref, n, &half_p, floor),
                           {{0, 0, 0}, {1, 0, 0.01}, {0.6, 1, 0}}) < 1e-6);  // sj 0.857
    }
  }
}

TEST_CASE("cost values: untangle energy 1 on a unit cube corner at eps -> 0, condition 1, and "
          "false where a corner is inverted",
          "[optimize][costs]") {
  const double eps = 1e-9;
  const double c0[3] = {0, 0, 0}, a[3] = {1, 0, 0}, b[3] = {0, 1, 0}, d[3] = {0, 0, 1};
  const double dn[3] = {0, 0, -1};
  double r[2];
  HexCornerUntangleCost u(1.0, &eps, 0.5);
  REQUIRE(u(c0, a, b, d, r));
  CHECK(r[0] * r[0] == Approx(1.0).epsilon(1e-9));
  const double scaled_a[3] = {2e3, 0, 0}, scaled_b[3] = {0, 2e3, 0}, scaled_d[3] = {0, 0, 2e3};
  HexCornerUntangleCost us(1.0 / 2e3, &eps, 0.5);  // the same corner in other units
  REQUIRE(us(c0, scaled_a, scaled_b, scaled_d, r));
  CHECK(r[0] * r[0] == Approx(1.0).epsilon(1e-9));
  const double one = 1.0;
  HexCornerConditionCost k(&one, &one);
  REQUIRE(k(c0, a, b, d, r));
  CHECK(r[0] == Approx(1.0));
  CHECK(r[1] == 0.0);
  CHECK_FALSE(k(c0, a, b, dn, r));
  // The inverted corner's untangle energy is finite and larger than the cube's.
  REQUIRE(u(c0, a, b, dn, r));
  CHECK(std::isfinite(r[0]));
  CHECK(r[0] * r[0] > 10.0);
}

// The analytic energies of optimize/frame_energy.h (what the L-BFGS untangler and shape stage
// minimise) against their reference formulas, the autodiff functors of optimize/untangle_cost.h
// and optimize/condition_cost.h:
//   1. values: the element energies equal the sums of the squared functor residuals (1e-12);
//   2. gradients: the hand-written gradients match finite differences (ceres::GradientChecker
//      and central differences, entry by entry);
//   3. failure contract: the shape energies return false exactly when a frame in the mask has a
//      non-positive determinant.
// Ceres (glog) defines CHECK too: include it first and let Catch's CHECK win.
#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#undef CHECK
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "mesh/types.h"
#include "optimize/condition_cost.h"
#include "optimize/frame_energy.h"
#include "optimize/untangle_cost.h"

using namespace hexflow::optimize_detail;
using hexflow::kHexCornerNeighbors;

namespace {

struct Hex8 {
  std::string name;
  double x[8][3];
  double size;  // edge length of the undistorted cube (the untangler's target size)
};

struct Quad4 {
  std::string name;
  double x[4][3];
  double size;
};

constexpr double kCube[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
constexpr double kTheta = 0.5;

std::string num(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

std::string eps_label(double eps) { return "eps " + num(eps); }

// Rotation by `angle` about the (normalised) axis, Rodrigues' formula.
void rotation(const double* axis, double angle, double R[3][3]) {
  const double l = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
  const double k[3] = {axis[0] / l, axis[1] / l, axis[2] / l};
  const double c = std::cos(angle), s = std::sin(angle);
  const double K[3][3] = {{0, -k[2], k[1]}, {k[2], 0, -k[0]}, {-k[1], k[0], 0}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double kk = 0;
      for (int m = 0; m < 3; ++m) kk += K[i][m] * K[m][j];
      R[i][j] = (i == j ? 1.0 : 0.0) + s * K[i][j] + (1 - c) * kk;
    }
}

// Reference hex (unit-cube coordinates `ref`) placed in mesh units: size * R ref + shift.
Hex8 place_hex(const std::string& name, const double (*ref)[3], double size) {
  const double axis[3] = {1, 2, 3}, shift[3] = {3.0, -1.0, 2.0};
  double R[3][3];
  rotation(axis, 0.7, R);
  Hex8 h{name, {}, size};
  for (int v = 0; v < 8; ++v)
    for (int i = 0; i < 3; ++i)
      h.x[v][i] =
          shift[i] + size * (R[i][0] * ref[v][0] + R[i][1] * ref[v][1] + R[i][2] * ref[v][2]);
  return h;
}

// The test hexes: positive (a rotated cube), mildly distorted, inverted (one vertex pushed
// through the element), near-flat (height `flat` of the width, 1e-3 by default), mirrored (every
// frame inverted).
std::vector<Hex8> test_hexes(double flat_height = 1e-3) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> jitter(-0.15, 0.15);
  double mild[8][3], inverted[8][3], flat[8][3], mirrored[8][3];
  for (int v = 0; v < 8; ++v)
    for (int i = 0; i < 3; ++i) mild[v][i] = kCube[v][i] + jitter(rng);
  std::copy(&mild[0][0], &mild[0][0] + 24, &inverted[0][0]);
  inverted[6][0] = 0.3;
  inverted[6][1] = 0.35;
  inverted[6][2] = 0.25;
  for (int v = 0; v < 8; ++v) {
    flat[v][0] = kCube[v][0] + 0.5 * jitter(rng);
    flat[v][1] = kCube[v][1] + 0.5 * jitter(rng);
    flat[v][2] = flat_height * kCube[v][2];
    for (int i = 0; i < 3; ++i) mirrored[v][i] = mild[v][i];
    mirrored[v][2] = -mild[v][2];
  }
  return {place_hex("positive (rotated cube)", kCube, 2.5),
          place_hex("mildly distorted", mild, 1.5),
          place_hex("inverted (vertex 6 pushed inside)", inverted, 1.5),
          place_hex("near-flat (height " + num(flat_height) + ")", flat, 0.8),
          place_hex("mirrored (all frames inverted)", mirrored, 1.5)};
}

// A hex whose top face is turned by exactly 180 degrees: its 8 corner frames are positive
// (det 1) and its centre frame is flat (det exactly 0).
Hex8 twisted_hex() {
  Hex8 h{"top face turned 180 degrees", {}, 2.0};
  const int top[4] = {6, 7, 4, 5};  // vertex 4 + k sits where the cube's vertex top[k] is
  for (int v = 0; v < 8; ++v)
    for (int i = 0; i < 3; ++i)
      h.x[v][i] = 2.0 * kCube[v < 4 ? v : top[v - 4]][i] + (i == 0 ? 1.0 : -2.0);
  return h;
}

// Unit normal of the quads' plane (not along an axis) and an orthonormal basis (u, v) of the
// plane with u x v = n.
struct Plane {
  double n[3], u[3], v[3];
};

Plane test_plane() {
  Plane P;
  const double n0[3] = {0.2, -0.3, 1.0};
  const double l = std::sqrt(n0[0] * n0[0] + n0[1] * n0[1] + n0[2] * n0[2]);
  for (int i = 0; i < 3; ++i) P.n[i] = n0[i] / l;
  double u[3] = {1.0 - P.n[0] * P.n[0], -P.n[0] * P.n[1], -P.n[0] * P.n[2]};
  const double lu = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  for (int i = 0; i < 3; ++i) P.u[i] = u[i] / lu;
  cross3(P.n, P.u, P.v);
  return P;
}

// Quad from plane coordinates (a, b) and offsets w along the normal (a non-planar quad).
Quad4 place_quad(const std::string& name, const Plane& P, const double (*ab)[2], const double* w,
                 double size) {
  const double shift[3] = {-1.0, 0.5, 2.0};
  Quad4 q{name, {}, size};
  for (int k = 0; k < 4; ++k)
    for (int i = 0; i < 3; ++i)
      q.x[k][i] = shift[i] + size * (ab[k][0] * P.u[i] + ab[k][1] * P.v[i] + w[k] * P.n[i]);
  return q;
}

// Positive (square), mildly distorted and non-planar, inverted (vertex 2 pulled inside past the
// diagonal: corner 2 folded), near-flat (height `flat_height`), bow-tie (vertices 2 and 3
// swapped).
std::vector<Quad4> test_quads(const Plane& P, double flat_height = 1e-3) {
  const double square[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const double mild[4][2] = {{0.08, -0.1}, {1.12, 0.05}, {0.9, 1.1}, {-0.05, 0.87}};
  const double folded[4][2] = {{0, 0}, {1, 0}, {0.3, 0.35}, {0, 1}};
  const double flat[4][2] = {{0, 0}, {1.1, 0}, {0.95, flat_height}, {0.05, flat_height}};
  const double bowtie[4][2] = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
  const double planar[4] = {0, 0, 0, 0};
  const double bumpy[4] = {0.05, -0.04, 0.03, -0.06};
  return {place_quad("positive (square)", P, square, planar, 0.8),
          place_quad("mildly distorted, non-planar", P, mild, bumpy, 1.2),
          place_quad("inverted (corner 2 folded)", P, folded, bumpy, 1.2),
          place_quad("near-flat (height " + num(flat_height) + ")", P, flat, planar, 0.8),
          place_quad("bow-tie (vertices 2 and 3 swapped)", P, bowtie, bumpy, 1.2)};
}

// ---- reference formulas (the autodiff functors evaluated with doubles) ----

// Frame f of a hex (0..7 corners, 8 the centre frame) as columns J[0..2], J[3..5], J[6..8].
void hex_frame(const Hex8& h, int f, double* J) {
  if (f < 8) {
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < 3; ++i) J[3 * k + i] = h.x[kHexCornerNeighbors[f][k]][i] - h.x[f][i];
    return;
  }
  const double* x[8];
  for (int v = 0; v < 8; ++v) x[v] = h.x[v];
  hex_centre_frame(x, J);
}

double hex_frame_det(const Hex8& h, int f) {
  double J[9];
  hex_frame(h, f, J);
  return det3(J, J + 3, J + 6);
}

double hex_frame_sj(const Hex8& h, int f) {
  double J[9];
  hex_frame(h, f, J);
  return det3(J, J + 3, J + 6) / std::sqrt(dot3(J, J) * dot3(J + 3, J + 3) * dot3(J + 6, J + 6));
}

void quad_frame(const Quad4& q, int c, double* e1, double* e2) {
  for (int i = 0; i < 3; ++i) {
    e1[i] = q.x[(c + 1) % 4][i] - q.x[c][i];
    e2[i] = q.x[(c + 3) % 4][i] - q.x[c][i];
  }
}

double quad_frame_det(const Quad4& q, const double* n, int c) {
  double e1[3], e2[3], x[3];
  quad_frame(q, c, e1, e2);
  cross3(e1, e2, x);
  return dot3(n, x);
}

double quad_frame_sj(const Quad4& q, const double* n, int c) {
  double e1[3], e2[3];
  quad_frame(q, c, e1, e2);
  return quad_frame_det(q, n, c) / std::sqrt(dot3(e1, e1) * dot3(e2, e2));
}

double ref_hex_untangle(const Hex8& h, double inv_size, unsigned mask, double eps) {
  const HexCornerUntangleCost corner(inv_size, &eps, kTheta);
  const HexCentreUntangleCost centre(inv_size, &eps, kTheta);
  double total = 0, r[1];
  for (int c = 0; c < 8; ++c) {
    if (!(mask >> c & 1u)) continue;
    const int* nb = kHexCornerNeighbors[c];
    REQUIRE(corner(h.x[c], h.x[nb[0]], h.x[nb[1]], h.x[nb[2]], r));
    total += r[0] * r[0];
  }
  if (mask >> 8 & 1u) {
    REQUIRE(centre(h.x[0], h.x[1], h.x[2], h.x[3], h.x[4], h.x[5], h.x[6], h.x[7], r));
    total += r[0] * r[0];
  }
  return total;
}

double ref_quad_untangle(const Quad4& q, const double* n, double inv_size, unsigned mask,
                         double eps) {
  const QuadCornerUntangleCost corner(inv_size, n, &eps, kTheta);
  double total = 0, r[1];
  for (int c = 0; c < 4; ++c) {
    if (!(mask >> c & 1u)) continue;
    REQUIRE(corner(q.x[c], q.x[(c + 1) % 4], q.x[(c + 3) % 4], r));
    total += r[0] * r[0];
  }
  return total;
}

// 1/2 sum of the squared residuals; false when a functor returns false. *guarded counts the
// frames whose guard residual is non-zero.
bool ref_hex_shape(const Hex8& h, unsigned mask, double inv_ref, double p, double floor,
                   double* value, int* guarded = nullptr) {
  const double half_p = p / 2;
  const HexCornerConditionCost corner(&inv_ref, &half_p, floor);
  const HexCentreGuard centre(floor);
  double total = 0, r[2];
  int active = 0;
  for (int c = 0; c < 8; ++c) {
    if (!(mask >> c & 1u)) continue;
    const int* nb = kHexCornerNeighbors[c];
    if (!corner(h.x[c], h.x[nb[0]], h.x[nb[1]], h.x[nb[2]], r)) return false;
    total += 0.5 * (r[0] * r[0] + r[1] * r[1]);
    active += r[1] != 0;
  }
  if (mask >> 8 & 1u) {
    if (!centre(h.x[0], h.x[1], h.x[2], h.x[3], h.x[4], h.x[5], h.x[6], h.x[7], r)) return false;
    total += 0.5 * r[0] * r[0];
    active += r[0] != 0;
  }
  *value = total;
  if (guarded) *guarded = active;
  return true;
}

bool ref_quad_shape(const Quad4& q, const double* n, unsigned mask, double inv_ref, double p,
                    double floor, double* value, int* guarded = nullptr) {
  const double half_p = p / 2;
  const QuadCornerConditionCost corner(&inv_ref, n, &half_p, floor);
  double total = 0, r[2];
  int active = 0;
  for (int c = 0; c < 4; ++c) {
    if (!(mask >> c & 1u)) continue;
    if (!corner(q.x[c], q.x[(c + 1) % 4], q.x[(c + 3) % 4], r)) return false;
    total += 0.5 * (r[0] * r[0] + r[1] * r[1]);
    active += r[1] != 0;
  }
  *value = total;
  if (guarded) *guarded = active;
  return true;
}

// Worst corner condition number of a (positive) element: the shape stage's kappa_ref.
double hex_worst_kappa(const Hex8& h) {
  double worst = 0;
  for (int c = 0; c < 8; ++c) {
    double J[9], kappa = 0;  // set by hex_frame_condition() when it returns true
    hex_frame(h, c, J);
    REQUIRE(hex_frame_condition(J, J + 3, J + 6, &kappa));
    worst = std::max(worst, kappa);
  }
  return worst;
}

double quad_worst_kappa(const Quad4& q, const double* n) {
  double worst = 0;
  for (int c = 0; c < 4; ++c) {
    double e1[3], e2[3];
    quad_frame(q, c, e1, e2);
    const double D = quad_frame_det(q, n, c);
    REQUIRE(D > 0);
    worst = std::max(worst, (dot3(e1, e1) + dot3(e2, e2)) / (2 * D));
  }
  return worst;
}

// Scaled-Jacobian floors for a set of frame values sj: below all of them (guard inactive), in
// the middle of the widest gap between two of them (guard active on some frames; skipped when
// the gap is under 0.02) and above all of them (active on every frame). Every floor is at least
// 0.01 away from every sj, so finite differences never cross the guard's hinge.
std::vector<std::pair<std::string, double>> guard_floors(std::vector<double> sj) {
  std::sort(sj.begin(), sj.end());
  std::vector<std::pair<std::string, double>> floors = {{"guard inactive", sj.front() - 0.1}};
  double gap = 0, mid = 0;
  for (std::size_t k = 1; k < sj.size(); ++k)
    if (sj[k] - sj[k - 1] > gap) {
      gap = sj[k] - sj[k - 1];
      mid = 0.5 * (sj[k] + sj[k - 1]);
    }
  if (gap > 0.02) floors.push_back({"guard active on some frames", mid});
  floors.push_back({"guard active on all frames", sj.back() + 0.05});
  return floors;
}

// ---- gradients ----

// Gradients of the reference energies from the functors' autodiff Jacobians: E = r^2 per
// untangling frame (dE = 2 r dr), 1/2 (r0^2 + r1^2) per shape frame (dE = r0 dr0 + r1 dr1).
// `vertices` lists the element vertices of the functor's parameter blocks, in order.
void add_autodiff_gradient(ceres::CostFunction* raw, const double (*x)[3],
                           const std::vector<int>& vertices, double factor, double (*g)[3]) {
  const std::unique_ptr<ceres::CostFunction> cost(raw);
  const int nr = cost->num_residuals();
  std::vector<const double*> params;
  std::vector<std::vector<double>> J(vertices.size(), std::vector<double>(3 * nr));
  std::vector<double*> jac;
  for (std::size_t k = 0; k < vertices.size(); ++k) {
    params.push_back(x[vertices[k]]);
    jac.push_back(J[k].data());
  }
  double r[2] = {0, 0};
  REQUIRE(cost->Evaluate(params.data(), r, jac.data()));
  for (std::size_t k = 0; k < vertices.size(); ++k)
    for (int i = 0; i < 3; ++i)
      for (int m = 0; m < nr; ++m) g[vertices[k]][i] += factor * r[m] * J[k][3 * m + i];
}

std::vector<int> corner_vertices(int c) {
  return {c, kHexCornerNeighbors[c][0], kHexCornerNeighbors[c][1], kHexCornerNeighbors[c][2]};
}

const std::vector<int> kAllHexVertices = {0, 1, 2, 3, 4, 5, 6, 7};

// max_entry |g - ref| / max(max_entry |ref|, 1)
template <int N>
double gradient_difference(const double (&g)[N][3], const double (&ref)[N][3]) {
  double worst = 0, scale = 0;
  for (int k = 0; k < N; ++k)
    for (int i = 0; i < 3; ++i) {
      worst = std::max(worst, std::abs(g[k][i] - ref[k][i]));
      scale = std::max(scale, std::abs(ref[k][i]));
    }
  return worst / std::max(scale, 1.0);
}


// An element energy as a ceres::CostFunction: 1 residual (the energy), one 3-vector block per
// vertex, Jacobian = the analytic gradient.
using Energy = std::function<bool(const double (*x)[3], double* value, double (*g)[3])>;

class EnergyCost : public ceres::CostFunction {
 public:
  EnergyCost(int vertices, Energy energy) : n_(vertices), energy_(std::move(energy)) {
    set_num_residuals(1);
    for (int k = 0; k < n_; ++k) mutable_parameter_block_sizes()->push_back(3);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    double x[8][3] = {}, g[8][3] = {};
    for (int k = 0; k < n_; ++k)
      for (int i = 0; i < 3; ++i) x[k][i] = parameters[k][i];
    double value = 0;
    if (!energy_(x, &value, g)) return false;
    residuals[0] = value;
    if (jacobians)
      for (int k = 0; k < n_; ++k)
        if (jacobians[k])
          for (int i = 0; i < 3; ++i) jacobians[k][i] = g[k][i];
    return true;
  }

 private:
  int n_;
  Energy energy_;
};

// Largest errors over the probes of one kernel, and the case where each was reached.
struct ErrorTally {
  double checker = 0;  // GradientChecker: |J - J_fd|_F / max(|J_fd|_F, 1), Ridders' differences
  double central = 0;  // central differences: max_entry |J - J_fd| / max(max_entry |J_fd|, 1)
  std::string checker_case, central_case;
  int probes = 0;
};

// Probes `cost` at x[0..n) with ceres::GradientChecker and with central differences (step
// 1e-6), and records both errors in `tally`.
void probe(const ceres::CostFunction& cost, const double (*x)[3], int n, const std::string& label,
           ErrorTally* tally) {
  std::vector<std::array<double, 3>> blocks(n);
  std::vector<const double*> ptrs(n);
  for (int k = 0; k < n; ++k) {
    for (int i = 0; i < 3; ++i) blocks[k][i] = x[k][i];
    ptrs[k] = blocks[k].data();
  }
  // GradientChecker differentiates with Ridders' extrapolation (DynamicNumericDiffCostFunction
  // <CostFunction, RIDDERS>): relative_step_size is not used; the first step is
  // 2^(max_num_ridders_extrapolations / 2) max(s, s |x|), s = ridders_relative_initial_step_size:
  // 0.32 max(1, |x|) at the default s = 1e-2, which inverts the elements here (the shape energy
  // then returns false). s = 1e-6: first step 3.2e-5 max(1, |x|), halved at each extrapolation.
  ceres::NumericDiffOptions nd;
  nd.ridders_relative_initial_step_size = 1e-6;
  const std::vector<const ceres::Manifold*>* euclidean = nullptr;
  const ceres::GradientChecker checker(&cost, euclidean, nd);
  ceres::GradientChecker::ProbeResults results;
  checker.Probe(ptrs.data(), 1e-5, &results);
  INFO(label);
  INFO(results.error_log);
  REQUIRE(results.return_value);
  double diff = 0, ref = 0;
  for (std::size_t k = 0; k < results.jacobians.size(); ++k) {
    diff += (results.jacobians[k] - results.numeric_jacobians[k]).squaredNorm();
    ref += results.numeric_jacobians[k].squaredNorm();
  }
  const double checker_err = std::sqrt(diff) / std::max(std::sqrt(ref), 1.0);

  double r = 0, rp = 0, rm = 0;
  std::vector<std::array<double, 3>> J(n);
  std::vector<double*> jac(n);
  for (int k = 0; k < n; ++k) jac[k] = J[k].data();
  REQUIRE(cost.Evaluate(ptrs.data(), &r, jac.data()));
  double worst = 0, scale = 0;
  const double h = 1e-6;
  for (int k = 0; k < n; ++k)
    for (int i = 0; i < 3; ++i) {
      const double x0 = blocks[k][i];
      blocks[k][i] = x0 + h;
      REQUIRE(cost.Evaluate(ptrs.data(), &rp, nullptr));
      blocks[k][i] = x0 - h;
      REQUIRE(cost.Evaluate(ptrs.data(), &rm, nullptr));
      blocks[k][i] = x0;
      const double fd = (rp - rm) / (2 * h);
      worst = std::max(worst, std::abs(fd - J[k][i]));
      scale = std::max(scale, std::abs(fd));
    }
  const double central_err = worst / std::max(scale, 1.0);
  ++tally->probes;
  if (checker_err >= tally->checker) {
    tally->checker = checker_err;
    tally->checker_case = label;
  }
  if (central_err >= tally->central) {
    tally->central = central_err;
    tally->central_case = label + " (max derivative " + num(scale) + ")";
  }
}

// Both error bounds for one kernel: GradientChecker's (Ridders) differences within 1e-6 of the
// gradient's norm, central differences within 1e-6 of the largest derivative, entry by entry.
void check_tally(const std::string& kernel, const ErrorTally& t) {
  INFO(kernel << ": " << t.probes << " probes; worst GradientChecker error " << num(t.checker)
              << " at " << t.checker_case << "; worst central-difference error " << num(t.central)
              << " at " << t.central_case);
  CHECK(t.probes > 0);
  CHECK(t.checker <= 1e-6);
  CHECK(t.central <= 1e-6);
}

}  // namespace

TEST_CASE("1. frame energies: hex and quad untangling energies equal the sums of the squared "
          "autodiff residuals within 1e-12 (relative)",
          "[optimize][frame_energy]") {
  const auto hexes = test_hexes();
  const Plane P = test_plane();
  const auto quads = test_quads(P);
  double worst_hex = 0, worst_quad = 0;
  std::string hex_case, quad_case;
  for (double eps : {1.0, 1e-2, 1e-6})
    for (unsigned mask : {0x1FFu, 0x0FFu, 0x100u, 0x15Au}) {
      for (const Hex8& h : hexes) {
        double g[8][3] = {};
        const double e = hex_untangle_energy(h.x, 1 / h.size, mask, eps, kTheta, g);
        const double ref = ref_hex_untangle(h, 1 / h.size, mask, eps);
        const double rel = std::abs(e - ref) / ref;
        if (rel >= worst_hex) {
          worst_hex = rel;
          hex_case = h.name + ", " + eps_label(eps) + ", mask " + num(mask);
        }
      }
      for (const Quad4& q : quads) {
        double g[4][3] = {};
        const unsigned qmask = mask & 0xFu;
        if (!qmask) continue;
        const double e = quad_untangle_energy(q.x, P.n, 1 / q.size, qmask, eps, kTheta, g);
        const double ref = ref_quad_untangle(q, P.n, 1 / q.size, qmask, eps);
        const double rel = std::abs(e - ref) / ref;
        if (rel >= worst_quad) {
          worst_quad = rel;
          quad_case = q.name + ", " + eps_label(eps) + ", mask " + num(qmask);
        }
      }
    }
  INFO("worst hex relative difference " << num(worst_hex) << " at " << hex_case
                                        << "; worst quad relative difference " << num(worst_quad)
                                        << " at " << quad_case);
  CHECK(worst_hex < 1e-12);
  CHECK(worst_quad < 1e-12);
}

TEST_CASE("1. frame energies: hex and quad shape energies equal 1/2 the sum of the squared "
          "condition and guard residuals within 1e-12 (relative), guard inactive and active",
          "[optimize][frame_energy]") {
  const auto hexes = test_hexes();
  const Plane P = test_plane();
  const auto quads = test_quads(P);
  double worst_hex = 0, worst_quad = 0;
  std::string hex_case, quad_case;
  int hex_probes = 0, quad_probes = 0, hex_guarded = 0, quad_guarded = 0;
  for (const Hex8& h : hexes) {
    bool positive = true;
    std::vector<double> sj;
    for (int f = 0; f < 9; ++f) {
      positive = positive && hex_frame_det(h, f) > 0;
      sj.push_back(hex_frame_sj(h, f));
    }
    if (!positive) continue;  // the shape energy is undefined there (test 3)
    const double inv_ref = 1 / hex_worst_kappa(h);
    for (double p : {2.0, 4.0, 8.0, 16.0})
      for (const auto& [floor_name, floor] : guard_floors(sj)) {
        double e = 0, ref = 0, g[8][3] = {};
        int guarded = 0;
        REQUIRE(hex_shape_energy(h.x, 0x1FF, inv_ref, p, floor, kSjGuardWeight, &e, g));
        REQUIRE(ref_hex_shape(h, 0x1FF, inv_ref, p, floor, &ref, &guarded));
        hex_guarded += guarded;
        ++hex_probes;
        const double rel = std::abs(e - ref) / ref;
        if (rel >= worst_hex) {
          worst_hex = rel;
          hex_case = h.name + ", p " + num(p) + ", " + floor_name;
        }
      }
  }
  for (const Quad4& q : quads) {
    bool positive = true;
    std::vector<double> sj;
    for (int c = 0; c < 4; ++c) {
      positive = positive && quad_frame_det(q, P.n, c) > 0;
      sj.push_back(quad_frame_sj(q, P.n, c));
    }
    if (!positive) continue;
    const double inv_ref = 1 / quad_worst_kappa(q, P.n);
    for (double p : {2.0, 4.0, 8.0, 16.0})
      for (const auto& [floor_name, floor] : guard_floors(sj)) {
        double e = 0, ref = 0, g[4][3] = {};
        int guarded = 0;
        REQUIRE(quad_shape_energy(q.x, P.n, 0xF, inv_ref, p, floor, kSjGuardWeight, &e, g));
        REQUIRE(ref_quad_shape(q, P.n, 0xF, inv_ref, p, floor, &ref, &guarded));
        quad_guarded += guarded;
        ++quad_probes;
        const double rel = std::abs(e - ref) / ref;
        if (rel >= worst_quad) {
          worst_quad = rel;
          quad_case = q.name + ", p " + num(p) + ", " + floor_name;
        }
      }
  }
  // Positive elements: the cube, the mildly distorted and the near-flat hex; the square, the
  // mildly distorted and the near-flat quad. The guard must have been active somewhere.
  CHECK(hex_probes >= 3 * 4 * 2);
  CHECK(quad_probes >= 3 * 4 * 2);
  CHECK(hex_guarded > 0);
  CHECK(quad_guarded > 0);
  INFO("worst hex relative difference " << num(worst_hex) << " at " << hex_case
                                        << "; worst quad relative difference " << num(worst_quad)
                                        << " at " << quad_case);
  CHECK(worst_hex < 1e-12);
  CHECK(worst_quad < 1e-12);
}

TEST_CASE("2. frame energies: untangling gradients match finite differences (GradientChecker "
          "within 1e-6, central differences within 1e-6 of the largest derivative) at eps 1 and "
          "1e-3",
          "[optimize][frame_energy]") {
  const auto hexes = test_hexes();
  const Plane P = test_plane();
  const auto quads = test_quads(P);
  ErrorTally hex_tally, quad_tally;
  for (double eps : {1.0, 1e-3}) {
    for (const Hex8& h : hexes) {
      const double inv_size = 1 / h.size;
      const EnergyCost cost(8, [&](const double (*x)[3], double* v, double (*g)[3]) {
        *v = hex_untangle_energy(x, inv_size, 0x1FF, eps, kTheta, g);
        return true;
      });
      probe(cost, h.x, 8, h.name + ", " + eps_label(eps), &hex_tally);
    }
    for (const Quad4& q : quads) {
      const double inv_size = 1 / q.size;
      const EnergyCost cost(4, [&](const double (*x)[3], double* v, double (*g)[3]) {
        *v = quad_untangle_energy(x, P.n, inv_size, 0xF, eps, kTheta, g);
        return true;
      });
      probe(cost, q.x, 4, q.name + ", " + eps_label(eps), &quad_tally);
    }
  }
  check_tally("hex_untangle_energy", hex_tally);
  check_tally("quad_untangle_energy", quad_tally);
}

TEST_CASE("2. frame energies: shape gradients match finite differences (GradientChecker within "
          "1e-6, central differences within 1e-6 of the largest derivative) at p 4, 8, 16, guard "
          "inactive and active",
          "[optimize][frame_energy]") {
  // The flat elements are 0.05 high here, not 1e-3: (kappa / kappa_ref)^p varies on a length of
  // about height / p, so central differences of step 1e-6 carry a truncation error of about
  // (p 1e-6 / height)^2 / 6, 7e-5 of the largest derivative at height 8e-4 and p 16 (measured:
  // it falls as the step squared, 7e-3 at step 1e-5, i.e. the gradient is right there too).
  const auto hexes = test_hexes(0.05);
  const Plane P = test_plane();
  const auto quads = test_quads(P, 0.05);
  ErrorTally hex_tally, quad_tally;
  for (const Hex8& h : hexes) {
    bool positive = true;
    std::vector<double> sj;
    for (int f = 0; f < 9; ++f) {
      positive = positive && hex_frame_det(h, f) > 0;
      sj.push_back(hex_frame_sj(h, f));
    }
    if (!positive) continue;
    const double inv_ref = 1 / hex_worst_kappa(h);
    for (double p : {4.0, 8.0, 16.0})
      for (const auto& [floor_name, floor] : guard_floors(sj)) {
        const EnergyCost cost(8, [&, floor = floor](const double (*x)[3], double* v, double (*g)[3]) {
          return hex_shape_energy(x, 0x1FF, inv_ref, p, floor, kSjGuardWeight, v, g);
        });
        probe(cost, h.x, 8, h.name + ", p " + num(p) + ", " + floor_name, &hex_tally);
      }
  }
  for (const Quad4& q : quads) {
    bool positive = true;
    std::vector<double> sj;
    for (int c = 0; c < 4; ++c) {
      positive = positive && quad_frame_det(q, P.n, c) > 0;
      sj.push_back(quad_frame_sj(q, P.n, c));
    }
    if (!positive) continue;
    const double inv_ref = 1 / quad_worst_kappa(q, P.n);
    for (double p : {4.0, 8.0, 16.0})
      for (const auto& [floor_name, floor] : guard_floors(sj)) {
        const EnergyCost cost(4, [&, floor = floor](const double (*x)[3], double* v, double (*g)[3]) {
          return quad_shape_energy(x, P.n, 0xF, inv_ref, p, floor, kSjGuardWeight, v, g);
        });
        probe(cost, q.x, 4, q.name + ", p " + num(p) + ", " + floor_name, &quad_tally);
      }
  }
  CHECK(hex_tally.probes >= 3 * 3 * 2);
  CHECK(quad_tally.probes >= 3 * 3 * 2);
  check_tally("hex_shape_energy", hex_tally);
  check_tally("quad_shape_energy", quad_tally);
}

TEST_CASE("2. frame energies: analytic gradients equal the autodiff gradients of the reference "
          "functors within 1e-10 of the largest entry (untangling at eps 1, 1e-2, 1e-6; shape at "
          "p 2 to 16, guard inactive and active)",
          "[optimize][frame_energy]") {
  const auto hexes = test_hexes();
  const Plane P = test_plane();
  const auto quads = test_quads(P);
  double worst[4] = {0, 0, 0, 0};  // hex untangle, quad untangle, hex shape, quad shape
  std::string where[4];
  auto record = [&](int kernel, double err, const std::string& label) {
    if (err >= worst[kernel]) {
      worst[kernel] = err;
      where[kernel] = label;
    }
  };
  for (double eps : {1.0, 1e-2, 1e-6}) {
    for (const Hex8& h : hexes) {
      double g[8][3] = {}, ref[8][3] = {};
      const double inv_size = 1 / h.size;
      hex_untangle_energy(h.x, inv_size, 0x1FF, eps, kTheta, g);
      for (int c = 0; c < 8; ++c)
        add_autodiff_gradient(HexCornerUntangleCost::create(inv_size, &eps, kTheta), h.x,
                              corner_vertices(c), 2.0, ref);
      add_autodiff_gradient(HexCentreUntangleCost::create(inv_size, &eps, kTheta), h.x,
                            kAllHexVertices, 2.0, ref);
      record(0, gradient_difference(g, ref), h.name + ", " + eps_label(eps));
    }
    for (const Quad4& q : quads) {
      double g[4][3] = {}, ref[4][3] = {};
      const double inv_size = 1 / q.size;
      quad_untangle_energy(q.x, P.n, inv_size, 0xF, eps, kTheta, g);
      for (int c = 0; c < 4; ++c)
        add_autodiff_gradient(QuadCornerUntangleCost::create(inv_size, P.n, &eps, kTheta), q.x,
                              {c, (c + 1) % 4, (c + 3) % 4}, 2.0, ref);
      record(1, gradient_difference(g, ref), q.name + ", " + eps_label(eps));
    }
  }
  int shape_cases = 0;
  for (const Hex8& h : hexes) {
    bool positive = true;
    std::vector<double> sj;
    for (int f = 0; f < 9; ++f) {
      positive = positive && hex_frame_det(h, f) > 0;
      sj.push_back(hex_frame_sj(h, f));
    }
    if (!positive) continue;
    const double inv_ref = 1 / hex_worst_kappa(h);
    for (double p : {2.0, 4.0, 8.0, 16.0})
      for (const auto& [floor_name, floor] : guard_floors(sj)) {
        const double half_p = p / 2;
        double g[8][3] = {}, ref[8][3] = {}, v = 0;
        REQUIRE(hex_shape_energy(h.x, 0x1FF, inv_ref, p, floor, kSjGuardWeight, &v, g));
        for (int c = 0; c < 8; ++c)
          add_autodiff_gradient(HexCornerConditionCost::create(&inv_ref, &half_p, floor), h.x,
                                corner_vertices(c), 1.0, ref);
        add_autodiff_gradient(HexCentreGuard::create(floor), h.x, kAllHexVertices, 1.0, ref);
        record(2, gradient_difference(g, ref), h.name + ", p " + num(p) + ", " + floor_name);
        ++shape_cases;
      }
  }
  for (const Quad4& q : quads) {
    bool positive = true;
    std::vector<double> sj;
    for (int c = 0; c < 4; ++c) {
      positive = positive && quad_frame_det(q, P.n, c) > 0;
      sj.push_back(quad_frame_sj(q, P.n, c));
    }
    if (!positive) continue;
    const double inv_ref = 1 / quad_worst_kappa(q, P.n);
    for (double p : {2.0, 4.0, 8.0, 16.0})
      for (const auto& [floor_name, floor] : guard_floors(sj)) {
        const double half_p = p / 2;
        double g[4][3] = {}, ref[4][3] = {}, v = 0;
        REQUIRE(quad_shape_energy(q.x, P.n, 0xF, inv_ref, p, floor, kSjGuardWeight, &v, g));
        for (int c = 0; c < 4; ++c)
          add_autodiff_gradient(QuadCornerConditionCost::create(&inv_ref, P.n, &half_p, floor),
                                q.x, {c, (c + 1) % 4, (c + 3) % 4}, 1.0, ref);
        record(3, gradient_difference(g, ref), q.name + ", p " + num(p) + ", " + floor_name);
        ++shape_cases;
      }
  }
  CHECK(shape_cases >= 2 * 3 * 4 * 2);
  const char* kernels[4] = {"hex_untangle_energy", "quad_untangle_energy", "hex_shape_energy",
                            "quad_shape_energy"};
  for (int k = 0; k < 4; ++k) {
    INFO(kernels[k] << ": largest difference from autodiff " << num(worst[k]) << " at "
                    << where[k]);
    CHECK(worst[k] <= 1e-10);
  }
}

TEST_CASE("2. frame energies: the signed guard (docs/METHOD.md §8.7) is defined on inverted and "
          "mirrored frames, equals 1/2 sum over the frames of (w max(0, t - sj))^2 within 1e-12, "
          "and its gradient matches finite differences (within 1e-6); false only for an edge of "
          "length 0",
          "[optimize][frame_energy]") {
  // 1/2 sum of (w max(0, t - sj))^2 over the frames' values sj.
  auto guard_sum = [](const std::vector<double>& sj, double floor) {
    double sum = 0;
    for (double s : sj) {
      const double gap = std::max(0.0, floor - s);
      sum += 0.5 * kSjGuardWeight * kSjGuardWeight * gap * gap;
    }
    return sum;
  };
  ErrorTally hex_tally, quad_tally;
  int inverted_hexes = 0, inverted_quads = 0;
  for (const Hex8& h : test_hexes(0.05)) {
    std::vector<double> sj;
    bool inverted = false;
    for (int f = 0; f < 9; ++f) {
      sj.push_back(hex_frame_sj(h, f));
      inverted = inverted || hex_frame_det(h, f) <= 0;
    }
    inverted_hexes += inverted;
    for (const auto& [floor_name, floor] : guard_floors(sj)) {
      const double expected = guard_sum(sj, floor);
      double v = -1, g[8][3] = {};
      INFO(h.name << ", " << floor_name);
      // inv_ref and p do not matter: the condition term is off.
      REQUIRE(hex_shape_energy(h.x, 0x1FF, 1.0, 8.0, floor, kSjGuardWeight, &v, g, true));
      CHECK(std::abs(v - expected) <= 1e-12 * std::max(1.0, expected));
      const EnergyCost cost(8, [floor = floor](const double (*x)[3], double* e, double (*gr)[3]) {
        return hex_shape_energy(x, 0x1FF, 1.0, 8.0, floor, kSjGuardWeight, e, gr, true);
      });
      probe(cost, h.x, 8, h.name + ", signed guard, " + floor_name, &hex_tally);
    }
  }
  const Plane P = test_plane();
  for (const Quad4& q : test_quads(P, 0.05)) {
    std::vector<double> sj;
    bool inverted = false;
    for (int c = 0; c < 4; ++c) {
      sj.push_back(quad_frame_sj(q, P.n, c));
      inverted = inverted || quad_frame_det(q, P.n, c) <= 0;
    }
    inverted_quads += inverted;
    for (const auto& [floor_name, floor] : guard_floors(sj)) {
      const double expected = guard_sum(sj, floor);
      double v = -1, g[4][3] = {};
      INFO(q.name << ", " << floor_name);
      REQUIRE(quad_shape_energy(q.x, P.n, 0xF, 1.0, 8.0, floor, kSjGuardWeight, &v, g, true));
      CHECK(std::abs(v - expected) <= 1e-12 * std::max(1.0, expected));
      const EnergyCost cost(4, [&, floor = floor](const double (*x)[3], double* e, double (*gr)[3]) {
        return quad_shape_energy(x, P.n, 0xF, 1.0, 8.0, floor, kSjGuardWeight, e, gr, true);
      });
      probe(cost, q.x, 4, q.name + ", signed guard, " + floor_name, &quad_tally);
    }
  }
  CHECK(inverted_hexes == 2);  // the inverted and the mirrored hex
  CHECK(inverted_quads == 2);  // the folded quad and the bow-tie
  check_tally("hex_shape_energy (signed guard)", hex_tally);
  check_tally("quad_shape_energy (signed guard)", quad_tally);
  // An edge of length 0 leaves sj undefined: false.
  Hex8 collapsed = test_hexes()[1];
  for (int i = 0; i < 3; ++i) collapsed.x[1][i] = collapsed.x[0][i];
  double v = 0, g[8][3] = {};
  CHECK_FALSE(hex_shape_energy(collapsed.x, 0x001, 1.0, 8.0, 0.1, kSjGuardWeight, &v, g, true));
}

TEST_CASE("3. frame energies: shape energies return false iff a frame in the mask has det <= 0 "
          "(inverted corner, flat centre frame) and true with those frames left out",
          "[optimize][frame_energy]") {
  auto hexes = test_hexes();
  hexes.push_back(twisted_hex());
  const double floor = 0.3, p = 8;
  int rejected_hexes = 0;
  for (const Hex8& h : hexes) {
    INFO(h.name);
    unsigned positive_frames = 0;
    for (int f = 0; f < 9; ++f) {
      const bool positive = hex_frame_det(h, f) > 0;
      if (positive) positive_frames |= 1u << f;
      double v = 0, ref = 0, g[8][3] = {};
      INFO("frame " << f << " det " << hex_frame_det(h, f));
      CHECK(hex_shape_energy(h.x, 1u << f, 1.0, p, floor, kSjGuardWeight, &v, g) == positive);
      CHECK(ref_hex_shape(h, 1u << f, 1.0, p, floor, &ref) == positive);
    }
    double v = 0, g[8][3] = {};
    const bool all_positive = positive_frames == 0x1FFu;
    CHECK(hex_shape_energy(h.x, 0x1FF, 1.0, p, floor, kSjGuardWeight, &v, g) == all_positive);
    if (!all_positive) {
      ++rejected_hexes;
      double ref = 0;
      REQUIRE(hex_shape_energy(h.x, positive_frames, 1.0, p, floor, kSjGuardWeight, &v, g));
      REQUIRE(ref_hex_shape(h, positive_frames, 1.0, p, floor, &ref));
      CHECK(std::abs(v - ref) <= 1e-12 * ref);
    }
  }
  CHECK(rejected_hexes == 3);  // inverted, mirrored, twisted

  // The twisted hex: every corner positive, the centre frame exactly flat: only bit 8 rejects.
  const Hex8 t = twisted_hex();
  for (int c = 0; c < 8; ++c) REQUIRE(hex_frame_det(t, c) == Approx(8.0));
  REQUIRE(hex_frame_det(t, 8) == 0.0);
  double v = 0, g[8][3] = {};
  CHECK(hex_shape_energy(t.x, 0x0FF, 1.0, p, floor, kSjGuardWeight, &v, g));
  CHECK_FALSE(hex_shape_energy(t.x, 0x100, 1.0, p, floor, kSjGuardWeight, &v, g));
  CHECK_FALSE(hex_shape_energy(t.x, 0x1FF, 1.0, p, floor, kSjGuardWeight, &v, g));
  // The inverted hex: corner 6 is inverted; leaving it (and the other inverted frames) out of
  // the mask makes the energy defined.
  const Hex8& inv = hexes[2];
  REQUIRE(hex_frame_det(inv, 6) < 0);
  CHECK_FALSE(hex_shape_energy(inv.x, 1u << 6, 1.0, p, floor, kSjGuardWeight, &v, g));

  const Plane P = test_plane();
  int rejected_quads = 0;
  for (const Quad4& q : test_quads(P)) {
    INFO(q.name);
    unsigned positive_frames = 0;
    for (int c = 0; c < 4; ++c) {
      const bool positive = quad_frame_det(q, P.n, c) > 0;
      if (positive) positive_frames |= 1u << c;
      double qv = 0, ref = 0, qg[4][3] = {};
      INFO("corner " << c << " det " << quad_frame_det(q, P.n, c));
      CHECK(quad_shape_energy(q.x, P.n, 1u << c, 1.0, p, floor, kSjGuardWeight, &qv, qg) ==
            positive);
      CHECK(ref_quad_shape(q, P.n, 1u << c, 1.0, p, floor, &ref) == positive);
    }
    double qv = 0, qg[4][3] = {};
    const bool all_positive = positive_frames == 0xFu;
    CHECK(quad_shape_energy(q.x, P.n, 0xF, 1.0, p, floor, kSjGuardWeight, &qv, qg) ==
          all_positive);
    if (!all_positive) {
      ++rejected_quads;
      if (positive_frames) {
        double ref = 0;
        REQUIRE(quad_shape_energy(q.x, P.n, positive_frames, 1.0, p, floor, kSjGuardWeight, &qv,
                                  qg));
        REQUIRE(ref_quad_shape(q, P.n, positive_frames, 1.0, p, floor, &ref));
        CHECK(std::abs(qv - ref) <= 1e-12 * ref);
      }
    }
  }
  CHECK(rejected_quads == 2);  // folded corner, bow-tie
}

// Denoising that survives real noise (flow_surface / flow_hex with denoise, docs/METHOD.md §4-6,
// §11): every normal step runs (folds are repaired where they happen), noise makes no features,
// the shape's figures on noisy cube-spheres, cubes and O-grid balls.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "flow/hex_flow.h"
#include "flow/surface_flow.h"
#include "mesh/features.h"
#include "mesh/generators.h"
#include "metrics/mesh_quality.h"

using namespace hexflow;

namespace {

struct Stats {
  double mean = 0, sd = 0;
};

Stats radius_stats(const std::vector<Vec3>& p) {
  Stats s;
  for (const Vec3& x : p) s.mean += x.norm();
  s.mean /= p.size();
  for (const Vec3& x : p) s.sd += std::pow(x.norm() - s.mean, 2);
  s.sd = std::sqrt(s.sd / p.size());
  return s;
}

QuadMesh noisy_sphere(std::uint64_t seed) {
  QuadMesh m = make_cube_sphere(24, 1.0);  // 3,456 quads
  add_normal_noise(m, 0.02, 1.0, seed);
  return m;
}

// Unit cube [-0.5, 0.5]^3, 12 x 12 quads per face, every vertex moved along its normal by
// 1 % of the side times N(0, 1).
QuadMesh noisy_cube(std::uint64_t seed) {
  QuadMesh m = make_cube_surface(12, 1.0);
  add_normal_noise(m, 0.01, 1.0, seed);
  return m;
}

int plane_axes(const Vec3& c) {
  int n = 0;
  for (int a = 0; a < 3; ++a) n += std::abs(std::abs(c[a]) - 0.5) < 1e-12;
  return n;
}

// Standard deviation of the face vertices' distance from their face planes.
double flatness(const QuadMesh& m, const QuadMesh& clean) {
  std::vector<Vec3> d;
  std::vector<double> x;
  for (std::size_t v = 0; v < m.num_vertices(); ++v) {
    const Vec3& c = clean.point(static_cast<int>(v));
    if (plane_axes(c) != 1) continue;
    for (int a = 0; a < 3; ++a)
      if (std::abs(std::abs(c[a]) - 0.5) < 1e-12) x.push_back((c[a] > 0 ? 1 : -1) * m.point(static_cast<int>(v))[a] - 0.5);
  }
  double mean = 0, sd = 0;
  for (double t : x) mean += t;
  mean /= x.size();
  for (double t : x) sd += (t - mean) * (t - mean);
  return std::sqrt(sd / x.size());
}

// Largest distance of a cube-edge vertex from its edge line.
double edge_deviation(const QuadMesh& m, const QuadMesh& clean) {
  double worst = 0;
  for (std::size_t v = 0; v < m.num_vertices(); ++v) {
    const Vec3& c = clean.point(static_cast<int>(v));
    if (plane_axes(c) != 2) continue;
    double d2 = 0;
    for (int a = 0; a < 3; ++a)
      if (std::abs(std::abs(c[a]) - 0.5) < 1e-12) d2 += std::pow(m.point(static_cast<int>(v))[a] - c[a], 2);
    worst = std::max(worst, std::sqrt(d2));
  }
  return worst;
}

}  // namespace

TEST_CASE("noise makes no features: 0 feature edges on cube-spheres with 2 % noise and exactly 12 "
          "curves and 8 corners on unit cubes with 1 % noise (seeds 1-10)",
          "[flow][features][denoise]") {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    INFO("seed " << seed);
    const Features s = detect_features(noisy_sphere(seed));
    CHECK(s.num_feature_edges() == 0);
    const Features c = detect_features(noisy_cube(seed));
    CHECK(c.num_curves == 12);
    CHECK(c.count(kCorner) == 8);
    CHECK(c.num_feature_edges() == 12 * 12);
  }
}

TEST_CASE("denoise on a 3,456-quad cube-sphere with 2 % noise (seeds 1 and 3): all 20 normal "
          "steps run, radius spread falls >= 8x, volume changes < 0.05 %, mean radius within 0.1 %, "
          "no quad folds",
          "[flow][diffusion][denoise]") {
  for (std::uint64_t seed : {1, 3}) {
    INFO("seed " << seed);
    QuadMesh m = noisy_sphere(seed);
    const Stats before = radius_stats(m.points());
    SurfaceFlowOptions o;
    o.denoise = true;
    const SurfaceFlowReport j = flow_surface(m, o);
    const Stats after = radius_stats(m.points());
    INFO("spread " << before.sd << " -> " << after.sd << ", volume change "
                   << j.volume_change_relative << ", moves " << j.moves.kept << " kept, " << j.moves.shortened << " shortened, " << j.moves.dropped << " dropped");
    CHECK(j.normal_steps.size() == 20);
    CHECK(j.normal_stop_reason == NormalStop::steps);
    CHECK(before.sd / after.sd >= 8);
    CHECK(std::abs(j.volume_change_relative) < 5e-4);
    CHECK(std::abs(after.mean / before.mean - 1) < 1e-3);
    CHECK(j.inverted_after == 0);
    CHECK(j.quality_after.inverted == 0);
  }
}

TEST_CASE("the tangent moves on a denoised noisy sphere are mostly kept: kept + shortened >= 2x "
          "dropped (the Verdict centre-normal ring rule kept about half as many)",
          "[flow][tangent][denoise]") {
  QuadMesh m = noisy_sphere(1);
  SurfaceFlowOptions o;
  o.denoise = true;
  const SurfaceFlowReport j = flow_surface(m, o);
  const auto kept = static_cast<double>(j.moves.kept), shortened = static_cast<double>(j.moves.shortened),
             dropped = static_cast<double>(j.moves.dropped);
  INFO("moves " << j.moves.kept << " kept, " << j.moves.shortened << " shortened, " << j.moves.dropped << " dropped");
  CHECK(kept + shortened >= 2 * dropped);
  CHECK(j.quality_after.scaled_jacobian.worst >=
        j.quality_before.scaled_jacobian.worst);
}

TEST_CASE("a quad nearly folded in the input does not stop the normal steps: all 20 run, the fold "
          "safeguard repairs locally (>= 1 quad), 0 quads folded against the input's orientation",
          "[flow][diffusion][denoise]") {
  QuadMesh m = noisy_sphere(2);
  // Vertex 1000 moved 90 % of the way onto an edge neighbour: its quads are nearly folded.
  const int v = 1000;
  const int u = m.topology().vertex_vertices.row(v)[0];
  m.points()[v] += 0.9 * (m.point(u) - m.point(v));
  SurfaceFlowOptions o;
  o.denoise = true;
  o.tangent = false;
  const SurfaceFlowReport j = flow_surface(m, o);
  INFO("repair " << j.normal_repair.folding_quads << " folding, " << j.normal_repair.halved << " halved, " << j.normal_repair.held << " held");
  CHECK(j.normal_steps.size() == 20);
  CHECK(j.normal_stop_reason == NormalStop::steps);
  CHECK(j.normal_repair.folding_quads >= 1);
  CHECK(j.inverted_after <= j.inverted_before);
  CHECK(j.normal_repair.folded_after == 0);
}

TEST_CASE("denoise on a unit cube with 1 % noise (seeds 2 and 3): face flatness spread falls >= 5x, "
          "edge vertices within 0.012 of their edge lines (0.024-0.029 before), dihedral angles "
          "at the edges and corner angles within 7 degrees of 90",
          "[flow][diffusion][features][denoise]") {
  const QuadMesh clean = make_cube_surface(12, 1.0);
  for (std::uint64_t seed : {2, 3}) {
    INFO("seed " << seed);
    QuadMesh m = noisy_cube(seed);
    const double f0 = flatness(m, clean), e0 = edge_deviation(m, clean);
    SurfaceFlowOptions o;
    o.denoise = true;
    const SurfaceFlowReport j = flow_surface(m, o);
    const double f1 = flatness(m, clean), e1 = edge_deviation(m, clean);
    INFO("flatness " << f0 << " -> " << f1 << ", edge deviation " << e0 << " -> " << e1);
    CHECK(j.features.curves == 12);
    CHECK(j.features.corner_vertices == 8);
    CHECK(f0 / f1 >= 5);
    CHECK(e1 <= 0.012);
    // Dihedral angles across the cube edges.
    const QuadTopology& t = m.topology();
    const double deg = 180 / std::acos(-1.0);
    double worst = 0;
    for (std::size_t e = 0; e < t.edges.size(); ++e) {
      if (plane_axes(clean.point(t.edges[e][0])) < 2 || plane_axes(clean.point(t.edges[e][1])) < 2) continue;
      const Vec3 a = quad_normal(m, t.edge_quads[e][0]), b = quad_normal(m, t.edge_quads[e][1]);
      worst = std::max(worst, std::abs(std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * deg - 90));
    }
    INFO("largest dihedral deviation from 90 degrees " << worst);
    CHECK(worst <= 7);
    CHECK(j.inverted_after == 0);
  }
}

// Measured: 7.1x, 8.7x, 9.6x for seeds 1-3 (5.1x, 6.0x, 6.9x while a move could not lower its
// ring's worst at all); volume within 4e-8 after its restoration; worst 0.577 -> 0.712-0.715.
TEST_CASE("hex flow --denoise on an O-grid ball with 1 % boundary noise (seeds 1-3): boundary spread "
          "falls >= 6x, volume within 1e-6, 0 inverted hexes, worst scaled Jacobian not below the input's",
          "[flow][hex][denoise]") {
  const int seed = GENERATE(1, 2, 3);
  HexMesh mesh = make_ogrid_ball(12, 4, 1.0);
  add_boundary_normal_noise(mesh, 0.01, 1.0, static_cast<std::uint64_t>(seed));
  const double worst_before = summarize(hex_mesh_quality(mesh)).scaled_jacobian.worst;
  auto spread = [](const HexMesh& h) {
    std::vector<Vec3> b;
    for (int v : h.topology().boundary_vertices) b.push_back(h.point(v));
    return radius_stats(b).sd;
  };
  const double s0 = spread(mesh);
  HexFlowOptions o;
  o.surface.denoise = true;
  const HexFlowReport j = flow_hex(mesh, o);
  INFO("seed " << seed << ": spread " << s0 << " -> " << spread(mesh) << ", volume change "
                << j.volume_change_relative);
  CHECK(s0 / spread(mesh) >= 6);
  CHECK(std::abs(j.volume_change_relative) < 1e-6);
  CHECK(j.volume_offset > 0);  // the tangent steps on the flat quads took volume: given back
  CHECK(j.inverted_after == 0);
  const QualitySummary after = summarize(hex_mesh_quality(mesh));
  CHECK(after.inverted == 0);
  CHECK(after.scaled_jacobian.worst >= worst_before);
}

TEST_CASE("normal_step_shape: a checkerboard move on a flat grid has edge correlation -1, a "
          "uniform one +1 and its rms; held vertices and their edges are left out",
          "[flow][denoise]") {
  std::vector<Vec3> pts;
  std::vector<Quad> quads;
  for (int k = 0; k <= 6; ++k)
    for (int i = 0; i <= 6; ++i) pts.emplace_back(i, k, 0);
  for (int k = 0; k < 6; ++k)
    for (int i = 0; i < 6; ++i)
      quads.push_back({k * 7 + i, k * 7 + i + 1, (k + 1) * 7 + i + 1, (k + 1) * 7 + i});
  const QuadMesh grid(pts, quads);
  const std::vector<Vec3>& before = grid.points();
  std::vector<Vec3> checker = before, uniform = before;
  for (std::size_t v = 0; v < before.size(); ++v) {
    const int i = static_cast<int>(std::lround(before[v].x()));
    const int k = static_cast<int>(std::lround(before[v].y()));
    checker[v].z() += (i + k) % 2 ? 0.1 : -0.1;
    uniform[v].z() += 0.05;
  }
  const NormalStepShape c = normal_step_shape(grid, before, checker, {});
  CHECK(c.edge_correlation == Approx(-1).margin(1e-12));
  CHECK(c.rms == Approx(0.1).epsilon(1e-12));
  const NormalStepShape u = normal_step_shape(grid, before, uniform, {});
  CHECK(u.edge_correlation == Approx(1).margin(1e-12));
  CHECK(u.rms == Approx(0.05).epsilon(1e-12));
  // Holding every vertex but one leaves no edge: correlation 0, rms of that vertex alone.
  std::vector<char> held(before.size(), 1);
  held[7] = 0;
  const NormalStepShape one = normal_step_shape(grid, before, checker, held);
  CHECK(one.edge_correlation == 0);
  CHECK(one.rms == Approx(0.1).epsilon(1e-12));
  // The rule: coherent and not small stops; white or small does not.
  CHECK(removes_shape({0.05, 0.7}, {0.1, 0.2}));
  CHECK_FALSE(removes_shape({0.05, 0.4}, {0.1, 0.2}));   // not coherent
  CHECK_FALSE(removes_shape({0.02, 0.9}, {0.1, 0.2}));   // small: a fifth of the first step
}

namespace {
// 20 random atoms (seed 1) at spacing 0.35, the boundary moved along its normals by noise of 5 %
// of the spacing (seed 1).
HexMesh noisy_molecule() {
  MoleculeOptions mo;
  mo.spacing = 0.35;
  HexMesh m = make_molecule(random_atoms(20, 1), mo);
  add_boundary_normal_noise(m, 0.05, mo.spacing, 1);
  return m;
}
}  // namespace

TEST_CASE("hex flow --denoise on a noisy molecule isosurface (20 random atoms, noise 5 % of the "
          "0.35 spacing): the stopping rule ends the normal steps at the shape, and the boundary "
          "ends >= 10 % closer to the true level set than the noisy input, where running all 20 "
          "steps ends >= 3x farther",
          "[flow][hex][denoise]") {
  const std::vector<Atom> atoms = random_atoms(20, 1);
  MoleculeOptions mo;
  mo.spacing = 0.35;
  HexMesh noisy = noisy_molecule();
  // Distance of the boundary from the surface phi = 0, to first order |phi| / |grad phi|, rms.
  auto error = [&](const HexMesh& m) {
    double sum = 0;
    std::size_t n = 0;
    for (int v : m.topology().boundary_vertices) {
      Vec3 g;
      const double phi = molecule_level_set(atoms, mo.blobbiness, m.point(v), &g);
      sum += phi * phi / g.squaredNorm();
      ++n;
    }
    return std::sqrt(sum / static_cast<double>(n));
  };
  const double e0 = error(noisy);
  HexMesh ruled = noisy, all = noisy;
  HexFlowOptions o;
  o.surface.denoise = true;
  const HexFlowReport r = flow_hex(ruled, o);
  o.surface.stop_at_shape = false;
  const HexFlowReport ra = flow_hex(all, o);
  INFO("rms distance from the level set: noisy " << e0 << ", with the rule " << error(ruled)
                                                 << " (" << r.normal_steps_done
                                                 << " normal steps), all steps " << error(all));
  CHECK(r.normal_stop_reason == NormalStop::shape);
  REQUIRE(!r.normal_steps.empty());
  CHECK(r.normal_steps.back().undone);
  CHECK(r.normal_steps_done == static_cast<int>(r.normal_steps.size()) - 1);
  CHECK(r.normal_steps.front().shape.edge_correlation < 0.5);  // the first step took out noise
  CHECK(error(ruled) <= 0.9 * e0);
  CHECK(ra.normal_stop_reason == NormalStop::steps);
  CHECK(ra.normal_steps_done == 20);
  CHECK(error(all) >= 3 * e0);
  CHECK(r.inverted_after <= r.inverted_before);
}

TEST_CASE("surface flow --denoise on the noisy molecule's boundary quads: the stopping rule "
          "undoes its last step, and normal_repair counts the fold repairs of the kept steps "
          "only",
          "[flow][surface][denoise]") {
  QuadMesh q = noisy_molecule().boundary_surface();
  SurfaceFlowOptions o;
  o.denoise = true;
  const SurfaceFlowReport r = flow_surface(q, o);
  REQUIRE(r.normal_stop_reason == NormalStop::shape);
  REQUIRE(!r.normal_steps.empty());
  CHECK(r.normal_steps.back().undone);
  FoldRepair kept, undone;
  for (const SurfaceNormalStep& s : r.normal_steps) (s.undone ? undone : kept) += s.repair;
  INFO("repairs: kept steps " << kept.halved << " halved, " << kept.held << " held; the undone "
                              << "step " << undone.halved << " halved, " << undone.held << " held");
  CHECK(r.normal_repair.halved == kept.halved);
  CHECK(r.normal_repair.held == kept.held);
  CHECK(r.normal_repair.folding_quads == kept.folding_quads);
}

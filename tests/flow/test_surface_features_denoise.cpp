// Feature-preserving denoising (flow_surface with denoise, docs/METHOD.md §4-5): on a cube whose face
// interiors are noisy, the surface diffusion holds the feature edges and corners, the faces get
// flat, and the tangent steps keep the edge vertices on the edge lines.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "flow/surface_diffusion.h"
#include "flow/surface_flow.h"
#include "mesh/features.h"
#include "mesh/errors.h"
#include "mesh/generators.h"

using namespace hexflow;

namespace {

constexpr int kN = 12;         // quads per face edge
constexpr double kSide = 2.0;  // cube [-1, 1]^3
constexpr double kHalf = kSide / 2;

// Axes on which a vertex of the unperturbed cube lies on a face plane (|x_a| = 1): one for a
// face-interior vertex, two on an edge, three at a corner.
int plane_axes(const Vec3& p) {
  int n = 0;
  for (int a = 0; a < 3; ++a) n += std::abs(p[a]) == kHalf;
  return n;
}

int face_axis(const Vec3& p) {
  for (int a = 0; a < 3; ++a)
    if (std::abs(p[a]) == kHalf) return a;
  return -1;
}

// The cube with normal noise of sigma * side on the face-interior vertices only.
QuadMesh noisy_cube(double sigma, std::uint64_t seed) {
  QuadMesh m = make_cube_surface(kN, kSide);
  Rng rng(seed);
  for (Vec3& p : m.points())
    if (plane_axes(p) == 1) {
      const int a = face_axis(p);
      p[a] += (p[a] > 0 ? 1 : -1) * sigma * kSide * rng.normal();
    }
  return m;
}

struct PlaneStats {
  double mean = 0, sd = 0;
};

// Signed distance of the face-interior vertices (as classified on the clean cube `clean`) from
// their face plane: its mean and standard deviation.
PlaneStats face_plane_stats(const QuadMesh& m, const QuadMesh& clean) {
  std::vector<double> d;
  for (std::size_t v = 0; v < m.num_vertices(); ++v) {
    const Vec3& c = clean.point(v);
    if (plane_axes(c) != 1) continue;
    const int a = face_axis(c);
    d.push_back((c[a] > 0 ? 1 : -1) * m.point(v)[a] - kHalf);
  }
  PlaneStats s;
  for (double x : d) s.mean += x;
  s.mean /= d.size();
  for (double x : d) s.sd += (x - s.mean) * (x - s.mean);
  s.sd = std::sqrt(s.sd / d.size());
  return s;
}

// Distance of an edge vertex of the clean cube (two plane axes) from its edge line.
double edge_line_distance(const Vec3& p, const Vec3& clean) {
  double d2 = 0;
  for (int a = 0; a < 3; ++a)
    if (std::abs(clean[a]) == kHalf) d2 += (p[a] - clean[a]) * (p[a] - clean[a]);
  return std::sqrt(d2);
}

}  // namespace

// Measured with seed 3: 1 % face noise read with the raw dihedral rule (no normal filtering, every
// sharp edge kept) makes 19 extra feature vertices in small clusters of feature edges (159 in
// all). The default detection (filtered normals, small sets of sharp edges dropped) finds exactly
// the cube's 140 edge and corner vertices, whether or not short curves are held.
TEST_CASE("feature_diffusion_fixed holds exactly the 140 edge and corner vertices of a noisy cube "
          "(1 % face noise), with or without short curves held; the raw-normal rule gives more "
          "than 140", "[flow][diffusion][features]") {
  QuadMesh m = noisy_cube(0.01, 3);
  const Features f = detect_features(m, FeatureOptions{});
  const std::vector<char> all = feature_diffusion_fixed(m, f);
  const std::vector<char> long_sets = feature_diffusion_fixed(m, f, 4);
  FeatureOptions raw;
  raw.smoothing_passes = 0;
  raw.min_feature_edges = 1;
  const std::vector<char> raw_all = feature_diffusion_fixed(m, detect_features(m, raw));
  const QuadMesh clean = make_cube_surface(kN, kSide);
  std::size_t wrong = 0;
  for (std::size_t v = 0; v < m.num_vertices(); ++v) wrong += (long_sets[v] != 0) != (plane_axes(clean.point(v)) >= 2);
  CHECK(std::count(long_sets.begin(), long_sets.end(), 1) == 12 * (kN - 1) + 8);
  CHECK(std::count(all.begin(), all.end(), 1) == 12 * (kN - 1) + 8);
  CHECK(wrong == 0);
  CHECK(std::count(raw_all.begin(), raw_all.end(), 1) > 12 * (kN - 1) + 8);
  const QuadMesh sphere = make_cube_sphere(8, 1.0);
  const std::vector<char> none = feature_diffusion_fixed(sphere, detect_features(sphere));
  CHECK(std::count(none.begin(), none.end(), 1) == 0);
  CHECK_THROWS_AS(feature_diffusion_fixed(sphere, f), MeshError);
}

// Before the features were held, the same run moved the cube's edge vertices by up to 0.31 (15 %
// of the side: rounded edges) and made the face-plane spread 2.4x larger. Faces next to held
// edges also bulge (measured with the 159 feature vertices held: spread 1.8x larger) unless the
// held vertices' curvature is kept out of the flow (SurfaceDiffusionSolverOptions::insulate_fixed).
TEST_CASE("denoise on a noisy cube (12x12 per face, 1 % face noise) holds its 140 feature vertices "
          "within 1e-12 in the normal steps", "[flow][diffusion][features]") {
  const QuadMesh clean = make_cube_surface(kN, kSide);
  QuadMesh m = noisy_cube(0.01, 3);
  const QuadMesh input(m.points(), m.quads());
  SurfaceFlowOptions o;
  o.denoise = true;
  o.tangent = false;
  const SurfaceFlowReport j = flow_surface(m, o);
  CHECK(j.denoise_fixed_vertices == 12 * (kN - 1) + 8);
  CHECK(j.normal_steps.size() == 20);
  double worst = 0;
  int held = 0;
  for (std::size_t v = 0; v < m.num_vertices(); ++v)
    if (plane_axes(clean.point(v)) >= 2) {
      worst = std::max(worst, (m.point(v) - input.point(v)).norm());
      ++held;
    }
  INFO("largest feature vertex move " << worst);
  CHECK(held == 12 * (kN - 1) + 8);
  CHECK(worst <= 1e-12);
}

TEST_CASE("denoise with tangent steps on a noisy cube keeps edge vertices within 1e-9 of the edge "
          "lines and the corners unmoved, face-plane noise falls >= 3x, no quad folds",
          "[flow][diffusion][features]") {
  const QuadMesh clean = make_cube_surface(kN, kSide);
  QuadMesh m = noisy_cube(0.01, 3);
  const PlaneStats before = face_plane_stats(m, clean);
  SurfaceFlowOptions o;
  o.denoise = true;
  const SurfaceFlowReport j = flow_surface(m, o);
  const PlaneStats after = face_plane_stats(m, clean);
  double edge = 0, corner = 0;
  for (std::size_t v = 0; v < m.num_vertices(); ++v) {
    const int k = plane_axes(clean.point(v));
    if (k == 2) edge = std::max(edge, edge_line_distance(m.point(v), clean.point(v)));
    if (k == 3) corner = std::max(corner, (m.point(v) - clean.point(v)).norm());
  }
  INFO("face-plane sd " << before.sd << " -> " << after.sd << " (mean " << after.mean << "), edge-line distance "
                        << edge << ", corner move " << corner);
  CHECK(edge <= 1e-9);
  CHECK(corner == 0);
  CHECK(before.sd / after.sd >= 3);
  CHECK(j.inverted_after == 0);
  CHECK(j.quality_after.inverted == 0);
}

// The denoising figures (docs/METHOD.md §4-6): on noisy meshes of a few thousand elements, what
// `--denoise` does to the shape and what the run reports. Prints one block per surface:
//   sphere  cube-sphere of radius 1, 24 x 24 quads per face (3,456 quads), 2 % normal noise,
//           seeds 1-5: radius spread (standard deviation of |x|) before and after, its ratio,
//           volume change, mean radius change, folded quads, normal steps run, fold repairs,
//           features found, tangent moves kept / shortened / dropped;
//   cube    unit cube, 12 x 12 quads per face, 1 % normal noise (of the side) on every vertex,
//           seeds 1-5: feature curves and corners found, face flatness spread (standard deviation
//           of the face vertices' distance from their face plane) before and after, largest
//           distance of an edge vertex from its cube edge line, dihedral angles across the edges
//           (from the quads along them) and corner angles (between the edge chords of two edges);
//   ball    O-grid hex ball (12^3 core, 4 shells, radius 1), 1 % boundary normal noise, seeds 1-3:
//           boundary radius spread before and after, volume change, inverted hexes;
//   clean   noise-free cube-sphere (24 per face): largest move over 100 normal steps.
// Usage: bench_denoise [seeds] (default 5).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <fmt/core.h>

#include "flow/hex_flow.h"
#include "flow/surface_diffusion.h"
#include "flow/surface_flow.h"
#include "mesh/features.h"
#include "mesh/generators.h"
#include "metrics/mesh_quality.h"
#include "report/report_json.h"

using namespace hexflow;

namespace {

struct Stats {
  double mean = 0, sd = 0;
};

Stats stats(const std::vector<double>& x) {
  Stats s;
  for (double v : x) s.mean += v;
  s.mean /= x.size();
  for (double v : x) s.sd += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(s.sd / x.size());
  return s;
}

Stats radii(const std::vector<Vec3>& p) {
  std::vector<double> r;
  for (const Vec3& x : p) r.push_back(x.norm());
  return stats(r);
}

int plane_axes(const Vec3& c) {
  int n = 0;
  for (int a = 0; a < 3; ++a) n += std::abs(std::abs(c[a]) - 0.5) < 1e-12;
  return n;
}

// Face flatness: distance of the face-interior vertices (by the clean cube) from their planes.
double flatness(const QuadMesh& m, const QuadMesh& clean) {
  std::vector<double> d;
  for (std::size_t v = 0; v < m.num_vertices(); ++v) {
    const Vec3& c = clean.point(static_cast<int>(v));
    if (plane_axes(c) != 1) continue;
    for (int a = 0; a < 3; ++a)
      if (std::abs(std::abs(c[a]) - 0.5) < 1e-12) d.push_back((c[a] > 0 ? 1 : -1) * m.point(static_cast<int>(v))[a] - 0.5);
  }
  return stats(d).sd;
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

// Dihedral angles (degrees, between outward quad normals: 90 for a cube edge) across the cube's
// edges, and the angles at the corners between the chords to the edge vertices two edges away.
void angles(const QuadMesh& m, const QuadMesh& clean, double& dmin, double& dmax, double& cmin,
            double& cmax) {
  const QuadTopology& t = m.topology();
  const double deg = 180 / std::acos(-1.0);
  dmin = cmin = 1e9;
  dmax = cmax = -1e9;
  for (std::size_t e = 0; e < t.edges.size(); ++e) {
    const int a = t.edges[e][0], b = t.edges[e][1];
    if (plane_axes(clean.point(a)) < 2 || plane_axes(clean.point(b)) < 2) continue;
    const Vec3 na = quad_normal(m, t.edge_quads[e][0]), nb = quad_normal(m, t.edge_quads[e][1]);
    const double ang = std::acos(std::clamp(na.dot(nb), -1.0, 1.0)) * deg;
    dmin = std::min(dmin, ang);
    dmax = std::max(dmax, ang);
  }
  for (std::size_t v = 0; v < m.num_vertices(); ++v) {
    const Vec3& c = clean.point(static_cast<int>(v));
    if (plane_axes(c) != 3) continue;
    // The vertices two edges along each cube edge from this corner.
    std::vector<Vec3> ends;
    for (std::size_t u = 0; u < m.num_vertices(); ++u) {
      const Vec3& cu = clean.point(static_cast<int>(u));
      if (plane_axes(cu) < 2) continue;
      const Vec3 d = cu - c;
      int along = 0;
      for (int a = 0; a < 3; ++a) along += std::abs(d[a]) > 1e-12;
      if (along == 1 && std::abs(d.norm() - 2.0 / 12) < 1e-9) ends.push_back(m.point(static_cast<int>(u)));
    }
    for (std::size_t i = 0; i < ends.size(); ++i)
      for (std::size_t j = i + 1; j < ends.size(); ++j) {
        const Vec3 x = (ends[i] - m.point(static_cast<int>(v))).normalized();
        const Vec3 y = (ends[j] - m.point(static_cast<int>(v))).normalized();
        const double ang = std::acos(std::clamp(x.dot(y), -1.0, 1.0)) * deg;
        cmin = std::min(cmin, ang);
        cmax = std::max(cmax, ang);
      }
  }
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 5;
  fmt::print("sphere (3456 quads, r = 1, 2 % noise)\n{:>4} {:>8} {:>8} {:>6} {:>10} {:>10} {:>6} {:>6} {:>7} {:>6} {:>6} "
             "{:>6} {:>7} {:>7} {:>7}\n",
             "seed", "spread0", "spread1", "ratio", "dvol", "dmean_r", "folds", "steps", "rquads", "halved", "held",
             "fedges", "kept", "short", "dropped");
  for (int seed = 1; seed <= seeds; ++seed) {
    QuadMesh m = make_cube_sphere(24, 1.0);
    add_normal_noise(m, 0.02, 1.0, seed);
    const Stats r0 = radii(m.points());
    SurfaceFlowOptions o;
    o.denoise = true;
    const nlohmann::json j = to_json(flow_surface(m, o));
    const Stats r1 = radii(m.points());
    fmt::print("{:>4} {:>8.5f} {:>8.5f} {:>6.2f} {:>10.2e} {:>10.2e} {:>6} {:>6} {:>7} {:>6} {:>6} {:>6} {:>7} {:>7} {:>7}\n",
               seed, r0.sd, r1.sd, r0.sd / r1.sd, j["volume_change_relative"].get<double>(),
               r1.mean / r0.mean - 1, j["inverted_after"].get<int>(), j["normal_steps"].size(),
               j["normal_repair"]["folding_quads"].get<int>(), j["normal_repair"]["halved"].get<int>(),
               j["normal_repair"]["held"].get<int>(), j["features"]["feature_edges"].get<int>(),
               j["moves"]["kept"].get<int>(), j["moves"]["shortened"].get<int>(), j["moves"]["dropped"].get<int>());
    std::fflush(stdout);
  }

  fmt::print("\ncube (12 x 12 per face, side 1, 1 % noise)\n{:>4} {:>6} {:>7} {:>8} {:>8} {:>6} {:>8} {:>8} "
             "{:>13} {:>13} {:>10} {:>7} {:>7}\n",
             "seed", "curves", "corners", "flat0", "flat1", "ratio", "edge0", "edge1", "dihedral", "corner",
             "dvol", "kept", "dropped");
  const QuadMesh clean_cube = make_cube_surface(12, 1.0);
  for (int seed = 1; seed <= seeds; ++seed) {
    QuadMesh m = clean_cube;
    add_normal_noise(m, 0.01, 1.0, seed);
    const Features f = detect_features(m);
    const double f0 = flatness(m, clean_cube), e0 = edge_deviation(m, clean_cube);
    SurfaceFlowOptions o;
    o.denoise = true;
    const nlohmann::json j = to_json(flow_surface(m, o));
    double dmin, dmax, cmin, cmax;
    angles(m, clean_cube, dmin, dmax, cmin, cmax);
    const double f1 = flatness(m, clean_cube);
    fmt::print("{:>4} {:>6} {:>7} {:>8.5f} {:>8.5f} {:>6.2f} {:>8.5f} {:>8.5f} {:>6.2f}-{:<6.2f} {:>6.2f}-{:<6.2f} "
               "{:>10.2e} {:>7} {:>7}\n",
               seed, f.num_curves, f.count(kCorner), f0, f1, f0 / f1, e0, edge_deviation(m, clean_cube), dmin, dmax,
               cmin, cmax, j["volume_change_relative"].get<double>(), j["moves"]["kept"].get<int>(),
               j["moves"]["dropped"].get<int>());
    std::fflush(stdout);
  }

  fmt::print("\nO-grid ball (12^3 core, 4 shells, r = 1, 1 % boundary noise)\n{:>4} {:>8} {:>8} {:>6} {:>10} "
             "{:>8} {:>7} {:>7} {:>7} {:>13} {:>13}\n",
             "seed", "spread0", "spread1", "ratio", "dvol", "inverted", "nkept", "nshort", "ndrop",
             "sj worst0/1", "sj avg0/1");
  for (int seed = 1; seed <= std::min(seeds, 3); ++seed) {
    HexMesh mesh = make_ogrid_ball(12, 4, 1.0);
    add_boundary_normal_noise(mesh, 0.01, 1.0, seed);
    auto spread = [&](const HexMesh& h) {
      std::vector<Vec3> b;
      for (int v : h.topology().boundary_vertices) b.push_back(h.point(v));
      return radii(b).sd;
    };
    const double s0 = spread(mesh);
    const HexMesh start = mesh;
    HexFlowOptions o;
    o.surface.denoise = true;
    const nlohmann::json j = to_json(flow_hex(mesh, o));
    const QualitySummary q0 = summarize(hex_mesh_quality(start)), q1 = summarize(hex_mesh_quality(mesh));
    fmt::print("{:>4} {:>8.5f} {:>8.5f} {:>6.2f} {:>10.2e} {:>8} {:>7} {:>7} {:>7} {:>6.3f}/{:<6.3f} {:>6.3f}/{:<6.3f}\n",
               seed, s0, spread(mesh), s0 / spread(mesh), j["volume_change_relative"].get<double>(),
               j["inverted_after"].get<int>(), j["moves"]["normal"]["kept"].get<int>(),
               j["moves"]["normal"]["shortened"].get<int>(), j["moves"]["normal"]["dropped"].get<int>(),
               q0.scaled_jacobian.worst, q1.scaled_jacobian.worst, q0.scaled_jacobian.average,
               q1.scaled_jacobian.average);
    std::fflush(stdout);
  }

  QuadMesh clean = make_cube_sphere(24, 1.0);
  const QuadMesh start = clean;
  SurfaceDiffusion sd(clean);
  const double dt = default_diffusion_dt(clean);
  for (int s = 0; s < 100; ++s) sd.step(clean, dt);
  double worst = 0;
  for (std::size_t v = 0; v < clean.num_vertices(); ++v)
    worst = std::max(worst, (clean.point(static_cast<int>(v)) - start.point(static_cast<int>(v))).norm());
  fmt::print("\nclean sphere (24 per face, r = 1): largest move over 100 normal steps {:.3e}\n", worst);
  return 0;
}

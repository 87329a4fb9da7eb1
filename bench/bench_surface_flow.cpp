// Cost of one surface diffusion (normal) step and one tangent sweep on cube-spheres (noise 10 % of
// the edge length along the normals) of about
// 10k, 100k and 1M vertices, on 1 and 2 threads. Prints seconds and microseconds per vertex (a
// linear cost keeps the latter flat). Usage: bench_surface_flow [max_vertices] (default 1100000).
#include <omp.h>

#include <cstdio>
#include <cstdlib>

#include <fmt/core.h>

#include "flow/laplace_beltrami.h"
#include "flow/surface_diffusion.h"
#include "flow/tangent_relaxation.h"
#include "mesh/features.h"
#include "mesh/generators.h"
#include "mesh/surface_projection.h"

using namespace hexflow;

int main(int argc, char** argv) {
  const double max_vertices = argc > 1 ? std::atof(argv[1]) : 1.1e6;
  fmt::print("{:>9} {:>7} {:>10} {:>10} {:>9} {:>10} {:>10} {:>10} {:>9}\n", "vertices", "threads",
             "diff_setup", "diff_step", "us/vtx", "proj_setup", "tan_sweep", "tan_jacobi", "us/vtx");
  for (int n : {41, 129, 408}) {
    if (6.0 * n * n + 2 > max_vertices) break;
    QuadMesh base = make_cube_sphere(n, 1.0);
    // Noise of 10 % of the edge length along the normals: the same roughness at every size.
    add_normal_noise(base, 0.1, mean_edge_length(base), 1);
    base.topology();
    for (int threads : {1, 2}) {
      omp_set_num_threads(threads);
      QuadMesh m = base;
      double t0 = omp_get_wtime();
      SurfaceDiffusion diffusion(m);
      const double setup = omp_get_wtime() - t0;
      const double dt = default_diffusion_dt(m);
      t0 = omp_get_wtime();
      const SurfaceDiffusionStep info = diffusion.step(m, dt);
      const double step = omp_get_wtime() - t0;

      QuadMesh s = base;
      t0 = omp_get_wtime();
      const Features f = detect_features(s);
      const SurfaceProjector proj(s, f);
      const double psetup = omp_get_wtime() - t0;
      TangentRelaxationOptions o;
      o.steps = 1;
      t0 = omp_get_wtime();
      relax_tangent(s, f, proj, o);
      const double sweep = omp_get_wtime() - t0;
      t0 = omp_get_wtime();
      const std::vector<Vec3> targets = tangent_targets(s, f, proj, 0.5);
      const double jacobi = omp_get_wtime() - t0;
      const double nv = static_cast<double>(m.num_vertices());
      fmt::print("{:>9} {:>7} {:>10.3f} {:>10.3f} {:>9.2f} {:>10.3f} {:>10.3f} {:>10.3f} {:>9.2f}"
                 "   (BiCGSTAB {} iterations)\n",
                 m.num_vertices(), threads, setup, step, 1e6 * step / nv, psetup, sweep, jacobi,
                 1e6 * sweep / nv, info.solver_iterations);
      std::fflush(stdout);
    }
  }
  return 0;
}

// Hex flow speed: one full step (boundary tangent step + interior relaxation step, every move
// accepted smartly) on perturbed structured grids of about 10k, 100k and 1M hexes, on 1 and 2
// threads. Prints set-up time, the median of `reps` steps (wall clock), the time per hex, and the
// process CPU time of the median step (all threads; shows the work, also on a busy machine).
// Usage: bench_hex_flow [max_hexes (default 1000000)] [reps (default 3)]
#include <fmt/core.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdlib>
#include <vector>

#include "flow/hex_flow.h"
#include "mesh/generators.h"

using namespace hexflow;

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

int main(int argc, char** argv) {
  const long max_hexes = argc > 1 ? std::atol(argv[1]) : 1000000;
  const int reps = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  fmt::print("hex flow, one full step (boundary tangent + interior), grid with interior moved by "
             "30% of the spacing; median of {} steps after one warm-up step\n", reps);
  fmt::print("{:>9} {:>9} {:>7} {:>10} {:>10} {:>12} {:>10}\n", "hexes", "vertices", "threads",
             "setup_s", "step_s", "step_ns/hex", "step_cpu_s");
  for (int n : {22, 46, 100}) {
    const long hexes = static_cast<long>(n) * n * n;
    if (hexes > max_hexes) break;
    for (int threads : {1, 2}) {
      omp_set_num_threads(threads);
      HexMesh mesh = make_grid(n, n, n, Vec3(0, 0, 0), Vec3(1, 1, 1));
      perturb_interior(mesh, 0.3, 1);
      HexFlowOptions options;
      options.interior_steps = reps + 1;
      options.surface.tangent_steps = reps + 1;
      auto t0 = std::chrono::steady_clock::now();
      HexFlowRun run(mesh, options);
      run.full_step();  // warm-up: also builds the boundary grading offsets
      const double setup = seconds_since(t0);
      std::vector<std::pair<double, double>> times;  // wall, cpu
      for (int r = 0; r < reps; ++r) {
        t0 = std::chrono::steady_clock::now();
        const std::clock_t c0 = std::clock();
        run.full_step();
        times.emplace_back(seconds_since(t0), double(std::clock() - c0) / CLOCKS_PER_SEC);
      }
      std::sort(times.begin(), times.end());
      const double step = times[times.size() / 2].first, cpu = times[times.size() / 2].second;
      run.finish();
      fmt::print("{:>9} {:>9} {:>7} {:>10.3f} {:>10.3f} {:>12.0f} {:>10.3f}\n", hexes,
                 mesh.num_vertices(), threads, setup, step, 1e9 * step / hexes, cpu);
    }
  }
  return 0;
}

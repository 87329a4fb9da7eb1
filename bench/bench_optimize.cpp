// Speed of optimize_hex on perturbed grids, single and two threads:
//   bench_optimize [n] [fraction] [threads] [min_sj] [max_cond]
// Default job: the 50^3 = 125,000-hex box whose interior vertices are moved by up to `fraction`
// of the local spacing (perturb_interior), untangled and shape-improved with the boundary fixed.
// Prints: hexes, inverted / bad before, seconds, inverted after, worst scaled Jacobian and
// worst condition number before and after.
#include <fmt/core.h>

#include <cstdlib>
#include <string>

#include "mesh/generators.h"
#include "metrics/mesh_quality.h"
#include "optimize/optimize_mesh.h"

using namespace hexflow;

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 50;
  const double fraction = argc > 2 ? std::atof(argv[2]) : 0.6;
  const int threads = argc > 3 ? std::atoi(argv[3]) : 1;
  OptimizeOptions o;
  if (argc > 4) o.min_scaled_jacobian = std::atof(argv[4]);
  if (argc > 5) o.max_condition = std::atof(argv[5]);
  o.threads = threads;
  o.max_seconds = 600;
  HexMesh m = make_grid(n, n, n, Vec3(0, 0, 0), Vec3(1, 1, 1));
  perturb_interior(m, fraction, 7);
  std::size_t bad = 0;
  for (const HexQuality& q : hex_mesh_quality(m))
    bad += q.inverted || q.scaled_jacobian < o.min_scaled_jacobian || q.condition > o.max_condition;
  const OptimizeReport r = optimize_hex(m, o);
  fmt::print("hexes {} perturbation {} threads {} thresholds sj<{} cond>{}\n", m.num_hexes(), fraction,
             threads, o.min_scaled_jacobian, o.max_condition);
  fmt::print("  inverted {} -> {}, bad {}, worst SJ {:.4f} -> {:.4f}, worst condition {:.3f} -> {:.3f}\n",
             r.inverted_before, r.inverted_after, bad, r.worst_scaled_jacobian_before,
             r.worst_scaled_jacobian_after, r.worst_condition_before, r.worst_condition_after);
  fmt::print("  {:.2f} s, {} rounds, {} patches ({} accepted), stop: {}\n", r.seconds, r.rounds,
             r.patches_solved, r.patches_accepted, to_string(r.stop_reason));
  return 0;
}

// Optimisation on mesh files: before/after rows and time.
//   bench_optimize_files [--fixed-boundary] [--surface-tolerance D] [--scale S] [--max-seconds S] [--max-rings R]
//                        [--max-patch-elements N] [--feature-angle A] [--json] FILE...
// Prints one row per file: elements, inverted before -> after, worst scaled Jacobian and worst
// (valid) condition number before -> after, seconds, stop reason, unfixable elements.
#include <fmt/core.h>

#include <cstring>
#include <string>
#include <vector>

#include "mesh/io/mesh_io.h"
#include "optimize/optimize_mesh.h"
#include "report/report_json.h"

using namespace hexflow;

int main(int argc, char** argv) {
  OptimizeOptions options;
  double scale = 1;
  bool json = false;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--fixed-boundary")) options.fixed_boundary = true;
    else if (!std::strcmp(argv[i], "--surface-tolerance") && i + 1 < argc) options.surface_tolerance = std::stod(argv[++i]);
    else if (!std::strcmp(argv[i], "--scale") && i + 1 < argc) scale = std::stod(argv[++i]);
    else if (!std::strcmp(argv[i], "--max-seconds") && i + 1 < argc) options.max_seconds = std::stod(argv[++i]);
    else if (!std::strcmp(argv[i], "--max-rings") && i + 1 < argc) options.max_rings = std::stoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--max-patch-elements") && i + 1 < argc) options.max_patch_elements = std::stoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--feature-angle") && i + 1 < argc) options.feature_angle_deg = std::stod(argv[++i]);
    else if (!std::strcmp(argv[i], "--json")) json = true;
    else files.push_back(argv[i]);
  }
  fmt::print("| mesh | elements | inverted before -> after | worst SJ before -> after | worst condition before -> after | seconds | stop | unfixable |\n");
  fmt::print("| --- | --- | --- | --- | --- | --- | --- | --- |\n");
  for (const std::string& f : files) {
    ReadOptions ro;
    ReadResult rr = read_mesh(f, ro);
    OptimizeReport r;
    std::size_t ne = 0;
    if (rr.kind == MeshKind::hex) {
      for (Vec3& p : rr.hex.points()) p *= scale;
      ne = rr.hex.num_hexes();
      r = optimize_hex(rr.hex, options);
    } else {
      for (Vec3& p : rr.quad.points()) p *= scale;
      ne = rr.quad.num_quads();
      r = optimize_quads(rr.quad, options);
    }
    const std::string name = f.substr(f.find_last_of('/') + 1);
    fmt::print("| {} | {} | {} -> {} | {:.4f} -> {:.4f} | {:.3f} -> {:.3f} | {:.2f} | {} | {} |\n", name, ne,
               r.inverted_before, r.inverted_after, r.worst_scaled_jacobian_before,
               r.worst_scaled_jacobian_after, r.worst_condition_before, r.worst_condition_after,
               r.seconds, to_string(r.stop_reason), r.unfixable.size());
    if (!options.fixed_boundary)
      fmt::print("  max surface distance {:.3g} ({:.3g} of the mean edge length)\n",
                 r.max_surface_distance, r.max_surface_distance_relative);
    if (json) fmt::print("{}\n", to_json(r).dump(1));
  }
  return 0;
}

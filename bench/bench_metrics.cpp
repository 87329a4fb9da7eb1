// Benchmark of metrics/: scaled Jacobian, condition and Oddy of every hex of a 1M-hex perturbed
// grid (100^3 on the unit cube, interior vertices moved by up to 30 % of the spacing), in one
// pass (hex_mesh_quality), on 1 and 2 OpenMP threads, and with the summary (summarize).
//   bench_metrics [--n N] [--repeat R] [--write MESH.vtu]
// --write saves the mesh so that bench/vtk_quality.py can time VTK's vtkMeshQuality on the same
// hexes (by hand: /usr/bin/python3 bench/vtk_quality.py MESH.vtu).
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "mesh/generators.h"
#include "mesh/io/mesh_io.h"
#include "metrics/mesh_quality.h"

using namespace hexflow;

namespace {
double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

int main(int argc, char** argv) {
  int n = 100, repeat = 5;
  std::string write;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--n") && i + 1 < argc) n = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) repeat = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--write") && i + 1 < argc) write = argv[++i];
    else {
      std::fprintf(stderr, "usage: bench_metrics [--n N] [--repeat R] [--write MESH.vtu]\n");
      return 2;
    }
  }
  double t0 = now();
  HexMesh mesh = make_grid(n, n, n, Vec3(0, 0, 0), Vec3(1, 1, 1));
  perturb_interior(mesh, 0.3, 12345);
  const double build_s = now() - t0;
  const double hexes = static_cast<double>(mesh.num_hexes());
  fmt::print("mesh: {}^3 = {} hexes, {} vertices, interior moved by up to 30 % of the spacing "
             "(built in {:.2f} s)\n", n, mesh.num_hexes(), mesh.num_vertices(), build_s);
  if (!write.empty()) {
    WriteOptions wo;
    wo.binary = true;
    write_mesh(write, mesh, wo);
    fmt::print("wrote {}\n", write);
  }

  const int max_threads = omp_get_max_threads();
  double one_thread_rate = 0;
  for (int threads : {1, 2}) {
    if (threads > std::max(2, max_threads)) continue;
    omp_set_num_threads(threads);
    std::vector<double> tq, ts, cpu, treuse, cpu_reuse, cpu_sum;
    std::vector<HexQuality> buffer;
    hex_mesh_quality(mesh, buffer);
    QualitySummary s;
    for (int r = 0; r < repeat; ++r) {
      const std::clock_t c0 = std::clock();
      t0 = now();
      const std::vector<HexQuality> q = hex_mesh_quality(mesh);
      const double t1 = now();
      cpu.push_back(static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
      s = summarize(q);
      const double t2 = now();
      cpu_sum.push_back(static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
      tq.push_back(t1 - t0);
      const double t3 = now();
      const std::clock_t c3 = std::clock();
      hex_mesh_quality(mesh, buffer);
      treuse.push_back(now() - t3);
      cpu_reuse.push_back(static_cast<double>(std::clock() - c3) / CLOCKS_PER_SEC);
      ts.push_back(t2 - t0);
    }
    std::sort(tq.begin(), tq.end());
    std::sort(ts.begin(), ts.end());
    std::sort(cpu.begin(), cpu.end());
    std::sort(treuse.begin(), treuse.end());
    std::sort(cpu_reuse.begin(), cpu_reuse.end());
    std::sort(cpu_sum.begin(), cpu_sum.end());
    const double rate = hexes / tq[tq.size() / 2];
    const double reuse_rate = hexes / treuse[treuse.size() / 2];
    if (threads == 1) one_thread_rate = rate;
    fmt::print("{} thread{}: into a reused buffer median {:.4f} s (best {:.4f} s) = {:.2f} M hexes/s; "
               "CPU time (all threads) {:.4f} s\n",
               threads, threads > 1 ? "s" : " ", treuse[treuse.size() / 2], treuse.front(),
               reuse_rate / 1e6, cpu_reuse[cpu_reuse.size() / 2]);
    fmt::print("{} thread{}: fresh vector median {:.4f} s (best {:.4f} s) = {:.2f} M hexes/s; "
               "with summarize {:.4f} s = {:.2f} M hexes/s; CPU time (all threads) {:.4f} s, with "
               "summarize {:.4f} s{}\n",
               threads, threads > 1 ? "s" : " ", tq[tq.size() / 2], tq.front(), rate / 1e6,
               ts[ts.size() / 2], hexes / ts[ts.size() / 2] / 1e6, cpu[cpu.size() / 2],
               cpu_sum[cpu_sum.size() / 2],
               threads > 1 ? fmt::format("; speed-up {:.2f}x", rate / one_thread_rate) : "");
    if (threads == 1)
      fmt::print("  quality: SJ {:.4f}/{:.4f}/{:.4f}, condition {:.4f}/{:.4f}/{:.4f}, "
                 "Oddy {:.4f}/{:.4f}/{:.4f}, inverted {}\n",
                 s.scaled_jacobian.best, s.scaled_jacobian.average, s.scaled_jacobian.worst,
                 s.condition.best, s.condition.average, s.condition.worst, s.oddy.best,
                 s.oddy.average, s.oddy.worst, s.inverted);
  }
  fmt::print("Wall times need an idle machine; CPU times stay comparable under load.\n");
  fmt::print("VTK 9.1 vtkMeshQuality on the same mesh: run /usr/bin/python3 bench/vtk_quality.py "
             "MESH.vtu (with --write MESH.vtu here) and compare its hexes/s.\n");
  return 0;
}

// Mesh I/O throughput: writes and reads a 100^3 = 1,000,000-hex grid as binary and ASCII legacy
// .vtk (and binary .vtu), printing seconds for each step. Usage: bench_io [n] [folder]
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include "mesh/io/mesh_io.h"

using namespace hexflow;

namespace {
HexMesh grid(int n) {
  std::vector<Vec3> p;
  p.reserve(static_cast<std::size_t>(n + 1) * (n + 1) * (n + 1));
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) p.emplace_back(i / double(n), j / double(n), k / double(n) + 1e-3 * i / 7.0);
  auto id = [n](int i, int j, int k) { return (k * (n + 1) + j) * (n + 1) + i; };
  std::vector<Hex> h;
  h.reserve(static_cast<std::size_t>(n) * n * n);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        h.push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
                     id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)});
  return HexMesh(std::move(p), std::move(h));
}

template <class F>
double seconds(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 100;
  const std::string dir = argc > 2 ? argv[2] : std::filesystem::temp_directory_path().string();
  const HexMesh m = grid(n);
  std::printf("bench_io: %zu hexes, %zu vertices\n", m.num_hexes(), m.num_vertices());
  struct Case {
    const char* name;
    const char* file;
    bool binary;
  };
  const Case cases[] = {{"vtk legacy binary", "bench_io_b.vtk", true},
                        {"vtk legacy ASCII", "bench_io_a.vtk", false},
                        {"vtu base64 binary", "bench_io_b.vtu", true}};
  for (const Case& c : cases) {
    const std::string path = dir + "/" + c.file;
    WriteOptions wo;
    wo.binary = c.binary;
    const double tw = seconds([&] { write_mesh(path, m, wo); });
    const double mb = std::filesystem::file_size(path) / 1e6;
    ReadOptions parse_only;
    parse_only.validate = false;
    std::size_t nh = 0;
    const double tr = seconds([&] { nh = read_mesh(path, parse_only).hex.num_hexes(); });
    const double tv = seconds([&] {
      ReadResult r = read_mesh(path);
      nh = r.hex.num_hexes();
    });
    std::printf("%-18s %7.1f MB  write %6.2f s  read %6.2f s  read+validate+topology %6.2f s  (%zu hexes)\n", c.name,
                mb, tw, tr, tv, nh);
    std::filesystem::remove(path);
  }
  return 0;
}

// Helpers of the mesh I/O tests: small meshes made in code, a scratch folder, file helpers.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include "mesh/errors.h"
#include "mesh/hex_mesh.h"
#include "mesh/quad_mesh.h"

namespace hexflow::test {

// nx*ny*nz unit hexes, positively oriented; coordinates perturbed by awkward doubles (values
// whose shortest decimal form needs 17 digits, tiny and huge magnitudes) when `awkward`.
inline HexMesh grid_hex(int nx, int ny, int nz, bool awkward = true) {
  std::vector<Vec3> pts;
  auto id = [&](int i, int j, int k) { return (k * (ny + 1) + j) * (nx + 1) + i; };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        Vec3 p(i, j, k);
        if (awkward) p += Vec3(0.1 / 3.0 * std::sin(i + 2 * j + 3 * k), 1e-7 / 7.0 * (j + 1), 1.0 / 3.0 * 0.01);
        pts.push_back(p);
      }
  if (awkward) pts[0] = Vec3(1e-300 / 3.0, -2.2250738585072014e-308, 0.1 + 0.2);
  std::vector<Hex> hexes;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        hexes.push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
                         id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)});
  return HexMesh(std::move(pts), std::move(hexes));
}

// nx*ny quads of a planar grid in z = 0, counter-clockwise seen from +z.
inline QuadMesh grid_quad(int nx, int ny, bool awkward = true) {
  std::vector<Vec3> pts;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      Vec3 p(i, j, 0);
      if (awkward) p += Vec3(1.0 / 3.0 * 0.1 * std::cos(i * j), 1e-9 / 3.0, 0);
      pts.push_back(p);
    }
  std::vector<Quad> q;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i;
      q.push_back({a, a + 1, a + nx + 2, a + nx + 1});
    }
  return QuadMesh(std::move(pts), std::move(q));
}

// Number of points that differ in any coordinate (bitwise double comparison); the larger size
// when the counts differ.
inline std::size_t differing_points(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  if (a.size() != b.size()) return std::max(a.size(), b.size());
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!(a[i].x() == b[i].x() && a[i].y() == b[i].y() && a[i].z() == b[i].z())) ++n;
  return n;
}

// Scratch folder, removed at the end of the test.
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    static int counter = 0;
    path = std::filesystem::temp_directory_path() /
           ("hexflow_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline std::string data_file(const std::string& name) { return std::string(HEXFLOW_DATA_DIR) + "/" + name; }

// Runs a shell command, returns its exit status (stdout/stderr to `log` when given).
inline int run(const std::string& cmd, const std::string& log = "") {
  const std::string full = log.empty() ? cmd : cmd + " >" + log + " 2>&1";
  const int rc = std::system(full.c_str());
  if (rc == -1) return -1;
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
}

}  // namespace hexflow::test

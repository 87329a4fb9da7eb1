// Basic types shared by every module.
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace hexflow {

using Vec3 = Eigen::Vector3d;
// Hex in VTK node order: [0 1 2 3] bottom (counter-clockwise seen from below... i.e. right-handed
// with 4 above 0), [4 5 6 7] top. See docs/METHOD.md §1.
using Hex = std::array<int, 8>;
// The same hex with its bottom and top faces swapped: the mirror numbering, whose corner
// Jacobians are those of h negated (docs/METHOD.md §1).
inline Hex mirrored(const Hex& h) { return {h[4], h[5], h[6], h[7], h[0], h[1], h[2], h[3]}; }
// Quad in VTK order [0 1 2 3], counter-clockwise seen from outside.
using Quad = std::array<int, 4>;

// Named scalar fields (one double per vertex or per cell). Integer fields (e.g. Gmsh physical
// tags) are stored as doubles that hold integers.
using Fields = std::map<std::string, std::vector<double>>;

// Compressed sparse rows: row i is indices[offsets[i] .. offsets[i+1]).
struct Csr {
  std::vector<int> offsets{0};
  std::vector<int> indices;

  std::size_t rows() const { return offsets.size() - 1; }
  int size(std::size_t i) const { return offsets[i + 1] - offsets[i]; }
  const int* begin(std::size_t i) const { return indices.data() + offsets[i]; }
  const int* end(std::size_t i) const { return indices.data() + offsets[i + 1]; }

  struct Row {
    const int* b;
    const int* e;
    const int* begin() const { return b; }
    const int* end() const { return e; }
    int size() const { return static_cast<int>(e - b); }
    int operator[](int k) const { return b[k]; }
  };
  Row row(std::size_t i) const { return {begin(i), end(i)}; }
};

// Builds a CSR of `rows` rows from (row, value) pairs given by a callback that is run twice
// (count, then fill): emit(put) calls put(row, value) for every pair, in the same order both
// times; each row keeps its values in that order.
template <class Emit>
Csr build_csr(std::size_t rows, Emit emit) {
  Csr csr;
  csr.offsets.assign(rows + 1, 0);
  emit([&](int r, int) { ++csr.offsets[r + 1]; });
  for (std::size_t i = 0; i < rows; ++i) csr.offsets[i + 1] += csr.offsets[i];
  csr.indices.resize(csr.offsets[rows]);
  std::vector<int> fill(csr.offsets.begin(), csr.offsets.end() - 1);
  emit([&](int r, int v) { csr.indices[fill[r]++] = v; });
  return csr;
}

// Outward faces of a positively oriented hex (VTK order), each counter-clockwise seen from
// outside: -z, +z, -y, +x, +y, -x.
inline constexpr int kHexFaces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                        {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
// The 12 edges of a hex.
inline constexpr int kHexEdges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                         {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
// Corner edge triples (right-handed on the unit cube), docs/METHOD.md §1: corner c has edges to
// kHexCornerNeighbors[c][0..2].
inline constexpr int kHexCornerNeighbors[8][3] = {{1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7},
                                                  {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3}};

}  // namespace hexflow

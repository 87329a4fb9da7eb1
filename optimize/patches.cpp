#include "optimize/patches.h"

#include <algorithm>
#include <numeric>

namespace hexflow {
namespace {

int find_root(std::vector<int>& parent, int a) {
  while (parent[a] != a) {
    parent[a] = parent[parent[a]];
    a = parent[a];
  }
  return a;
}

}  // namespace

std::vector<Patch> build_patches(const std::vector<int>& element_vertices, int nodes,
                                 const Csr& vertex_elements, const std::vector<char>& movable,
                                 const std::vector<int>& seeds, int rings) {
  const std::size_t ne = element_vertices.size() / nodes;
  const std::size_t nv = vertex_elements.rows();
  std::vector<char> in(ne, 0), vseen(nv, 0);
  std::vector<int> front;
  for (int s : seeds)
    if (!in[s]) {
      in[s] = 1;
      front.push_back(s);
    }
  // Grow by vertex rings: each ring adds every element touching a vertex of the current front.
  for (int r = 0; r < rings && !front.empty(); ++r) {
    std::vector<int> next;
    for (int e : front)
      for (int k = 0; k < nodes; ++k) {
        const int v = element_vertices[e * nodes + k];
        if (vseen[v]) continue;
        vseen[v] = 1;
        for (int f : vertex_elements.row(v))
          if (!in[f]) {
            in[f] = 1;
            next.push_back(f);
          }
      }
    front.swap(next);
  }
  // Connected components of the selected elements through shared vertices.
  std::vector<int> parent(ne);
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t v = 0; v < nv; ++v) {
    int first = -1;
    for (int e : vertex_elements.row(v)) {
      if (!in[e]) continue;
      if (first < 0) {
        first = e;
      } else {
        const int a = find_root(parent, first), b = find_root(parent, e);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
    }
  }
  std::vector<int> patch_of(ne, -1);
  std::vector<Patch> patches;
  for (std::size_t e = 0; e < ne; ++e) {
    if (!in[e]) continue;
    const int root = find_root(parent, static_cast<int>(e));
    if (patch_of[root] < 0) {
      patch_of[root] = static_cast<int>(patches.size());
      patches.emplace_back();
    }
    patches[patch_of[root]].elements.push_back(static_cast<int>(e));
  }
  std::vector<char> is_seed(ne, 0);
  for (int s : seeds) is_seed[s] = 1;
  std::fill(vseen.begin(), vseen.end(), 0);
  for (Patch& p : patches) {
    for (int e : p.elements) {
      if (is_seed[e]) p.seeds.push_back(e);
      for (int k = 0; k < nodes; ++k) {
        const int v = element_vertices[e * nodes + k];
        if (!vseen[v]) {
          vseen[v] = 1;
          p.vertices.push_back(v);
        }
      }
    }
    std::sort(p.vertices.begin(), p.vertices.end());
    for (int v : p.vertices) {
      if (!movable[v]) continue;
      bool inside = true;
      for (int e : vertex_elements.row(v))
        if (!in[e]) {
          inside = false;
          break;
        }
      if (inside) p.free_vertices.push_back(v);
    }
  }
  return patches;
}

}  // namespace hexflow

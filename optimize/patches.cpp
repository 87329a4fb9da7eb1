#include "optimize/patches.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <utility>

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

// Hex and Quad are std::array<int, N>, laid out as N ints with no padding, so a vector of them
// is one flat array of ints.
static_assert(sizeof(Hex) == 8 * sizeof(int) && sizeof(Quad) == 4 * sizeof(int));
ElementList element_list(const std::vector<Hex>& hexes) {
  return {hexes.empty() ? nullptr : hexes.front().data(), hexes.size(), 8};
}
ElementList element_list(const std::vector<Quad>& quads) {
  return {quads.empty() ? nullptr : quads.front().data(), quads.size(), 4};
}

PatchSelection build_patches(const ElementList& elements, const Csr& vertex_elements,
                             const std::vector<char>& movable, const std::vector<int>& seeds,
                             int rings, std::size_t max_elements) {
  const std::size_t ne = elements.size;
  const int nodes = elements.nodes;
  PatchSelection out;
  // region_of[e]: id of the region holding element e (-1: none); regions merge by union-find.
  std::unordered_map<int, int> region_of;
  std::vector<int> parent;
  std::vector<std::size_t> size;
  std::vector<std::vector<int>> members;
  std::vector<int> region, front, next, touching;
  std::unordered_map<int, char> in_region, seen_vertex;
  for (int s : seeds) {
    if (static_cast<std::size_t>(s) >= ne) continue;
    auto it = region_of.find(s);
    if (it != region_of.end()) {
      members[find_root(parent, it->second)].push_back(-1 - s);  // covered seed (negative tag)
      continue;
    }
    // Grow the seed's region by vertex rings.
    region.assign(1, s);
    in_region.clear();
    seen_vertex.clear();
    in_region[s] = 1;
    front.assign(1, s);
    for (int r = 0; r < rings && !front.empty(); ++r) {
      next.clear();
      for (int e : front)
        for (int k = 0; k < nodes; ++k) {
          const int v = elements(static_cast<std::size_t>(e), k);
          if (!seen_vertex.emplace(v, 1).second) continue;
          for (int f : vertex_elements.row(v))
            if (in_region.emplace(f, 1).second) {
              region.push_back(f);
              next.push_back(f);
            }
        }
      front.swap(next);
    }
    // Regions it overlaps.
    touching.clear();
    std::size_t merged = 0;
    for (int e : region) {
      auto r = region_of.find(e);
      if (r == region_of.end()) {
        ++merged;
        continue;
      }
      const int root = find_root(parent, r->second);
      if (std::find(touching.begin(), touching.end(), root) == touching.end()) {
        touching.push_back(root);
        merged += size[root];
      }
    }
    if (!touching.empty() && merged > max_elements) {
      out.deferred.push_back(s);
      continue;
    }
    const int id = static_cast<int>(parent.size());
    parent.push_back(id);
    size.push_back(0);
    members.emplace_back();
    for (int root : touching) {
      parent[root] = id;
      size[id] += size[root];
      members[id].insert(members[id].end(), members[root].begin(), members[root].end());
      members[root].clear();
      members[root].shrink_to_fit();
    }
    for (int e : region)
      if (region_of.emplace(e, id).second) {
        ++size[id];
        members[id].push_back(e);
      }
    members[id].push_back(-1 - s);
  }
  // Collect the patches.
  for (std::size_t id = 0; id < parent.size(); ++id) {
    if (parent[id] != static_cast<int>(id)) continue;
    Patch p;
    for (int m : members[id]) {
      if (m < 0) p.seeds.push_back(-1 - m);
      else p.elements.push_back(m);
    }
    std::sort(p.elements.begin(), p.elements.end());
    std::sort(p.seeds.begin(), p.seeds.end());
    p.seeds.erase(std::unique(p.seeds.begin(), p.seeds.end()), p.seeds.end());
    for (int e : p.elements)
      for (int k = 0; k < nodes; ++k) p.vertices.push_back(elements(static_cast<std::size_t>(e), k));
    std::sort(p.vertices.begin(), p.vertices.end());
    p.vertices.erase(std::unique(p.vertices.begin(), p.vertices.end()), p.vertices.end());
    for (int v : p.vertices) {
      if (!movable[v]) continue;
      bool inside = true;
      for (int e : vertex_elements.row(v)) {
        auto r = region_of.find(e);
        if (r == region_of.end() || find_root(parent, r->second) != static_cast<int>(id)) {
          inside = false;
          break;
        }
      }
      if (inside) p.free_vertices.push_back(v);
    }
    out.patches.push_back(std::move(p));
  }
  return out;
}

std::vector<Patch> split_patch(const ElementList& elements, const std::vector<Vec3>& points,
                               const Patch& patch, std::size_t max_elements, int shift) {
  const int n = elements.nodes;
  const std::size_t m = patch.elements.size();
  if (m <= max_elements || max_elements == 0) return {patch};
  std::vector<Vec3> centre(m);
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (std::size_t i = 0; i < m; ++i) {
    Vec3 c = Vec3::Zero();
    for (int k = 0; k < n; ++k) c += points[elements(static_cast<std::size_t>(patch.elements[i]), k)];
    centre[i] = c / n;
    lo = lo.cwiseMin(centre[i]);
    hi = hi.cwiseMax(centre[i]);
  }
  const double span = std::max((hi - lo).maxCoeff(), 1e-300);
  auto spread = [](std::uint64_t x) {  // 21 bits to every third bit of 63
    x &= 0x1fffff;
    x = (x | x << 32) & 0x1f00000000ffffULL;
    x = (x | x << 16) & 0x1f0000ff0000ffULL;
    x = (x | x << 8) & 0x100f00f00f00f00fULL;
    x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
    x = (x | x << 2) & 0x1249249249249249ULL;
    return x;
  };
  std::vector<std::pair<std::uint64_t, int>> order(m);
  for (std::size_t i = 0; i < m; ++i) {
    std::uint64_t key = 0;
    for (int a = 0; a < 3; ++a) {
      double r = (centre[i][a] - lo[a]) / span;
      r = r > 0 ? std::min(r, 1.0) : 0.0;  // also for a non-finite centroid
      // shift 1: the curve of a grid moved by a third of the box and twice as large, whose
      // cell faces at every level miss those of shift 0 (a dyadic k / 2^L never equals
      // 2 k' / 2^L - 1/3).
      const double t = shift == 0 ? r : (r + 1.0 / 3.0) / 2.0;
      key |= spread(static_cast<std::uint64_t>(t * 2097151.0)) << a;
    }
    order[i] = {key, patch.elements[i]};
  }
  std::sort(order.begin(), order.end());
  const std::size_t count = (m + max_elements - 1) / max_elements;
  const std::size_t run = (m + count - 1) / count;
  std::vector<Patch> blocks(count);
  std::vector<long> owner(points.size(), -1);  // -1 none yet, -2 several blocks
  for (std::size_t pos = 0; pos < m; ++pos) {
    const int e = order[pos].second;
    const long b = static_cast<long>(pos / run);
    blocks[b].elements.push_back(e);
    for (int k = 0; k < n; ++k) {
      long& o = owner[elements(static_cast<std::size_t>(e), k)];
      o = o == -1 || o == b ? b : -2;
    }
  }
  std::vector<char> free(owner.size(), 0);
  for (int v : patch.free_vertices) free[v] = 1;
  for (Patch& b : blocks) std::sort(b.elements.begin(), b.elements.end());
  std::vector<char> seen(owner.size(), 0);
  for (Patch& b : blocks) {
    for (int e : b.elements)
      for (int k = 0; k < n; ++k) {
        const int v = elements(static_cast<std::size_t>(e), k);
        if (!seen[v]) seen[v] = 1, b.vertices.push_back(v);
      }
    for (int v : b.vertices) seen[v] = 0;
    std::sort(b.vertices.begin(), b.vertices.end());
    const long id = &b - blocks.data();
    for (int v : b.vertices)
      if (owner[v] == id && free[v]) b.free_vertices.push_back(v);
  }
  return blocks;
}

}  // namespace hexflow

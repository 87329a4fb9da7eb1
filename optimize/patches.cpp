#include "optimize/patches.h"

#include <algorithm>
#include <unordered_map>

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

PatchSelection build_patches(const std::vector<int>& element_vertices, int nodes,
                             const Csr& vertex_elements, const std::vector<char>& movable,
                             const std::vector<int>& seeds, int rings,
                             std::size_t max_elements) {
  const std::size_t ne = element_vertices.size() / nodes;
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
          const int v = element_vertices[static_cast<std::size_t>(e) * nodes + k];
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
      for (int k = 0; k < nodes; ++k) p.vertices.push_back(element_vertices[static_cast<std::size_t>(e) * nodes + k]);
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

}  // namespace hexflow

#include "mesh/validate.h"

#include <algorithm>
#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "mesh/errors.h"
#include "mesh/huge_pages_detail.h"

namespace hexflow {

namespace {

std::string prefix(const ValidationOptions& o) { return o.source.empty() ? "" : o.source + ": "; }

std::string id_list(const std::vector<int>& ids, std::size_t max = 10) {
  std::string s;
  for (std::size_t i = 0; i < ids.size() && i < max; ++i) s += (i ? " " : "") + std::to_string(ids[i]);
  if (ids.size() > max) s += " ...";
  return s;
}

void check_points(const std::vector<Vec3>& pts, const ValidationOptions& o) {
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (!pts[i].allFinite())
      throw MeshError(prefix(o) + "vertex " + std::to_string(i) + " has a non-finite coordinate");
}

// Index range, repeated vertices, duplicate elements (same vertex set); throws MeshError.
// Duplicates share their smallest vertex, so the elements are bucketed by it (a counting sort)
// and only the sorted vertex lists within a bucket are compared: linear time, where sorting
// every element's list would be n log n.
template <std::size_t N>
void check_elements(const std::vector<std::array<int, N>>& cells, std::size_t nv, const char* what,
                    const ValidationOptions& o) {
  if (cells.empty()) throw MeshError(prefix(o) + "no " + what + "es");
  // What is wrong with cell c alone ("" when nothing): an index out of range, a repeated vertex.
  const auto problem = [&](std::size_t c) -> std::string {
    std::array<int, N> s = cells[c];
    for (int v : s)
      if (v < 0 || static_cast<std::size_t>(v) >= nv)
        return prefix(o) + what + " " + std::to_string(c) + ": vertex index " + std::to_string(v) +
               " out of range (" + std::to_string(nv) + " vertices)";
    std::sort(s.begin(), s.end());
    for (std::size_t k = 1; k < N; ++k)
      if (s[k] == s[k - 1])
        return prefix(o) + what + " " + std::to_string(c) + ": vertex " + std::to_string(s[k]) + " appears twice";
    return {};
  };
  // Every cell in parallel; the message is that of the lowest bad id, whatever the thread count.
  const auto ncells = static_cast<std::ptrdiff_t>(cells.size());
  std::ptrdiff_t first_bad = ncells;
#pragma omp parallel for schedule(static) reduction(min : first_bad) if (ncells > 20000)
  for (std::ptrdiff_t c = 0; c < ncells; ++c)
    if (!problem(static_cast<std::size_t>(c)).empty()) first_bad = std::min(first_bad, c);
  if (first_bad < ncells) throw MeshError(problem(static_cast<std::size_t>(first_bad)));
  std::vector<int> start;  // bucket of vertex v: order[start[v] .. start[v + 1])
  resize_huge(start, nv + 1);
  for (const auto& cell : cells) ++start[static_cast<std::size_t>(*std::min_element(cell.begin(), cell.end())) + 1];
  for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<int> order;
  resize_huge(order, cells.size());
  {
    std::vector<int> fill;
    reserve_huge(fill, nv);
    fill.assign(start.begin(), start.end() - 1);
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const int m = *std::min_element(cells[c].begin(), cells[c].end());
      order[static_cast<std::size_t>(fill[static_cast<std::size_t>(m)]++)] = static_cast<int>(c);
    }
  }
  std::vector<std::pair<std::array<int, N>, int>> keys;
  for (std::size_t v = 0; v < nv; ++v) {
    const int b = start[v], e = start[v + 1];
    if (e - b < 2) continue;
    keys.clear();
    for (int i = b; i < e; ++i) {
      const int c = order[static_cast<std::size_t>(i)];
      std::array<int, N> s = cells[static_cast<std::size_t>(c)];
      std::sort(s.begin(), s.end());
      keys.emplace_back(s, c);
    }
    std::sort(keys.begin(), keys.end());
    for (std::size_t i = 1; i < keys.size(); ++i)
      if (keys[i].first == keys[i - 1].first)
        throw MeshError(prefix(o) + what + " " + std::to_string(keys[i].second) + " duplicates " + what + " " +
                        std::to_string(keys[i - 1].second) + " (same vertices)");
  }
}

template <std::size_t N>
std::size_t count_unused(const std::vector<std::array<int, N>>& cells, std::size_t nv) {
  std::vector<char> used(nv, 0);
  for (const auto& c : cells)
    for (int v : c) used[static_cast<std::size_t>(v)] = 1;
  return static_cast<std::size_t>(std::count(used.begin(), used.end(), 0));
}

struct PointKey {
  std::uint64_t x, y, z;
  bool operator==(const PointKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct PointKeyHash {
  std::size_t operator()(const PointKey& k) const {
    std::uint64_t h = k.x * 0x9E3779B97F4A7C15ull;
    h = (h ^ (h >> 29) ^ k.y) * 0xBF58476D1CE4E5B9ull;
    h = (h ^ (h >> 31) ^ k.z) * 0x94D049BB133111EBull;
    return static_cast<std::size_t>(h ^ (h >> 32));
  }
};
std::uint64_t bits(double v) {
  if (v == 0) v = 0;  // -0 and +0 are the same place
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

void warn_coincident(const std::vector<Vec3>& pts, const char* elements, const ValidationOptions& o,
                     ValidationReport& r) {
  const CoincidentVertices c = coincident_vertices(pts);
  r.coincident_vertex_groups = c.groups;
  r.coincident_vertices = c.vertices;
  if (c.groups == 0) return;
  r.warnings.push_back(prefix(o) + std::to_string(c.vertices) + " vertices lie at " +
                       std::to_string(c.groups) + " places shared by two or more vertices (points " +
                       "never merged? vertices " + id_list(c.examples) + "): the " + elements +
                       " there are not connected, so those vertices are boundary corners that "
                       "improve never moves");
}

}  // namespace

CoincidentVertices coincident_vertices(const std::vector<Vec3>& pts, std::size_t max_examples) {
  CoincidentVertices c;
  // Open addressing with linear probing over a power-of-two table at most half full: each slot
  // holds the first vertex seen at a place, and count[] the vertices at that place.
  std::size_t size = 16;
  while (size < 2 * pts.size()) size *= 2;
  const std::size_t mask = size - 1;
  std::vector<int> slot, count;
  reserve_huge(slot, size);
  slot.assign(size, -1);
  resize_huge(count, pts.size());
  const PointKeyHash hash;
  for (std::size_t v = 0; v < pts.size(); ++v) {
    const PointKey k{bits(pts[v][0]), bits(pts[v][1]), bits(pts[v][2])};
    for (std::size_t i = hash(k) & mask;; i = (i + 1) & mask) {
      const int f = slot[i];
      if (f < 0) {
        slot[i] = static_cast<int>(v);
        count[v] = 1;
        break;
      }
      const Vec3& q = pts[static_cast<std::size_t>(f)];
      if (PointKey{bits(q[0]), bits(q[1]), bits(q[2])} == k) {
        ++count[static_cast<std::size_t>(f)];
        break;
      }
    }
  }
  for (std::size_t v = 0; v < pts.size(); ++v)
    if (count[v] > 1) {
      ++c.groups;
      c.vertices += static_cast<std::size_t>(count[v]);
      if (c.examples.size() < max_examples) c.examples.push_back(static_cast<int>(v));
    }
  return c;
}

OrientationCounts hex_orientation(const HexMesh& mesh) {
  std::size_t positive = 0, negative = 0, tangled = 0, degenerate = 0;
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(mesh.num_hexes());
#pragma omp parallel for schedule(static) reduction(+ : positive, negative, tangled, degenerate) if (n > 20000)
  for (std::ptrdiff_t h = 0; h < n; ++h) {
    auto p = hex_points(mesh, static_cast<int>(h));
    // Far from unit size the signs are taken on the element scaled by a power of two (exact), so
    // that a grid at 1e-200 spacing does not underflow to zero determinants.
    double extent = 0;
    for (int k = 1; k < 8; ++k) extent = std::max(extent, (p[k] - p[0]).cwiseAbs().maxCoeff());
    if (extent > 0 && std::isfinite(extent) && (extent < 0x1p-16 || extent > 0x1p16)) {
      const double s = std::ldexp(1.0, std::clamp(-std::ilogb(extent), -1022, 1023));
      for (Vec3& x : p) x *= s;
    }
    bool zero_edge = false;
    for (const auto& e : kHexEdges)
      if (p[e[0]] == p[e[1]]) zero_edge = true;
    int pos = 0, neg = 0, zero = 0;
    for (int k = 0; k < 8; ++k) {
      const double d = hex_corner_frame(p, k).determinant();
      if (d > 0) ++pos;
      else if (d < 0) ++neg;
      else ++zero;
    }
    if (zero_edge || zero) ++degenerate;
    else if (pos == 8) ++positive;
    else if (neg == 8) ++negative;
    else ++tangled;
  }
  OrientationCounts c;
  c.positive = positive;
  c.negative = negative;
  c.tangled = tangled;
  c.degenerate = degenerate;
  return c;
}

ValidationReport validate(HexMesh& mesh, const ValidationOptions& o) {
  ValidationReport r;
  check_points(mesh.points(), o);
  check_elements(mesh.hexes(), mesh.num_vertices(), "hex", o);
  r.unused_vertices = count_unused(mesh.hexes(), mesh.num_vertices());
  if (r.unused_vertices && !mesh.other_cells().empty()) {
    // Vertices of the other cells are used too.
    std::vector<char> used = mesh.other_cell_vertex_mask();
    for (const Hex& h : mesh.hexes())
      for (int v : h) used[v] = 1;
    r.unused_vertices = static_cast<std::size_t>(std::count(used.begin(), used.end(), 0));
  }
  if (r.unused_vertices)
    r.warnings.push_back(prefix(o) + std::to_string(r.unused_vertices) + " vertices belong to no " +
                         (mesh.other_cells().empty() ? "hex" : "cell"));

  if (o.topology) warn_coincident(mesh.points(), "hexes", o, r);

  r.orientation = hex_orientation(mesh);
  const OrientationCounts oc = r.orientation;  // as read (r.orientation is updated by a flip)
  const bool all_negative = oc.negative > 0 && oc.positive == 0 && oc.tangled == 0;
  if (all_negative) {
    if (o.fix_orientation) {
      std::vector<Hex> flipped = mesh.hexes();
      for (Hex& h : flipped) h = mirrored(h);
      mesh.set_hexes(std::move(flipped));
      r.flipped = true;
      r.orientation = hex_orientation(mesh);
      r.warnings.push_back(prefix(o) + "all " + std::to_string(oc.negative) +
                           " hexes were negatively oriented; flipped (top and bottom faces swapped)");
    } else {
      r.warnings.push_back(prefix(o) + "all " + std::to_string(oc.negative) +
                           " hexes are negatively oriented (mirrored); use fix_orientation to flip them");
    }
  } else if (o.topology && mesh.topology().mirrored_faces > 0) {
    // Hexes ordered against their neighbours (gmsh's all-hex subdivision writes some): their
    // "inverted" corners are a numbering error, not a shape; reordered, the optimiser sees the
    // shape the mesh has (docs/METHOD.md §1).
    std::size_t unresolved = 0;
    const std::vector<int> m = mirrored_hexes(mesh, &unresolved);
    r.mirrored = m.size();
    if (!m.empty() && o.fix_orientation) {
      std::vector<Hex> h = mesh.hexes();
      for (int e : m) h[e] = mirrored(h[e]);
      mesh.set_hexes(std::move(h));
      r.reoriented = true;
      r.orientation = hex_orientation(mesh);
    }
    if (!m.empty())
      r.warnings.push_back(prefix(o) + std::to_string(m.size()) +
                           (m.size() == 1 ? " hex is" : " hexes are") +
                           " numbered mirrored against the hexes around them (a face they "
                           "share runs the same way in both; hexes " + id_list(m) + ")" +
                           (o.fix_orientation ? "; reordered (top and bottom faces swapped)"
                                              : ": use fix_orientation to reorder them"));
    if (unresolved > 0)
      r.warnings.push_back(prefix(o) + std::to_string(unresolved) +
                           " face-connected parts have hexes numbered so that no reordering makes "
                           "their shared faces run opposite ways; left as they are");
  }
  const OrientationCounts& now = r.orientation;
  if (!all_negative && (now.negative > 0 || now.tangled > 0)) {
    r.warnings.push_back(prefix(o) + "hex orientation is mixed: " + std::to_string(now.positive) + " positive, " +
                         std::to_string(now.negative) + " negative, " + std::to_string(now.tangled) +
                         " tangled, " + std::to_string(now.degenerate) + " degenerate");
  }
  if (oc.degenerate > 0 && !(oc.negative > 0 || oc.tangled > 0))
    r.warnings.push_back(prefix(o) + std::to_string(oc.degenerate) +
                         " hexes are degenerate (a zero corner Jacobian or a zero-length edge)");

  if (!o.topology) return r;
  const HexTopology& t = mesh.topology();
  if (!t.nonmanifold_face_hexes.empty())
    r.warnings.push_back(prefix(o) + std::to_string(t.nonmanifold_face_hexes.size()) +
                         " faces are shared by three or more hexes (non-manifold; owning hexes " +
                         id_list(t.nonmanifold_face_hexes) + ")");
  if (!t.surface_quads.empty()) {
    const QuadTopology qt = build_quad_topology(t.surface_to_mesh.size(), t.surface_quads);
    r.nonmanifold_edges = qt.nonmanifold_edges;
    if (!qt.nonmanifold_edges.empty()) {
      std::vector<int> verts;
      for (std::size_t i = 0; i < qt.nonmanifold_edges.size() && i < 5; ++i) {
        const auto& e = qt.edges[static_cast<std::size_t>(qt.nonmanifold_edges[i])];
        verts.push_back(t.surface_to_mesh[static_cast<std::size_t>(e[0])]);
        verts.push_back(t.surface_to_mesh[static_cast<std::size_t>(e[1])]);
      }
      std::string pairs;
      for (std::size_t i = 0; i + 1 < verts.size(); i += 2)
        pairs += (i ? ", " : "") + std::to_string(verts[i]) + "-" + std::to_string(verts[i + 1]);
      r.warnings.push_back(prefix(o) + std::to_string(qt.nonmanifold_edges.size()) +
                           " non-manifold boundary edges (shared by more than two boundary faces; surface edge ids " +
                           id_list(qt.nonmanifold_edges) + "; vertices " + pairs +
                           (qt.nonmanifold_edges.size() > 5 ? ", ..." : "") + ")");
    }
    // Vertices where the boundary is pinched, other than on the non-manifold edges above: hexes
    // that meet there at this vertex only.
    std::vector<char> on_edge(t.surface_to_mesh.size(), 0);
    for (int e : qt.nonmanifold_edges)
      for (int k = 0; k < 2; ++k) on_edge[static_cast<std::size_t>(qt.edges[static_cast<std::size_t>(e)][k])] = 1;
    for (int sv : qt.nonmanifold_vertices)
      if (!on_edge[static_cast<std::size_t>(sv)])
        r.nonmanifold_vertices.push_back(t.surface_to_mesh[static_cast<std::size_t>(sv)]);
    if (!r.nonmanifold_vertices.empty())
      r.warnings.push_back(prefix(o) + std::to_string(r.nonmanifold_vertices.size()) +
                           " non-manifold vertices (hexes meet there at the vertex only; vertices " +
                           id_list(r.nonmanifold_vertices) + ")");
  }
  return r;
}

ValidationReport validate(QuadMesh& mesh, const ValidationOptions& o) {
  ValidationReport r;
  check_points(mesh.points(), o);
  check_elements(mesh.quads(), mesh.num_vertices(), "quad", o);
  r.unused_vertices = count_unused(mesh.quads(), mesh.num_vertices());
  if (r.unused_vertices)
    r.warnings.push_back(prefix(o) + std::to_string(r.unused_vertices) + " vertices belong to no quad");
  warn_coincident(mesh.points(), "quads", o, r);
  const QuadTopology& t = mesh.topology();
  r.nonmanifold_edges = t.nonmanifold_edges;
  if (!t.nonmanifold_edges.empty())
    r.warnings.push_back(prefix(o) + std::to_string(t.nonmanifold_edges.size()) +
                         " non-manifold edges (shared by three or more quads; edge ids " +
                         id_list(t.nonmanifold_edges) + ")");
  if (!t.nonmanifold_vertices.empty())
    r.warnings.push_back(prefix(o) + std::to_string(t.nonmanifold_vertices.size()) +
                         " non-manifold vertices (quads around them do not form one fan; vertices " +
                         id_list(t.nonmanifold_vertices) + ")");
  if (!t.misoriented_edges.empty())
    r.warnings.push_back(prefix(o) + std::to_string(t.misoriented_edges.size()) +
                         " edges where neighbouring quads are oriented inconsistently (edge ids " +
                         id_list(t.misoriented_edges) + ")");
  // A consistently oriented closed surface should enclose a positive volume (outward normals).
  if (t.closed() && t.manifold() && t.misoriented_edges.empty() && enclosed_volume(mesh) < 0) {
    if (o.fix_orientation) {
      std::vector<Quad> q = mesh.quads();
      for (Quad& x : q) std::swap(x[1], x[3]);
      mesh.set_quads(std::move(q));
      r.flipped = true;
      r.warnings.push_back(prefix(o) + "closed surface was oriented inward; flipped every quad");
    } else {
      r.warnings.push_back(prefix(o) + "closed surface is oriented inward (negative enclosed volume); use "
                                       "fix_orientation to flip it");
    }
  }
  return r;
}

}  // namespace hexflow

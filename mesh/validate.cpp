#include "mesh/validate.h"

#include <algorithm>
#include <Eigen/Dense>
#include <cmath>

#include "mesh/errors.h"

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
template <std::size_t N>
void check_elements(const std::vector<std::array<int, N>>& cells, std::size_t nv, const char* what,
                    const ValidationOptions& o) {
  if (cells.empty()) throw MeshError(prefix(o) + "no " + what + "es");
  std::vector<std::pair<std::array<int, N>, int>> keys(cells.size());
  for (std::size_t c = 0; c < cells.size(); ++c) {
    std::array<int, N> s = cells[c];
    for (int v : s)
      if (v < 0 || static_cast<std::size_t>(v) >= nv)
        throw MeshError(prefix(o) + what + " " + std::to_string(c) + ": vertex index " + std::to_string(v) +
                        " out of range (" + std::to_string(nv) + " vertices)");
    std::sort(s.begin(), s.end());
    for (std::size_t k = 1; k < N; ++k)
      if (s[k] == s[k - 1])
        throw MeshError(prefix(o) + what + " " + std::to_string(c) + ": vertex " + std::to_string(s[k]) +
                        " appears twice");
    keys[c] = {s, static_cast<int>(c)};
  }
  std::sort(keys.begin(), keys.end());
  for (std::size_t i = 1; i < keys.size(); ++i)
    if (keys[i].first == keys[i - 1].first)
      throw MeshError(prefix(o) + what + " " + std::to_string(keys[i].second) + " duplicates " + what + " " +
                      std::to_string(keys[i - 1].second) + " (same vertices)");
}

template <std::size_t N>
std::size_t count_unused(const std::vector<std::array<int, N>>& cells, std::size_t nv) {
  std::vector<char> used(nv, 0);
  for (const auto& c : cells)
    for (int v : c) used[static_cast<std::size_t>(v)] = 1;
  return static_cast<std::size_t>(std::count(used.begin(), used.end(), 0));
}

}  // namespace

OrientationCounts hex_orientation(const HexMesh& mesh) {
  OrientationCounts c;
  for (std::size_t h = 0; h < mesh.num_hexes(); ++h) {
    const auto p = hex_points(mesh, static_cast<int>(h));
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
    if (zero_edge || zero) ++c.degenerate;
    else if (pos == 8) ++c.positive;
    else if (neg == 8) ++c.negative;
    else ++c.tangled;
  }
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

  r.orientation = hex_orientation(mesh);
  const OrientationCounts& oc = r.orientation;
  if (oc.negative > 0 && oc.positive == 0 && oc.tangled == 0) {
    if (o.fix_orientation) {
      std::vector<Hex> flipped = mesh.hexes();
      for (Hex& h : flipped) h = {h[4], h[5], h[6], h[7], h[0], h[1], h[2], h[3]};
      mesh.set_hexes(std::move(flipped));
      r.flipped = true;
      r.orientation = hex_orientation(mesh);
      r.warnings.push_back(prefix(o) + "all " + std::to_string(oc.negative) +
                           " hexes were negatively oriented; flipped (top and bottom faces swapped)");
    } else {
      r.warnings.push_back(prefix(o) + "all " + std::to_string(oc.negative) +
                           " hexes are negatively oriented (mirrored); use fix_orientation to flip them");
    }
  } else if (oc.negative > 0 || oc.tangled > 0) {
    r.warnings.push_back(prefix(o) + "hex orientation is mixed: " + std::to_string(oc.positive) + " positive, " +
                         std::to_string(oc.negative) + " negative, " + std::to_string(oc.tangled) +
                         " tangled, " + std::to_string(oc.degenerate) + " degenerate");
  }
  if (oc.degenerate > 0 && !(oc.negative > 0 || oc.tangled > 0))
    r.warnings.push_back(prefix(o) + std::to_string(oc.degenerate) +
                         " hexes are degenerate (a zero corner Jacobian or a zero-length edge)");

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

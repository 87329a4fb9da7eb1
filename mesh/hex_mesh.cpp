#include "mesh/hex_mesh.h"

#include <Eigen/Dense>  // determinant(), cross()
#include <algorithm>

#include "mesh/errors.h"

namespace hexflow {

namespace {

// Calls visit(ids, count) once for every distinct face of the hexes (faces with the same sorted
// vertex set are one face), ids[0..count) the hex * 6 + side of the hexes that have it, in id
// order. Faces are bucketed by their smallest vertex; the visits come in that vertex's order.
template <class Visit>
void for_each_face(std::size_t nv, const std::vector<Hex>& hexes, Visit&& visit) {
  struct FaceKey {
    std::array<int, 4> s;
    int id;  // hex * 6 + side
  };
  const int nh = static_cast<int>(hexes.size());
  std::vector<int> bucket_off(nv + 1, 0);
  auto face_of = [&](int h, int f) {
    std::array<int, 4> s;
    for (int k = 0; k < 4; ++k) s[k] = hexes[h][kHexFaces[f][k]];
    std::sort(s.begin(), s.end());
    return s;
  };
  for (int h = 0; h < nh; ++h)
    for (int f = 0; f < 6; ++f) ++bucket_off[face_of(h, f)[0] + 1];
  for (std::size_t i = 0; i < nv; ++i) bucket_off[i + 1] += bucket_off[i];
  std::vector<FaceKey> faces(bucket_off[nv]);
  {
    std::vector<int> fill(bucket_off.begin(), bucket_off.end() - 1);
    for (int h = 0; h < nh; ++h)
      for (int f = 0; f < 6; ++f) {
        auto s = face_of(h, f);
        faces[fill[s[0]]++] = {s, h * 6 + f};
      }
  }
  std::vector<char> matched;
  std::vector<int> ids;
  for (std::size_t v = 0; v < nv; ++v) {
    const int b = bucket_off[v], e = bucket_off[v + 1];
    matched.assign(e - b, 0);
    for (int i = b; i < e; ++i) {
      if (matched[i - b]) continue;
      ids.assign(1, faces[i].id);
      for (int j = i + 1; j < e; ++j)
        if (!matched[j - b] && faces[j].s == faces[i].s) {
          matched[j - b] = 1;
          ids.push_back(faces[j].id);
        }
      visit(ids.data(), static_cast<int>(ids.size()));
    }
  }
}

// Whether the faces a and b (hex * 6 + side, the same four vertices) run around their vertices in
// the same direction. Two hexes of one consistently ordered mesh run around a face they share in
// opposite directions (each face of kHexFaces is ordered outward for its hex).
bool traversed_alike(const std::vector<Hex>& hexes, int a, int b) {
  const Hex& ha = hexes[a / 6];
  const Hex& hb = hexes[b / 6];
  const int* fa = kHexFaces[a % 6];
  const int* fb = kHexFaces[b % 6];
  int k = 0;
  while (k < 4 && hb[fb[k]] != ha[fa[0]]) ++k;
  return k < 4 && hb[fb[(k + 1) % 4]] == ha[fa[1]];
}

}  // namespace

HexTopology build_hex_topology(std::size_t nv, const std::vector<Hex>& hexes) {
  HexTopology t;
  const int nh = static_cast<int>(hexes.size());
  for (int h = 0; h < nh; ++h)
    for (int v : hexes[h])
      if (v < 0 || static_cast<std::size_t>(v) >= nv)
        throw MeshError("hex " + std::to_string(h) + ": vertex index " + std::to_string(v) +
                        " out of range (" + std::to_string(nv) + " vertices)");

  // vertex -> hexes
  t.vertex_hexes = build_csr(nv, [&](auto&& put) {
    for (int h = 0; h < nh; ++h)
      for (int v : hexes[h]) put(v, h);
  });
  const Csr& vh = t.vertex_hexes;

  // vertex -> vertices along hex edges (deduplicated per vertex)
  Csr& vv = t.vertex_vertices;
  vv.offsets.assign(nv + 1, 0);
  std::vector<int> tmp;
  std::vector<std::vector<int>> rows;  // avoided: build in two passes with a scratch buffer
  std::vector<int> counts(nv, 0);
  auto neighbours = [&](std::size_t v, std::vector<int>& out) {
    out.clear();
    for (int h : vh.row(v)) {
      const Hex& H = hexes[h];
      for (const auto& e : kHexEdges) {
        if (H[e[0]] == static_cast<int>(v)) out.push_back(H[e[1]]);
        else if (H[e[1]] == static_cast<int>(v)) out.push_back(H[e[0]]);
      }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    out.erase(std::remove(out.begin(), out.end(), static_cast<int>(v)), out.end());
  };
  for (std::size_t v = 0; v < nv; ++v) {
    neighbours(v, tmp);
    vv.offsets[v + 1] = vv.offsets[v] + static_cast<int>(tmp.size());
  }
  vv.indices.resize(vv.offsets[nv]);
  for (std::size_t v = 0; v < nv; ++v) {
    neighbours(v, tmp);
    std::copy(tmp.begin(), tmp.end(), vv.indices.begin() + vv.offsets[v]);
  }

  for_each_face(nv, hexes, [&](const int* ids, int count) {
    if (count == 1) {
      const int h = ids[0] / 6, f = ids[0] % 6;
      Quad q;
      for (int k = 0; k < 4; ++k) q[k] = hexes[h][kHexFaces[f][k]];
      t.boundary_faces.push_back(q);
      t.boundary_face_hex.push_back(h);
      t.boundary_face_side.push_back(static_cast<char>(f));
    } else if (count == 2) {
      if (traversed_alike(hexes, ids[0], ids[1])) ++t.mirrored_faces;
    } else {
      t.nonmanifold_face_hexes.push_back(ids[0] / 6);
    }
  });
  // Deterministic order: by owning hex, then side.
  {
    std::vector<int> order(t.boundary_faces.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      return t.boundary_face_hex[a] * 6 + t.boundary_face_side[a] <
             t.boundary_face_hex[b] * 6 + t.boundary_face_side[b];
    });
    std::vector<Quad> bf(order.size());
    std::vector<int> bh(order.size());
    std::vector<char> bs(order.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
      bf[i] = t.boundary_faces[order[i]];
      bh[i] = t.boundary_face_hex[order[i]];
      bs[i] = t.boundary_face_side[order[i]];
    }
    t.boundary_faces.swap(bf);
    t.boundary_face_hex.swap(bh);
    t.boundary_face_side.swap(bs);
  }

  t.is_boundary_vertex.assign(nv, 0);
  for (const Quad& q : t.boundary_faces)
    for (int v : q) t.is_boundary_vertex[v] = 1;
  t.mesh_to_surface.assign(nv, -1);
  for (std::size_t v = 0; v < nv; ++v)
    if (t.is_boundary_vertex[v]) {
      t.mesh_to_surface[v] = static_cast<int>(t.surface_to_mesh.size());
      t.surface_to_mesh.push_back(static_cast<int>(v));
    }
  t.boundary_vertices = t.surface_to_mesh;
  t.surface_quads.resize(t.boundary_faces.size());
  for (std::size_t i = 0; i < t.boundary_faces.size(); ++i)
    for (int k = 0; k < 4; ++k) t.surface_quads[i][k] = t.mesh_to_surface[t.boundary_faces[i][k]];
  return t;
}

std::vector<int> mirrored_hexes(const HexMesh& mesh, std::size_t* unresolved) {
  if (unresolved) *unresolved = 0;
  const HexTopology& t = mesh.topology();
  if (t.mirrored_faces == 0) return {};
  const std::vector<Hex>& hexes = mesh.hexes();
  const std::size_t nh = hexes.size();
  // Face neighbours of each hex, with 1 where the shared face runs the same way in both.
  struct Link {
    int other;
    char alike;
  };
  std::vector<std::array<int, 2>> pairs;
  std::vector<char> alike;
  pairs.reserve(3 * nh);
  for_each_face(mesh.num_vertices(), hexes, [&](const int* ids, int count) {
    if (count != 2) return;
    pairs.push_back({ids[0] / 6, ids[1] / 6});
    alike.push_back(traversed_alike(hexes, ids[0], ids[1]) ? 1 : 0);
  });
  std::vector<int> off(nh + 1, 0);
  for (const auto& p : pairs) ++off[p[0] + 1], ++off[p[1] + 1];
  for (std::size_t h = 0; h < nh; ++h) off[h + 1] += off[h];
  std::vector<Link> links(off[nh]);
  {
    std::vector<int> fill(off.begin(), off.end() - 1);
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      links[fill[pairs[i][0]]++] = {pairs[i][1], alike[i]};
      links[fill[pairs[i][1]]++] = {pairs[i][0], alike[i]};
    }
  }
  // Each face-connected set from its lowest hex, breadth first: a neighbour across a face run
  // the same way has the opposite flag.
  std::vector<signed char> flip(nh, -1);
  std::vector<int> queue, set;
  std::vector<int> out;
  for (std::size_t seed = 0; seed < nh; ++seed) {
    if (flip[seed] >= 0) continue;
    flip[seed] = 0;
    queue.assign(1, static_cast<int>(seed));
    set.clear();
    bool consistent = true;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const int h = queue[head];
      set.push_back(h);
      for (int i = off[h]; i < off[h + 1]; ++i) {
        const int o = links[i].other;
        const signed char want = static_cast<signed char>(flip[h] ^ links[i].alike);
        if (flip[o] < 0) {
          flip[o] = want;
          queue.push_back(o);
        } else if (flip[o] != want) {
          consistent = false;
        }
      }
    }
    if (!consistent) {
      if (unresolved) ++*unresolved;
      continue;
    }
    // The set's two consistent orderings: the flags applied (signed volume `volume`) or every
    // other hex reordered (volume -volume); the one with the larger volume is kept.
    double volume = 0;
    for (int h : set) {
      const double v = hex_volume(hex_points(mesh, h));
      volume += flip[h] ? -v : v;
    }
    const bool invert = -volume > volume;
    for (int h : set)
      if ((flip[h] != 0) != invert) out.push_back(h);
  }
  std::sort(out.begin(), out.end());
  return out;
}

const HexTopology& HexMesh::topology() const {
  if (!topology_)
    topology_ = std::make_shared<const HexTopology>(build_hex_topology(points_.size(), hexes_));
  return *topology_;
}

std::vector<char> HexMesh::other_cell_vertex_mask() const {
  std::vector<char> mask(points_.size(), 0);
  for (int v : other_cells_.connectivity)
    if (v >= 0 && static_cast<std::size_t>(v) < mask.size()) mask[v] = 1;
  return mask;
}

QuadMesh HexMesh::boundary_surface() const {
  const HexTopology& t = topology();
  std::vector<Vec3> pts(t.surface_to_mesh.size());
  for (std::size_t i = 0; i < pts.size(); ++i) pts[i] = points_[t.surface_to_mesh[i]];
  return QuadMesh(std::move(pts), t.surface_quads);
}

Eigen::Matrix3d hex_corner_frame(const std::array<Vec3, 8>& p, int c) {
  Eigen::Matrix3d J;
  for (int k = 0; k < 3; ++k) J.col(k) = p[kHexCornerNeighbors[c][k]] - p[c];
  return J;
}

std::array<Vec3, 8> hex_points(const HexMesh& mesh, int h) {
  std::array<Vec3, 8> p;
  const Hex& H = mesh.hex(h);
  for (int k = 0; k < 8; ++k) p[k] = mesh.point(H[k]);
  return p;
}

double hex_volume(const std::array<Vec3, 8>& p) {
  // Reference coordinates of the VTK corners.
  static constexpr int ref[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                    {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const double g[2] = {0.5 - 0.28867513459481288225, 0.5 + 0.28867513459481288225};
  double vol = 0;
  for (double u : g)
    for (double v : g)
      for (double w : g) {
        Eigen::Matrix3d D = Eigen::Matrix3d::Zero();
        for (int k = 0; k < 8; ++k) {
          const double fu = ref[k][0] ? u : 1 - u, fv = ref[k][1] ? v : 1 - v,
                       fw = ref[k][2] ? w : 1 - w;
          const double su = ref[k][0] ? 1 : -1, sv = ref[k][1] ? 1 : -1, sw = ref[k][2] ? 1 : -1;
          D.col(0) += su * fv * fw * p[k];
          D.col(1) += fu * sv * fw * p[k];
          D.col(2) += fu * fv * sw * p[k];
        }
        vol += D.determinant() / 8.0;
      }
  return vol;
}

double mean_edge_length(const std::vector<Vec3>& points, const HexTopology& topology) {
  const Csr& nb = topology.vertex_vertices;
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t v = 0; v < nb.rows(); ++v)
    for (int w : nb.row(v))
      if (static_cast<std::size_t>(w) > v) {
        sum += (points[w] - points[v]).norm();
        ++count;
      }
  return count ? sum / static_cast<double>(count) : 0;
}

double mean_edge_length(const HexMesh& mesh) { return mean_edge_length(mesh.points(), mesh.topology()); }

std::vector<char> reversed_boundary_faces(const HexMesh& mesh) {
  const HexTopology& t = mesh.topology();
  const std::vector<Vec3>& p = mesh.points();
  const std::size_t nf = t.boundary_faces.size();
  std::vector<Vec3> normal(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    const Quad& q = t.boundary_faces[f];
    normal[f] = (p[q[2]] - p[q[0]]).cross(p[q[3]] - p[q[1]]);
  }
  // Boundary faces around each vertex, then each face against its neighbours' sum.
  const Csr around_vertex = build_csr(p.size(), [&](auto&& put) {
    for (std::size_t f = 0; f < nf; ++f)
      for (int v : t.boundary_faces[f]) put(v, static_cast<int>(f));
  });
  std::vector<char> out(nf, 0);
  std::vector<int> around;
  for (std::size_t f = 0; f < nf; ++f) {
    around.clear();
    for (int v : t.boundary_faces[f])
      for (int g : around_vertex.row(v))
        if (g != static_cast<int>(f)) around.push_back(g);
    std::sort(around.begin(), around.end());
    around.erase(std::unique(around.begin(), around.end()), around.end());
    Vec3 sum = Vec3::Zero();
    for (int g : around) sum += normal[g].normalized();
    out[f] = !around.empty() && normal[f].dot(sum) < 0;
  }
  return out;
}

}  // namespace hexflow

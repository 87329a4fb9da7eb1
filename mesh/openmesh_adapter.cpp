#include "mesh/openmesh_adapter.h"

#include <OpenMesh/Core/System/omstream.hh>
#include <algorithm>

#include "mesh/errors.h"
#include "mesh/io/openmesh_detail.h"

namespace hexflow {

namespace io {

void silence_openmesh() {
  static const bool done = [] {
    omerr().disable();
    omlog().disable();
    omout().disable();
    return true;
  }();
  (void)done;
}

OmMesh to_openmesh(const QuadMesh& mesh, const std::string& source) {
  silence_openmesh();
  OmMesh om;
  om.reserve(mesh.num_vertices(), 2 * mesh.num_quads() + mesh.num_vertices(), mesh.num_quads());
  for (const Vec3& p : mesh.points()) om.add_vertex(OmMesh::Point(p.x(), p.y(), p.z()));
  std::vector<OmMesh::VertexHandle> vh(4);
  const std::string prefix = source.empty() ? "" : source + ": ";
  for (std::size_t q = 0; q < mesh.num_quads(); ++q) {
    const Quad& Q = mesh.quad(static_cast<int>(q));
    for (int k = 0; k < 4; ++k) {
      if (Q[k] < 0 || static_cast<std::size_t>(Q[k]) >= mesh.num_vertices())
        throw MeshError(prefix + "quad " + std::to_string(q) + ": vertex index " + std::to_string(Q[k]) +
                        " out of range");
      vh[k] = OmMesh::VertexHandle(Q[k]);
    }
    const OmMesh::FaceHandle f = om.add_face(vh);
    if (!f.is_valid())
      throw MeshError(prefix + "quad " + std::to_string(q) +
                      ": OpenMesh cannot add it (non-manifold edge or vertex, or orientation "
                      "inconsistent with its neighbours)");
  }
  return om;
}

QuadMesh from_openmesh(const OmMesh& om, const std::string& source) {
  std::vector<Vec3> pts;
  pts.reserve(om.n_vertices());
  for (auto v : om.vertices()) {
    const auto& p = om.point(v);
    pts.emplace_back(p[0], p[1], p[2]);
  }
  std::vector<Quad> quads;
  quads.reserve(om.n_faces());
  const std::string prefix = source.empty() ? "" : source + ": ";
  for (auto f : om.faces()) {
    Quad q;
    int k = 0;
    for (auto v : om.fv_range(f)) {
      if (k < 4) q[k] = v.idx();
      ++k;
    }
    if (k != 4)
      throw MeshError(prefix + "face " + std::to_string(f.idx()) + " has " + std::to_string(k) +
                      " vertices: quad surfaces hold quads only (" +
                      (k == 3 ? "a triangle" : "an n-gon") + ")");
    quads.push_back(q);
  }
  return QuadMesh(std::move(pts), std::move(quads));
}

}  // namespace io

bool openmesh_topology_matches(const QuadMesh& mesh, std::string* why) {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  const io::OmMesh om = io::to_openmesh(mesh);
  const QuadTopology& t = mesh.topology();
  for (std::size_t v = 0; v < mesh.num_vertices(); ++v) {
    const auto vh = io::OmMesh::VertexHandle(static_cast<int>(v));
    std::vector<int> ccw;
    for (auto w : om.vv_ccw_range(vh)) ccw.push_back(w.idx());
    std::vector<int> ring(t.ordered_ring.begin(v), t.ordered_ring.end(v));
    if (ccw.size() != ring.size())
      return fail("vertex " + std::to_string(v) + ": ring of " + std::to_string(ring.size()) +
                  " vertices, OpenMesh has " + std::to_string(ccw.size()));
    if (ring.empty()) continue;
    auto it = std::find(ccw.begin(), ccw.end(), ring[0]);
    if (it == ccw.end()) return fail("vertex " + std::to_string(v) + ": ring vertex not in OpenMesh's ring");
    std::rotate(ccw.begin(), it, ccw.end());
    if (ccw != ring) return fail("vertex " + std::to_string(v) + ": ring order differs from OpenMesh's ccw order");
    if (om.is_boundary(vh)) {
      // An open ring starts at the boundary edge that a quad traverses away from v.
      const auto h = om.find_halfedge(vh, io::OmMesh::VertexHandle(ring[0]));
      if (!h.is_valid() || om.is_boundary(h) || !om.is_boundary(om.opposite_halfedge_handle(h)))
        return fail("vertex " + std::to_string(v) + ": open ring does not start at its boundary edge");
    }
  }
  std::size_t boundary_halfedges = 0;
  for (auto h : om.halfedges())
    if (om.is_boundary(h)) ++boundary_halfedges;
  std::size_t in_loops = 0;
  for (const auto& loop : t.boundary_loops) {
    in_loops += loop.size();
    for (std::size_t i = 0; i < loop.size(); ++i) {
      const int a = loop[i], b = loop[(i + 1) % loop.size()];
      const auto h = om.find_halfedge(io::OmMesh::VertexHandle(b), io::OmMesh::VertexHandle(a));
      if (!h.is_valid() || !om.is_boundary(h))
        return fail("boundary loop edge " + std::to_string(a) + "-" + std::to_string(b) +
                    " is not a boundary edge for OpenMesh");
    }
  }
  if (in_loops != boundary_halfedges)
    return fail("boundary loops hold " + std::to_string(in_loops) + " edges, OpenMesh has " +
                std::to_string(boundary_halfedges));
  return true;
}

bool openmesh_round_trip_matches(const QuadMesh& mesh) {
  const QuadMesh back = io::from_openmesh(io::to_openmesh(mesh));
  if (back.num_vertices() != mesh.num_vertices() || back.quads() != mesh.quads()) return false;
  for (std::size_t i = 0; i < mesh.num_vertices(); ++i)
    if (back.points()[i] != mesh.points()[i]) return false;
  return true;
}

}  // namespace hexflow

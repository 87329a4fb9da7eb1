// Properties of the cached topology of hex meshes and quad surfaces (mesh/hex_mesh.h,
// mesh/quad_mesh.h), cross-checked against OpenMesh's halfedge structure where it has one.
#include <catch2/catch.hpp>
#include <Eigen/Geometry>
#include <set>

#include "io_test_util.h"
#include "mesh/generators.h"
#include "mesh/io/mesh_io.h"
#include "mesh/openmesh_adapter.h"

using namespace hexflow;

TEST_CASE("hex CSR adjacency: 8 entries per hex, symmetric vertex neighbours, 3 at corners and 6 inside",
          "[topology]") {
  const HexMesh m = hexflow::test::grid_hex(3, 2, 2, false);
  const HexTopology& t = m.topology();
  CHECK(t.vertex_hexes.rows() == m.num_vertices());
  CHECK(t.vertex_hexes.indices.size() == 8 * m.num_hexes());
  for (std::size_t v = 0; v < m.num_vertices(); ++v) {
    for (int h : t.vertex_hexes.row(v)) {
      const Hex& H = m.hex(h);
      CHECK(std::find(H.begin(), H.end(), static_cast<int>(v)) != H.end());
    }
    for (int w : t.vertex_vertices.row(v)) {
      const auto r = t.vertex_vertices.row(static_cast<std::size_t>(w));
      CHECK(std::find(r.begin(), r.end(), static_cast<int>(v)) != r.end());
    }
  }
  CHECK(t.vertex_vertices.size(0) == 3);
  const int centre = (1 * 3 + 1) * 4 + 1;  // (1,1,1) in a 4x3x3 lattice
  CHECK(t.vertex_vertices.size(centre) == 6);
  CHECK(t.vertex_hexes.size(centre) == 8);
}

TEST_CASE("hex boundary: 2(xy+yz+zx) faces, all pointing out of their hex, enclosing the mesh volume",
          "[topology]") {
  const HexMesh m = hexflow::test::grid_hex(3, 2, 2);
  const HexTopology& t = m.topology();
  REQUIRE(t.boundary_faces.size() == 2 * (3 * 2 + 2 * 2 + 3 * 2));
  for (std::size_t f = 0; f < t.boundary_faces.size(); ++f) {
    const Quad& q = t.boundary_faces[f];
    const auto& P = m.points();
    const Vec3 n = (P[q[2]] - P[q[0]]).cross(P[q[3]] - P[q[1]]);
    const Vec3 fc = (P[q[0]] + P[q[1]] + P[q[2]] + P[q[3]]) / 4;
    Vec3 hc = Vec3::Zero();
    for (int v : m.hex(t.boundary_face_hex[f])) hc += P[v] / 8;
    CHECK(n.dot(fc - hc) > 0);
  }
  double vol = 0;
  for (std::size_t h = 0; h < m.num_hexes(); ++h) vol += hex_volume(hex_points(m, static_cast<int>(h)));
  const QuadMesh s = m.boundary_surface();
  CHECK(enclosed_volume(s) == Approx(vol).epsilon(1e-12));
  CHECK(s.topology().closed());
  CHECK(s.topology().misoriented_edges.empty());
}

TEST_CASE("boundary surface map: interior vertices map to -1 and boundary ones round-trip", "[topology]") {
  const HexMesh m = hexflow::test::grid_hex(3, 3, 3, false);
  const HexTopology& t = m.topology();
  CHECK(t.boundary_vertices.size() == m.num_vertices() - 2 * 2 * 2);
  for (std::size_t v = 0; v < m.num_vertices(); ++v) {
    if (t.is_boundary_vertex[v]) CHECK(t.surface_to_mesh[static_cast<std::size_t>(t.mesh_to_surface[v])] == int(v));
    else CHECK(t.mesh_to_surface[v] == -1);
  }
  const QuadMesh s = m.boundary_surface();
  for (std::size_t i = 0; i < s.num_vertices(); ++i) CHECK(s.points()[i] == m.points()[t.surface_to_mesh[i]]);
}

TEST_CASE("an interior face whose 4 vertices are all on the boundary is not part of the surface (docs/METHOD.md §6)",
          "[topology]") {
  const HexMesh m = hexflow::test::grid_hex(2, 1, 1, false);  // two hexes sharing face x = 1
  const HexTopology& t = m.topology();
  CHECK(t.boundary_faces.size() == 10);
  CHECK(t.boundary_vertices.size() == 12);
  std::set<int> shared = {1, 4, 7, 10};  // the x = 1 vertices of the 3x2x2 lattice
  for (const Quad& q : t.boundary_faces) {
    std::set<int> s(q.begin(), q.end());
    CHECK(s != shared);
  }
}

TEST_CASE("a face shared by three hexes is reported as non-manifold", "[topology]") {
  HexMesh m = hexflow::test::grid_hex(1, 1, 1, false);
  std::vector<Vec3> p = m.points();
  std::vector<Hex> h = m.hexes();
  // Two more hexes on the top face of the first one, both using the same four top vertices.
  for (int k = 0; k < 2; ++k) {
    const int b = static_cast<int>(p.size());
    for (int v = 4; v < 8; ++v) p.push_back(m.point(v) + Vec3(0.1 * k, 0, 1));
    h.push_back({4, 5, 6, 7, b, b + 1, b + 2, b + 3});
  }
  const HexMesh nm(p, h);
  CHECK(nm.topology().nonmanifold_face_hexes.size() == 1);
}

TEST_CASE("quad ordered rings run counter-clockwise seen from outside, open rings start at the boundary",
          "[topology]") {
  const QuadMesh m = hexflow::test::grid_quad(3, 3, false);
  const QuadTopology& t = m.topology();
  const auto& P = m.points();
  for (std::size_t v = 0; v < m.num_vertices(); ++v) {
    const auto r = t.ordered_ring.row(v);
    const bool boundary = t.is_boundary_vertex[v];
    CHECK(r.size() == t.vertex_quads.size(v) + (boundary ? 1 : 0));
    // Consecutive ring vertices turn left around v (positive z of the cross product).
    const int steps = boundary ? r.size() - 1 : r.size();
    for (int k = 0; k < steps; ++k) {
      const Vec3 a = P[r[k]] - P[v], b = P[r[(k + 1) % r.size()]] - P[v];
      CHECK(a.cross(b).z() > 0);
    }
  }
  std::string why;
  CHECK(openmesh_topology_matches(m, &why));
  INFO(why);
}

TEST_CASE("boundary loops: one loop of 2(nx+ny) vertices following the quads (counter-clockwise here)",
          "[topology]") {
  const QuadMesh m = hexflow::test::grid_quad(4, 3, false);
  const QuadTopology& t = m.topology();
  REQUIRE(t.boundary_loops.size() == 1);
  const auto& loop = t.boundary_loops[0];
  CHECK(loop.size() == 14);
  double area2 = 0;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const Vec3 &a = m.point(loop[i]), &b = m.point(loop[(i + 1) % loop.size()]);
    area2 += a.x() * b.y() - b.x() * a.y();
  }
  CHECK(area2 / 2 == Approx(12.0));
  // A hole: the 3x3 grid without its centre quad has two loops of 12 and 4 vertices.
  QuadMesh g = hexflow::test::grid_quad(3, 3, false);
  std::vector<Quad> q = g.quads();
  q.erase(q.begin() + 4);
  g.set_quads(q);
  std::multiset<std::size_t> sizes;
  for (const auto& l : g.topology().boundary_loops) sizes.insert(l.size());
  CHECK(sizes == std::multiset<std::size_t>{4, 12});
  std::string why;
  CHECK(openmesh_topology_matches(g, &why));
  INFO(why);
}

TEST_CASE("a flipped quad inside a grid gives exactly its 4 edges as misoriented", "[topology]") {
  QuadMesh m = hexflow::test::grid_quad(3, 3, false);
  std::vector<Quad> q = m.quads();
  std::swap(q[4][1], q[4][3]);
  m.set_quads(q);
  CHECK(m.topology().misoriented_edges.size() == 4);
}

TEST_CASE("three quads on one edge give 1 non-manifold edge, two quads touching at a corner give 1 non-manifold vertex",
          "[topology]") {
  std::vector<Vec3> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, -1, 0}, {1, -1, 0}, {0, 0, 1}, {1, 0, 1}};
  const QuadMesh fin(p, {{0, 1, 2, 3}, {0, 4, 5, 1}, {0, 1, 7, 6}});
  CHECK(fin.topology().nonmanifold_edges.size() == 1);
  std::vector<Vec3> b = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 1, 0}, {2, 2, 0}, {1, 2, 0}};
  const QuadMesh bowtie(b, {{0, 1, 2, 3}, {2, 4, 5, 6}});
  const auto& nv = bowtie.topology().nonmanifold_vertices;
  CHECK(nv == std::vector<int>{2});
}

TEST_CASE("the boundary of a Mesquite hex mesh and a Mesquite quad mesh match OpenMesh's rings and loops",
          "[topology]") {
  const HexMesh h = read_hex_mesh(hexflow::test::data_file("hexes_4by2by2.vtk"));
  std::string why;
  CHECK(openmesh_topology_matches(h.boundary_surface(), &why));
  INFO(why);
  const QuadMesh q = read_quad_mesh(hexflow::test::data_file("tangled_quad.vtk"));
  CHECK(openmesh_topology_matches(q, &why));
  INFO(why);
  CHECK(openmesh_round_trip_matches(q));
}

#include "mesh/io/openmesh_detail.h"

TEST_CASE("an OpenMesh surface with a triangle is a MeshError naming the face when made a QuadMesh", "[topology]") {
  io::OmMesh om;
  std::vector<io::OmMesh::VertexHandle> v;
  for (int i = 0; i < 5; ++i) v.push_back(om.add_vertex(io::OmMesh::Point(i % 2, i / 2, 0)));
  om.add_face(std::vector<io::OmMesh::VertexHandle>{v[0], v[1], v[3], v[2]});
  om.add_face(std::vector<io::OmMesh::VertexHandle>{v[2], v[3], v[4]});
  try {
    io::from_openmesh(om, "s.obj");
    FAIL("no exception");
  } catch (const MeshError& e) {
    CHECK(std::string(e.what()) == "s.obj: face 1 has 3 vertices: quad surfaces hold quads only (a triangle)");
  }
}

// Two cells of 2 x 1 x 1 side by side along x: 8 x-edges of length 2, 6 y-edges and 6 z-edges of
// length 1 when each edge counts once, so (16 + 6 + 6) / 20 = 1.4; counting each edge once per
// hex it belongs to would give (4 * 2 + 8 * 1) / 12 = 1.333.
TEST_CASE("mean_edge_length counts each edge once: 1.4 for two 2x1x1 hexes, 11/7 for two 2x1 quads, 0 when empty",
          "[topology]") {
  const HexMesh hm = make_grid(2, 1, 1, Vec3(0, 0, 0), Vec3(4, 1, 1));
  CHECK(std::abs(mean_edge_length(hm) - 1.4) < 1e-15);
  std::vector<Vec3> doubled = hm.points();
  for (Vec3& p : doubled) p *= 2;
  CHECK(std::abs(mean_edge_length(doubled, hm.topology()) - 2.8) < 1e-15);

  // A strip of two quads: 4 edges of length 2 along x, 3 of length 1 across.
  const QuadMesh qm({{0, 0, 0}, {2, 0, 0}, {4, 0, 0}, {0, 1, 0}, {2, 1, 0}, {4, 1, 0}},
                    {{0, 1, 4, 3}, {1, 2, 5, 4}});
  CHECK(std::abs(mean_edge_length(qm) - 11.0 / 7.0) < 1e-15);
  std::vector<Vec3> halved = qm.points();
  for (Vec3& p : halved) p *= 0.5;
  CHECK(std::abs(mean_edge_length(halved, qm.topology()) - 11.0 / 14.0) < 1e-15);

  CHECK(mean_edge_length(HexMesh()) == 0);
  CHECK(mean_edge_length(QuadMesh()) == 0);
}

TEST_CASE("reversed_boundary_faces flags 1 of 30 faces of a slab whose middle top face is "
          "mirrored, 0 of a grid, and the molecule's 5 folded faces",
          "[topology]") {
  HexMesh grid = make_grid(3, 3, 1, Vec3(0, 0, 0), Vec3(3, 3, 1));
  const std::vector<char> none = reversed_boundary_faces(grid);
  REQUIRE(none.size() == 30u);  // top 9, bottom 9, sides 4 * 3
  CHECK(std::count(none.begin(), none.end(), 1) == 0);
  // Mirror the middle top face in x: its vertices at x = 1 and x = 2 swap places.
  auto at = [&](double x, double y) {
    for (std::size_t v = 0; v < grid.num_vertices(); ++v)
      if ((grid.point(static_cast<int>(v)) - Vec3(x, y, 1)).norm() < 1e-12) return static_cast<int>(v);
    return -1;
  };
  for (double y : {1.0, 2.0}) std::swap(grid.points()[at(1, y)], grid.points()[at(2, y)]);
  const std::vector<char> one = reversed_boundary_faces(grid);
  CHECK(std::count(one.begin(), one.end(), 1) == 1);
  const HexTopology& t = grid.topology();
  for (std::size_t f = 0; f < one.size(); ++f)
    if (one[f]) {
      // The flagged face is the middle hex's top face.
      const Hex& h = grid.hex(t.boundary_face_hex[f]);
      Vec3 c = Vec3::Zero();
      for (int v : h) c += grid.point(v) / 8;
      CHECK((c - Vec3(1.5, 1.5, 0.5)).norm() < 1e-12);
    }
  // The bundled molecule's pillowed isosurface has 5 faces folded over.
  const HexMesh mol = read_hex_mesh(hexflow::test::data_file("molecule.vtk"));
  const std::vector<char> folds = reversed_boundary_faces(mol);
  std::set<int> hexes;
  for (std::size_t f = 0; f < folds.size(); ++f)
    if (folds[f]) hexes.insert(mol.topology().boundary_face_hex[f]);
  CHECK(hexes == std::set<int>{9551, 10463, 10865, 13270, 13704});
}

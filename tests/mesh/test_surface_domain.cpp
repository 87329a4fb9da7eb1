// The surface domain (docs/METHOD.md §10): triangle features, vertex freedoms, the exact
// projector, target surfaces in every format, pinned vertices.
#include <catch2/catch.hpp>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include "mesh/errors.h"
#include "mesh/generators.h"
#include "mesh/io/mesh_io.h"
#include "mesh/io/triangle_surface.h"
#include "mesh/surface_domain.h"
#include "io_test_util.h"

using namespace hexflow;
using hexflow::test::TempDir;
using hexflow::test::write_text;

namespace {

const std::string kData = HEXFLOW_DATA_DIR;

// The unit box's surface, each face an n x n grid of quads split into triangles.
TargetSurface box_triangles(int n) {
  const QuadMesh q = make_cube_surface(n, 1.0);
  TargetSurface s;
  for (const Vec3& p : q.points()) s.points.push_back(p + Vec3(0.5, 0.5, 0.5));  // [0, 1]^3
  for (const Quad& f : q.quads()) {
    s.triangles.push_back({f[0], f[1], f[2]});
    s.triangles.push_back({f[0], f[2], f[3]});
  }
  return s;
}

// The surface written in one format by hand (so the readers are checked against files this
// test writes, not against our own writers).
void write_surface(const std::string& path, const TargetSurface& s, const std::string& kind) {
  std::string t;
  char buf[256];
  auto pt = [&](const Vec3& p) {
    std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g", p[0], p[1], p[2]);
    return std::string(buf);
  };
  if (kind == "obj") {
    t += "# box\n";
    for (const Vec3& p : s.points) t += "v " + pt(p) + "\n";
    for (const auto& f : s.triangles)
      t += "f " + std::to_string(f[0] + 1) + "/1 " + std::to_string(f[1] + 1) + " " + std::to_string(f[2] + 1) + "\n";
  } else if (kind == "off") {
    t += "OFF\n" + std::to_string(s.points.size()) + " " + std::to_string(s.triangles.size()) + " 0\n";
    for (const Vec3& p : s.points) t += pt(p) + "\n";
    for (const auto& f : s.triangles)
      t += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) + "\n";
  } else if (kind == "stl") {
    t += "solid box\n";
    for (const auto& f : s.triangles) {
      t += " facet normal 0 0 0\n  outer loop\n";
      for (int k = 0; k < 3; ++k) t += "   vertex " + pt(s.points[f[k]]) + "\n";
      t += "  endloop\n endfacet\n";
    }
    t += "endsolid box\n";
  } else if (kind == "stlb") {
    t.assign(80, ' ');
    const std::uint32_t n = static_cast<std::uint32_t>(s.triangles.size());
    t.append(reinterpret_cast<const char*>(&n), 4);
    for (const auto& f : s.triangles) {
      float v[12] = {0, 0, 0};
      for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 3; ++c) v[3 + 3 * k + c] = static_cast<float>(s.points[f[k]][c]);
      t.append(reinterpret_cast<const char*>(v), 48);
      t.append(2, '\0');
    }
  } else if (kind == "ply") {
    t += "ply\nformat ascii 1.0\ncomment box\nelement vertex " + std::to_string(s.points.size()) +
         "\nproperty double x\nproperty double y\nproperty double z\nproperty uchar red\nelement face " +
         std::to_string(s.triangles.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
    for (const Vec3& p : s.points) t += pt(p) + " 7\n";
    for (const auto& f : s.triangles)
      t += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) + "\n";
  } else if (kind == "plyb") {
    t += "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(s.points.size()) +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
         std::to_string(s.triangles.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
    for (const Vec3& p : s.points) {
      const float v[3] = {float(p[0]), float(p[1]), float(p[2])};
      t.append(reinterpret_cast<const char*>(v), 12);
    }
    for (const auto& f : s.triangles) {
      t += '\3';
      const std::int32_t v[3] = {f[0], f[1], f[2]};
      t.append(reinterpret_cast<const char*>(v), 12);
    }
  } else if (kind == "vtk") {
    t += "# vtk DataFile Version 3.0\nbox\nASCII\nDATASET POLYDATA\nPOINTS " +
         std::to_string(s.points.size()) + " double\n";
    for (const Vec3& p : s.points) t += pt(p) + "\n";
    t += "POLYGONS " + std::to_string(s.triangles.size()) + " " + std::to_string(4 * s.triangles.size()) + "\n";
    for (const auto& f : s.triangles)
      t += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) + "\n";
  }
  write_text(path, t);
}

double largest_boundary_distance(const HexMesh& m, const SurfaceDomain& d) {
  double w = 0;
  for (int v : m.topology().boundary_vertices) w = std::max(w, d.distance(m.point(v)));
  return w;
}

}  // namespace

TEST_CASE("a triangulated box has 8 corners and 12 feature curves", "[surface_domain]") {
  for (int n : {1, 5}) {
    const TriangleFeatures f = detect_triangle_features(box_triangles(n));
    CHECK(f.corners.size() == 8);
    CHECK(f.curves.size() == 12);
    for (const auto& c : f.curves) CHECK(c.size() == static_cast<std::size_t>(n + 1));
  }
}

TEST_CASE("a smooth triangulated sphere has 0 feature curves and 0 corners", "[surface_domain]") {
  const QuadMesh q = make_cube_sphere(12, 1.0);
  TargetSurface s;
  s.points = q.points();
  for (const Quad& f : q.quads()) {
    s.triangles.push_back({f[0], f[1], f[2]});
    s.triangles.push_back({f[0], f[2], f[3]});
  }
  const TriangleFeatures f = detect_triangle_features(s);
  CHECK(f.curves.empty());
  CHECK(f.corners.empty());
}

TEST_CASE("the domain of a 4x4x4 grid on its own boundary: 8 corners, 36 curve, 54 face, 27 interior vertices",
          "[surface_domain]") {
  const HexMesh m = make_grid(4, 4, 4, Vec3(0, 0, 0), Vec3(1, 1, 1));
  const SurfaceDomain d(m, {});
  CHECK(d.count(Freedom::corner) == 8);
  CHECK(d.count(Freedom::curve) == 36);
  CHECK(d.count(Freedom::face) == 54);
  CHECK(d.count(Freedom::interior) == 27);
  CHECK(d.reference_curves() == 12);
  // A face vertex moved off its face comes back onto the plane exactly; a curve vertex onto its
  // edge line; a corner stays.
  for (int v = 0; v < static_cast<int>(m.num_vertices()); ++v) {
    const Vec3 p = m.point(v);
    const Vec3 x = p + Vec3(0.013, -0.021, 0.017);
    const Vec3 y = d.project(v, x);
    switch (d.freedom(v)) {
      case Freedom::corner:
        CHECK(y == p);
        break;
      case Freedom::interior:
        CHECK(y == x);
        break;
      default:
        CHECK(d.distance(y) <= 1e-15);
    }
  }
}

TEST_CASE("the tangent plane where a vertex is now: on a grid's boundary the normal at any point of a face is that face's (error < 1e-12), and a curve's tangent is its edge's direction",
          "[surface_domain]") {
  const HexMesh m = make_grid(4, 4, 4, Vec3(0, 0, 0), Vec3(1, 1, 1));
  const SurfaceDomain d(m, {});
  const SurfaceProjector& p = d.projector();
  int face_top = -1, curve_x = -1;  // a face vertex on z = 1, a curve vertex on the edge y = z = 0
  for (int v = 0; v < static_cast<int>(m.num_vertices()); ++v) {
    const Vec3& x = m.point(v);
    if (d.freedom(v) == Freedom::face && x.z() == 1.0 && face_top < 0) face_top = v;
    if (d.freedom(v) == Freedom::curve && x.y() == 0.0 && x.z() == 0.0 && curve_x < 0) curve_x = v;
  }
  REQUIRE(face_top >= 0);
  REQUIRE(curve_x >= 0);
  const int s = d.mesh_to_surface()[face_top];
  // Inside a triangle, at a vertex of the triangles, on the face after a slide.
  for (const Vec3& x : {Vec3(0.4, 0.6, 1.0), m.point(face_top), Vec3(0.9, 0.1, 1.0)})
    CHECK((p.normal_at(s, x) - Vec3(0, 0, 1)).norm() < 1e-12);
  // On the box's edge y = 1, z = 1 the triangles of the face y = 1 are as close, but they do not
  // face the vertex's side (as in project()): still the top face's normal.
  CHECK((p.normal_at(s, Vec3(0.5, 1.0, 1.0)) - Vec3(0, 0, 1)).norm() < 1e-12);
  const int c = d.mesh_to_surface()[curve_x];
  const SurfaceProjector::VertexTarget& t = p.vertex_target(c);
  REQUIRE(t.kind == kCurve);
  const Vec3 dir = p.curve_tangent_at(t.curve, Vec3(0.3, 0.0, 0.0));
  CHECK(std::abs(std::abs(dir.x()) - 1) < 1e-12);
  CHECK(std::abs(dir.y()) + std::abs(dir.z()) < 1e-12);
}

TEST_CASE("target surfaces read from .obj .off .stl (ASCII, binary) .ply (ASCII, binary) .vtk give the box's 8 corners and 12 curves",
          "[surface_domain][io]") {
  const TargetSurface box = box_triangles(3);
  TempDir tmp;
  for (const std::string kind : {"obj", "off", "stl", "stlb", "ply", "plyb", "vtk"}) {
    const std::string ext = kind == "stlb" ? "stl" : (kind == "plyb" ? "ply" : kind);
    const std::string path = tmp.file(kind + "." + ext);
    write_surface(path, box, kind);
    INFO(kind);
    const TargetSurface s = read_triangle_surface(path);
    CHECK(s.triangles.size() == box.triangles.size());
    CHECK(s.points.size() == box.points.size());
    const TriangleFeatures f = detect_triangle_features(s);
    CHECK(f.corners.size() == 8);
    CHECK(f.curves.size() == 12);
  }
}

TEST_CASE("a target box: the grid's 8 corners snap to its corners and every boundary vertex projects within 1e-12",
          "[surface_domain]") {
  HexMesh m = make_grid(4, 4, 4, Vec3(0, 0, 0), Vec3(1, 1, 1));
  for (Vec3& p : m.points()) p = 1.02 * p - Vec3(0.01, 0.01, 0.01);  // a little off the target
  const TargetSurface box = box_triangles(2);
  SurfaceDomainOptions o;
  o.target = &box;
  const SurfaceDomain d(m, o);
  CHECK(d.has_target());
  CHECK(d.reference_corners() == 8);
  CHECK(d.reference_curves() == 12);
  CHECK(d.count(Freedom::corner) == 8);
  CHECK(d.count(Freedom::curve) == 36);
  CHECK(d.count(Freedom::face) == 54);
  CHECK(largest_boundary_distance(m, d) > 0.009);
  for (int v : m.topology().boundary_vertices) {
    const Vec3 y = d.project(v, m.point(v));
    CHECK(d.distance(y) <= 1e-12);
    if (d.freedom(v) == Freedom::corner) {
      for (int k = 0; k < 3; ++k) CHECK((y[k] == 0.0 || y[k] == 1.0));
    }
    if (d.freedom(v) == Freedom::curve) {
      int on = 0;  // an edge of the box: two coordinates at 0 or 1
      for (int k = 0; k < 3; ++k) on += std::abs(y[k]) < 1e-12 || std::abs(y[k] - 1) < 1e-12;
      CHECK(on >= 2);
    }
  }
}

TEST_CASE("pinned vertices: 2 pinned, they project to their own position bit for bit", "[surface_domain]") {
  const HexMesh m = make_grid(3, 3, 3, Vec3(0, 0, 0), Vec3(1, 1, 1));
  SurfaceDomainOptions o;
  o.pinned.assign(m.num_vertices(), 0);
  o.pinned[0] = 1;   // a corner
  o.pinned[21] = 1;  // interior (1,1,1) of the 4x4x4 vertex grid
  const SurfaceDomain d(m, o);
  CHECK(d.count(Freedom::pinned) == 2);
  CHECK(d.count(Freedom::corner) == 7);
  for (int v : {0, 21}) {
    CHECK(d.pinned(v));
    CHECK(d.project(v, m.point(v) + Vec3(0.1, 0.2, 0.3)) == m.point(v));
  }
  o.pinned.pop_back();
  CHECK_THROWS_AS(SurfaceDomain(m, o), MeshError);
}

TEST_CASE("a surface file whose count exceeds its bytes is refused before allocating (ParseError naming line 2)",
          "[surface_domain][io]") {
  TempDir tmp;
  const std::string path = tmp.file("huge.off");
  write_text(path, "OFF\n2000000000 1 0\n0 0 0\n");
  try {
    read_triangle_surface(path);
    FAIL("no error");
  } catch (const ParseError& e) {
    CHECK(e.line() == 2);
  }
  const std::string stl = tmp.file("bad.stl");
  write_text(stl, "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 nan\n");
  CHECK_THROWS_AS(read_triangle_surface(stl), ParseError);
}

TEST_CASE("fixed ids: one 0-based id per line, out of range is a ParseError", "[surface_domain][io]") {
  TempDir tmp;
  const std::string path = tmp.file("ids.txt");
  write_text(path, "# pinned\n3\n0\n\n7\n");
  const std::vector<char> f = read_vertex_ids(path, 8);
  CHECK(std::count(f.begin(), f.end(), 1) == 3);
  CHECK((f[0] && f[3] && f[7]));
  write_text(path, "3\n8\n");
  CHECK_THROWS_AS(read_vertex_ids(path, 8), ParseError);
}

TEST_CASE("CAD4's target surface: 56 corners and 84 curves, each corner matched by one corner of the hex mesh, whose boundary lies within 2e-6 of the diagonal from it",
          "[surface_domain][data]") {
  const TargetSurface s = read_triangle_surface(kData + "/hexopt-CAD4.obj");
  const TriangleFeatures f = detect_triangle_features(s);
  // Two detections agree: on the .obj's triangles and on the hex mesh's boundary quads (each
  // target corner has a mesh corner within one edge length).
  INFO("corners " << f.corners.size() << " curves " << f.curves.size());
  CHECK(f.corners.size() == 56);
  CHECK(f.curves.size() == 84);
  const HexMesh m = read_hex_mesh(kData + "/hexopt-CAD4.vtk");
  SurfaceDomainOptions o;
  o.target = &s;
  const SurfaceDomain d(m, o);
  // The .obj holds single-precision coordinates: the input is 1.2e-6 of the diagonal off it.
  CHECK(largest_boundary_distance(m, d) <= 2e-6 * d.diagonal());
  // Every corner of the target is taken by one mesh corner.
  CHECK(d.count(Freedom::corner) == f.corners.size());
}

TEST_CASE("the fixed field of Mesquite's mixed mesh pins 408 vertices", "[surface_domain][data]") {
  const ReadResult r = read_mesh(kData + "/mixed-hex-pyr-tet.vtk");
  REQUIRE(r.kind == MeshKind::hex);
  const std::vector<char> p = pinned_from_field(r.hex, "fixed");
  // The hex part keeps all points, so the count is the file's.
  CHECK(std::count(p.begin(), p.end(), 1) == 408);
}

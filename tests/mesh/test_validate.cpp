// Load-time checks (mesh/validate.h): what is an error (MeshError naming the element) and what
// is a warning (counted in the report).
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <utility>

#include "io_test_util.h"
#include "mesh/io/mesh_io.h"
#include "mesh/validate.h"

using namespace hexflow;

namespace {
std::string mesh_error(HexMesh m) {
  try {
    validate(m, ValidationOptions{false, "in.vtk"});
  } catch (const MeshError& e) {
    return e.what();
  }
  return "";
}
// Two unit cubes of a 3x3x2 lattice (18 points, 4 of them unused) sharing only one edge: that
// boundary edge is shared by four boundary faces.
std::pair<std::vector<Vec3>, std::vector<Hex>> two_cubes_sharing_an_edge() {
  std::vector<Vec3> p;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) p.emplace_back(i, j, k);
  auto id = [](int i, int j, int k) { return k * 9 + j * 3 + i; };
  std::vector<Hex> h = {{id(0, 0, 0), id(1, 0, 0), id(1, 1, 0), id(0, 1, 0), id(0, 0, 1), id(1, 0, 1), id(1, 1, 1), id(0, 1, 1)},
                        {id(1, 1, 0), id(2, 1, 0), id(2, 2, 0), id(1, 2, 0), id(1, 1, 1), id(2, 1, 1), id(2, 2, 1), id(1, 2, 1)}};
  return {p, h};
}

bool has(const std::vector<std::string>& w, const std::string& s) {
  for (const auto& x : w)
    if (x.find(s) != std::string::npos) return true;
  return false;
}
}  // namespace

TEST_CASE("errors: out-of-range index, non-finite coordinate, repeated vertex, duplicate hex, no hexes", "[validate]") {
  HexMesh m = hexflow::test::grid_hex(2, 1, 1, false);
  {
    std::vector<Hex> h = m.hexes();
    h[1][3] = 99;
    HexMesh b(m.points(), h);
    CHECK(mesh_error(b) == "in.vtk: hex 1: vertex index 99 out of range (12 vertices)");
  }
  {
    HexMesh b = m;
    b.points()[5].y() = std::numeric_limits<double>::quiet_NaN();
    CHECK(mesh_error(b) == "in.vtk: vertex 5 has a non-finite coordinate");
  }
  {
    std::vector<Hex> h = m.hexes();
    h[0][7] = h[0][0];
    CHECK(mesh_error(HexMesh(m.points(), h)).find("in.vtk: hex 0: vertex 0 appears twice") == 0);
  }
  {
    std::vector<Hex> h = m.hexes();
    Hex d = h[0];
    std::rotate(d.begin(), d.begin() + 4, d.end());  // same vertex set, other order
    h.push_back(d);
    CHECK(mesh_error(HexMesh(m.points(), h)) == "in.vtk: hex 2 duplicates hex 0 (same vertices)");
  }
  CHECK(mesh_error(HexMesh(m.points(), {})) == "in.vtk: no hexes");
}

TEST_CASE("all-negative hexes: a warning by default, flipped to all positive with fix_orientation", "[validate]") {
  const HexMesh good = hexflow::test::grid_hex(2, 2, 1);
  std::vector<Hex> flipped = good.hexes();
  for (Hex& h : flipped) h = mirrored(h);
  HexMesh a(good.points(), flipped);
  const ValidationReport r = validate(a);
  CHECK(r.orientation.negative == 4);
  CHECK_FALSE(r.flipped);
  CHECK(has(r.warnings, "negatively oriented"));
  HexMesh b(good.points(), flipped);
  const ValidationReport f = validate(b, ValidationOptions{true, ""});
  CHECK(f.flipped);
  CHECK(f.orientation.positive == 4);
  CHECK(f.orientation.negative == 0);
  CHECK(b.topology().boundary_faces.size() == 16);
}

TEST_CASE("a hex numbered mirrored against its neighbour: counted and left without fix_orientation, reordered with it", "[validate]") {
  const HexMesh good = hexflow::test::grid_hex(2, 1, 1, false);
  std::vector<Hex> h = good.hexes();
  h[1] = mirrored(h[1]);
  HexMesh m(good.points(), h);
  CHECK(m.topology().mirrored_faces == 1);
  const ValidationReport r = validate(m);
  CHECK(r.mirrored == 1);
  CHECK_FALSE(r.reoriented);
  CHECK(m.hexes() == h);
  CHECK(r.orientation.positive == 1);
  CHECK(r.orientation.negative == 1);
  CHECK(has(r.warnings, "1 hex is numbered mirrored against the hexes around them"));
  CHECK(has(r.warnings, "mixed: 1 positive, 1 negative, 0 tangled, 0 degenerate"));

  HexMesh f(good.points(), h);
  const ValidationReport fr = validate(f, ValidationOptions{true, ""});
  CHECK_FALSE(fr.flipped);  // not every hex: only the mirrored one
  CHECK(fr.reoriented);
  CHECK(f.hexes() == good.hexes());
  CHECK(fr.orientation.positive == 2);
  CHECK(f.topology().mirrored_faces == 0);
  CHECK(f.topology().boundary_faces.size() == 10);
  CHECK_FALSE(has(fr.warnings, "mixed"));
}

TEST_CASE("mirrored_hexes keeps, in each face-connected part, the orientation of the larger signed volume", "[validate]") {
  // A row of three hexes, the first two numbered mirrored: they are the ones reordered, though
  // the lowest-numbered hex is one of them.
  const HexMesh good = hexflow::test::grid_hex(3, 1, 1, false);
  std::vector<Hex> h = good.hexes();
  h[0] = mirrored(h[0]);
  h[1] = mirrored(h[1]);
  HexMesh row(good.points(), h);
  CHECK(row.topology().mirrored_faces == 1);
  CHECK(mirrored_hexes(row) == std::vector<int>{0, 1});

  // The centre hex of a 3x3x3 grid numbered mirrored: all six of its faces run the same way as
  // in its neighbours.
  const HexMesh g3 = hexflow::test::grid_hex(3, 3, 3, false);
  std::vector<Hex> c = g3.hexes();
  c[13] = mirrored(c[13]);
  HexMesh centre(g3.points(), c);
  CHECK(centre.topology().mirrored_faces == 6);
  std::size_t unresolved = 7;
  CHECK(mirrored_hexes(centre, &unresolved) == std::vector<int>{13});
  CHECK(unresolved == 0);
  const ValidationReport r = validate(centre, ValidationOptions{true, ""});
  CHECK(r.orientation.positive == 27);
  CHECK(r.warnings.size() == 1);
}

TEST_CASE("an inverted hex numbered like its neighbours is a shape, not a numbering error: never reordered", "[validate]") {
  // The centre vertex of a 2x2x2 grid pushed through a corner of the grid: its hexes tangle, but
  // every shared face still runs opposite ways.
  HexMesh m = hexflow::test::grid_hex(2, 2, 2, false);
  const Hex before = m.hex(0);
  m.points()[13] = Vec3(-0.5, -0.5, -0.5);
  const std::vector<Hex> hexes = m.hexes();
  const ValidationReport r = validate(m, ValidationOptions{true, ""});
  CHECK(r.mirrored == 0);
  CHECK_FALSE(r.reoriented);
  CHECK(m.hexes() == hexes);
  CHECK(m.hex(0) == before);
  CHECK(r.orientation.positive < 8);
  CHECK(has(r.warnings, "orientation is mixed"));
}

TEST_CASE("Mesquite's hex_5_tangled reads with 89 positive and 36 tangled hexes as a warning", "[validate]") {
  const ReadResult r = read_mesh(hexflow::test::data_file("hex_5_tangled.vtk"));
  CHECK(r.validation.orientation.positive == 89);
  CHECK(r.validation.orientation.tangled == 36);
  CHECK(has(r.warnings, "orientation is mixed"));
}

TEST_CASE("non-manifold boundary edges are a warning listing their ids", "[validate]") {
  const auto [p, h] = two_cubes_sharing_an_edge();
  HexMesh m(p, h);
  const ValidationReport r = validate(m);
  CHECK(r.nonmanifold_edges.size() == 1);
  CHECK(has(r.warnings, "1 non-manifold boundary edges"));
  CHECK(r.unused_vertices == 18 - 14);
  CHECK(has(r.warnings, "4 vertices belong to no hex"));
}

TEST_CASE("topology = false skips the connectivity checks (coincident points, non-manifold edges) and builds no topology, the rest stays", "[validate]") {
  // The two cubes sharing one edge plus a coincident vertex pair.
  auto [p, h] = two_cubes_sharing_an_edge();
  p.push_back(p[0]);
  h[0][0] = static_cast<int>(p.size()) - 1;  // vertex 0 stays, unused, at the same place as 18
  ValidationOptions o;
  o.topology = false;
  HexMesh m(p, h);
  const ValidationReport r = validate(m, o);
  CHECK(r.nonmanifold_edges.empty());
  CHECK_FALSE(has(r.warnings, "non-manifold"));
  CHECK(r.coincident_vertex_groups == 0);
  CHECK_FALSE(has(r.warnings, "coincident"));
  CHECK(r.unused_vertices == 19 - 14);
  CHECK(r.orientation.positive == 2);
  HexMesh full(p, h);
  const ValidationReport f = validate(full);
  CHECK(f.coincident_vertex_groups == 1);
  CHECK(f.coincident_vertices == 2);
  CHECK(f.nonmanifold_edges.size() == 1);
  CHECK(has(f.warnings, "1 non-manifold boundary edges"));
}

TEST_CASE("duplicates are found among many hexes sharing their smallest vertex, and coincident groups counted", "[validate]") {
  // A fan of 40 hexes around the axis through vertex 0 (a star: every hex's smallest vertex is
  // 0), then one hex repeated with its vertices in another order.
  std::vector<Vec3> p = {Vec3(0, 0, 0), Vec3(0, 0, 1)};
  std::vector<Hex> h;
  const int n = 40;
  for (int s = 0; s < n; ++s)
    for (int r = 1; r <= 2; ++r) {
      const double a = 2 * 3.14159265358979 * s / n;
      p.emplace_back(r * std::cos(a), r * std::sin(a), 0.0);
      p.emplace_back(r * std::cos(a), r * std::sin(a), 1.0);
    }
  auto v = [&](int s, int r, int z) { return 2 + 4 * (s % n) + 2 * (r - 1) + z; };
  for (int s = 0; s < n; ++s)
    h.push_back({0, v(s, 1, 0), v(s + 1, 1, 0), v(s + 1, 2, 0), 1, v(s, 1, 1), v(s + 1, 1, 1), v(s + 1, 2, 1)});
  CHECK(mesh_error(HexMesh(p, h)).empty());
  std::vector<Hex> d = h;
  Hex x = h[17];
  std::reverse(x.begin(), x.end());
  d.push_back(x);
  CHECK(mesh_error(HexMesh(p, d)) == "in.vtk: hex 40 duplicates hex 17 (same vertices)");
  // Three places held by 2, 3 and 2 vertices: 3 groups, 7 vertices, the first vertex of each.
  std::vector<Vec3> q = p;
  q.push_back(p[5]);
  q.push_back(p[5]);
  q.push_back(p[9]);
  q.push_back(Vec3(-0.0, 0, 0));  // -0 is the place of +0
  const CoincidentVertices c = coincident_vertices(q);
  CHECK(c.groups == 3);
  CHECK(c.vertices == 7);
  CHECK(c.examples == std::vector<int>{0, 5, 9});
}

TEST_CASE("quad surfaces: misoriented quads and an inward closed surface are warnings, fix flips it",
          "[validate]") {
  QuadMesh g = hexflow::test::grid_quad(3, 3, false);
  std::vector<Quad> q = g.quads();
  std::swap(q[4][1], q[4][3]);
  g.set_quads(q);
  const ValidationReport r = validate(g);
  CHECK(has(r.warnings, "4 edges where neighbouring quads are oriented inconsistently"));
  const HexMesh cube = hexflow::test::grid_hex(1, 1, 1, false);
  QuadMesh s = cube.boundary_surface();
  std::vector<Quad> inward = s.quads();
  for (Quad& x : inward) std::swap(x[1], x[3]);
  s.set_quads(inward);
  CHECK(has(validate(s).warnings, "oriented inward"));
  const ValidationReport f = validate(s, ValidationOptions{true, ""});
  CHECK(f.flipped);
  CHECK(enclosed_volume(s) == Approx(1.0));
}

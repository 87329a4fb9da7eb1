// MFEM mesh v1.0 (.mesh, told from MEDIT by its first line): hexes and quads, element attributes
// as the cell field "mfem:attribute", comments, and errors naming the line and the element.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Geometry>

#include "io_test_util.h"
#include "mesh/io/mesh_io.h"
#include "mesh/validate.h"

using namespace hexflow;
using hexflow::test::TempDir;
using hexflow::test::write_text;

namespace {

// A 2x1x1 grid of unit cubes: vertex (i, j, k) has id (k*2 + j)*3 + i, i in 0..2, j, k in 0..1.
// Line numbers are those the error tests below refer to.
std::string two_hexes(const std::string& element_1 = "1 5 0 1 4 3 6 7 10 9",
                      const std::string& element_2 = "7 5 1 2 5 4 7 8 11 10") {
  std::string s =
      "MFEM mesh v1.0\n"       // 1
      "#\n"                    // 2
      "# two unit cubes\n"     // 3
      "\n"                     // 4
      "dimension\n"            // 5
      "3\n"                    // 6
      "\n"                     // 7
      "elements   # count\n"   // 8
      "2\n"                    // 9
      + element_1 + "\n"       // 10
      + element_2 + "\n"       // 11
      "\n"                     // 12
      "boundary\n"             // 13
      "1\n"                    // 14
      "1 3 0 3 4 1\n"          // 15
      "\n"                     // 16
      "vertices\n"             // 17
      "12\n"                   // 18
      "3\n";                   // 19
  for (int v = 0; v < 12; ++v)  // lines 20..31
    s += std::to_string(v % 3) + ".0 " + std::to_string(v / 3 % 2) + ".0 " + std::to_string(v / 6) + ".0\n";
  return s;
}

// Smallest corner scaled Jacobian of a hex (VTK order): det[a b c] / (|a||b||c|) at each corner.
double min_corner_scaled_jacobian(const HexMesh& m, int h) {
  static const int nb[8][3] = {{1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7},
                               {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3}};
  const Hex& x = m.hex(h);
  double best = 2;
  for (int c = 0; c < 8; ++c) {
    const Vec3 p = m.points()[x[c]];
    const Vec3 a = m.points()[x[nb[c][0]]] - p, b = m.points()[x[nb[c][1]]] - p, d = m.points()[x[nb[c][2]]] - p;
    best = std::min(best, a.dot(b.cross(d)) / (a.norm() * b.norm() * d.norm()));
  }
  return best;
}

// The ParseError of reading `path`, its line and message.
ParseError parse_error(const std::string& path) {
  try {
    read_mesh(path);
  } catch (const ParseError& e) {
    return e;
  }
  FAIL("no ParseError reading " << path);
  return ParseError(path, 0, "");
}

}  // namespace

TEST_CASE("an MFEM 2x1x1 hex mesh gives 2 hexes, 12 exact vertices, Jacobians 1, attributes 1 and 7", "[io][mfem]") {
  TempDir tmp;
  write_text(tmp.file("a.mesh"), two_hexes());
  const ReadResult r = read_mesh(tmp.file("a.mesh"));
  CHECK(r.format == "mfem");
  REQUIRE(r.kind == MeshKind::hex);
  CHECK(r.warnings.empty());
  REQUIRE(r.hex.num_vertices() == 12);
  CHECK(r.hex.hexes() == std::vector<Hex>{{0, 1, 4, 3, 6, 7, 10, 9}, {1, 2, 5, 4, 7, 8, 11, 10}});
  for (int v = 0; v < 12; ++v) CHECK(r.hex.points()[v] == Vec3(double(v % 3), double(v / 3 % 2), double(v / 6)));
  CHECK(r.hex.points()[11] == Vec3(2, 1, 1));
  // MFEM's cube order is VTK's: unit cubes, every corner Jacobian positive, scaled Jacobian 1.
  CHECK(r.validation.orientation.positive == 2);
  CHECK(min_corner_scaled_jacobian(r.hex, 0) == 1.0);
  CHECK(min_corner_scaled_jacobian(r.hex, 1) == 1.0);
  CHECK(r.hex.cell_fields().at("mfem:attribute") == std::vector<double>{1, 7});
  CHECK(r.hex.cell_fields().size() == 1);
}

TEST_CASE("the mfem:attribute field is kept when the MFEM mesh is written to .vtu", "[io][mfem]") {
  TempDir tmp;
  write_text(tmp.file("a.mesh"), two_hexes());
  write_mesh(tmp.file("b.vtu"), read_hex_mesh(tmp.file("a.mesh")));
  const HexMesh b = read_hex_mesh(tmp.file("b.vtu"));
  CHECK(b.num_hexes() == 2);
  CHECK(b.cell_fields().at("mfem:attribute") == std::vector<double>{1, 7});
}

TEST_CASE("MFEM comments anywhere, blank lines, CRLF and a 2D quad mesh with space dimension 2", "[io][mfem]") {
  TempDir tmp;
  // 2 unit squares side by side: vertex (i, j) has id j*3 + i.
  write_text(tmp.file("q.mesh"),
             "\n\nMFEM mesh v1.0\r\n# geometry 3: square\r\n\r\ndimension\r\n2\r\n# elements next\r\n"
             "elements\r\n2\r\n3 3 0 1 4 3 # first\r\n4 3 1 2 5 4\r\n\r\nboundary\r\n0\r\n\r\n"
             "vertices\r\n6\r\n2\r\n0 0\r\n1 0\r\n2 0\r\n0 1\r\n# between coordinates\r\n1 1\r\n2 1\r\n");
  const ReadResult r = read_mesh(tmp.file("q.mesh"));
  CHECK(r.format == "mfem");
  REQUIRE(r.kind == MeshKind::quad);
  CHECK(r.quad.quads() == std::vector<Quad>{{0, 1, 4, 3}, {1, 2, 5, 4}});
  REQUIRE(r.quad.num_vertices() == 6);
  CHECK(r.quad.points()[4] == Vec3(1, 1, 0));
  CHECK(r.quad.points()[5] == Vec3(2, 1, 0));
  CHECK(r.quad.cell_fields().at("mfem:attribute") == std::vector<double>{3, 4});
}

TEST_CASE("MFEM errors name the file, the line and the element", "[io][mfem]") {
  TempDir tmp;
  const std::string f = tmp.file("e.mesh");
  SECTION("vertex id 12 of 12 vertices: element 2, line 11") {
    write_text(f, two_hexes("1 5 0 1 4 3 6 7 10 9", "7 5 1 2 5 4 7 8 12 10"));
    const ParseError e = parse_error(f);
    CHECK(e.line() == 11);
    CHECK_THAT(e.what(), Catch::Contains("e.mesh:11: element 2: vertex id 12 out of range (0..11)"));
  }
  SECTION("a negative vertex id: element 1, line 10") {
    write_text(f, two_hexes("1 5 0 1 4 3 6 7 10 -9"));
    const ParseError e = parse_error(f);
    CHECK(e.line() == 10);
    CHECK_THAT(e.what(), Catch::Contains("element 1: vertex id '-9'"));
  }
  SECTION("unknown geometry 9: element 1, line 10") {
    write_text(f, two_hexes("1 9 0 1 4 3 6 7 10 9"));
    const ParseError e = parse_error(f);
    CHECK(e.line() == 10);
    CHECK_THAT(e.what(), Catch::Contains("element 1: geometry type 9 (unknown)"));
  }
  SECTION("a tetrahedron (4) in the hex mesh: element 2, line 11") {
    write_text(f, two_hexes("1 5 0 1 4 3 6 7 10 9", "1 4 1 2 5 4"));
    const ParseError e = parse_error(f);
    CHECK(e.line() == 11);
    CHECK_THAT(e.what(), Catch::Contains("element 2: geometry type 4 (tetrahedron)"));
  }
  SECTION("truncated in the last vertex (line 31)") {
    std::string s = two_hexes();
    s.resize(s.size() - 5);  // "2.0 1.0 1.0\n" -> "2.0 1.0"
    write_text(f, s);
    const ParseError e = parse_error(f);
    CHECK(e.line() == 31);
    CHECK_THAT(e.what(), Catch::Contains("unexpected end of file (expected a coordinate)"));
  }
  SECTION("truncated after the first element: the count 2 cannot fit (line 9)") {
    std::string s = two_hexes();
    s.resize(s.find("7 5 1 2"));
    write_text(f, s);
    const ParseError e = parse_error(f);
    CHECK(e.line() == 9);
    CHECK_THAT(e.what(), Catch::Contains("element count 2 needs at least 40 bytes"));
  }
  SECTION("a curved mesh (nodes) is not supported") {
    write_text(f, "MFEM mesh v1.0\ndimension\n3\nelements\n0\nboundary\n0\nvertices\n8\n\nnodes\n"
                  "FiniteElementSpace\nFiniteElementCollection: H1_3D_P2\n");
    const ParseError e = parse_error(f);
    CHECK(e.line() == 11);
    CHECK_THAT(e.what(), Catch::Contains("'nodes' section") && Catch::Contains("not supported"));
  }
  SECTION("another MFEM version is refused by name") {
    write_text(f, "MFEM NC mesh v1.0\ndimension\n3\n");
    const ParseError e = parse_error(f);
    CHECK(e.line() == 1);
    CHECK_THAT(e.what(), Catch::Contains("not an MFEM mesh v1.0 file (first line 'MFEM NC mesh v1.0'"));
  }
}

TEST_CASE("a MEDIT .mesh is still read as MEDIT", "[io][mfem]") {
  TempDir tmp;
  std::string s = "MeshVersionFormatted 2\nDimension 3\nVertices\n8\n";
  for (int v = 0; v < 8; ++v)
    s += std::to_string((v % 2) ^ (v / 2 % 2)) + " " + std::to_string(v / 2 % 2) + " " + std::to_string(v / 4) + " 0\n";
  s += "Hexahedra\n1\n1 2 3 4 5 6 7 8 5\nEnd\n";
  write_text(tmp.file("m.mesh"), s);
  const ReadResult r = read_mesh(tmp.file("m.mesh"));
  CHECK(r.format == "medit");
  REQUIRE(r.kind == MeshKind::hex);
  CHECK(r.hex.num_hexes() == 1);
  CHECK(r.hex.cell_fields().at("medit:ref") == std::vector<double>{5});
  CHECK(r.hex.cell_fields().count("mfem:attribute") == 0);
}

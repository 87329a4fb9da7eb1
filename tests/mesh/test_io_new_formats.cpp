// ABAQUS .inp, binary Gmsh 4.1 and STL output: sets, GENERATE ranges, byte order, and counts that the file
// cannot hold (refused before anything is sized from them).
#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include <filesystem>

#include "io_test_util.h"
#include "mesh/io/mesh_io.h"
#include "mesh/io/triangle_surface.h"

using namespace hexflow;
using hexflow::test::differing_points;
using hexflow::test::TempDir;
using hexflow::test::write_text;

namespace {
const char* kTwoHexes =
    "*HEADING\n two hexes\n** a comment\n*NODE\n"
    "10, 0, 0, 0\n11, 1, 0, 0\n12, 1, 1, 0\n13, 0, 1, 0\n14, 0, 0, 1\n15, 1, 0, 1\n16, 1, 1, 1\n17, 0, 1, 1\n"
    "18, 0, 0, 2\n19, 1, 0, 2\n20, 1, 1, 2\n21, 0, 1, 2\n"
    "*ELEMENT, TYPE=C3D8R, ELSET=Steel\n101, 10, 11, 12, 13, 14, 15, 16, 17\n"
    "*ELEMENT, type=C3D8\n102, 14, 15, 16, 17,\n18, 19, 20, 21\n"
    "*ELSET, ELSET=Top\n102\n*ELSET, ELSET=All, GENERATE\n101, 102, 1\n"
    "*NSET, NSET=Base\n10, 11, 12, 13\n*BOUNDARY\nBase, ENCASTRE\n";
}  // namespace

TEST_CASE("an ABAQUS file with 2 C3D8 hexes gives 3 element sets and 1 node set as 0/1 fields", "[io][abaqus]") {
  TempDir tmp;
  write_text(tmp.file("a.inp"), kTwoHexes);
  const ReadResult r = read_mesh(tmp.file("a.inp"));
  REQUIRE(r.kind == MeshKind::hex);
  CHECK(r.hex.num_vertices() == 12);
  CHECK(r.hex.hexes() == std::vector<Hex>{{0, 1, 2, 3, 4, 5, 6, 7}, {4, 5, 6, 7, 8, 9, 10, 11}});
  CHECK(r.hex.cell_fields().at("elset:Steel") == std::vector<double>{1, 0});
  CHECK(r.hex.cell_fields().at("elset:Top") == std::vector<double>{0, 1});
  CHECK(r.hex.cell_fields().at("elset:All") == std::vector<double>{1, 1});
  CHECK(r.hex.point_fields().at("nset:Base") == std::vector<double>{1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0});
  // *BOUNDARY is not mesh data: one warning names it.
  REQUIRE(r.warnings.size() == 1);
  CHECK(r.warnings[0].find("*BOUNDARY") != std::string::npos);
}

TEST_CASE("ABAQUS sets round-trip exactly (write, read: 0 differing points, same sets)", "[io][abaqus]") {
  TempDir tmp;
  write_text(tmp.file("a.inp"), kTwoHexes);
  const HexMesh a = read_hex_mesh(tmp.file("a.inp"));
  write_mesh(tmp.file("b.inp"), a);
  const ReadResult b = read_mesh(tmp.file("b.inp"));
  CHECK(differing_points(b.hex.points(), a.points()) == 0);
  CHECK(b.hex.hexes() == a.hexes());
  CHECK(b.hex.cell_fields() == a.cell_fields());
  CHECK(b.hex.point_fields() == a.point_fields());
  CHECK(b.warnings.empty());
}

TEST_CASE("ABAQUS refuses a GENERATE range naming more ids than defined and an undefined node (line given)", "[io][abaqus]") {
  TempDir tmp;
  write_text(tmp.file("g.inp"), "*NODE\n1, 0, 0, 0\n*NSET, NSET=x, GENERATE\n1, 2000000000, 1\n");
  try {
    read_mesh(tmp.file("g.inp"));
    FAIL("no error");
  } catch (const ParseError& e) {
    CHECK(e.line() == 4);
    CHECK(std::string(e.what()).find("more than the 1 defined") != std::string::npos);
  }
  write_text(tmp.file("u.inp"), "*NODE\n1, 0, 0, 0\n*ELEMENT, TYPE=C3D4\n1, 1, 2, 3, 4\n");
  try {
    read_mesh(tmp.file("u.inp"));
    FAIL("no error");
  } catch (const ParseError& e) {
    CHECK(e.line() == 4);
    CHECK(std::string(e.what()).find("node 2 is not defined") != std::string::npos);
  }
}

TEST_CASE("binary Gmsh 4.1 round-trips a hex mesh exactly with its physical tags (0 differing points)", "[io][gmsh]") {
  TempDir tmp;
  HexMesh m = hexflow::test::grid_hex(3, 2, 2);
  std::vector<double>& ph = m.cell_fields()["gmsh:physical"];
  for (std::size_t i = 0; i < m.num_hexes(); ++i) ph.push_back(i < 6 ? 7.0 : 9.0);
  WriteOptions o;
  o.binary = true;
  write_mesh(tmp.file("b.msh"), m, o);
  CHECK(hexflow::test::read_text(tmp.file("b.msh")).substr(0, 20) == "$MeshFormat\n4.1 1 8\n");
  const ReadResult r = read_mesh(tmp.file("b.msh"));
  CHECK(differing_points(r.hex.points(), m.points()) == 0);
  CHECK(r.hex.hexes() == m.hexes());
  CHECK(r.hex.cell_fields().at("gmsh:physical") == ph);
  o.gmsh_version = "2.2";
  CHECK_THROWS_AS(write_mesh(tmp.file("c.msh"), m, o), OptionsError);
}

TEST_CASE("binary Gmsh with a node count larger than the file is refused before allocating (ParseError)", "[io][gmsh]") {
  TempDir tmp;
  std::string f = "$MeshFormat\n4.1 1 8\n";
  const std::int32_t one = 1;
  f.append(reinterpret_cast<const char*>(&one), 4);
  f += "\n$EndMeshFormat\n$Nodes\n";
  const std::uint64_t head[4] = {1, std::uint64_t{1} << 60, 1, std::uint64_t{1} << 60};
  f.append(reinterpret_cast<const char*>(head), sizeof head);
  write_text(tmp.file("huge.msh"), f);
  try {
    read_mesh(tmp.file("huge.msh"));
    FAIL("no error");
  } catch (const ParseError& e) {
    CHECK(std::string(e.what()).find("more than the file can hold") != std::string::npos);
  }
}

TEST_CASE("STL output of a quad surface: 2 triangles per quad, ASCII and binary (84 + 50 bytes per triangle), the same 48 triangles read back, area kept within 1e-6, and reading .stl as a mesh is refused",
          "[io][stl]") {
  TempDir t;
  const HexMesh m = read_hex_mesh(std::string(HEXFLOW_DATA_DIR) + "/cube_hex_2.vtk");
  const QuadMesh s = m.boundary_surface();
  REQUIRE(s.num_quads() == 24);
  double quad_area = 0;
  for (std::size_t q = 0; q < s.num_quads(); ++q) {
    const Quad& Q = s.quad(static_cast<int>(q));
    const Vec3 &a = s.point(Q[0]), &b = s.point(Q[1]), &c = s.point(Q[2]), &d = s.point(Q[3]);
    quad_area += 0.5 * (c - a).cross(d - b).norm();  // planar quads: exact
  }
  for (bool binary : {false, true}) {
    INFO((binary ? "binary" : "ASCII"));
    const std::string path = t.file(binary ? "b.stl" : "a.stl");
    WriteOptions o;
    o.binary = binary;
    write_mesh(path, s, o);
    if (binary) CHECK(std::filesystem::file_size(path) == 84u + 50u * 48u);
    const TargetSurface r = read_triangle_surface(path);
    REQUIRE(r.triangles.size() == 48);
    double area = 0;
    for (const auto& tri : r.triangles)
      area += 0.5 * (r.points[tri[1]] - r.points[tri[0]]).cross(r.points[tri[2]] - r.points[tri[0]]).norm();
    CHECK(area == Approx(quad_area).epsilon(1e-6));
  }
  CHECK_THROWS_AS(read_mesh(t.file("a.stl")), IoError);
}

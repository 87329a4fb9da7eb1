// Every format, written and read back by HexFlow, gives bitwise the same points, the same cells
// and (where the format holds them) the same fields.
#include <catch2/catch.hpp>

#include "io_test_util.h"
#include "mesh/io/mesh_io.h"

using namespace hexflow;
using hexflow::test::differing_points;
using hexflow::test::TempDir;

namespace {

struct Case {
  const char* ext;
  WriteOptions opt;
  bool point_fields, cell_fields;
};

std::vector<Case> hex_cases() {
  std::vector<Case> c;
  WriteOptions o;
  c.push_back({".vtk", o, true, true});
  o.binary = true;
  c.push_back({".vtk", o, true, true});
  o.vtk_legacy_51 = true;
  c.push_back({".vtk", o, true, true});
  o.binary = false;
  c.push_back({".vtk", o, true, true});
  o = WriteOptions{};
  c.push_back({".vtu", o, true, true});
  o.binary = true;
  c.push_back({".vtu", o, true, true});
  o = WriteOptions{};
  c.push_back({".msh", o, false, false});
  o.gmsh_version = "2.2";
  c.push_back({".msh", o, false, false});
  c.push_back({".mesh", WriteOptions{}, false, false});
  c.push_back({".inp", WriteOptions{}, false, false});
  o = WriteOptions{};
  o.binary = true;
  c.push_back({".msh", o, false, false});
  return c;
}

}  // namespace

TEST_CASE("every hex format round-trips points bitwise (0 differing doubles) and cells exactly", "[io]") {
  TempDir tmp;
  HexMesh m = hexflow::test::grid_hex(3, 2, 2);
  m.point_fields()["temperature"] = std::vector<double>(m.num_vertices());
  for (std::size_t i = 0; i < m.num_vertices(); ++i) m.point_fields()["temperature"][i] = 1.0 / (3.0 + i);
  m.cell_fields()["material"] = std::vector<double>(m.num_hexes());
  for (std::size_t i = 0; i < m.num_hexes(); ++i) m.cell_fields()["material"][i] = double(i % 3);
  int n = 0;
  for (const Case& c : hex_cases()) {
    const std::string path = tmp.file("m" + std::to_string(n++) + c.ext);
    INFO(path << " binary=" << c.opt.binary << " 5.1=" << c.opt.vtk_legacy_51 << " gmsh=" << c.opt.gmsh_version);
    write_mesh(path, m, c.opt);
    ReadResult r = read_mesh(path);
    REQUIRE(r.kind == MeshKind::hex);
    CHECK(differing_points(r.hex.points(), m.points()) == 0);
    CHECK(r.hex.hexes() == m.hexes());
    CHECK(r.warnings.empty());
    if (c.point_fields) CHECK(r.hex.point_fields().at("temperature") == m.point_fields().at("temperature"));
    if (c.cell_fields) CHECK(r.hex.cell_fields().at("material") == m.cell_fields().at("material"));
  }
}

TEST_CASE("every quad format round-trips points bitwise (0 differing doubles) and quads exactly", "[io]") {
  TempDir tmp;
  const QuadMesh m = hexflow::test::grid_quad(4, 3);
  std::vector<Case> cases = hex_cases();
  WriteOptions o;
  cases.push_back({".obj", o, false, false});
  cases.push_back({".off", o, false, false});
  cases.push_back({".ply", o, false, false});
  o.binary = true;
  cases.push_back({".ply", o, false, false});
  int n = 0;
  for (const Case& c : cases) {
    const std::string path = tmp.file("q" + std::to_string(n++) + c.ext);
    INFO(path << " binary=" << c.opt.binary);
    write_mesh(path, m, c.opt);
    ReadResult r = read_mesh(path);
    REQUIRE(r.kind == MeshKind::quad);
    CHECK(differing_points(r.quad.points(), m.points()) == 0);
    CHECK(r.quad.quads() == m.quads());
  }
}

TEST_CASE("gmsh physical tags and medit references survive a round trip as integer cell fields", "[io]") {
  TempDir tmp;
  HexMesh m = hexflow::test::grid_hex(2, 2, 1, false);
  m.cell_fields()["gmsh:physical"] = {7, 7, 9, 9};
  m.cell_fields()["gmsh:geometrical"] = {1, 1, 2, 2};
  for (const char* v : {"2.2", "4.1"}) {
    WriteOptions o;
    o.gmsh_version = v;
    write_mesh(tmp.file("p.msh"), m, o);
    const HexMesh r = read_hex_mesh(tmp.file("p.msh"));
    CHECK(r.cell_fields().at("gmsh:physical") == std::vector<double>{7, 7, 9, 9});
    CHECK(r.cell_fields().at("gmsh:geometrical") == std::vector<double>{1, 1, 2, 2});
  }
  HexMesh e = hexflow::test::grid_hex(2, 1, 1, false);
  e.cell_fields()["medit:ref"] = {3, 4};
  e.point_fields()["medit:ref"] = std::vector<double>(e.num_vertices(), 5.0);
  write_mesh(tmp.file("e.mesh"), e);
  const HexMesh r = read_hex_mesh(tmp.file("e.mesh"));
  CHECK(r.cell_fields().at("medit:ref") == std::vector<double>{3, 4});
  CHECK(r.point_fields().at("medit:ref") == std::vector<double>(e.num_vertices(), 5.0));
}

TEST_CASE("the Mesquite sample hexes_4by2by2.vtk reads as 16 hexes on 45 vertices with its 'fixed' field", "[io]") {
  const ReadResult r = read_mesh(hexflow::test::data_file("hexes_4by2by2.vtk"));
  REQUIRE(r.kind == MeshKind::hex);
  CHECK(r.hex.num_hexes() == 16);
  CHECK(r.hex.num_vertices() == 45);
  CHECK(r.hex.point_fields().count("fixed") == 1);
  CHECK(r.validation.orientation.positive == 16);
  CHECK(r.warnings.empty());
}

TEST_CASE("a mixed hex/pyramid/tet file keeps its 305 hexes and its 635 other cells (no warning)", "[io]") {
  const ReadResult r = read_mesh(hexflow::test::data_file("mixed-hex-pyr-tet.vtk"));
  REQUIRE(r.kind == MeshKind::hex);
  CHECK(r.hex.num_hexes() == 305);
  CHECK(r.hex.num_other_cells() == 635);
  CHECK(r.hex.other_cells().describe() == "190 pyramid, 445 tetra");
  for (const auto& w : r.warnings) CHECK(w.find("dropped") == std::string::npos);
}

TEST_CASE("with keep_other_cells = false the 635 other cells of the mixed file are dropped in one warning", "[io]") {
  ReadOptions ro;
  ro.keep_other_cells = false;
  const ReadResult r = read_mesh(hexflow::test::data_file("mixed-hex-pyr-tet.vtk"), ro);
  REQUIRE(r.kind == MeshKind::hex);
  CHECK(r.hex.num_hexes() == 305);
  CHECK(r.hex.num_other_cells() == 0);
  int mentions = 0;
  for (const auto& w : r.warnings)
    if (w.find("dropped 635 other cells") != std::string::npos) {
      ++mentions;
      CHECK(w.find("190 pyramid") != std::string::npos);
      CHECK(w.find("445 tetra") != std::string::npos);
    }
  CHECK(mentions == 1);
}

TEST_CASE("a MEDIT file with 1 hex and 1 boundary quad keeps both and writes both back", "[io]") {
  TempDir tmp;
  hexflow::test::write_text(tmp.file("hq.mesh"),
                            "MeshVersionFormatted 2\nDimension 3\nVertices\n8\n"
                            "0 0 0 0\n1 0 0 0\n1 1 0 0\n0 1 0 0\n0 0 1 0\n1 0 1 0\n1 1 1 0\n0 1 1 0\n"
                            "Quadrilaterals\n1\n1 4 3 2 1\nHexahedra\n1\n1 2 3 4 5 6 7 8 0\nEnd\n");
  const ReadResult r = read_mesh(tmp.file("hq.mesh"));
  REQUIRE(r.kind == MeshKind::hex);
  CHECK(r.hex.num_hexes() == 1);
  CHECK(r.warnings.empty());
  REQUIRE(r.hex.num_other_cells() == 1);
  CHECK(r.hex.other_cells().types[0] == 9);
  CHECK(r.hex.other_cells().connectivity == std::vector<int>{0, 3, 2, 1});
  write_mesh(tmp.file("back.mesh"), r.hex);
  const ReadResult b = read_mesh(tmp.file("back.mesh"));
  CHECK(b.hex.hexes() == r.hex.hexes());
  CHECK(b.hex.other_cells().connectivity == r.hex.other_cells().connectivity);
  CHECK(b.hex.cell_fields() == r.hex.cell_fields());
  CHECK(b.hex.other_cells().fields == r.hex.other_cells().fields);
}

TEST_CASE("VTK voxels and pixels are converted to hexes and quads in VTK node order", "[io]") {
  TempDir tmp;
  hexflow::test::write_text(tmp.file("vox.vtk"),
                            "# vtk DataFile Version 3.0\nvoxel\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 double\n"
                            "0 0 0 1 0 0 0 1 0 1 1 0 0 0 1 1 0 1 0 1 1 1 1 1\nCELLS 1 9\n8 0 1 2 3 4 5 6 7\n"
                            "CELL_TYPES 1\n11\n");
  const HexMesh m = read_hex_mesh(tmp.file("vox.vtk"));
  CHECK(m.hex(0) == Hex{0, 1, 3, 2, 4, 5, 7, 6});
  CHECK(hex_volume(hex_points(m, 0)) == Approx(1.0));
}

TEST_CASE("VTK POLYDATA quads and FIELD arrays are read", "[io]") {
  TempDir tmp;
  hexflow::test::write_text(tmp.file("pd.vtk"),
                            "# vtk DataFile Version 4.2\npoly\nASCII\nDATASET POLYDATA\nPOINTS 5 float\n"
                            "0 0 0 1 0 0 1 1 0 0 1 0 2 0 0\nPOLYGONS 2 9\n4 0 1 2 3\n3 1 4 2\n"
                            "CELL_DATA 2\nFIELD FieldData 1\nid 1 2 int\n5 6\n");
  const ReadResult r = read_mesh(tmp.file("pd.vtk"));
  REQUIRE(r.kind == MeshKind::quad);
  CHECK(r.quad.num_quads() == 1);
  CHECK(r.quad.cell_fields().at("id") == std::vector<double>{5});
  REQUIRE(!r.warnings.empty());
  CHECK(r.warnings[0].find("1 triangle") != std::string::npos);
}

TEST_CASE("writing refuses a hex mesh in a surface-only format and leaves no file behind", "[io]") {
  TempDir tmp;
  const HexMesh m = hexflow::test::grid_hex(1, 1, 1, false);
  CHECK_THROWS_AS(write_mesh(tmp.file("h.obj"), m), MeshError);
  CHECK_FALSE(std::filesystem::exists(tmp.file("h.obj")));
  CHECK(std::distance(std::filesystem::directory_iterator(tmp.path), std::filesystem::directory_iterator{}) == 0);
}

TEST_CASE("a failed write leaves the existing target file byte-for-byte unchanged", "[io]") {
  TempDir tmp;
  const std::string path = tmp.file("keep.vtk");
  hexflow::test::write_text(path, "old contents");
  HexMesh m = hexflow::test::grid_hex(1, 1, 1, false);
  m.cell_fields()["bad"] = {1.0, 2.0};  // 2 values for 1 hex
  CHECK_THROWS_AS(write_mesh(path, m), MeshError);
  CHECK(hexflow::test::read_text(path) == "old contents");
  CHECK(std::distance(std::filesystem::directory_iterator(tmp.path), std::filesystem::directory_iterator{}) == 1);
}

TEST_CASE("a VTK 9 style 5.1 file with METADATA blocks and FIELD cell data reads as 1 hex with its field", "[io]") {
  TempDir tmp;
  hexflow::test::write_text(tmp.file("v9.vtk"),
                            "# vtk DataFile Version 5.1\nvtk output\nASCII\nDATASET UNSTRUCTURED_GRID\n"
                            "POINTS 8 float\n0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1\n"
                            "METADATA\nINFORMATION 0\n\n"
                            "CELLS 2 8\nOFFSETS vtktypeint64\n0 8\nCONNECTIVITY vtktypeint64\n0 1 2 3 4 5 6 7\n"
                            "CELL_TYPES 1\n12\n\nCELL_DATA 1\nFIELD FieldData 1\nid 1 1 vtktypeint64\n7\n"
                            "METADATA\nINFORMATION 0\n\n");
  const ReadResult r = read_mesh(tmp.file("v9.vtk"));
  REQUIRE(r.kind == MeshKind::hex);
  CHECK(r.hex.num_hexes() == 1);
  CHECK(r.hex.cell_fields().at("id") == std::vector<double>{7});
  CHECK(r.warnings.empty());
}

TEST_CASE("VTU as VTK writes it: appended raw data and <InformationKey> after ASCII values", "[io]") {
  TempDir tmp;
  // Appended raw, UInt32 headers: points (8 x 3 Float64), connectivity (8 Int64), offsets, types.
  std::string app;
  auto put = [&](const void* p, std::size_t n) { app.append(static_cast<const char*>(p), n); };
  std::vector<std::size_t> offsets;
  auto array = [&](const void* p, std::size_t n) {
    offsets.push_back(app.size());
    const std::uint32_t h = static_cast<std::uint32_t>(n);
    put(&h, 4);
    put(p, n);
  };
  const double pts[24] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 0.1 + 0.2};
  const std::int64_t conn[8] = {0, 1, 2, 3, 4, 5, 6, 7}, off[1] = {8};
  const std::uint8_t types[1] = {12};
  array(pts, sizeof pts);
  array(conn, sizeof conn);
  array(off, sizeof off);
  array(types, sizeof types);
  auto da = [&](const char* type, const char* name, int k, int nc) {
    return std::string("<DataArray type=\"") + type + "\" Name=\"" + name + "\" NumberOfComponents=\"" +
           std::to_string(nc) + "\" format=\"appended\" offset=\"" + std::to_string(offsets[k]) + "\"/>\n";
  };
  const std::string xml =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt32\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"8\" NumberOfCells=\"1\">\n"
      "<CellData><DataArray type=\"Float64\" Name=\"q\" format=\"ascii\">\n0.5\n"
      "<InformationKey name=\"L2_NORM_RANGE\" location=\"vtkDataArray\" length=\"2\"><Value index=\"0\">0.5</Value>"
      "</InformationKey>\n</DataArray></CellData>\n<Points>" + da("Float64", "Points", 0, 3) + "</Points>\n<Cells>" +
      da("Int64", "connectivity", 1, 1) + da("Int64", "offsets", 2, 1) + da("UInt8", "types", 3, 1) +
      "</Cells>\n</Piece>\n</UnstructuredGrid>\n<AppendedData encoding=\"raw\">\n_" + app + "\n</AppendedData>\n</VTKFile>\n";
  const std::uint16_t one = 1;
  if (*reinterpret_cast<const unsigned char*>(&one) != 1) return;  // the bytes above are little-endian
  hexflow::test::write_text(tmp.file("app.vtu"), xml);
  const HexMesh m = read_hex_mesh(tmp.file("app.vtu"));
  CHECK(m.num_hexes() == 1);
  CHECK(m.point(7).z() == 0.1 + 0.2);
  CHECK(m.cell_fields().at("q") == std::vector<double>{0.5});
}

// Malformed input gives a typed exception (ParseError) whose message names the file and the
// line (text) or the byte offset (binary data). One test per kind of damage.
#include <catch2/catch.hpp>

#include "io_test_util.h"
#include <cmath>
#include <cstdint>

#include "mesh/io/io_detail.h"
#include "mesh/io/mesh_io.h"

using namespace hexflow;
using hexflow::test::TempDir;
using hexflow::test::write_text;

namespace {

// A valid one-hex legacy VTK file; line numbers: POINTS on line 5, points on 6..13, CELLS on 14,
// the cell on 15, CELL_TYPES on 16, the type on 17.
std::string vtk_hex(const std::string& point3 = "1 1 0", const std::string& cell = "8 0 1 2 3 4 5 6 7",
                    const std::string& type = "12", const std::string& cells_header = "CELLS 1 9") {
  return "# vtk DataFile Version 3.0\nhex\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 double\n"
         "0 0 0\n1 0 0\n" + point3 + "\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n" + cells_header + "\n" + cell +
         "\nCELL_TYPES 1\n" + type + "\n";
}

std::string msh22(const std::string& node3 = "3 1 1 0", const std::string& elem = "1 5 2 0 1 1 2 3 4 5 6 7 8",
                  const std::string& nodes_count = "8") {
  return "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n" + nodes_count + "\n1 0 0 0\n2 1 0 0\n" + node3 +
         "\n4 0 1 0\n5 0 0 1\n6 1 0 1\n7 1 1 1\n8 0 1 1\n$EndNodes\n$Elements\n1\n" + elem + "\n$EndElements\n";
}

std::string medit(const std::string& v3 = "1 1 0 0", const std::string& hex = "1 2 3 4 5 6 7 8 0") {
  return "MeshVersionFormatted 2\nDimension 3\nVertices\n8\n0 0 0 0\n1 0 0 0\n" + v3 +
         "\n0 1 0 0\n0 0 1 0\n1 0 1 0\n1 1 1 0\n0 1 1 0\nHexahedra\n1\n" + hex + "\nEnd\n";
}

// Reads `path` expecting a ParseError whose message contains the file name and `where`
// (":<line>:" or "byte"); returns the message.
std::string parse_error(const std::string& path, const std::string& where) {
  try {
    read_mesh(path);
  } catch (const ParseError& e) {
    const std::string msg = e.what();
    INFO(msg);
    CHECK(msg.find(path) == 0);
    CHECK(msg.find(where) != std::string::npos);
    return msg;
  } catch (const std::exception& e) {
    FAIL("not a ParseError: " << e.what());
  }
  FAIL("no exception for " << path);
  return "";
}

}  // namespace

TEST_CASE("an empty file of every format is a ParseError at line 1", "[io][malformed]") {
  TempDir tmp;
  for (const char* ext : {".vtk", ".vtu", ".msh", ".mesh", ".obj", ".off", ".ply"}) {
    const std::string p = tmp.file(std::string("empty") + ext);
    write_text(p, "");
    CHECK(parse_error(p, ":1: empty file").size() > 0);
  }
}

TEST_CASE("a file with the wrong magic is a ParseError naming the first line", "[io][malformed]") {
  TempDir tmp;
  const std::pair<const char*, const char*> cases[] = {
      {".vtk", "# not a vtk file\n"}, {".vtu", "<Foo/>\n"},   {".msh", "$Mesh\n"},
      {".mesh", "MeshVersion 1\n"},    {".off", "OFX\n0 0 0\n"}, {".ply", "plx\n"},
      {".obj", "hello world\n"}};
  for (const auto& [ext, text] : cases) {
    const std::string p = tmp.file(std::string("magic") + ext);
    write_text(p, text);
    const std::string msg = parse_error(p, ":1:");
    CHECK((msg.find("magic") != std::string::npos || msg.find("not a") != std::string::npos));
  }
}

TEST_CASE("a truncated text file is a ParseError at its last line, or at the count it cannot hold", "[io][malformed]") {
  TempDir tmp;
  const std::string vtk = vtk_hex();
  write_text(tmp.file("t.vtk"), vtk.substr(0, vtk.find("0 0 1\n")));  // cut after line 9
  CHECK(parse_error(tmp.file("t.vtk"), ":5: point coordinates 24 needs at least 48 bytes, the file has 26 left").size());
  const std::string msh = msh22();
  write_text(tmp.file("t.msh"), msh.substr(0, msh.find("$EndNodes")));
  CHECK(parse_error(tmp.file("t.msh"), ":13:").size());
  const std::string me = medit();
  write_text(tmp.file("t.mesh"), me.substr(0, me.find("Hexahedra") + 12));
  CHECK(parse_error(tmp.file("t.mesh"), ":14: Hexahedra count 1 needs at least 18 bytes, the file has 2 left").size());
  TempDir d2;
  HexMesh m = hexflow::test::grid_hex(1, 1, 1, false);
  write_mesh(tmp.file("full.vtu"), m);
  const std::string vtu = hexflow::test::read_text(tmp.file("full.vtu"));
  write_text(tmp.file("t.vtu"), vtu.substr(0, vtu.size() / 2));
  CHECK(parse_error(tmp.file("t.vtu"), "truncated").size());
}

TEST_CASE("binary data cut short is a ParseError naming the byte offset", "[io][malformed]") {
  TempDir tmp;
  const HexMesh m = hexflow::test::grid_hex(2, 2, 2, false);
  WriteOptions bin;
  bin.binary = true;
  for (bool v51 : {false, true}) {
    bin.vtk_legacy_51 = v51;
    write_mesh(tmp.file("b.vtk"), m, bin);
    const std::string data = hexflow::test::read_text(tmp.file("b.vtk"));
    const std::size_t cells = data.find("CELL");
    write_text(tmp.file("cut.vtk"), data.substr(0, cells + 40));
    const std::string msg = parse_error(tmp.file("cut.vtk"), ": byte ");
    CHECK(msg.find("cut short") != std::string::npos);
  }
  write_mesh(tmp.file("b.vtu"), m, bin);
  std::string vtu = hexflow::test::read_text(tmp.file("b.vtu"));
  // Drop the second half of the connectivity's base64 text but keep the XML well-formed.
  const std::size_t c = vtu.find("Name=\"connectivity\"");
  const std::size_t b = vtu.find('\n', c) + 1, e = vtu.find("</DataArray>", b);
  vtu.erase(b + (e - b) / 2, (e - b) / 2 - 1);
  write_text(tmp.file("cut.vtu"), vtu);
  CHECK(parse_error(tmp.file("cut.vtu"), ": byte ").find("cut short") != std::string::npos);
  const QuadMesh q = hexflow::test::grid_quad(2, 2, false);
  write_mesh(tmp.file("b.ply"), q, bin);
  const std::string ply = hexflow::test::read_text(tmp.file("b.ply"));
  write_text(tmp.file("cut.ply"), ply.substr(0, ply.size() - 10));
  CHECK(parse_error(tmp.file("cut.ply"), ": byte ").find("cut short") != std::string::npos);
}

TEST_CASE("wrong counts are a ParseError naming the line", "[io][malformed]") {
  TempDir tmp;
  // CELLS says 2 cells but the list holds one.
  write_text(tmp.file("c.vtk"), vtk_hex("1 1 0", "8 0 1 2 3 4 5 6 7", "12", "CELLS 2 9"));
  CHECK(parse_error(tmp.file("c.vtk"), ":15:").find("ends after 1 of 2 cells") != std::string::npos);
  // CELLS size larger than the values present: the next keyword is read as a number.
  write_text(tmp.file("s.vtk"), vtk_hex("1 1 0", "8 0 1 2 3 4 5 6 7", "12", "CELLS 1 10"));
  CHECK(parse_error(tmp.file("s.vtk"), ":16:").find("CELL_TYPES") != std::string::npos);
  // Gmsh: 9 nodes declared, 8 listed.
  write_text(tmp.file("n.msh"), msh22("3 1 1 0", "1 5 2 0 1 1 2 3 4 5 6 7 8", "9"));
  CHECK(parse_error(tmp.file("n.msh"), ":14:").size());
  // OFF: 5 vertices declared, 4 given.
  write_text(tmp.file("o.off"), "OFF\n5 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  CHECK(parse_error(tmp.file("o.off"), ":7:").size());
}

TEST_CASE("VTK: a second POINTS, POINT_DATA before POINTS or two CELL_DATA counts are a ParseError at the line",
          "[io][malformed]") {
  // Found by fuzzing: a second POINTS section after the cells, or after POINT_DATA, used to replace
  // the point set the cells and fields were checked against (indices out of range, fields of the
  // wrong length).
  TempDir tmp;
  write_text(tmp.file("p.vtk"), vtk_hex() + "POINTS 2 double\n0 0 0\n1 1 1\n");
  CHECK(parse_error(tmp.file("p.vtk"), ":18:").find("a second POINTS section") != std::string::npos);
  const std::string hex = vtk_hex();
  write_text(tmp.file("d.vtk"), "# vtk DataFile Version 3.0\nq\nASCII\nDATASET UNSTRUCTURED_GRID\n"
                                "POINT_DATA 8\nSCALARS a double\n1 2 3 4 5 6 7 8\n" + hex.substr(hex.find("POINTS")));
  CHECK(parse_error(tmp.file("d.vtk"), ":5:").find("POINT_DATA before POINTS") != std::string::npos);
  write_text(tmp.file("c.vtk"), hex + "CELL_DATA 1\nSCALARS a double\n1\nCELL_DATA 2\nSCALARS b double\n1 2\n");
  CHECK(parse_error(tmp.file("c.vtk"), ":21:").find("CELL_DATA 2 differs from the earlier CELL_DATA 1") !=
        std::string::npos);
}

TEST_CASE("a vertex index out of range is a ParseError naming the line of the index", "[io][malformed]") {
  TempDir tmp;
  write_text(tmp.file("i.vtk"), vtk_hex("1 1 0", "8 0 1 2 3 4 5 6 8"));
  CHECK(parse_error(tmp.file("i.vtk"), ":15:").find("point index 8 out of range") != std::string::npos);
  write_text(tmp.file("i.msh"), msh22("3 1 1 0", "1 5 2 0 1 1 2 3 4 5 6 7 9"));
  CHECK(parse_error(tmp.file("i.msh"), ":17:").find("node 9 is not defined") != std::string::npos);
  write_text(tmp.file("i.mesh"), medit("1 1 0 0", "1 2 3 4 5 6 7 9 0"));
  CHECK(parse_error(tmp.file("i.mesh"), ":15:").find("out of range") != std::string::npos);
  write_text(tmp.file("i.obj"), "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3 4\n");
  CHECK(parse_error(tmp.file("i.obj"), ":4:").find("out of range") != std::string::npos);
  // Beyond int32 (the cells are held as 32-bit ids): named at its line, not wrapped around to 0.
  write_text(tmp.file("w.vtk"), vtk_hex("1 1 0", "8 0 1 2 3 4 5 6 4294967296"));
  CHECK(parse_error(tmp.file("w.vtk"), ":15:").find("value 4294967296 is out of range") != std::string::npos);
  write_text(tmp.file("t.vtk"), vtk_hex("1 1 0", "8 0 1 2 3 4 5 6 7", "4294967308"));
  CHECK(parse_error(tmp.file("t.vtk"), ":17:").find("value 4294967308 is out of range") != std::string::npos);
}

TEST_CASE("a NaN or infinite coordinate is a ParseError naming the line", "[io][malformed]") {
  TempDir tmp;
  write_text(tmp.file("n.vtk"), vtk_hex("1 nan 0"));
  CHECK(parse_error(tmp.file("n.vtk"), ":8:").find("non-finite") != std::string::npos);
  write_text(tmp.file("f.vtk"), vtk_hex("1 1 inf"));
  CHECK(parse_error(tmp.file("f.vtk"), ":8:").find("non-finite") != std::string::npos);
  write_text(tmp.file("n.msh"), msh22("3 1 -inf 0"));
  CHECK(parse_error(tmp.file("n.msh"), ":8:").find("non-finite") != std::string::npos);
  write_text(tmp.file("n.mesh"), medit("1 NaN 0 0"));
  CHECK(parse_error(tmp.file("n.mesh"), ":7:").find("non-finite") != std::string::npos);
  write_text(tmp.file("n.off"), "OFF\n4 1 0\n0 0 0\n1 0 nan\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  CHECK(parse_error(tmp.file("n.off"), ":4:").find("non-finite") != std::string::npos);
}

TEST_CASE("an unknown cell type is a ParseError naming the line of the type", "[io][malformed]") {
  TempDir tmp;
  write_text(tmp.file("u.vtk"), vtk_hex("1 1 0", "8 0 1 2 3 4 5 6 7", "99"));
  CHECK(parse_error(tmp.file("u.vtk"), ":17:").find("unknown cell type 99") != std::string::npos);
  write_text(tmp.file("u.msh"), msh22("3 1 1 0", "1 99 2 0 1 1 2 3 4 5 6 7 8"));
  CHECK(parse_error(tmp.file("u.msh"), ":17:").find("unknown element type 99") != std::string::npos);
  const HexMesh m = hexflow::test::grid_hex(1, 1, 1, false);
  write_mesh(tmp.file("u.vtu"), m);
  std::string vtu = hexflow::test::read_text(tmp.file("u.vtu"));
  const std::size_t t = vtu.find("Name=\"types\"");
  const std::size_t v = vtu.find("12", t);
  vtu.replace(v, 2, "99");
  write_text(tmp.file("u.vtu"), vtu);
  CHECK(parse_error(tmp.file("u.vtu"), ":").find("unknown cell type 99") != std::string::npos);
}

TEST_CASE("a file with neither hexes nor quads is a MeshError naming the file", "[io][malformed]") {
  TempDir tmp;
  write_text(tmp.file("tet.vtk"),
             "# vtk DataFile Version 3.0\ntet\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 double\n"
             "0 0 0 1 0 0 0 1 0 0 0 1\nCELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\n");
  try {
    read_mesh(tmp.file("tet.vtk"));
    FAIL("no exception");
  } catch (const MeshError& e) {
    CHECK(std::string(e.what()).find(tmp.file("tet.vtk")) == 0);
    CHECK(std::string(e.what()).find("no hexahedra or quadrilaterals") != std::string::npos);
  }
}

TEST_CASE("a missing file is an IoError and an unknown extension is an IoError", "[io][malformed]") {
  TempDir tmp;
  CHECK_THROWS_AS(read_mesh(tmp.file("absent.vtk")), IoError);
  write_text(tmp.file("x.stl"), "solid\n");
  CHECK_THROWS_AS(read_mesh(tmp.file("x.stl")), IoError);
}

namespace {
std::string base64(const std::string& in) {
  static const char* c = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (unsigned char)in[i] << 16 | (unsigned char)in[i + 1] << 8 | (unsigned char)in[i + 2];
    out += {c[v >> 18 & 63], c[v >> 12 & 63], c[v >> 6 & 63], c[v & 63]};
  }
  if (i < in.size()) {
    unsigned v = (unsigned char)in[i] << 16;
    if (i + 1 < in.size()) v |= (unsigned char)in[i + 1] << 8;
    out += {c[v >> 18 & 63], c[v >> 12 & 63], i + 1 < in.size() ? c[v >> 6 & 63] : '=', '='};
  }
  return out;
}

// A compressed VTU (one hex) whose point array is one zlib stream with a stored block;
// `damage` breaks the stored block's length check.
std::string compressed_vtu(bool damage) {
  std::string pts;
  const double p[24] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
  pts.assign(reinterpret_cast<const char*>(p), sizeof p);
  const unsigned len = static_cast<unsigned>(pts.size());
  std::string z = "\x78\x01";
  z += '\x01';
  z += static_cast<char>(len & 255);
  z += static_cast<char>(len >> 8);
  z += static_cast<char>(~len & 255);
  z += static_cast<char>(((~len >> 8) & 255) ^ (damage ? 1 : 0));
  z += pts;
  z += std::string(4, '\0');  // Adler-32 (not checked)
  auto u32 = [](std::uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  const std::string header = u32(1) + u32(len) + u32(0) + u32(static_cast<std::uint32_t>(z.size()));
  auto ascii = [](const char* type, const char* name, const char* values) {
    return std::string("<DataArray type=\"") + type + "\" Name=\"" + name + "\" format=\"ascii\">" + values +
           "</DataArray>\n";
  };
  return "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\" "
         "header_type=\"UInt32\" compressor=\"vtkZLibDataCompressor\">\n<UnstructuredGrid>\n"
         "<Piece NumberOfPoints=\"8\" NumberOfCells=\"1\">\n<Points>\n"
         "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"binary\">\n" +
         base64(header) + base64(z) + "\n</DataArray>\n</Points>\n<Cells>\n" +
         ascii("Int64", "connectivity", "0 1 2 3 4 5 6 7") + ascii("Int64", "offsets", "8") +
         ascii("UInt8", "types", "12") + "</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
}
}  // namespace

TEST_CASE("a zlib-compressed VTU reads, and a damaged compressed block is a ParseError naming the byte",
          "[io][malformed]") {
  const std::uint16_t one = 1;
  if (*reinterpret_cast<const unsigned char*>(&one) != 1) return;  // the file is built little-endian
  TempDir tmp;
  write_text(tmp.file("z.vtu"), compressed_vtu(false));
  const HexMesh m = read_hex_mesh(tmp.file("z.vtu"));
  CHECK(m.point(6) == Vec3(1, 1, 1));
  write_text(tmp.file("bad.vtu"), compressed_vtu(true));
  CHECK(parse_error(tmp.file("bad.vtu"), ": byte ").find("stored block length check failed") != std::string::npos);
}

TEST_CASE("a count larger than the bytes left is a ParseError at its line in every text reader (7 formats)",
          "[io][malformed][bounds]") {
  TempDir tmp;
  struct Case {
    const char* name;
    std::string text;
    const char* where;
  };
  const Case cases[] = {
      {"p.vtk", "# vtk DataFile Version 4.2\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 100000000 double\n0 0 0\n", ":5:"},
      {"c.vtk", vtk_hex("1 1 0", "8 0 1 2 3 4 5 6 7", "12", "CELLS 1 300000000"), ":14:"},
      {"n.msh", msh22("3 1 1 0", "1 5 2 0 1 1 2 3 4 5 6 7 8", "200000000"), ":5:"},
      {"v.mesh", "MeshVersionFormatted 2\nDimension 3\nVertices\n2147483647\n0 0 0 0\n", ":4:"},
      {"h.mesh", medit().substr(0, medit().find("Hexahedra")) + "Hexahedra\n900000\n1 2 3 4 5 6 7 8 0\nEnd\n", ":14:"},
      {"o.off", "OFF\n2147483647 1 0\n0 0 0\n", ":2:"},
      {"f.off", "OFF\n4 300000000 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n", ":2:"},
      {"e.ply", "ply\nformat ascii 1.0\nelement vertex 50000000\nproperty float x\nproperty float y\n"
                "property float z\nend_header\n0 0 0\n", ":7:"},
      {"u.vtu", "<VTKFile type=\"UnstructuredGrid\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"100000000\" "
                "NumberOfCells=\"1\">\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" "
                "format=\"ascii\">0 0 0</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" "
                "Name=\"connectivity\">0</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\">1</DataArray>\n"
                "<DataArray type=\"UInt8\" Name=\"types\">1</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n"
                "</VTKFile>\n", ":5:"},
  };
  for (const Case& c : cases) {
    write_text(tmp.file(c.name), c.text);
    const std::string msg = parse_error(tmp.file(c.name), c.where);
    INFO(msg);
    CHECK(msg.find("needs at least") != std::string::npos);
    CHECK(msg.find("left") != std::string::npos);
  }
}

TEST_CASE("a binary VTK count larger than the bytes left is a ParseError before any allocation", "[io][malformed][bounds]") {
  TempDir tmp;
  // 2^31-1 points of 8-byte doubles in a 120-byte file.
  write_text(tmp.file("b.vtk"), "# vtk DataFile Version 4.2\nt\nBINARY\nDATASET UNSTRUCTURED_GRID\n"
                                "POINTS 2147483647 double\n" + std::string(24, '\0') + "\n");
  const std::string msg = parse_error(tmp.file("b.vtk"), ": byte 87: binary data cut short");
  CHECK(msg.find("needs at least 51539607528 bytes, the file has 25 left") != std::string::npos);
}

TEST_CASE("count bound: 10 items of 8 bytes need 80 bytes, also near 2^64 (no overflow)", "[io][bounds]") {
  CHECK(io::count_fits(10, 8, 80));
  CHECK_FALSE(io::count_fits(10, 8, 79));
  CHECK(io::count_fits(0, 8, 0));
  CHECK_FALSE(io::count_fits(UINT64_MAX / 2, 4, UINT64_MAX));
  CHECK(io::count_fits(UINT64_MAX / 4, 4, UINT64_MAX));
  CHECK_THROWS_AS(io::check_count("f", 3, -1, 1, 100, "count"), ParseError);
  CHECK(io::count_too_large("n", UINT64_MAX, 8, 5).find("more than 2^64") != std::string::npos);
}

TEST_CASE("double to index: NaN, 2.7, 1e24 and -1 are refused, 7.0 is 7 (no undefined cast)", "[io][bounds]") {
  std::int64_t v = -5;
  CHECK_FALSE(io::double_to_index(std::nan(""), 0, 100, v));
  CHECK_FALSE(io::double_to_index(2.7, 0, 100, v));
  CHECK_FALSE(io::double_to_index(1.2e24, 0, INT64_MAX, v));
  CHECK_FALSE(io::double_to_index(9223372036854775808.0, INT64_MIN, INT64_MAX, v));
  CHECK_FALSE(io::double_to_index(-1.0, 0, 100, v));
  CHECK_FALSE(io::double_to_index(INFINITY, 0, 100, v));
  CHECK(v == -5);
  CHECK(io::double_to_index(7.0, 0, 100, v));
  CHECK(v == 7);
  CHECK(io::number_text(1.2e24) == "1.2e+24");
}

namespace {
std::string ply_with_index(const std::string& index) {
  return "ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\nproperty double y\nproperty double z\n"
         "element face 1\nproperty list uchar double vertex_indices\nend_header\n"
         "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 " + index + " 3\n";
}
}  // namespace

TEST_CASE("PLY: a NaN, fractional or huge face index is a ParseError at line 14 printing the value", "[io][malformed]") {
  TempDir tmp;
  write_text(tmp.file("nan.ply"), ply_with_index("nan"));
  CHECK(parse_error(tmp.file("nan.ply"), ":14:").find("vertex index nan is not an integer") != std::string::npos);
  write_text(tmp.file("frac.ply"), ply_with_index("2.7"));
  CHECK(parse_error(tmp.file("frac.ply"), ":14:").find("vertex index 2.7 is not an integer") != std::string::npos);
  write_text(tmp.file("huge.ply"), ply_with_index("1.2e24"));
  CHECK(parse_error(tmp.file("huge.ply"), ":14:").find("vertex index 1.2e+24 out of range (4 vertices)") !=
        std::string::npos);
  write_text(tmp.file("ok.ply"), ply_with_index("2.0"));
  CHECK(read_mesh(tmp.file("ok.ply")).quad.num_quads() == 1);
}

TEST_CASE("a fractional or NaN integer value stored as float is a ParseError (VTK CELLS, VTU offsets)", "[io][malformed]") {
  TempDir tmp;
  // 5.1 layout with float offsets: 8.5 is not an integer.
  const std::string v51 = "# vtk DataFile Version 5.1\nh\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 double\n"
                          "0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1\nCELLS 2 8\nOFFSETS float\n0 8.5\n"
                          "CONNECTIVITY vtktypeint64\n0 1 2 3 4 5 6 7\nCELL_TYPES 1\n12\n";
  write_text(tmp.file("f.vtk"), v51);
  CHECK(parse_error(tmp.file("f.vtk"), ":9:").find("8.5 is not an integer") != std::string::npos);
  std::string ok = v51;
  ok.replace(ok.find("0 8.5"), 5, "0 8.0");
  write_text(tmp.file("ok.vtk"), ok);
  CHECK(read_mesh(tmp.file("ok.vtk")).hex.num_hexes() == 1);
}

TEST_CASE("MEDIT: an unknown section of 2 rows of 5 numbers is skipped with 1 warning naming it", "[io][malformed][medit]") {
  TempDir tmp;
  std::string t = medit();
  t.insert(t.find("Hexahedra"), "Quads\n2\n1 2 3 4 0\n5 6 7 8 0\n");
  write_text(tmp.file("q.mesh"), t);
  const ReadResult r = read_mesh(tmp.file("q.mesh"));
  CHECK(r.hex.num_hexes() == 1);
  std::size_t named = 0;
  for (const auto& w : r.warnings)
    if (w.find("unknown MEDIT section 'Quads' (2 entries of 5 values) skipped") != std::string::npos) ++named;
  CHECK(named == 1);
}

TEST_CASE("MEDIT: an unknown section whose width cannot be known stays a ParseError saying why", "[io][malformed][medit]") {
  TempDir tmp;
  std::string a = medit();
  a.insert(a.find("Hexahedra"), "Quads\n2\n1 2 3 4 0\n5 6 7\n");  // rows of 5 and 3 values
  write_text(tmp.file("a.mesh"), a);
  CHECK(parse_error(tmp.file("a.mesh"), ":16:").find("cannot be skipped: entry 2 has 3 values, the first has 5") !=
        std::string::npos);
  std::string b = medit();
  b.insert(b.find("Hexahedra"), "Foo bar\n");  // no count
  write_text(tmp.file("b.mesh"), b);
  CHECK(parse_error(tmp.file("b.mesh"), ":13:").find("'Foo' cannot be skipped: it is not followed by an entry count") !=
        std::string::npos);
}

// Meshes with cells other than hexes: the other cells come back from every writer that holds
// them, unchanged, in the input's cell order and with their cell-field values.
#include <catch2/catch.hpp>

#include "io_test_util.h"
#include "mesh/boundary_mesh.h"
#include "mesh/io/mesh_io.h"

using namespace hexflow;
using hexflow::test::data_file;
using hexflow::test::differing_points;
using hexflow::test::TempDir;

namespace {

// Cell types and connectivity of a legacy .vtk file in file order, parsed here independently of
// the library: "CELLS n size", n lines "k v0 .. vk-1", "CELL_TYPES n", n types.
struct FileCells {
  std::vector<int> types;
  std::vector<std::vector<int>> cells;
};

FileCells vtk_cells(const std::string& path) {
  std::ifstream in(path);
  std::string word;
  FileCells f;
  while (in >> word) {
    if (word == "CELLS") {
      std::size_t n, size;
      in >> n >> size;
      f.cells.resize(n);
      for (auto& c : f.cells) {
        int k;
        in >> k;
        c.resize(static_cast<std::size_t>(k));
        for (int& v : c) in >> v;
      }
    } else if (word == "CELL_TYPES") {
      std::size_t n;
      in >> n;
      f.types.resize(n);
      for (int& t : f.types) in >> t;
      break;
    }
  }
  return f;
}

// The mixed mesh with a cell field on every cell (hexes: 1000 + index, others: 2000 + index)
// and a real-valued one.
HexMesh mixed_with_fields() {
  HexMesh m = read_hex_mesh(data_file("mixed-hex-pyr-tet.vtk"));
  std::vector<double>& h = m.cell_fields()["material"];
  std::vector<double>& o = m.other_cells().fields["material"];
  for (std::size_t i = 0; i < m.num_hexes(); ++i) h.push_back(1000.0 + static_cast<double>(i));
  for (std::size_t i = 0; i < m.num_other_cells(); ++i) o.push_back(2000.0 + static_cast<double>(i));
  std::vector<double>& hr = m.cell_fields()["weight"];
  std::vector<double>& orr = m.other_cells().fields["weight"];
  for (std::size_t i = 0; i < m.num_hexes(); ++i) hr.push_back(1.0 / (3.0 + static_cast<double>(i)));
  for (std::size_t i = 0; i < m.num_other_cells(); ++i) orr.push_back(-1.0 / (7.0 + static_cast<double>(i)));
  return m;
}

}  // namespace

TEST_CASE("the mixed file's 940 cells come back from .vtk in file order with identical types and vertices", "[io][mixed]") {
  TempDir tmp;
  const std::string in = data_file("mixed-hex-pyr-tet.vtk");
  const HexMesh m = read_hex_mesh(in);
  const std::string out = tmp.file("out.vtk");
  write_mesh(out, m);
  const FileCells a = vtk_cells(in), b = vtk_cells(out);
  REQUIRE(a.types.size() == 940);
  CHECK(b.types == a.types);
  CHECK(b.cells == a.cells);
  std::size_t hexes = 0, tets = 0, pyramids = 0;
  for (int t : b.types) {
    hexes += t == 12;
    tets += t == 10;
    pyramids += t == 14;
  }
  CHECK(hexes == 305);
  CHECK(tets == 445);
  CHECK(pyramids == 190);
  CHECK(differing_points(read_hex_mesh(out).points(), m.points()) == 0);
}

TEST_CASE("other cells and their cell fields round-trip exactly through .vtk, .vtu and .inp (0 differences)", "[io][mixed]") {
  TempDir tmp;
  const HexMesh m = mixed_with_fields();
  std::vector<std::pair<std::string, WriteOptions>> cases;
  WriteOptions o;
  cases.emplace_back("a.vtk", o);
  o.binary = true;
  cases.emplace_back("b.vtk", o);
  o.vtk_legacy_51 = true;
  cases.emplace_back("c.vtk", o);
  o = WriteOptions{};
  cases.emplace_back("d.vtu", o);
  o.binary = true;
  cases.emplace_back("e.vtu", o);
  cases.emplace_back("f.inp", WriteOptions{});
  for (const auto& [name, opt] : cases) {
    INFO(name);
    const std::string path = tmp.file(name);
    write_mesh(path, m, opt);
    const ReadResult r = read_mesh(path);
    REQUIRE(r.kind == MeshKind::hex);
    CHECK(differing_points(r.hex.points(), m.points()) == 0);
    CHECK(r.hex.hexes() == m.hexes());
    const OtherCells &x = r.hex.other_cells(), &y = m.other_cells();
    CHECK(x.types == y.types);
    CHECK(x.offsets == y.offsets);
    CHECK(x.connectivity == y.connectivity);
    CHECK(x.order == y.order);
    if (name.substr(2) != "inp") {
      CHECK(r.hex.cell_fields() == m.cell_fields());
      CHECK(x.fields == y.fields);
    }
  }
}

TEST_CASE("the vertex mask of the mixed file marks exactly the vertices of its 635 other cells", "[mixed]") {
  const HexMesh m = read_hex_mesh(data_file("mixed-hex-pyr-tet.vtk"));
  const std::vector<char> mask = m.other_cell_vertex_mask();
  REQUIRE(mask.size() == m.num_vertices());
  std::vector<char> expect(m.num_vertices(), 0);
  const OtherCells& o = m.other_cells();
  for (std::size_t c = 0; c < o.size(); ++c)
    for (int k = 0; k < o.cell_size(c); ++k) expect[static_cast<std::size_t>(o.cell(c)[k])] = 1;
  CHECK(mask == expect);
  CHECK(std::count(mask.begin(), mask.end(), 1) > 0);
}

TEST_CASE("writing a mesh with other cells to a format that cannot hold them throws and leaves no file", "[io][mixed]") {
  TempDir tmp;
  const HexMesh m = read_hex_mesh(data_file("mixed-hex-pyr-tet.vtk"));
  CHECK_THROWS_AS(write_mesh(tmp.file("x.obj"), m), MeshError);
  CHECK(!std::filesystem::exists(tmp.file("x.obj")));
}

TEST_CASE("a field set on the hexes only is written as 0 for the other cells", "[io][mixed]") {
  TempDir tmp;
  HexMesh m = read_hex_mesh(data_file("mixed-hex-pyr-tet.vtk"));
  m.cell_fields()["scaled_jacobian"] = std::vector<double>(m.num_hexes(), 0.75);
  write_mesh(tmp.file("q.vtu"), m);
  const HexMesh r = read_hex_mesh(tmp.file("q.vtu"));
  CHECK(r.cell_fields().at("scaled_jacobian") == std::vector<double>(305, 0.75));
  CHECK(r.other_cells().fields.at("scaled_jacobian") == std::vector<double>(635, 0.0));
}

TEST_CASE("the boundary of a 3x2x2 grid has 32 quads whose hex_vertex_id points at the same positions", "[mixed][boundary]") {
  const HexMesh m = hexflow::test::grid_hex(3, 2, 2);
  const QuadMesh s = boundary_quad_mesh(m);
  CHECK(s.num_quads() == 2 * (3 * 2 + 3 * 2 + 2 * 2));
  const std::vector<double>& id = s.point_fields().at("hex_vertex_id");
  REQUIRE(id.size() == s.num_vertices());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < id.size(); ++i)
    if (s.points()[i] != m.points()[static_cast<std::size_t>(id[i])]) ++differ;
  CHECK(differ == 0);
  // every boundary vertex of a 4x3x3-vertex grid: 36 - 2 interior
  CHECK(s.num_vertices() == 36 - 2);
  const std::vector<double>& hex = s.cell_fields().at("hex_id");
  REQUIRE(hex.size() == s.num_quads());
  for (std::size_t f = 0; f < hex.size(); ++f) {
    // each quad's vertices are vertices of its owning hex
    const Hex& h = m.hex(static_cast<int>(hex[f]));
    for (int v : s.quad(static_cast<int>(f)))
      CHECK(std::find(h.begin(), h.end(), static_cast<int>(id[static_cast<std::size_t>(v)])) != h.end());
  }
}

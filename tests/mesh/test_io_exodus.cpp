// Exodus II (.e .exo .ex2) through the Exodus II library: exact round trips of hex meshes with
// their blocks, node sets, side sets and variables; mixed meshes keep every cell; quad surfaces;
// bad files are ParseErrors naming the file; meshio and VTK's vtkExodusIIReader read our files
// with identical points and cells.
#include <catch2/catch.hpp>

#include <map>
#include <set>

#include "io_test_util.h"
#include "mesh/io/mesh_io.h"

using namespace hexflow;
using hexflow::test::data_file;
using hexflow::test::differing_points;
using hexflow::test::TempDir;

namespace {

std::string here() {
  const std::string f = __FILE__;
  return f.substr(0, f.find_last_of('/'));
}

// A 4x3x2 grid (awkward doubles) with two blocks (ids 1 "left" and 7), a named node set (the
// vertices with z < 0.5), a side set of the top faces (side 6 of Exodus's hex) and of the
// x = 0 faces (side 4), a point field and a cell field.
HexMesh grid_with_sets() {
  HexMesh m = hexflow::test::grid_hex(4, 3, 2);
  const std::size_t nh = m.num_hexes(), nv = m.num_vertices();
  std::vector<double>& block = m.cell_fields()["exodus:block_id"];
  std::vector<double>& left = m.cell_fields()["exodus:block_name:left"];
  std::vector<double>& sides = m.cell_fields()["exodus:sideset:2:top_and_x0"];
  std::vector<double>& weight = m.cell_fields()["weight"];
  for (std::size_t c = 0; c < nh; ++c) {
    const bool first = c < nh / 2;
    block.push_back(first ? 1 : 7);
    left.push_back(first ? 1 : 0);
    const std::size_t i = c % 4, k = c / 12;
    sides.push_back((k == 1 ? 32 : 0) + (i == 0 ? 8 : 0));
    weight.push_back(1.0 / (3.0 + static_cast<double>(c)));
  }
  std::vector<double>& bottom = m.point_fields()["exodus:nodeset:3:bottom"];
  std::vector<double>& fixed = m.point_fields()["fixed"];
  for (std::size_t v = 0; v < nv; ++v) {
    bottom.push_back(m.points()[v].z() < 0.5 ? 1 : 0);
    fixed.push_back(v % 3 == 0 ? 1 : 0);
  }
  return m;
}

std::size_t count_nonzero(const std::vector<double>& v) {
  std::size_t n = 0;
  for (double x : v) n += x != 0;
  return n;
}

// Exodus II hex sides 1..6 (as 0-based corners of our hex, same node order): -y +x +y -x -z +z.
const int kExodusHexSides[6][4] = {{0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {0, 4, 7, 3}, {0, 3, 2, 1}, {4, 5, 6, 7}};

// Every cell of a hex mesh in its output order: (VTK type, vertices).
std::vector<std::pair<int, std::vector<int>>> all_cells(const HexMesh& m) {
  std::vector<std::pair<int, std::vector<int>>> out;
  const OtherCells& o = m.other_cells();
  std::vector<signed char> order = o.order;
  if (order.empty()) {
    order.assign(m.num_hexes(), 0);
    order.resize(m.num_hexes() + o.size(), 1);
  }
  std::size_t h = 0, c = 0;
  for (signed char k : order) {
    if (k == 0) {
      const Hex& x = m.hex(static_cast<int>(h++));
      out.emplace_back(12, std::vector<int>(x.begin(), x.end()));
    } else {
      out.emplace_back(o.types[c], std::vector<int>(o.cell(c), o.cell(c) + o.cell_size(c)));
      ++c;
    }
  }
  return out;
}

}  // namespace

TEST_CASE("Exodus II round trip of a hex grid is exact: points, hexes, 2 blocks, node set, side set, fields",
          "[io][exodus]") {
  TempDir tmp;
  const HexMesh a = grid_with_sets();
  for (const char* name : {"g.exo", "g.e", "g.ex2"}) {
    const std::string f = tmp.file(name);
    write_mesh(f, a);
    ReadResult r = read_mesh(f);
    INFO(name);
    REQUIRE(r.kind == MeshKind::hex);
    CHECK(r.format == "exodus");
    const HexMesh& b = r.hex;
    CHECK(differing_points(a.points(), b.points()) == 0);
    CHECK(b.num_hexes() == 24);
    CHECK(b.hexes() == a.hexes());
    CHECK(b.other_cells().empty());
    // Blocks, names, sets and variables: the same fields, value for value.
    for (const char* field : {"exodus:block_id", "exodus:block_name:left", "exodus:sideset:2:top_and_x0", "weight"}) {
      INFO(field);
      REQUIRE(b.cell_fields().count(field) == 1);
      CHECK(b.cell_fields().at(field) == a.cell_fields().at(field));
    }
    for (const char* field : {"exodus:nodeset:3:bottom", "fixed"}) {
      INFO(field);
      REQUIRE(b.point_fields().count(field) == 1);
      CHECK(b.point_fields().at(field) == a.point_fields().at(field));
    }
    CHECK(b.cell_fields().size() == a.cell_fields().size());
    CHECK(b.point_fields().size() == a.point_fields().size());
    CHECK(count_nonzero(b.point_fields().at("exodus:nodeset:3:bottom")) == 20);
    CHECK(count_nonzero(b.cell_fields().at("exodus:sideset:2:top_and_x0")) == 15);  // 12 top + 6 at x=0 - 3 both
  }
}

TEST_CASE("Exodus II: a mesh without blocks gets one block per cell type, interleaved blocks are grouped",
          "[io][exodus]") {
  TempDir tmp;
  HexMesh a = hexflow::test::grid_hex(3, 2, 1);
  write_mesh(tmp.file("plain.exo"), a);
  HexMesh b = read_hex_mesh(tmp.file("plain.exo"));
  CHECK(differing_points(a.points(), b.points()) == 0);
  CHECK(b.hexes() == a.hexes());
  CHECK(b.cell_fields().at("exodus:block_id") == std::vector<double>(6, 1.0));

  // Blocks 5, 9, 5, 9, 5, 9: written as block 5 (cells 0 2 4) then block 9 (1 3 5), the cell
  // field follows its cells, and a side set refers to the written order.
  std::vector<double>& block = a.cell_fields()["exodus:block_id"];
  std::vector<double>& tag = a.cell_fields()["tag"];
  std::vector<double>& side = a.cell_fields()["exodus:sideset:1"];
  for (std::size_t c = 0; c < 6; ++c) {
    block.push_back(c % 2 ? 9 : 5);
    tag.push_back(static_cast<double>(c));
    side.push_back(c == 3 ? 1 : 0);
  }
  write_mesh(tmp.file("mixed_blocks.exo"), a);
  b = read_hex_mesh(tmp.file("mixed_blocks.exo"));
  CHECK(b.cell_fields().at("exodus:block_id") == std::vector<double>{5, 5, 5, 9, 9, 9});
  CHECK(b.cell_fields().at("tag") == std::vector<double>{0, 2, 4, 1, 3, 5});
  CHECK(b.cell_fields().at("exodus:sideset:1") == std::vector<double>{0, 0, 0, 0, 1, 0});
  for (std::size_t c = 0; c < 6; ++c)
    CHECK(b.hex(static_cast<int>(c)) == a.hex(static_cast<int>(b.cell_fields().at("tag")[c])));
}

TEST_CASE("Exodus II keeps all 940 cells of the mixed hex/pyramid/tet mesh (305 + 190 + 445) and its fields",
          "[io][exodus][mixed]") {
  TempDir tmp;
  const HexMesh a = read_hex_mesh(data_file("mixed-hex-pyr-tet.vtk"));
  REQUIRE(a.num_hexes() + a.num_other_cells() == 940);
  write_mesh(tmp.file("mixed.exo"), a);
  const HexMesh b = read_hex_mesh(tmp.file("mixed.exo"));
  CHECK(differing_points(a.points(), b.points()) == 0);
  CHECK(b.num_hexes() == 305);
  CHECK(b.num_other_cells() == 635);
  const auto counts = b.other_cells().counts();
  CHECK(counts.at("pyramid") == 190);
  CHECK(counts.at("tetra") == 445);
  // The same cells (grouped by type into blocks): as sorted lists, equal.
  auto ca = all_cells(a), cb = all_cells(b);
  REQUIRE(cb.size() == 940);
  std::sort(ca.begin(), ca.end());
  std::sort(cb.begin(), cb.end());
  CHECK(ca == cb);
  for (const auto& [name, values] : a.point_fields()) {
    INFO(name);
    REQUIRE(b.point_fields().count(name) == 1);
    CHECK(b.point_fields().at(name) == values);
  }
  // Exodus -> Exodus: the same cells in the same order, the same blocks.
  write_mesh(tmp.file("mixed2.exo"), b);
  const HexMesh c = read_hex_mesh(tmp.file("mixed2.exo"));
  CHECK(differing_points(b.points(), c.points()) == 0);
  CHECK(all_cells(b) == all_cells(c));
  CHECK(c.cell_fields().at("exodus:block_id") == b.cell_fields().at("exodus:block_id"));
  CHECK(c.other_cells().fields.at("exodus:block_id") == b.other_cells().fields.at("exodus:block_id"));
}

TEST_CASE("Exodus II round trip of a quad surface (SHELL4 block) is exact", "[io][exodus]") {
  TempDir tmp;
  const QuadMesh a = hexflow::test::grid_quad(5, 4);
  write_mesh(tmp.file("q.exo"), a);
  const ReadResult r = read_mesh(tmp.file("q.exo"));
  REQUIRE(r.kind == MeshKind::quad);
  CHECK(differing_points(a.points(), r.quad.points()) == 0);
  CHECK(r.quad.quads() == a.quads());
}

TEST_CASE("Exodus II: bad files are ParseErrors naming the file, writing leaves no temporary", "[io][exodus]") {
  TempDir tmp;
  const std::string text = tmp.file("text.exo");
  hexflow::test::write_text(text, "this is not a netCDF file\n");
  CHECK_THROWS_AS(read_mesh(text), ParseError);
  CHECK_THROWS_WITH(read_mesh(text), Catch::Contains(text) && Catch::Contains("not an Exodus II file"));

  // A real file cut in half, and one with its header damaged after the signature.
  write_mesh(tmp.file("g.exo"), grid_with_sets());
  const std::string bytes = hexflow::test::read_text(tmp.file("g.exo"));
  const std::string cut = tmp.file("cut.exo");
  hexflow::test::write_text(cut, bytes.substr(0, bytes.size() / 2));
  CHECK_THROWS_AS(read_mesh(cut), ParseError);
  CHECK_THROWS_WITH(read_mesh(cut), Catch::Contains(cut));
  std::string damaged = bytes;
  for (std::size_t i = 8; i < 200 && i < damaged.size(); ++i) damaged[i] = static_cast<char>(0xff);
  const std::string dam = tmp.file("damaged.exo");
  hexflow::test::write_text(dam, damaged);
  CHECK_THROWS_AS(read_mesh(dam), ParseError);

  // A valid netCDF file that is not Exodus (no dimensions, attributes or variables), and the same
  // header cut short.
  const std::string plain = tmp.file("plain_netcdf.exo");
  hexflow::test::write_text(plain, std::string("CDF\x01", 4) + std::string(28, '\0'));
  CHECK_THROWS_AS(read_mesh(plain), ParseError);
  CHECK_THROWS_WITH(read_mesh(plain), Catch::Contains(plain) && Catch::Contains("not an Exodus II file"));
  const std::string short_header = tmp.file("short_header.exo");
  hexflow::test::write_text(short_header, std::string("CDF\x01", 4) + std::string(10, '\0'));
  CHECK_THROWS_WITH(read_mesh(short_header), Catch::Contains("netCDF header: the file ends inside"));
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(tmp.path))
    files += e.path().filename().string()[0] == '.';
  CHECK(files == 0);  // no temporaries left by the writer
}

TEST_CASE("meshio and VTK's vtkExodusIIReader read our Exodus II files with identical points and cells",
          "[io][exodus][interop]") {
  TempDir tmp;
  std::vector<std::pair<std::string, HexMesh>> meshes;
  meshes.emplace_back(tmp.file("grid.exo"), grid_with_sets());
  meshes.emplace_back(tmp.file("mixed.e"), read_hex_mesh(data_file("mixed-hex-pyr-tet.vtk")));
  std::string args;
  for (const auto& [f, m] : meshes) {
    write_mesh(f, m);
    args += " '" + f + "'";
  }
  const std::string log = tmp.file("log.txt");
  const int rc = hexflow::test::run("/usr/bin/python3 " + here() + "/exodus_check.py" + args, log);
  INFO("helper output: " << hexflow::test::read_text(log));
  REQUIRE(rc == 0);
  for (const auto& [f, m] : meshes) {
    const HexMesh ours = read_hex_mesh(f);
    const auto cells = all_cells(ours);
    for (const char* reader : {"meshio", "vtk"}) {
      INFO(f << " read by " << reader);
      std::istringstream in(hexflow::test::read_text(f + "." + reader + ".txt"));
      std::size_t np = 0, nc = 0, ns = 0;
      in >> np >> nc >> ns;
      std::vector<Vec3> pts(np);
      for (auto& p : pts)
        for (int k = 0; k < 3; ++k) {
          std::string s;
          in >> s;
          p[k] = std::strtod(s.c_str(), nullptr);
        }
      std::vector<std::pair<int, std::vector<int>>> theirs(nc);
      for (auto& [t, c] : theirs) {
        std::size_t n = 0;
        in >> t >> n;
        c.resize(n);
        for (int& v : c) in >> v;
      }
      CHECK(differing_points(ours.points(), pts) == 0);
      CHECK(differing_points(m.points(), pts) == 0);
      CHECK(nc == cells.size());
      std::size_t bad = 0;
      for (std::size_t c = 0; c < std::min(nc, cells.size()); ++c) bad += theirs[c] != cells[c];
      CHECK(bad == 0);
      // Node sets: the grid's one set of 20 vertices, the same members.
      std::vector<std::vector<int>> sets(ns);
      for (auto& s : sets) {
        std::size_t n = 0;
        in >> n;
        s.resize(n);
        for (int& v : s) in >> v;
      }
      std::vector<int> expected;
      for (const auto& [name, v] : ours.point_fields())
        if (name.rfind("exodus:nodeset:", 0) == 0)
          for (std::size_t i = 0; i < v.size(); ++i)
            if (v[i] != 0) expected.push_back(static_cast<int>(i));
      if (!expected.empty()) {
        REQUIRE(ns == 1);
        CHECK(expected.size() == 20);
        CHECK(sets[0] == expected);
      } else {
        CHECK(ns == 0);
      }
      // Side sets (VTK only): the faces that Exodus's side numbers name, as VTK builds them.
      std::string tag;
      std::size_t nss = 0;
      in >> tag >> nss;
      REQUIRE(tag == "S");
      std::vector<std::vector<int>> faces;
      for (std::size_t s = 0; s < nss; ++s) {
        std::size_t nf = 0;
        in >> nf;
        for (std::size_t k = 0; k < nf; ++k) {
          std::size_t n = 0;
          in >> n;
          std::vector<int> face(n);
          for (int& v : face) in >> v;
          faces.push_back(face);
        }
      }
      std::vector<std::vector<int>> expected_faces;
      for (const auto& [name, v] : ours.cell_fields())
        if (name.rfind("exodus:sideset:", 0) == 0)
          for (std::size_t c = 0; c < v.size(); ++c)
            for (int side = 0; side < 6; ++side)
              if (static_cast<long>(v[c]) & (1L << side)) {
                std::vector<int> face;
                for (int k : kExodusHexSides[side]) face.push_back(ours.hex(static_cast<int>(c))[static_cast<std::size_t>(k)]);
                std::sort(face.begin(), face.end());
                expected_faces.push_back(face);
              }
      if (std::string(reader) == "vtk") {
        std::sort(faces.begin(), faces.end());
        std::sort(expected_faces.begin(), expected_faces.end());
        CHECK(faces.size() == expected_faces.size());
        CHECK(faces == expected_faces);
        if (f.find("grid") != std::string::npos) CHECK(faces.size() == 18);  // 12 top + 6 at x = 0
      } else {
        CHECK(nss == 0);
      }
    }
  }
}

TEST_CASE("HexFlow reads the Exodus II file meshio writes (netCDF-4) of the mixed mesh: same points and 940 cells",
          "[io][exodus][interop]") {
  TempDir tmp;
  const std::string out = tmp.file("by_meshio.exo");
  const std::string log = tmp.file("log.txt");
  const int rc = hexflow::test::run("/usr/bin/python3 " + here() + "/exodus_check.py --meshio-write '" +
                                        data_file("mixed-hex-pyr-tet.vtk") + "' '" + out + "'",
                                    log);
  INFO("helper output: " << hexflow::test::read_text(log));
  REQUIRE(rc == 0);
  const HexMesh a = read_hex_mesh(data_file("mixed-hex-pyr-tet.vtk"));
  const HexMesh b = read_hex_mesh(out);
  CHECK(differing_points(a.points(), b.points()) == 0);
  CHECK(b.num_hexes() == 305);
  CHECK(b.num_other_cells() == 635);
  auto ca = all_cells(a), cb = all_cells(b);
  std::sort(ca.begin(), ca.end());
  std::sort(cb.begin(), cb.end());
  CHECK(ca == cb);
  // meshio's block ids are 0 (not valid Exodus ids): written back with new ids 1, 2, 3.
  write_mesh(tmp.file("again.exo"), b);
  const HexMesh c = read_hex_mesh(tmp.file("again.exo"));
  CHECK(all_cells(c) == all_cells(b));
  std::set<double> blocks(c.cell_fields().at("exodus:block_id").begin(), c.cell_fields().at("exodus:block_id").end());
  for (double v : c.other_cells().fields.at("exodus:block_id")) blocks.insert(v);
  CHECK(blocks == std::set<double>{1, 2, 3});
}

TEST_CASE("hexflow convert, quality and improve take and write Exodus II, a bad .exo exits 2 naming it",
          "[io][exodus][cli]") {
  TempDir tmp;
  const std::string exe = HEXFLOW_EXE;
  const std::string exo = tmp.file("mixed.exo"), out = tmp.file("improved.e"), err = tmp.file("err.txt");
  const auto run = [&](const std::string& args) {
    return hexflow::test::run(exe + " " + args + " >'" + tmp.file("out.txt") + "' 2>'" + err + "' </dev/null");
  };
  REQUIRE(run("convert '" + data_file("mixed-hex-pyr-tet.vtk") + "' '" + exo + "'") == 0);
  REQUIRE(run("quality '" + exo + "'") == 0);
  CHECK(hexflow::test::read_text(tmp.file("out.txt")).find("305") != std::string::npos);
  REQUIRE(run("improve '" + exo + "' '" + out + "'") == 0);
  const HexMesh in = read_hex_mesh(exo), res = read_hex_mesh(out);
  CHECK(res.num_hexes() == 305);
  CHECK(res.num_other_cells() == 635);
  CHECK(res.other_cells().connectivity == in.other_cells().connectivity);
  CHECK(res.cell_fields().at("exodus:block_id") == in.cell_fields().at("exodus:block_id"));
  CHECK(res.point_fields().at("fixed") == in.point_fields().at("fixed"));
  const std::string bad = tmp.file("bad.exo");
  hexflow::test::write_text(bad, "CDF\x01 but nothing else");
  CHECK(run("info '" + bad + "'") == 2);
  const std::string e = hexflow::test::read_text(err);
  CHECK(e.find(bad) != std::string::npos);
  CHECK(std::count(e.begin(), e.end(), '\n') == 1);
  // A damaged netCDF-4 (HDF5) file: one line too (the Exodus library would print three).
  const std::string h5 = tmp.file("bad_hdf5.exo");
  hexflow::test::write_text(h5, std::string("\x89HDF\r\n\x1a\n", 8) + std::string(200, 'x'));
  CHECK(run("info '" + h5 + "'") == 2);
  const std::string e5 = hexflow::test::read_text(err);
  CHECK(e5.find(h5) != std::string::npos);
  CHECK(std::count(e5.begin(), e5.end(), '\n') == 1);
}

// Interoperability with real readers: meshio (python3-meshio, run with /usr/bin/python3) reads
// what HexFlow writes with identical points and cells; HexFlow reads what meshio writes; Gmsh
// (/usr/bin/gmsh) opens HexFlow's .msh files. A missing tool makes these tests fail.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <map>
#include <sstream>

#include "io_test_util.h"
#include "mesh/io/mesh_io.h"

using namespace hexflow;
using hexflow::test::differing_points;
using hexflow::test::TempDir;

namespace {

const std::string kPython = "/usr/bin/python3";

std::string script(const char* name = "meshio_check.py") {
  const std::string f = __FILE__;
  return f.substr(0, f.find_last_of('/')) + "/" + name;
}

struct Dump {
  std::vector<Vec3> points;
  std::vector<std::vector<int>> cells;
};

// Runs the helper once (one python start for many files); REQUIREs exit code 0.
void run_helper(const std::string& args, const std::string& log, const char* helper = "meshio_check.py") {
  const int rc = hexflow::test::run(kPython + " " + script(helper) + " " + args, log);
  INFO("meshio helper output: " << hexflow::test::read_text(log));
  REQUIRE(rc == 0);
}

// What meshio read from `file` (written by the helper to file.txt).
Dump load_dump(const std::string& file) {
  std::istringstream in(hexflow::test::read_text(file + ".txt"));
  std::size_t np = 0, nc = 0, k = 0;
  in >> np >> nc >> k;
  Dump d;
  d.points.resize(np);
  for (auto& p : d.points)
    for (int j = 0; j < 3; ++j) {
      std::string s;
      in >> s;
      p[j] = std::strtod(s.c_str(), nullptr);
    }
  d.cells.assign(nc, std::vector<int>(k));
  for (auto& c : d.cells)
    for (auto& v : c) in >> v;
  return d;
}

template <class Cells>
std::size_t cell_mismatches(const Dump& d, const Cells& cells) {
  if (d.cells.size() != cells.size()) return std::max(d.cells.size(), cells.size());
  std::size_t bad = 0;
  for (std::size_t c = 0; c < cells.size(); ++c)
    if (!std::equal(cells[c].begin(), cells[c].end(), d.cells[c].begin(), d.cells[c].end())) ++bad;
  return bad;
}

struct Out {
  const char* name;
  WriteOptions opt;
};

std::vector<Out> volume_outputs() {
  std::vector<Out> v;
  WriteOptions o;
  v.push_back({"a42.vtk", o});
  o.binary = true;
  v.push_back({"b42.vtk", o});
  o.vtk_legacy_51 = true;
  v.push_back({"b51.vtk", o});
  o.binary = false;
  v.push_back({"a51.vtk", o});
  o = WriteOptions{};
  v.push_back({"a.vtu", o});
  o.binary = true;
  v.push_back({"b.vtu", o});
  o = WriteOptions{};
  v.push_back({"g41.msh", o});
  o.gmsh_version = "2.2";
  v.push_back({"g22.msh", o});
  v.push_back({"m.mesh", WriteOptions{}});
  v.push_back({"a.inp", WriteOptions{}});
  o = WriteOptions{};
  o.binary = true;
  v.push_back({"gb41.msh", o});
  return v;
}

}  // namespace

TEST_CASE("meshio reads every hex file HexFlow writes with identical points (0 differ) and cells (0 differ)",
          "[io][interop]") {
  TempDir tmp;
  HexMesh m = hexflow::test::grid_hex(3, 2, 2);
  m.cell_fields()["material"] = std::vector<double>(m.num_hexes(), 2.0);
  m.point_fields()["t"] = std::vector<double>(m.num_vertices(), 0.125);
  std::string files;
  for (const Out& o : volume_outputs()) {
    write_mesh(tmp.file(o.name), m, o.opt);
    files += " '" + tmp.file(o.name) + "'";
  }
  run_helper("dump" + files, tmp.file("dump.log"));
  for (const Out& o : volume_outputs()) {
    INFO(o.name);
    const Dump d = load_dump(tmp.file(o.name));
    CHECK(differing_points(d.points, m.points()) == 0);
    CHECK(cell_mismatches(d, m.hexes()) == 0);
  }
}

TEST_CASE("meshio reads every quad file HexFlow writes with identical points (0 differ) and quads (0 differ)",
          "[io][interop]") {
  TempDir tmp;
  const QuadMesh m = hexflow::test::grid_quad(4, 3);
  std::vector<Out> outs = volume_outputs();
  WriteOptions o;
  outs.push_back({"s.obj", o});
  outs.push_back({"a.ply", o});
  o.binary = true;
  outs.push_back({"b.ply", o});
  // Not .off: meshio's OFF reader reads triangles only.
  std::string files;
  for (const Out& x : outs) {
    write_mesh(tmp.file(x.name), m, x.opt);
    files += " '" + tmp.file(x.name) + "'";
  }
  run_helper("dump" + files, tmp.file("dump.log"));
  for (const Out& x : outs) {
    INFO(x.name);
    const Dump d = load_dump(tmp.file(x.name));
    CHECK(differing_points(d.points, m.points()) == 0);
    CHECK(cell_mismatches(d, m.quads()) == 0);
  }
}

namespace {
struct MeshioOut {
  const char* name;
  const char* writer;
  const char* options;
};
const MeshioOut kMeshioOutputs[] = {
    {"m51b.vtk", "vtk", "binary=True"},
    {"m51a.vtk", "vtk", "binary=False"},
    {"m42b.vtk", "vtk", "binary=True,fmt_version=4.2"},
    {"m42a.vtk", "vtk", "binary=False,fmt_version=4.2"},
    {"mb.vtu", "vtu", "binary=True,compression=None"},
    {"ma.vtu", "vtu", "binary=False"},
    {"mz.vtu", "vtu", "binary=True,compression=zlib"},
    {"mz64.vtu", "vtu", "binary=True,compression=zlib,header_type=UInt64"},
    {"m22.msh", "gmsh", "fmt_version=2.2,binary=False"},
    {"m41.msh", "gmsh", "fmt_version=4.1,binary=False"},
    {"m.mesh", "medit", ""},
    {"mb41.msh", "gmsh", "fmt_version=4.1,binary=True"},
    {"m.inp", "abaqus", ""},
};

// meshio writes each output from `src`; returns nothing, REQUIREs success.
void meshio_write_all(const TempDir& tmp, const std::string& src, const std::vector<MeshioOut>& outs) {
  std::string specs;
  for (const MeshioOut& o : outs) specs += " '" + tmp.file(o.name) + ":" + o.writer + ":" + o.options + "'";
  run_helper("write '" + src + "'" + specs, tmp.file("write.log"));
}
}  // namespace

TEST_CASE("HexFlow reads every hex file meshio writes with identical points (0 differ) and hexes (0 differ)",
          "[io][interop]") {
  TempDir tmp;
  // Large enough for several 32 KiB zlib blocks with dynamic Huffman codes in the .vtu files.
  const HexMesh m = hexflow::test::grid_hex(12, 12, 12);
  write_mesh(tmp.file("src.vtk"), m);
  const std::vector<MeshioOut> outs(std::begin(kMeshioOutputs), std::end(kMeshioOutputs));
  meshio_write_all(tmp, tmp.file("src.vtk"), outs);
  for (const MeshioOut& o : outs) {
    INFO(o.name << " " << o.options);
    const HexMesh r = read_hex_mesh(tmp.file(o.name));
    // Compared with what meshio itself reads from its file (its ASCII VTU writer rounds).
    const Dump d = load_dump(tmp.file(o.name));
    CHECK(differing_points(r.points(), d.points) == 0);
    CHECK(cell_mismatches(d, r.hexes()) == 0);
    CHECK(r.hexes() == m.hexes());
  }
}

TEST_CASE("HexFlow reads every quad file meshio writes with identical points (0 differ) and quads (0 differ)",
          "[io][interop]") {
  TempDir tmp;
  const QuadMesh m = hexflow::test::grid_quad(4, 3);
  write_mesh(tmp.file("src.vtk"), m);
  std::vector<MeshioOut> outs(std::begin(kMeshioOutputs), std::end(kMeshioOutputs));
  outs.push_back({"m.obj", "obj", ""});
  outs.push_back({"mb.ply", "ply", "binary=True"});
  outs.push_back({"ma.ply", "ply", "binary=False"});
  // Not .off: meshio's OFF writer skips quads.
  meshio_write_all(tmp, tmp.file("src.vtk"), outs);
  for (const MeshioOut& o : outs) {
    INFO(o.name << " " << o.options);
    const QuadMesh r = read_quad_mesh(tmp.file(o.name));
    const Dump d = load_dump(tmp.file(o.name));
    CHECK(differing_points(r.points(), d.points) == 0);
    CHECK(cell_mismatches(d, r.quads()) == 0);
    CHECK(r.quads() == m.quads());
  }
}

TEST_CASE("gmsh opens HexFlow's .msh 2.2, 4.1 and binary 4.1 files without an error (exit code 0)", "[io][interop]") {
  TempDir tmp;
  REQUIRE(std::filesystem::exists("/usr/bin/gmsh"));
  HexMesh m = hexflow::test::grid_hex(3, 2, 2);
  m.cell_fields()["gmsh:physical"] = std::vector<double>(m.num_hexes(), 4.0);
  const QuadMesh q = hexflow::test::grid_quad(3, 3);
  for (const char* v : {"2.2", "4.1", "4.1b"}) {
    WriteOptions o;
    o.gmsh_version = std::string(v).substr(0, 3);
    o.binary = std::string(v) == "4.1b";
    for (int kind = 0; kind < 2; ++kind) {
      const std::string path = tmp.file(std::string("g") + v + (kind ? "q" : "h") + ".msh");
      if (kind) write_mesh(path, q, o);
      else write_mesh(path, m, o);
      const std::string log = path + ".log";
      const int rc = hexflow::test::run("/usr/bin/gmsh -check '" + path + "' < /dev/null", log);
      const std::string out = hexflow::test::read_text(log);
      INFO(path << "\n" << out);
      CHECK(rc == 0);
      CHECK(out.find("Error") == std::string::npos);
      // Gmsh re-writes it; HexFlow reads the result back with the same number of elements.
      const std::string back = tmp.file(std::string("back") + v + (kind ? "q" : "h") + ".msh");
      CHECK(hexflow::test::run("/usr/bin/gmsh '" + path + "' -0 -format msh22 -o '" + back + "' < /dev/null",
                               log) == 0);
      const ReadResult r = read_mesh(back);
      CHECK((kind ? r.quad.num_quads() : r.hex.num_hexes()) == (kind ? q.num_quads() : m.num_hexes()));
    }
  }
}

TEST_CASE("VTK 9 with its default reader settings sees all 5 cell fields of .vtk (4.2 ASCII, 5.1 binary) and .vtu, exactly, with scaled_jacobian the active scalar",
          "[io][interop]") {
  TempDir tmp;
  HexMesh m = hexflow::test::grid_hex(3, 2, 2);
  const std::size_t n = m.num_hexes();
  std::vector<double> sj(n), cond(n), oddy(n), inv(n, 0.0), deg(n, 0.0);
  for (std::size_t e = 0; e < n; ++e) {
    sj[e] = 1.0 / (3.0 + static_cast<double>(e));  // not exact in decimal
    cond[e] = 1.0 + 0.1 * static_cast<double>(e);
    oddy[e] = 0.7 * static_cast<double>(e);
  }
  inv[1] = 1;
  m.cell_fields() = {{"scaled_jacobian", sj}, {"condition", cond}, {"oddy", oddy}, {"inverted", inv},
                     {"degenerate", deg}};
  std::string files;
  const std::vector<std::pair<std::string, WriteOptions>> outs = [] {
    WriteOptions a, b, c;
    b.binary = true;
    b.vtk_legacy_51 = true;
    c.binary = true;
    return std::vector<std::pair<std::string, WriteOptions>>{{"a42.vtk", a}, {"b51.vtk", b}, {"c.vtu", c}};
  }();
  for (const auto& [name, o] : outs) {
    write_mesh(tmp.file(name), m, o);
    files += " '" + tmp.file(name) + "'";
  }
  run_helper("fields" + files, tmp.file("vtkf.log"), "vtk_check.py");
  for (const auto& [name, o] : outs) {
    INFO(name);
    std::istringstream in(hexflow::test::read_text(tmp.file(name) + ".fields.txt"));
    std::string active;
    std::getline(in, active);
    CHECK(active == "scaled_jacobian");
    std::map<std::string, std::vector<double>> got;
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream ls(line);
      std::string field, v;
      ls >> field;
      while (ls >> v) got[field].push_back(std::strtod(v.c_str(), nullptr));
    }
    REQUIRE(got.size() == 5);
    for (const auto& [field, values] : m.cell_fields()) CHECK(got[field] == values);
  }
}

TEST_CASE("VTK 9 (ParaView's reader) reads HexFlow's .vtk and .vtu with identical points and cells, and back",
          "[io][interop]") {
  TempDir tmp;
  HexMesh m = hexflow::test::grid_hex(12, 12, 12);
  m.cell_fields()["material"] = std::vector<double>(m.num_hexes(), 3.0);
  m.point_fields()["t"] = std::vector<double>(m.num_vertices(), 0.25);
  std::string files;
  std::vector<std::string> names;
  for (const Out& o : volume_outputs()) {
    const std::string n = o.name;
    if (n.find(".vtk") == std::string::npos && n.find(".vtu") == std::string::npos) continue;
    write_mesh(tmp.file(n), m, o.opt);
    files += " '" + tmp.file(n) + "'";
    names.push_back(n);
  }
  run_helper("read" + files, tmp.file("vtk.log"), "vtk_check.py");
  for (const std::string& n : names) {
    INFO(n);
    const Dump d = load_dump(tmp.file(n));
    CHECK(differing_points(d.points, m.points()) == 0);
    CHECK(cell_mismatches(d, m.hexes()) == 0);
  }
  // VTK writes it in its own layouts (appended zlib-compressed raw VTU by default); HexFlow reads
  // the same points and cells as VTK does.
  run_helper("write '" + tmp.file("a42.vtk") + "' '" + tmp.path.string() + "'", tmp.file("vtkw.log"), "vtk_check.py");
  for (const char* n : {"vtk_default.vtu", "vtk_base64.vtu", "vtk_ascii.vtu", "vtk_51b.vtk", "vtk_42a.vtk"}) {
    INFO(n);
    const HexMesh r = read_hex_mesh(tmp.file(n));
    const Dump d = load_dump(tmp.file(n));
    CHECK(differing_points(r.points(), d.points) == 0);
    CHECK(cell_mismatches(d, r.hexes()) == 0);
    CHECK(r.hexes() == m.hexes());
    CHECK(r.cell_fields().count("material") == 1);
  }
}

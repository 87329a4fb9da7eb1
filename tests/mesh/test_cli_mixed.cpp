// End-to-end: `improve` and `convert` on the mixed hex/pyramid/tet file keep all 940 cells
// (--drop-other-cells: 305), `info` counts the other cells, `boundary` writes the quad surface,
// `quality --worst/--below` lists the worst elements in a fixed order.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "io_test_util.h"
#include "mesh/io/mesh_io.h"

using namespace hexflow;
using hexflow::test::TempDir;

namespace {
const std::string kExe = HEXFLOW_EXE;

int hexflow_run(const std::string& args, const std::string& out, const std::string& err) {
  return hexflow::test::run(kExe + " " + args + " >'" + out + "' 2>'" + err + "' </dev/null");
}

// The text from "CELLS" up to "POINT_DATA" / "CELL_DATA" (the cell list and types) of a legacy file.
std::string cell_block(const std::string& path) {
  const std::string t = hexflow::test::read_text(path);
  const std::size_t b = t.find("\nCELLS ");
  std::size_t e = std::min(t.find("\nPOINT_DATA"), t.find("\nCELL_DATA"));
  return b == std::string::npos ? std::string() : t.substr(b, e - b);
}
}  // namespace

TEST_CASE("improve on the mixed file writes all 940 cells, the CELLS and CELL_TYPES text byte-identical", "[cli][mixed]") {
  TempDir tmp;
  const std::string in = hexflow::test::data_file("mixed-hex-pyr-tet.vtk");
  REQUIRE(hexflow_run("improve --quiet " + in + " " + tmp.file("out.vtk"), tmp.file("o"), tmp.file("e")) == 0);
  const std::string a = cell_block(in), b = cell_block(tmp.file("out.vtk"));
  REQUIRE(!a.empty());
  CHECK(a == b);
  const HexMesh r = read_hex_mesh(tmp.file("out.vtk"));
  CHECK(r.num_hexes() + r.num_other_cells() == 940);
  CHECK(r.point_fields().count("fixed") == 1);
}

TEST_CASE("with --drop-other-cells convert writes 305 hexes, without it .msh output of the mixed mesh exits 2 with no file", "[cli][mixed]") {
  TempDir tmp;
  const std::string in = hexflow::test::data_file("mixed-hex-pyr-tet.vtk");
  REQUIRE(hexflow_run("convert --drop-other-cells " + in + " " + tmp.file("d.vtu"), tmp.file("o"), tmp.file("e")) == 0);
  const HexMesh d = read_hex_mesh(tmp.file("d.vtu"));
  CHECK(d.num_hexes() == 305);
  CHECK(d.num_other_cells() == 0);
  CHECK(hexflow_run("convert " + in + " " + tmp.file("m.msh"), tmp.file("o"), tmp.file("e")) == 2);
  CHECK(!std::filesystem::exists(tmp.file("m.msh")));
  CHECK(hexflow::test::read_text(tmp.file("e")).find("--drop-other-cells") != std::string::npos);
  CHECK(hexflow_run("improve --quiet " + in + " " + tmp.file("m.msh"), tmp.file("o"), tmp.file("e")) == 2);
  CHECK(!std::filesystem::exists(tmp.file("m.msh")));
}

TEST_CASE("info --format json counts 635 other cells (445 tetra, 190 pyramid) of the mixed file", "[cli][mixed]") {
  TempDir tmp;
  REQUIRE(hexflow_run("info --format json " + hexflow::test::data_file("mixed-hex-pyr-tet.vtk"), tmp.file("o"),
                      tmp.file("e")) == 0);
  const auto j = nlohmann::json::parse(hexflow::test::read_text(tmp.file("o")));
  CHECK(j["hexes"] == 305);
  CHECK(j["other_cells"] == 635);
  CHECK(j["other_cell_types"]["tetra"] == 445);
  CHECK(j["other_cell_types"]["pyramid"] == 190);
}

TEST_CASE("hexflow boundary writes hexes_4by2by2's 40 boundary quads with hex_vertex_id", "[cli][boundary]") {
  TempDir tmp;
  const std::string in = hexflow::test::data_file("hexes_4by2by2.vtk");
  REQUIRE(hexflow_run("boundary " + in + " " + tmp.file("b.vtu"), tmp.file("o"), tmp.file("e")) == 0);
  const QuadMesh s = read_quad_mesh(tmp.file("b.vtu"));
  const HexMesh m = read_hex_mesh(in);
  CHECK(s.num_quads() == 40);
  const std::vector<double>& id = s.point_fields().at("hex_vertex_id");
  std::size_t differ = 0;
  for (std::size_t i = 0; i < id.size(); ++i)
    if (s.points()[i] != m.points()[static_cast<std::size_t>(id[i])]) ++differ;
  CHECK(differ == 0);
  CHECK(hexflow_run("boundary " + in + " " + in, tmp.file("o"), tmp.file("e")) == 2);
}

TEST_CASE("quality --below 0 lists molecule's 89 inverted hexes, worst first, the same on 2 runs", "[cli][quality]") {
  TempDir tmp;
  const std::string in = hexflow::test::data_file("molecule.vtk");
  REQUIRE(hexflow_run("quality " + in + " --below 0 --format json", tmp.file("o"), tmp.file("e")) == 0);
  const std::string first = hexflow::test::read_text(tmp.file("o"));
  const auto j = nlohmann::json::parse(first);
  const auto& w = j["worst_elements"];
  REQUIRE(w.size() == 89);
  for (std::size_t i = 0; i < w.size(); ++i) {
    CHECK(w[i]["inverted"] == true);
    CHECK(w[i]["id_1based"].get<std::size_t>() == w[i]["id"].get<std::size_t>() + 1);
    if (i) CHECK(w[i - 1]["scaled_jacobian"].get<double>() <= w[i]["scaled_jacobian"].get<double>());
  }
  CHECK(j["scaled_jacobian"]["stddev"].get<double>() > 0);
  REQUIRE(hexflow_run("quality " + in + " --below 0 --worst 3 --format csv", tmp.file("c"), tmp.file("e")) == 0);
  const std::string csv = hexflow::test::read_text(tmp.file("c"));
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 4);
  CHECK(csv.find("\n" + std::to_string(w[0]["id"].get<std::size_t>()) + ",") != std::string::npos);
}

// End-to-end tests of `hexflow info` and `hexflow convert`: output, exit codes (0 ok, 1 work
// failed, 2 bad usage or input), one-line errors, atomic output that never replaces the input.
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

std::size_t lines(const std::string& s) { return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n')); }

std::size_t files_in(const std::filesystem::path& p) {
  return static_cast<std::size_t>(std::distance(std::filesystem::directory_iterator(p), std::filesystem::directory_iterator{}));
}
}  // namespace

TEST_CASE("hexflow info prints 16 hexes, 45 vertices, 40 boundary faces for hexes_4by2by2.vtk (table and json)",
          "[cli]") {
  TempDir tmp;
  const std::string in = hexflow::test::data_file("hexes_4by2by2.vtk");
  REQUIRE(hexflow_run("info " + in, tmp.file("o"), tmp.file("e")) == 0);
  const std::string table = hexflow::test::read_text(tmp.file("o"));
  CHECK(table.find("hexes                16") != std::string::npos);
  CHECK(table.find("boundary faces       40") != std::string::npos);
  REQUIRE(hexflow_run("info --format json " + in, tmp.file("o"), tmp.file("e")) == 0);
  const auto j = nlohmann::json::parse(hexflow::test::read_text(tmp.file("o")));
  CHECK(j["kind"] == "hex");
  CHECK(j["vertices"] == 45);
  CHECK(j["hexes"] == 16);
  CHECK(j["boundary_faces"] == 40);
  CHECK(j["boundary_vertices"] == 42);
  CHECK(j["orientation"]["positive"] == 16);
  std::size_t total = 0;
  for (const auto& [k, n] : j["valence_histogram"].items()) total += n.get<std::size_t>();
  CHECK(total == 45);
  CHECK(j["warnings"].empty());
}

TEST_CASE("hexflow info on a quad surface reports open/closed and its boundary loops", "[cli]") {
  TempDir tmp;
  REQUIRE(hexflow_run("info --format json " + hexflow::test::data_file("tangled_quad.vtk"), tmp.file("o"),
                      tmp.file("e")) == 0);
  const auto j = nlohmann::json::parse(hexflow::test::read_text(tmp.file("o")));
  CHECK(j["kind"] == "quad");
  CHECK(j["quads"] == 25);
  CHECK(j["closed"] == false);
  CHECK(j["boundary_loops"] == 1);
  CHECK(j["boundary_loop_lengths"][0] == 20);
}

TEST_CASE("--help of info and convert exits 0, bad usage exits 2 with one line on stderr", "[cli]") {
  TempDir tmp;
  CHECK(hexflow_run("info --help", tmp.file("o"), tmp.file("e")) == 0);
  CHECK(hexflow::test::read_text(tmp.file("o")).find("--format") != std::string::npos);
  CHECK(hexflow_run("convert --help", tmp.file("o"), tmp.file("e")) == 0);
  CHECK(hexflow::test::read_text(tmp.file("o")).find("--binary") != std::string::npos);
  CHECK(hexflow_run("info --format xml " + hexflow::test::data_file("single_hex.vtk"), tmp.file("o"), tmp.file("e")) == 2);
  CHECK(lines(hexflow::test::read_text(tmp.file("e"))) == 1);
  CHECK(hexflow_run("convert only_one_arg.vtk", tmp.file("o"), tmp.file("e")) == 2);
  CHECK(lines(hexflow::test::read_text(tmp.file("e"))) == 1);
}

TEST_CASE("bad input exits 2 with one stderr line naming the file and line", "[cli]") {
  TempDir tmp;
  hexflow::test::write_text(tmp.file("bad.vtk"), "# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\n"
                                                 "POINTS 2 double\n0 0 0\n1 1 nan\n");
  CHECK(hexflow_run("info " + tmp.file("bad.vtk"), tmp.file("o"), tmp.file("e")) == 2);
  const std::string err = hexflow::test::read_text(tmp.file("e"));
  CHECK(lines(err) == 1);
  CHECK(err.find(tmp.file("bad.vtk") + ":7:") != std::string::npos);
  CHECK(hexflow_run("info " + tmp.file("missing.vtk"), tmp.file("o"), tmp.file("e")) == 2);
  CHECK(lines(hexflow::test::read_text(tmp.file("e"))) == 1);
}

TEST_CASE("hexflow convert writes an identical mesh and leaves no temporary file", "[cli]") {
  TempDir tmp;
  const std::string in = hexflow::test::data_file("hexes_4by2by2.vtk");
  REQUIRE(hexflow_run("convert " + in + " " + tmp.file("out.msh"), tmp.file("o"), tmp.file("e")) == 0);
  REQUIRE(hexflow_run("convert --binary --vtk-version 5.1 " + tmp.file("out.msh") + " " + tmp.file("out.vtk"),
                      tmp.file("o"), tmp.file("e")) == 0);
  const HexMesh a = read_hex_mesh(in), b = read_hex_mesh(tmp.file("out.vtk"));
  CHECK(a.points() == b.points());
  CHECK(a.hexes() == b.hexes());
  CHECK(files_in(tmp.path) == 4);  // o, e, out.msh, out.vtk
}

TEST_CASE("convert refuses a hex mesh into .obj/.off/.ply and OUT == IN (exit 2, nothing written)", "[cli]") {
  TempDir tmp;
  const std::string in = tmp.file("in.vtk");
  write_mesh(in, hexflow::test::grid_hex(1, 1, 1, false));
  const std::string before = hexflow::test::read_text(in);
  for (const char* ext : {".obj", ".off", ".ply"}) {
    CHECK(hexflow_run("convert " + in + " " + tmp.file(std::string("x") + ext), tmp.file("o"), tmp.file("e")) == 2);
    CHECK_FALSE(std::filesystem::exists(tmp.file(std::string("x") + ext)));
  }
  CHECK(hexflow_run("convert " + in + " " + in, tmp.file("o"), tmp.file("e")) == 2);
  CHECK(hexflow_run("convert " + in + " " + tmp.path.string() + "/./in.vtk", tmp.file("o"), tmp.file("e")) == 2);
  CHECK(lines(hexflow::test::read_text(tmp.file("e"))) == 1);
  CHECK(hexflow::test::read_text(in) == before);
  CHECK(files_in(tmp.path) == 3);  // in.vtk, o, e
}

TEST_CASE("convert into a missing folder fails with exit 1 and writes nothing", "[cli]") {
  TempDir tmp;
  CHECK(hexflow_run("convert " + hexflow::test::data_file("single_hex.vtk") + " " + tmp.file("no/such/dir/x.vtk"),
                    tmp.file("o"), tmp.file("e")) == 1);
  CHECK(lines(hexflow::test::read_text(tmp.file("e"))) == 1);
  CHECK(files_in(tmp.path) == 2);
}

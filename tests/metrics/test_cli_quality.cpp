// End to end: `hexflow quality MESH [--format table|csv|json] [--cells OUT]`.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <sys/wait.h>

#include "mesh/io/mesh_io.h"
#include "metrics/mesh_quality.h"

using namespace hexflow;
namespace fs = std::filesystem;

namespace {

struct Tmp {
  fs::path dir;
  Tmp() {
    std::random_device rd;
    dir = fs::temp_directory_path() / ("hexflow_quality_test_" + std::to_string(rd()));
    fs::create_directories(dir);
  }
  ~Tmp() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  std::string file(const std::string& name) const { return (dir / name).string(); }
};

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Exit code of `hexflow ARGS`, stdout into *out.
int quality(const std::string& args, const Tmp& tmp, std::string* out = nullptr) {
  const std::string o = tmp.file("stdout"), e = tmp.file("stderr");
  const int status = std::system((std::string(HEXFLOW_EXE) + " quality " + args + " >'" + o +
                                  "' 2>'" + e + "' </dev/null")
                                     .c_str());
  if (out) *out = read_text(o);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string data(const std::string& name) { return std::string(HEXFLOW_DATA_DIR) + "/" + name; }

}  // namespace

TEST_CASE("hexflow quality --format json on hex_5_tangled gives 125 hexes, 36 inverted, worst SJ -0.865 (VTK's figures)",
          "[cli]") {
  Tmp tmp;
  std::string out;
  REQUIRE(quality("--format json " + data("hex_5_tangled.vtk"), tmp, &out) == 0);
  const auto j = nlohmann::json::parse(out);
  CHECK(j["elements"] == 125);
  CHECK(j["inverted"] == 36);
  CHECK(j["degenerate"] == 0);
  CHECK(j["scaled_jacobian"]["worst"].get<double>() == Approx(-0.8654).margin(5e-4));
  for (const char* m : {"scaled_jacobian", "condition", "oddy"})
    for (const char* k : {"best", "average", "worst"}) CHECK(j[m].contains(k));
  CHECK(j["timing"]["read_seconds"].get<double>() >= 0);
  CHECK(j["timing"]["metrics_seconds"].get<double>() >= 0);
}

TEST_CASE("hexflow quality --cells writes a .vtu whose cell fields equal the library's values for all 125 hexes",
          "[cli]") {
  Tmp tmp;
  const std::string cells = tmp.file("cells.vtu");
  REQUIRE(quality(data("hex_5_tangled.vtk") + " --cells " + cells, tmp) == 0);
  const HexMesh back = read_hex_mesh(cells);
  const auto q = hex_mesh_quality(read_hex_mesh(data("hex_5_tangled.vtk")));
  const Fields& f = back.cell_fields();
  for (const char* name : {"scaled_jacobian", "condition", "oddy", "inverted"}) {
    INFO(name);
    REQUIRE(f.count(name) == 1);
    REQUIRE(f.at(name).size() == 125);
  }
  int differ = 0, inverted = 0;
  for (std::size_t h = 0; h < q.size(); ++h) {
    differ += std::abs(f.at("scaled_jacobian")[h] - q[h].scaled_jacobian) > 1e-12 * std::abs(q[h].scaled_jacobian);
    differ += std::abs(f.at("condition")[h] - q[h].condition) > 1e-12 * std::abs(q[h].condition);
    differ += std::abs(f.at("oddy")[h] - q[h].oddy) > 1e-12 * std::abs(q[h].oddy);
    inverted += f.at("inverted")[h] == 1.0;
  }
  CHECK(differ == 0);
  CHECK(inverted == 36);
}

TEST_CASE("hexflow quality prints one table row and one csv row, quads of tangled_quad: 25 quads, 2 inverted",
          "[cli]") {
  Tmp tmp;
  std::string out;
  REQUIRE(quality("--format csv " + data("tangled_quad.vtk"), tmp, &out) == 0);
  std::istringstream lines(out);
  std::string header, row, extra;
  std::getline(lines, header);
  std::getline(lines, row);
  CHECK(header.rfind("mesh,element,elements,inverted,degenerate,scaled_jacobian_best", 0) == 0);
  CHECK(row.rfind("tangled_quad.vtk,quad,25,2,0,", 0) == 0);
  CHECK_FALSE(std::getline(lines, extra));
  REQUIRE(quality(data("tangled_quad.vtk"), tmp, &out) == 0);
  CHECK(out.find("tangled_quad.vtk") != std::string::npos);
  CHECK(out.find("non-degenerate") != std::string::npos);
}

TEST_CASE("hexflow quality exits 2 on bad usage: --cells to .obj, unknown --format, missing mesh",
          "[cli]") {
  Tmp tmp;
  CHECK(quality(data("hex_5_tangled.vtk") + " --cells " + tmp.file("x.obj"), tmp) == 2);
  CHECK_FALSE(fs::exists(tmp.file("x.obj")));
  CHECK(quality(data("hex_5_tangled.vtk") + " --format xml", tmp) == 2);
  CHECK(quality(tmp.file("missing.vtk"), tmp) == 2);
}

// The load-time checks' warnings as the commands print them (mesh/validate.h), on the reproducers
// of data/bad-inputs/.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/drivers/cli_support.h"

namespace {

std::string bad_input(const std::string& name) {
  return std::string(HEXFLOW_DATA_DIR) + "/bad-inputs/" + name;
}

nlohmann::json info(const fs::path& d, const std::string& file) {
  REQUIRE(hexflow(d, "info " + q(file) + " --format json") == 0);
  return nlohmann::json::parse(slurp(d / "stdout.txt"));
}

std::string warnings_of(const nlohmann::json& j) {
  std::string w;
  for (const auto& x : j["warnings"]) w += x.get<std::string>() + "\n";
  return w;
}

}  // namespace

TEST_CASE("a mirrored 27-hex grid is flipped with the warning 'all 27 hexes were negatively oriented', 0 inverted after",
          "[drivers][validate]") {
  const fs::path d = scratch("flip_count");
  const std::string in = bad_input("all_negative_grid_flip_message_says_0.vtk");
  CHECK(warnings_of(info(d, in)).find("all 27 hexes are negatively oriented") != std::string::npos);
  REQUIRE(hexflow(d, "convert " + q(in) + " " + q(d / "out.vtu") + " --fix-orientation") == 0);
  const std::string err = slurp(d / "stderr.txt");
  CHECK(err.find("all 27 hexes were negatively oriented; flipped") != std::string::npos);
  REQUIRE(hexflow(d, "quality " + q(d / "out.vtu") + " --format json") == 0);
  CHECK(nlohmann::json::parse(slurp(d / "stdout.txt"))["inverted"] == 0);
  fs::remove_all(d);
}

TEST_CASE("two hexes sharing only one vertex give a warning naming 1 non-manifold vertex (vertex 6)",
          "[drivers][validate]") {
  const fs::path d = scratch("pinch");
  const std::string w = warnings_of(info(d, bad_input("two_hexes_sharing_one_vertex_no_warning.vtk")));
  CHECK(w.find("1 non-manifold vertices (hexes meet there at the vertex only; vertices 6)") !=
        std::string::npos);
  // A plain grid has none, and two hexes sharing a face have none.
  REQUIRE(hexflow(d, "generate grid " + q(d / "g.vtu") + " --n 3") == 0);
  CHECK(warnings_of(info(d, (d / "g.vtu").string())).find("non-manifold") == std::string::npos);
  fs::remove_all(d);
}

TEST_CASE("a 64-hex grid whose points were never merged warns of 117 places with coincident vertices, and improve says that their 117 groups stay fixed",
          "[drivers][validate]") {
  const fs::path d = scratch("unmerged");
  const std::string in = bad_input("exploded_unmerged_grid_no_warning.mesh");
  const std::string w = warnings_of(info(d, in));
  CHECK(w.find("vertices lie at 117 places shared by two or more vertices") != std::string::npos);
  REQUIRE(hexflow(d, "improve " + q(in) + " " + q(d / "out.mesh") + " --report " + q(d / "r.json") + kFast) == 0);
  CHECK(slurp(d / "stderr.txt").find("117 groups of coincident vertices were never merged") != std::string::npos);
  const auto r = nlohmann::json::parse(slurp(d / "r.json"));
  CHECK(r["coincident_vertex_groups"] == 117);
  // A merged grid has no such warning.
  REQUIRE(hexflow(d, "generate grid " + q(d / "g.vtu") + " --n 4") == 0);
  CHECK(warnings_of(info(d, (d / "g.vtu").string())).find("places shared") == std::string::npos);
  fs::remove_all(d);
}

TEST_CASE("a perfect 27-hex grid at 1e-200 spacing reads as 27 positive hexes, 0 degenerate, and quality reports 0 inverted",
          "[drivers][validate]") {
  const fs::path d = scratch("tiny_grid");
  const std::string in = bad_input("perfect_grid_1e-200_reported_inverted.vtk");
  const auto j = info(d, in);
  CHECK(j["orientation"]["positive"] == 27);
  CHECK(j["orientation"]["degenerate"] == 0);
  CHECK(j["warnings"].empty());
  REQUIRE(hexflow(d, "quality " + q(in) + " --format json") == 0);
  const auto qj = nlohmann::json::parse(slurp(d / "stdout.txt"));
  CHECK(qj["inverted"] == 0);
  CHECK(qj["degenerate"] == 0);
  CHECK(std::abs(qj["scaled_jacobian"]["worst"].get<double>() - 1) < 1e-13);
  fs::remove_all(d);
}

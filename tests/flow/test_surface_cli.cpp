// `hexflow improve IN OUT --mode flow` on quad surfaces, end to end through the executable.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "mesh/generators.h"
#include "mesh/io/mesh_io.h"

using namespace hexflow;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("hexflow_test_surface_cli_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

int run(const std::string& args) {
  const std::string cmd = std::string("\"") + HEXFLOW_EXE + "\" " + args + " > /dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// The report of the flow stage inside the command's report.
nlohmann::json flow_report(const fs::path& file) {
  std::ifstream in(file);
  const nlohmann::json j = nlohmann::json::parse(in);
  for (const auto& s : j.at("stages"))
    if (s.at("name") == "flow") return s.at("report");
  FAIL("no flow stage in " << file);
  return {};
}

double radius_sd(const QuadMesh& m) {
  double mean = 0, sd = 0;
  for (const Vec3& p : m.points()) mean += p.norm();
  mean /= m.num_vertices();
  for (const Vec3& p : m.points()) sd += (p.norm() - mean) * (p.norm() - mean);
  return std::sqrt(sd / m.num_vertices());
}

}  // namespace

TEST_CASE("hexflow improve --mode flow keeps a quad surface: every vertex within 1e-9 diagonal of "
          "the input, quality and volume reported", "[flow][cli]") {
  const fs::path d = temp_dir("keep");
  QuadMesh m = make_cube_sphere(12, 1.0);
  add_normal_noise(m, 0.02, 1.0, 3);
  write_mesh((d / "in.vtk").string(), m);
  const std::string in = (d / "in.vtk").string(), out = (d / "out.vtk").string();
  REQUIRE(run("improve " + in + " " + out + " --mode flow --report " + (d / "r.json").string()) == 0);
  const nlohmann::json r = flow_report(d / "r.json");
  for (const char* key : {"quality_before", "quality_after", "volume_before", "volume_after",
                          "volume_change_relative", "normal_steps", "tangent_steps", "moves",
                          "max_distance_to_input"})
    CHECK(r.contains(key));
  CHECK(r["normal_steps"].empty());
  CHECK(r["tangent_steps"].size() >= 1);
  CHECK(r["max_distance_to_input_relative"].get<double>() < 1e-9);
  CHECK(r["quality_after"]["scaled_jacobian"]["worst"].get<double>() >=
        r["quality_before"]["scaled_jacobian"]["worst"].get<double>());
  const QuadMesh o = read_quad_mesh(out);
  REQUIRE(o.num_vertices() == m.num_vertices());
}

TEST_CASE("hexflow improve --mode flow --denoise on a noisy sphere: radius spread falls >= 4x, volume "
          "within 0.1 %", "[flow][cli]") {
  const fs::path d = temp_dir("denoise");
  QuadMesh m = make_cube_sphere(20, 1.0);
  add_normal_noise(m, 0.02, 1.0, 8);
  const std::string in = (d / "in.vtk").string(), out = (d / "out.vtk").string();
  write_mesh(in, m);
  REQUIRE(run("improve " + in + " " + out + " --mode flow --denoise --report " + (d / "r.json").string()) == 0);
  const QuadMesh o = read_quad_mesh(out);
  INFO("radius sd " << radius_sd(m) << " -> " << radius_sd(o));
  CHECK(radius_sd(m) / radius_sd(o) >= 4);
  CHECK(std::abs(enclosed_volume(o) / enclosed_volume(m) - 1) < 1e-3);
  const nlohmann::json r = flow_report(d / "r.json");
  CHECK(r["normal_steps"].size() == 20);
  CHECK(r["inverted_after"].get<int>() == 0);
}

TEST_CASE("hexflow improve --mode flow rejects a feature angle of 200 degrees with exit code 2 and "
          "writes nothing", "[flow][cli]") {
  const fs::path d = temp_dir("bad");
  write_mesh((d / "in.vtk").string(), make_cube_sphere(4, 1.0));
  const std::string out = (d / "out.vtk").string();
  CHECK(run("improve " + (d / "in.vtk").string() + " " + out + " --mode flow --feature-angle 200") == 2);
  CHECK(!fs::exists(out));
}

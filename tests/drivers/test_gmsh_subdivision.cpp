// gmsh's all-hex subdivision (-3, Mesh.SubdivisionAlgorithm 2, Mesh.RecombineAll 1) of a CAD-like
// part with a curved face: a plate with a round hole. Gmsh numbers some of the hexes it writes
// mirrored against their neighbours (docs/METHOD.md §1); reading reorders them, and the result
// has every shared face run opposite ways in its two hexes, a boundary that is one consistently
// oriented closed surface, and the inverted hexes the optimiser can then untangle.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/drivers/cli_support.h"

namespace {
// cli_support.h's hexflow(), named before the namespace hexflow is declared (the two would be
// ambiguous below).
int (*const run_hexflow)(const fs::path&, const std::string&) = hexflow;
}  // namespace

#include "mesh/io/mesh_io.h"
#include "metrics/mesh_quality.h"

using hexflow::Hex;
using hexflow::HexMesh;
using hexflow::MeshKind;
using hexflow::QuadMesh;
using hexflow::ReadOptions;
using hexflow::ReadResult;

namespace {

// The plate 2 x 1 x 0.5 with a hole of radius 0.3 through it, meshed by gmsh at size factor 6
// (about 6,600 hexes, some hundreds of them inverted and some hundreds numbered mirrored with
// Debian 12's gmsh 4.11).
fs::path gmsh_plate(const fs::path& d) {
  REQUIRE(fs::exists("/usr/bin/gmsh"));
  const fs::path geo = d / "plate.geo", msh = d / "plate.msh";
  std::ofstream(geo) << "SetFactory(\"OpenCASCADE\");\n"
                        "Box(1) = {0, 0, 0, 2, 1, 0.5};\n"
                        "Cylinder(2) = {1, 0.5, -1, 0, 0, 3, 0.3};\n"
                        "BooleanDifference(3) = { Volume{1}; Delete; }{ Volume{2}; Delete; };\n";
  const std::string cmd = "/usr/bin/gmsh " + q(geo) +
                          " -3 -clscale 6 -setnumber Mesh.SubdivisionAlgorithm 2 -setnumber "
                          "Mesh.RecombineAll 1 -o " + q(msh) + " > " + q(d / "gmsh.log") +
                          " 2>&1 < /dev/null";
  REQUIRE(std::system(cmd.c_str()) == 0);
  return msh;
}

ReadResult read_as_is(const fs::path& p) {
  ReadOptions o;
  o.validation.fix_orientation = false;
  return hexflow::read_mesh(p.string(), o);
}

std::vector<std::array<int, 8>> sorted_cells(const HexMesh& m) {
  std::vector<std::array<int, 8>> out;
  for (const Hex& h : m.hexes()) {
    std::array<int, 8> s;
    std::copy(h.begin(), h.end(), s.begin());
    std::sort(s.begin(), s.end());
    out.push_back(s);
  }
  return out;
}

}  // namespace

TEST_CASE("gmsh's all-hex plate with a hole: the hexes it numbers mirrored are reordered (convert --fix-orientation), the boundary is then one oriented closed surface with no pinched vertex",
          "[drivers][validate][interop]") {
  const fs::path d = scratch("gmsh_plate_orientation");
  const fs::path msh = gmsh_plate(d);
  const ReadResult raw = read_as_is(msh);
  REQUIRE(raw.kind == MeshKind::hex);
  // As gmsh writes it: some hexes mirrored, which makes the boundary look pinched and misoriented.
  CHECK(raw.validation.mirrored > 50);
  CHECK(raw.hex.topology().mirrored_faces > 50);
  CHECK_FALSE(raw.validation.nonmanifold_vertices.empty());

  REQUIRE(run_hexflow(d, "convert " + q(msh) + " " + q(d / "fixed.vtk") + " --fix-orientation") == 0);
  CHECK(slurp(d / "stderr.txt").find(std::to_string(raw.validation.mirrored) +
                                     " hexes are numbered mirrored against the hexes around them") !=
        std::string::npos);
  const ReadResult fixed = read_as_is(d / "fixed.vtk");
  CHECK(fixed.validation.mirrored == 0);
  CHECK(fixed.hex.topology().mirrored_faces == 0);
  CHECK(fixed.validation.nonmanifold_vertices.empty());
  CHECK(fixed.validation.nonmanifold_edges.empty());
  const QuadMesh boundary = fixed.hex.boundary_surface();
  CHECK(boundary.topology().misoriented_edges.empty());
  CHECK(boundary.topology().manifold());
  // Every cell comes back: the same vertex sets in the same order, only renumbered.
  CHECK(sorted_cells(fixed.hex) == sorted_cells(raw.hex));
  CHECK(fixed.hex.points() == raw.hex.points());
  fs::remove_all(d);
}

TEST_CASE("gmsh's all-hex plate with a hole, no budget: improve ends with 0 inverted, the boundary within 1e-9 of the diagonal, the volume within 1 %",
          "[drivers][interop]") {
  const fs::path d = scratch("gmsh_plate_improve");
  const fs::path msh = gmsh_plate(d);
  const ReadResult raw = read_as_is(msh);
  REQUIRE(run_hexflow(d, "improve " + q(msh) + " " + q(d / "out.vtk") + " --quiet --report " +
                         q(d / "report.json")) == 0);
  const nlohmann::json r = nlohmann::json::parse(slurp(d / "report.json"));
  CHECK(r["quality_before"]["inverted"].get<int>() > 100);
  CHECK(r["quality_after"]["inverted"] == 0);
  CHECK(r["left_inverted"].empty());
  CHECK(r["max_distance_to_input_relative"].get<double>() < 1e-9);
  const ReadResult out = read_as_is(d / "out.vtk");
  CHECK(out.hex.topology().mirrored_faces == 0);
  CHECK(hexflow::hex_mesh_summary(out.hex).inverted == 0);
  CHECK(std::abs(r["volume_change"].get<double>()) < 0.01);
  CHECK(sorted_cells(out.hex) == sorted_cells(raw.hex));
  fs::remove_all(d);
}

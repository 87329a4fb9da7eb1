// The surface-domain options of `hexflow improve` end to end (docs/METHOD.md §10): pinned
// vertices (--fixed-field, --fixed-ids), a target surface (--surface), --fixed-boundary, and the
// boundary staying exactly on the surface by default.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <string>

#include "io_test_util.h"
#include "mesh/generators.h"
#include "mesh/io/mesh_io.h"
#include "mesh/io/triangle_surface.h"
#include "mesh/surface_domain.h"

using namespace hexflow;
using namespace hexflow::test;

namespace {

std::string q(const std::string& s) { return "\"" + s + "\""; }

// Runs `hexflow improve IN OUT ARGS --report R --quiet`; returns the exit code.
int improve(const TempDir& t, const std::string& in, const std::string& args) {
  return run(q(HEXFLOW_EXE) + " improve " + q(in) + " " + q(t.file("out.vtk")) + " " + args +
                 " --report " + q(t.file("r.json")) + " --quiet",
             t.file("log.txt"));
}

nlohmann::json report(const TempDir& t) { return nlohmann::json::parse(read_text(t.file("r.json"))); }

// Largest distance of the boundary vertices of `m` to the domain's surface, relative to its
// diagonal.
double boundary_distance(const HexMesh& m, const SurfaceDomain& d) {
  double w = 0;
  for (int v : m.topology().boundary_vertices) w = std::max(w, d.distance(m.point(v)));
  return w / d.diagonal();
}

}  // namespace

TEST_CASE("improve honours the field 'fixed' of Mesquite's mixed mesh: 408 pinned, 0 of them and 0 "
          "vertices of its tets and pyramids moved, bit for bit",
          "[surface_domain][cli]") {
  TempDir t;
  const std::string in = data_file("mixed-hex-pyr-tet.vtk");
  REQUIRE(improve(t, in, "--tangent-steps 5 --interior-steps 5") == 0);
  const nlohmann::json r = report(t);
  CHECK(r["fixed_vertices"]["count"] == 408);
  CHECK(r["fixed_vertices"]["from"] == "field fixed");
  CHECK(r["fixed_vertices"]["moved"] == 0);
  const HexMesh a = read_hex_mesh(in), b = read_hex_mesh(t.file("out.vtk"));
  const std::vector<char> pinned = pinned_from_field(a, "fixed");
  const std::vector<char> other = a.other_cell_vertex_mask();
  // The domain pins the field's 408 vertices and every vertex of a tet or pyramid.
  std::size_t pinned_or_other = 0;
  for (std::size_t v = 0; v < pinned.size(); ++v) pinned_or_other += pinned[v] || other[v];
  CHECK(r["surface_domain"]["pinned"] == pinned_or_other);
  std::size_t moved = 0, other_moved = 0, others_moved = 0;
  for (std::size_t v = 0; v < pinned.size(); ++v) {
    const bool same = a.point(v).x() == b.point(v).x() && a.point(v).y() == b.point(v).y() &&
                      a.point(v).z() == b.point(v).z();
    if (pinned[v]) moved += !same;
    else if (other[v]) other_moved += !same;
    else others_moved += !same;
  }
  CHECK(moved == 0);
  CHECK(other_moved == 0);  // no vertex of a non-hex cell moves either
  CHECK(others_moved > 0);  // the run did move the other vertices
}

TEST_CASE("improve --fixed-ids pins the listed vertices of a perturbed grid: 0 of 20 move", "[surface_domain][cli]") {
  TempDir t;
  HexMesh m = make_grid(5, 5, 5, Vec3(0, 0, 0), Vec3(1, 1, 1));
  perturb_interior(m, 0.3, 7);
  write_mesh(t.file("in.vtk"), m);
  std::string ids;
  std::vector<int> list;
  for (int v = 0; v < static_cast<int>(m.num_vertices()) && list.size() < 20; v += 11) list.push_back(v);
  for (int v : list) ids += std::to_string(v) + "\n";
  write_text(t.file("ids.txt"), ids);
  REQUIRE(improve(t, t.file("in.vtk"), "--fixed-ids " + q(t.file("ids.txt")) +
                                            " --min-scaled-jacobian 0.95") == 0);
  const nlohmann::json r = report(t);
  CHECK(r["fixed_vertices"]["count"] == 20);
  const HexMesh out = read_hex_mesh(t.file("out.vtk"));
  std::size_t moved = 0;
  for (int v : list) moved += !(out.point(v) == m.point(v));
  CHECK(moved == 0);
  CHECK(differing_points(out.points(), m.points()) > 20);
  // A named field that is not there is an error (exit 2), and nothing is written.
  TempDir u;
  CHECK(improve(u, t.file("in.vtk"), "--fixed-field nothere") == 2);
  CHECK(!std::filesystem::exists(u.file("out.vtk")));
}

TEST_CASE("CAD4 --surface CAD4.obj: every boundary vertex within 1e-6 of the surface's diagonal",
          "[surface_domain][cli]") {
  TempDir t;
  const std::string in = data_file("hexopt-CAD4.vtk"), obj = data_file("hexopt-CAD4.obj");
  const TargetSurface s = read_triangle_surface(obj);
  SurfaceDomainOptions o;
  o.target = &s;
  const HexMesh a = read_hex_mesh(in);
  const SurfaceDomain d(a, o);
  const double before = boundary_distance(a, d);
  INFO("input's distance to CAD4.obj: " << before);
  CHECK(before > 1e-6);  // the input's boundary is not on it (single-precision .obj)
  // The boundary goes onto the target before the optimiser's first round and every move after
  // is projected, so the property holds wherever a budget stops the run.
  REQUIRE(improve(t, in, "--surface " + q(obj) + " --mode optimize --max-seconds 3") == 0);
  const nlohmann::json r = report(t);
  CHECK(r["surface_domain"]["target"] == true);
  CHECK(r["surface_domain"]["max_surface_distance_diagonal"].get<double>() <= 1e-6);
  const HexMesh b = read_hex_mesh(t.file("out.vtk"));
  CHECK(boundary_distance(b, d) <= 1e-6);
  CHECK(differing_points(a.points(), b.points()) > 0);
}

// HexOpt's workflow on one of its published meshes: `improve X.vtk --surface X.obj` with no
// budget reaches 0 inverted, a worst scaled Jacobian of at least `worst` (HexOpt's result) from
// an input below `input_below`, an average at least the input's - 0.005, and a boundary within
// 1e-6 of the target's diagonal. The worst condition number may rise for a higher worst scaled
// Jacobian, but by at most the global max-min rounds' cap: 4 max(8, its value) (docs/METHOD.md
// §9.3; a cap taken from each round's own worst compounded to 48.7 on mount2, from 10.6).
namespace {
void check_hexopt_mesh(const std::string& name, double input_below, double worst) {
  TempDir t;
  const std::string in = data_file("hexopt-" + name + ".vtk"), obj = data_file("hexopt-" + name + ".obj");
  REQUIRE(improve(t, in, "--surface " + q(obj)) == 0);
  const nlohmann::json r = report(t);
  const nlohmann::json& b = r["quality_before"];
  const nlohmann::json& a = r["quality_after"];
  INFO(name << ": worst " << a["scaled_jacobian"]["worst"] << ", average " << a["scaled_jacobian"]["average"]);
  CHECK(b["scaled_jacobian"]["worst"].get<double>() < input_below);
  CHECK(a["scaled_jacobian"]["worst"].get<double>() >= worst);
  CHECK(a["scaled_jacobian"]["average"].get<double>() >=
        b["scaled_jacobian"]["average"].get<double>() - 0.005);
  CHECK(a["inverted"] == 0);
  CHECK(r["surface_domain"]["max_surface_distance_diagonal"].get<double>() <= 1e-6);
  CHECK(a["condition"]["worst"].get<double>() <=
        4 * std::max(8.0, b["condition"]["worst"].get<double>()));
}
}  // namespace

TEST_CASE("CAD4 --surface CAD4.obj, no budget: worst scaled Jacobian >= 0.12 (HexOpt's published result), average >= input - 0.005, 0 inverted, boundary within 1e-6 of the diagonal",
          "[surface_domain][cli][maxmin]") {
  // Measured: 0.069 -> 0.214, average 0.8065 -> 0.8223, worst condition 31.2 -> 25.1.
  check_hexopt_mesh("CAD4", 0.07, 0.12);
}

TEST_CASE("mount2 --surface mount2.obj, no budget: worst scaled Jacobian >= 0.37 (HexOpt's published result), average >= input - 0.005, 0 inverted, boundary within 1e-6 of the diagonal",
          "[surface_domain][cli][maxmin]") {
  // Measured: 0.137 -> 0.429, average 0.7824 -> 0.8676, worst condition 10.6 -> 27.7, boundary
  // 1.6e-7 of the diagonal off the .obj (single-precision coordinates).
  check_hexopt_mesh("mount2", 0.14, 0.37);
}

TEST_CASE("bunny --surface hexopt-bunny.obj (HexOpt's workflow), no budget: 45 inverted -> 0 "
          "(the last fold needs the scaled-Jacobian untangling), worst scaled Jacobian >= 0.0698 "
          "and average >= 0.7468 (HexOpt's published result), boundary within 1e-6 of the "
          "surface's diagonal",
          "[surface_domain][cli][maxmin]") {
  TempDir t;
  const std::string in = data_file("bunny.vtk"), obj = data_file("hexopt-bunny.obj");
  // Measured: 45 -> 0 inverted, worst 0.0924 (HexOpt: 0.0698; 0.067 before the global
  // max-min rounds' step of the target shrank, docs/METHOD.md §9.3), average 0.7488 -> 0.825,
  // worst condition number 21.7; hex 81, with two boundary faces meeting where the surface is smooth,
  // is valid only as a near-wedge, which the barrier does not reach (it ended at -0.0012). With
  // every element of the last resort's patches in the signed guard, the worst was 0.034 and
  // the worst condition number 82.9 (docs/METHOD.md §8.7).
  REQUIRE(improve(t, in, "--surface " + q(obj)) == 0);  // exit 0: nothing is left inverted
  const nlohmann::json r = report(t);
  const nlohmann::json& a = r["quality_after"];
  INFO("worst " << a["scaled_jacobian"]["worst"] << ", average " << a["scaled_jacobian"]["average"]);
  CHECK(r["quality_before"]["inverted"] == 45);
  CHECK(a["inverted"] == 0);
  CHECK(a["degenerate"] == 0);
  CHECK(a["scaled_jacobian"]["worst"].get<double>() >= 0.0698);
  CHECK(a["condition"]["worst"].get<double>() < 50);
  CHECK(a["scaled_jacobian"]["average"].get<double>() >= 0.7468);
  CHECK(r["surface_domain"]["max_surface_distance_diagonal"].get<double>() <= 1e-6);
  int fixed = 0;
  for (const nlohmann::json& s : r["stages"])
    if (s.contains("report")) fixed += s["report"].value("sj_untangle_fixed", 0);
  CHECK(fixed >= 1);
}

TEST_CASE("noisy ball, defaults: 204 inverted -> 0 (the last resort keeps the valid elements valid), worst scaled Jacobian > 0.05, worst condition number < 1000, boundary within 1e-9 of the diagonal",
          "[surface_domain][cli]") {
  TempDir t;
  const std::string in = data_file("ball_noise.vtk");
  // Measured: 204 -> 0 inverted, worst 0.082, average 0.514 -> 0.721, worst condition number 197;
  // 16 folds removed by the scaled-Jacobian untangling. With every element of its patches in
  // the signed guard (docs/METHOD.md §8.7), 1 hex was left inverted (-0.18).
  REQUIRE(improve(t, in, "") == 0);  // exit 0: nothing is left inverted
  const nlohmann::json r = report(t);
  const nlohmann::json& a = r["quality_after"];
  CHECK(r["quality_before"]["inverted"] == 204);
  CHECK(a["inverted"] == 0);
  CHECK(a["degenerate"] == 0);
  CHECK(a["scaled_jacobian"]["worst"].get<double>() > 0.05);
  CHECK(a["condition"]["worst"].get<double>() < 1000);
  CHECK(r["surface_domain"]["max_surface_distance_diagonal"].get<double>() <= 1e-9);
}

TEST_CASE("bunny, no budget, on its own surface: 45 inverted -> 0, worst condition number < 1000 (no collapsed edge), every boundary vertex within 1e-9 of the diagonal of the input's boundary",
          "[surface_domain][cli]") {
  TempDir t;
  const std::string in = data_file("bunny.vtk");
  const HexMesh a = read_hex_mesh(in);
  const SurfaceDomain d(a, {});
  REQUIRE(improve(t, in, "") == 0);  // exit 0: nothing is left inverted
  const nlohmann::json r = report(t);
  CHECK(r["quality_before"]["inverted"] == 45);
  CHECK(r["quality_after"]["inverted"] == 0);
  // Measured: worst condition number 219 (worst scaled Jacobian 0.0047). With the guard alone
  // on the valid elements of the last resort's patches, an edge collapsed to 4e-10 of its
  // neighbours' 0.07 (condition 1.1e8; docs/METHOD.md §8.7).
  CHECK(r["quality_after"]["condition"]["worst"].get<double>() < 1000);
  const HexMesh b = read_hex_mesh(t.file("out.vtk"));
  CHECK(boundary_distance(b, d) <= 1e-9);
}

TEST_CASE("quad cells that are faces of the hexes (gmsh's boundary quads) pin nothing, and a quad that is no hex face pins its 4 vertices",
          "[surface_domain][cli]") {
  TempDir t;
  HexMesh m = make_grid(4, 4, 4, Vec3(0, 0, 0), Vec3(1, 1, 1));
  perturb_interior(m, 0.3, 5);
  const HexTopology& topo = m.topology();
  std::vector<Quad> faces = topo.boundary_faces;
  for (const Quad& f : faces) m.other_cells().add(9, f.data(), 4);
  write_mesh(t.file("faces.vtk"), m);
  REQUIRE(improve(t, t.file("faces.vtk"), "") == 0);
  CHECK(report(t)["surface_domain"]["pinned"] == 0);
  // One quad across the grid's interior (vertices of two different hexes): not a face.
  const int odd[4] = {m.hex(0)[0], m.hex(0)[1], m.hex(5)[6], m.hex(5)[7]};
  m.other_cells().add(9, odd, 4);
  write_mesh(t.file("odd.vtk"), m);
  REQUIRE(improve(t, t.file("odd.vtk"), "") == 0);
  CHECK(report(t)["surface_domain"]["pinned"] == 4);
  const HexMesh out = read_hex_mesh(t.file("out.vtk"));
  CHECK(out.num_other_cells() == faces.size() + 1);
}

TEST_CASE("by default the optimiser's boundary stays within 1e-9 of the diagonal of the input's own surface (bunny)",
          "[surface_domain][cli]") {
  TempDir t;
  const std::string in = data_file("bunny.vtk");
  const HexMesh a = read_hex_mesh(in);
  const SurfaceDomain d(a, {});
  REQUIRE(improve(t, in, "--mode optimize --allow-more-inverted") <= 1);
  const HexMesh b = read_hex_mesh(t.file("out.vtk"));
  std::size_t boundary_moved = 0;
  for (int v : a.topology().boundary_vertices) boundary_moved += !(a.point(v) == b.point(v));
  INFO("boundary vertices moved: " << boundary_moved);
  CHECK(boundary_moved > 0);
  CHECK(boundary_distance(b, d) <= 1e-9);
  const nlohmann::json r = report(t);
  CHECK(r["surface_domain"]["boundary_vertices_off_surface"] == 0);
  // Corners do not move.
  for (int v : a.topology().boundary_vertices)
    if (d.freedom(v) == Freedom::corner) CHECK(a.point(v) == b.point(v));
}

TEST_CASE("improve --fixed-boundary: 0 boundary vertices move in the optimiser", "[surface_domain][cli]") {
  TempDir t;
  const std::string in = data_file("hex_5_tangled.vtk");
  REQUIRE(improve(t, in, "--mode optimize --fixed-boundary --allow-more-inverted") <= 1);
  const HexMesh a = read_hex_mesh(in), b = read_hex_mesh(t.file("out.vtk"));
  std::size_t moved = 0;
  for (int v : a.topology().boundary_vertices) moved += !(a.point(v) == b.point(v));
  CHECK(moved == 0);
  CHECK(report(t)["options"]["fixed_boundary"] == true);
}

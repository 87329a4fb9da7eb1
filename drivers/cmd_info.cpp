// hexflow info MESH [--format table|json]: counts, bounding box, boundary, valence histogram,
// orientation and the warnings of the load-time checks.
#include <fmt/format.h>

#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "drivers/command.h"
#include "mesh/io/mesh_io.h"
#include "metrics/mesh_quality.h"

namespace hexflow::cli {
namespace {

struct InfoArgs {
  std::string mesh;
  std::string format = "table";
};

nlohmann::ordered_json bbox_json(const std::vector<Vec3>& pts) {
  Vec3 lo, hi;
  bounding_box(pts, lo, hi);
  if (pts.empty()) lo = hi = Vec3::Zero();
  return {{"min", {lo.x(), lo.y(), lo.z()}}, {"max", {hi.x(), hi.y(), hi.z()}}};
}

// Histogram of the row sizes of a CSR (elements per vertex); vertices in no element are skipped.
std::map<int, std::size_t> histogram(const Csr& csr) {
  std::map<int, std::size_t> h;
  for (std::size_t v = 0; v < csr.rows(); ++v)
    if (csr.size(v) > 0) ++h[csr.size(v)];
  return h;
}

nlohmann::ordered_json fields_json(const Fields& f) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const auto& [name, values] : f) a.push_back(name);
  return a;
}

nlohmann::ordered_json info_json(const ReadResult& r, const std::string& path) {
  nlohmann::ordered_json j;
  j["file"] = path;
  j["format"] = r.format;
  if (r.kind == MeshKind::hex) {
    const HexMesh& m = r.hex;
    const HexTopology& t = m.topology();
    j["kind"] = "hex";
    j["vertices"] = m.num_vertices();
    j["hexes"] = m.num_hexes();
    j["other_cells"] = m.num_other_cells();
    {
      nlohmann::ordered_json oc = nlohmann::ordered_json::object();
      for (const auto& [name, n] : m.other_cells().counts()) oc[name] = n;
      j["other_cell_types"] = oc;
    }
    j["boundary_faces"] = t.boundary_faces.size();
    j["boundary_vertices"] = t.boundary_vertices.size();
    j["bounding_box"] = bbox_json(m.points());
    nlohmann::ordered_json h = nlohmann::ordered_json::object();
    for (const auto& [k, n] : histogram(t.vertex_hexes)) h[std::to_string(k)] = n;
    j["valence_histogram"] = h;
    const OrientationCounts& o = r.validation.orientation;
    j["orientation"] = {{"positive", o.positive}, {"negative", o.negative}, {"tangled", o.tangled},
                        {"degenerate", o.degenerate}};
    j["flipped"] = r.validation.flipped;
    j["mirrored_hexes"] = r.validation.mirrored;
    j["nonmanifold_boundary_edges"] = r.validation.nonmanifold_edges.size();
    j["point_fields"] = fields_json(m.point_fields());
    j["cell_fields"] = fields_json(m.cell_fields());
  } else {
    const QuadMesh& m = r.quad;
    const QuadTopology& t = m.topology();
    j["kind"] = "quad";
    j["vertices"] = m.num_vertices();
    j["quads"] = m.num_quads();
    j["closed"] = t.closed();
    j["boundary_loops"] = t.boundary_loops.size();
    nlohmann::ordered_json lens = nlohmann::ordered_json::array();
    for (const auto& l : t.boundary_loops) lens.push_back(l.size());
    j["boundary_loop_lengths"] = lens;
    j["bounding_box"] = bbox_json(m.points());
    nlohmann::ordered_json h = nlohmann::ordered_json::object();
    for (const auto& [k, n] : histogram(t.vertex_quads)) h[std::to_string(k)] = n;
    j["valence_histogram"] = h;
    j["nonmanifold_edges"] = t.nonmanifold_edges.size();
    j["misoriented_edges"] = t.misoriented_edges.size();
    j["point_fields"] = fields_json(m.point_fields());
    j["cell_fields"] = fields_json(m.cell_fields());
  }
  // The same counts, in the same terms, as `hexflow quality`.
  std::size_t inverted = 0, degenerate = 0;
  const auto count = [&](const auto& qs) {
    for (const auto& q : qs) inverted += q.inverted, degenerate += q.degenerate;
  };
  if (r.kind == MeshKind::hex) count(hex_mesh_quality(r.hex));
  else count(quad_mesh_quality(r.quad));
  j["inverted"] = inverted;
  j["degenerate"] = degenerate;
  j["warnings"] = r.warnings;
  return j;
}

void print_table(const nlohmann::ordered_json& j) {
  auto row = [](const std::string& k, const std::string& v) { std::cout << fmt::format("{:<20} {}\n", k, v); };
  row("file", j["file"].get<std::string>());
  row("format", j["format"].get<std::string>());
  row("kind", j["kind"].get<std::string>() == "hex" ? "hex mesh" : "quad surface");
  row("vertices", std::to_string(j["vertices"].get<std::size_t>()));
  if (j["kind"] == "hex") {
    row("hexes", std::to_string(j["hexes"].get<std::size_t>()));
    if (j["other_cells"].get<std::size_t>() > 0) {
      std::string kinds;
      for (const auto& [k, n] : j["other_cell_types"].items())
        kinds += (kinds.empty() ? "" : ", ") + std::to_string(n.get<std::size_t>()) + " " + k;
      row("other cells", std::to_string(j["other_cells"].get<std::size_t>()) + " (" + kinds +
                             "; kept unchanged, not in the quality metrics)");
    }
    row("boundary faces", std::to_string(j["boundary_faces"].get<std::size_t>()));
    row("boundary vertices", std::to_string(j["boundary_vertices"].get<std::size_t>()));
  } else {
    row("quads", std::to_string(j["quads"].get<std::size_t>()));
    row("surface", j["closed"].get<bool>() ? "closed" : "open");
    std::string loops = std::to_string(j["boundary_loops"].get<std::size_t>());
    if (!j["boundary_loop_lengths"].empty()) {
      loops += " (edges:";
      for (const auto& n : j["boundary_loop_lengths"]) loops += " " + std::to_string(n.get<std::size_t>());
      loops += ")";
    }
    row("boundary loops", loops);
  }
  const auto& bb = j["bounding_box"];
  row("bounding box", fmt::format("[{:.6g}, {:.6g}] x [{:.6g}, {:.6g}] x [{:.6g}, {:.6g}]",
                                  bb["min"][0].get<double>(), bb["max"][0].get<double>(),
                                  bb["min"][1].get<double>(), bb["max"][1].get<double>(),
                                  bb["min"][2].get<double>(), bb["max"][2].get<double>()));
  std::string hist;
  for (const auto& [k, n] : j["valence_histogram"].items())
    hist += (hist.empty() ? "" : ", ") + k + ": " + std::to_string(n.get<std::size_t>());
  row(j["kind"] == "hex" ? "hexes per vertex" : "quads per vertex", hist);
  row("inverted", std::to_string(j["inverted"].get<std::size_t>()) +
                     " (some corner Jacobian <= 0, as hexflow quality counts them)");
  row("degenerate", std::to_string(j["degenerate"].get<std::size_t>()));
  if (j["kind"] == "hex") {
    const auto& o = j["orientation"];
    row("corner signs", fmt::format("{} all positive, {} all negative (mirrored), {} mixed "
                                    "(tangled), {} with a zero corner Jacobian or edge",
                                    o["positive"].get<std::size_t>(), o["negative"].get<std::size_t>(),
                                    o["tangled"].get<std::size_t>(), o["degenerate"].get<std::size_t>()));
    row("mirrored hexes", std::to_string(j["mirrored_hexes"].get<std::size_t>()) +
                              " (numbered mirrored against the hexes around them)");
  }
  auto names = [](const nlohmann::ordered_json& a) {
    std::string s;
    for (const auto& x : a) s += (s.empty() ? "" : ", ") + x.get<std::string>();
    return s.empty() ? std::string("-") : s;
  };
  row("point fields", names(j["point_fields"]));
  row("cell fields", names(j["cell_fields"]));
  if (j["warnings"].empty()) row("warnings", "none");
  for (const auto& w : j["warnings"]) row("warning", w.get<std::string>());
}

void setup(CLI::App& root) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* cmd = root.add_subcommand(
      "info", "Print counts, bounding box, boundary, valence histogram, orientation and warnings of a mesh");
  cmd->add_option("MESH", args->mesh, "Mesh file (.vtk .vtu .msh .mesh .obj .off .ply)")->required();
  cmd->add_option("--format", args->format, "Output format")
      ->check(CLI::IsMember({"table", "json"}))
      ->capture_default_str();
  cmd->callback([args] {
    const ReadResult r = read_mesh(args->mesh);
    const nlohmann::ordered_json j = info_json(r, args->mesh);
    if (args->format == "json") std::cout << j.dump(2) << "\n";
    else print_table(j);
  });
}

}  // namespace
HEXFLOW_COMMAND(10, setup);
}  // namespace hexflow::cli

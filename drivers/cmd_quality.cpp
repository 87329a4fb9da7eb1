// hexflow quality MESH [--format table|csv|json] [--cells OUT] [--worst N] [--below SJ]: the
// paper's table row (Fig. 10)
// for one mesh: (best, average, worst) of scaled Jacobian, condition number and Oddy, the
// inverted and degenerate counts (metrics/mesh_quality.h, Verdict's values). --cells writes the
// mesh with per-cell fields scaled_jacobian, condition, oddy, inverted (and degenerate) for
// ParaView. --worst / --below list the worst elements (metrics/worst_elements.h): with csv only
// that list is printed, with json it is "worst_elements".
#include <chrono>
#include <cmath>
#include <limits>
#include <filesystem>
#include <iostream>
#include <memory>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "drivers/command.h"
#include "report/report_json.h"
#include "drivers/output_check.h"
#include "mesh/io/mesh_io.h"
#include "metrics/mesh_quality.h"
#include "metrics/worst_elements.h"

namespace hexflow::cli {
namespace {

struct QualityArgs {
  std::string mesh, format = "table", cells;
  std::size_t worst = 0;  // 0: not asked
  double below = std::numeric_limits<double>::quiet_NaN();  // NaN: not asked
  bool list() const { return worst > 0 || !std::isnan(below); }
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string ext_of(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  for (auto& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

std::string g(double v) { return fmt::format("{:.6g}", v); }
// The elements chosen by --worst / --below, worst first.
void print_elements(const std::vector<ElementQuality>& list, const std::string& element, bool csv) {
  if (csv) {
    std::cout << "id,id_1based,centroid_x,centroid_y,centroid_z,scaled_jacobian,condition,oddy,"
                 "inverted,degenerate\n";
    for (const ElementQuality& e : list)
      std::cout << fmt::format("{},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{},{}\n", e.id,
                               e.id + 1, e.centroid.x(), e.centroid.y(), e.centroid.z(),
                               e.scaled_jacobian, e.condition, e.oddy, e.inverted ? 1 : 0,
                               e.degenerate ? 1 : 0);
    return;
  }
  std::cout << fmt::format("\n{} worst {} (by scaled Jacobian; id 0-based, #1-based):\n", list.size(),
                           element == "quad" ? "quads" : "hexes");
  std::cout << fmt::format("{:>9} {:>9}  {:<40} {:>12} {:>12} {:>12} {:>8}\n", "id", "#", "centroid",
                           "scaled Jac.", "condition", "Oddy", "inverted");
  for (const ElementQuality& e : list)
    std::cout << fmt::format("{:>9} {:>9}  {:<40} {:>12} {:>12} {:>12} {:>8}\n", e.id, e.id + 1,
                             fmt::format("({}, {}, {})", g(e.centroid.x()), g(e.centroid.y()),
                                         g(e.centroid.z())),
                             g(e.scaled_jacobian), g(e.condition), g(e.oddy),
                             e.inverted ? "yes" : (e.degenerate ? "degen." : "no"));
}

void print_table(const std::string& name, const QualitySummary& s) {
  const auto triple = [](const MetricStats& m) {
    return fmt::format("{} / {} / {}", g(m.best), g(m.average), g(m.worst));
  };
  std::cout << fmt::format("{:<28} {:>9} {:>8} {:>10}  {:<34} {:<34} {:<34}\n", "mesh",
                           s.element == "quad" ? "quads" : "hexes", "inverted", "degenerate",
                           "scaled Jacobian best/avg/worst", "condition best/avg/worst",
                           "Oddy best/avg/worst");
  std::cout << fmt::format("{:<28} {:>9} {:>8} {:>10}  {:<34} {:<34} {:<34}\n", name, s.elements,
                           s.inverted, s.degenerate, triple(s.scaled_jacobian),
                           triple(s.condition), triple(s.oddy));
  if (s.inverted + s.degenerate > 0) {
    const auto valid = [](const MetricStats& m) {
      return fmt::format("avg {} / worst {}", g(m.average_valid), g(m.worst_valid));
    };
    std::cout << fmt::format("{:<28} {:>9} {:>8} {:>10}  {:<34} {:<34} {:<34}\n",
                             "  valid elements only", s.elements - s.inverted - s.degenerate +
                                 0, "-", "-", valid(s.scaled_jacobian), valid(s.condition),
                             valid(s.oddy));
  }
  std::cout << "(averages over the non-degenerate elements; acceptable share: scaled Jacobian "
            << fmt::format("{:.1f} %, condition {:.1f} %, Oddy {:.1f} %)\n",
                           100 * s.scaled_jacobian.acceptable, 100 * s.condition.acceptable,
                           100 * s.oddy.acceptable);
  std::cout << fmt::format("(standard deviation: scaled Jacobian {}, condition {}, Oddy {})\n",
                           g(s.scaled_jacobian.stddev), g(s.condition.stddev), g(s.oddy.stddev));
}

void print_csv(const std::string& name, const QualitySummary& s) {
  std::cout << "mesh,element,elements,inverted,degenerate";
  for (const char* m : {"scaled_jacobian", "condition", "oddy"})
    for (const char* k : {"best", "average", "worst", "stddev"}) std::cout << "," << m << "_" << k;
  std::cout << "\n" << name << "," << s.element << "," << s.elements << "," << s.inverted << ","
            << s.degenerate;
  for (const MetricStats* m : {&s.scaled_jacobian, &s.condition, &s.oddy})
    std::cout << fmt::format(",{:.17g},{:.17g},{:.17g},{:.17g}", m->best, m->average, m->worst, m->stddev);
  std::cout << "\n";
}

void setup(CLI::App& root) {
  auto args = std::make_shared<QualityArgs>();
  CLI::App* cmd = root.add_subcommand(
      "quality",
      "Quality of a mesh: best/average/worst scaled Jacobian, condition number and Oddy "
      "(Verdict's values, as ParaView and VTK report them), inverted and degenerate counts");
  cmd->add_option("MESH", args->mesh, "Hex or quad mesh (.vtk .vtu .msh .mesh .obj .off .ply)")
      ->required();
  cmd->add_option("--format", args->format, "Output: table, csv or json")
      ->check(CLI::IsMember({"table", "csv", "json"}))
      ->capture_default_str();
  cmd->add_option("--cells", args->cells,
                  "Write the mesh with cell fields scaled_jacobian, condition, oddy, inverted, "
                  "degenerate (.vtu or .vtk)");
  cmd->add_option("--worst", args->worst,
                  "List the N elements with the lowest scaled Jacobian (id, centroid, qualities)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--below", args->below,
                  "List the elements with scaled Jacobian below SJ (with --worst: at most N of them)");
  cmd->callback([args] {
    if (!args->cells.empty()) {
      const std::string e = ext_of(args->cells);
      if (e != ".vtu" && e != ".vtk")
        throw UsageError(args->cells + ": --cells writes .vtu or .vtk only");
    }
    check_outputs({args->mesh}, {{"--cells", args->cells}});
    if (!is_supported_extension(args->mesh))
      throw UsageError(args->mesh + ": unknown mesh format (use .vtk .vtu .msh .mesh .obj .off .ply)");
    auto t0 = std::chrono::steady_clock::now();
    ReadOptions ro;
    ro.validation.topology = false;  // only the elements are measured
    ReadResult r = read_mesh(args->mesh, ro);
    const double read_s = seconds_since(t0);
    if (args->format != "json")
      for (const auto& w : r.warnings) std::cerr << "hexflow: warning: " << w << "\n";

    t0 = std::chrono::steady_clock::now();
    QualitySummary s;
    std::vector<HexQuality> hq;
    std::vector<QuadQuality> qq;
    if (r.kind == MeshKind::hex) {
      if (args->list() || !args->cells.empty()) {
        hq = hex_mesh_quality(r.hex);
        s = summarize(hq);
      } else {
        s = hex_mesh_summary(r.hex);  // no record per hex is kept
      }
    } else {
      qq = quad_mesh_quality(r.quad);
      s = summarize(qq);
    }
    std::vector<ElementQuality> list;
    if (args->list()) {
      WorstSelection sel;
      if (args->worst > 0) sel.worst = args->worst;
      if (!std::isnan(args->below)) sel.below = args->below;
      list = r.kind == MeshKind::hex ? worst_elements(r.hex, hq, sel) : worst_elements(r.quad, qq, sel);
    }
    const double metrics_s = seconds_since(t0);

    if (!args->cells.empty()) {
      WriteOptions wo;
      wo.binary = true;
      try {
        if (r.kind == MeshKind::hex) {
          set_quality_fields(r.hex.cell_fields(), hq);
          write_mesh(args->cells, r.hex, wo);
        } else {
          set_quality_fields(r.quad.cell_fields(), qq);
          write_mesh(args->cells, r.quad, wo);
        }
      } catch (const IoError& e) {
        throw WorkFailed(e.what());
      }
    }

    const std::string name = std::filesystem::path(args->mesh).filename().string();
    if (args->format == "json") {
      nlohmann::json j = to_json(s);
      j["mesh"] = args->mesh;
      j["vertices"] = r.kind == MeshKind::hex ? r.hex.num_vertices() : r.quad.num_vertices();
      j["warnings"] = r.warnings;
      j["timing"] = {{"read_seconds", read_s}, {"metrics_seconds", metrics_s}};
      if (!args->cells.empty()) j["cells"] = args->cells;
      if (args->list()) {
        nlohmann::json a = nlohmann::json::array();
        for (const ElementQuality& e : list) a.push_back(to_json(e));
        j["worst_elements"] = a;
        j["worst_elements_selection"] = {
            {"worst", args->worst > 0 ? nlohmann::json(args->worst) : nlohmann::json(nullptr)},
            {"below", std::isnan(args->below) ? nlohmann::json(nullptr) : nlohmann::json(args->below)},
            {"order", "scaled Jacobian ascending, then id"}};
      }
      std::cout << j.dump(2) << "\n";
    } else if (args->format == "csv") {
      if (args->list()) print_elements(list, s.element, true);
      else print_csv(name, s);
    } else {
      print_table(name, s);
      if (args->list()) print_elements(list, s.element, false);
      if (!args->cells.empty()) std::cout << "wrote " << args->cells << "\n";
    }
  });
}

}  // namespace
HEXFLOW_COMMAND(30, setup);
}  // namespace hexflow::cli

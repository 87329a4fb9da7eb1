// hexflow compare IN... [--out DIR] [flow/optimisation options]: the paper's table (its Fig. 10).
// Runs original / optimize / flow / combined (improve/pipeline.h) on a fresh copy of each input
// and writes DIR/table.md, table.csv, table.json, each mode's mesh as .vtu with per-cell quality
// fields, SVG histograms (scaled Jacobian, condition number: original against each mode) and an
// index.html that shows it all offline.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <set>

#include <fmt/format.h>

#include "drivers/command.h"
#include "report/report_json.h"
#include "drivers/html.h"
#include "drivers/metric_text.h"
#include "drivers/output_check.h"
#include "drivers/pipeline_flags.h"
#include "drivers/progress.h"
#include "mesh/io/atomic_file.h"
#include "mesh/io/mesh_io.h"
#include "improve/compare.h"
#include "metrics/worst_elements.h"

namespace hexflow::cli {
namespace {

namespace fs = std::filesystem;

const char* const kColours[4] = {"#888888", "#d62728", "#1f77b4", "#2ca02c"};

struct CompareArgs {
  std::vector<std::string> inputs;
  std::string out = "hexflow-compare";
  PipelineFlags flags;
  bool quiet = false, json = false;
  bool progress = false;  // --progress: show progress even when stderr is not a terminal
};

// One mode's row (improve/compare.h) and what the page needs besides it.
struct ModeResult : CompareRow {
  std::vector<double> sj, cond;  // per element, for the histograms
  std::string vtu;               // file name inside DIR
  std::string picture;           // the boundary as an inline <svg>
};

// Worst elements per mode in the report and the page.
constexpr std::size_t kWorstListed = 10;

// The boundary faces of a mesh for the picture, and the element each belongs to.
void boundary_faces(const HexMesh& m, std::vector<Quad>& faces, std::vector<int>& owner) {
  faces = m.topology().boundary_faces;
  owner = m.topology().boundary_face_hex;
}
void boundary_faces(const QuadMesh& m, std::vector<Quad>& faces, std::vector<int>& owner) {
  faces = m.quads();
  owner.resize(faces.size());
  for (std::size_t i = 0; i < owner.size(); ++i) owner[i] = static_cast<int>(i);
}

struct MeshResult {
  std::string input, stem, element;
  std::size_t elements = 0;
  std::vector<ModeResult> modes;  // in kCompareModes order
};


template <class Q>
void fill_values(const std::vector<Q>& q, ModeResult& r) {
  r.sj.resize(q.size());
  r.cond.resize(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) {
    r.sj[i] = q[i].scaled_jacobian;
    r.cond[i] = q[i].condition;
  }
}

void write_text(const std::string& path, const std::string& text) {
  write_atomically(path, [&](std::ostream& os) { os << text; });
}

template <class Mesh, class Quality>
void run_modes(const Mesh& input, const PipelineOptions& base, const std::string& dir,
               MeshResult& res, Progress& progress) {
  WriteOptions wo;
  wo.binary = true;
  CompareOptions co;
  co.pipeline = base;
  co.worst_listed = kWorstListed;
  co.before_mode = [&](const std::string& mode, PipelineOptions& o) {
    progress.set_prefix(res.stem + " " + mode);
    o.progress = progress.callback();
    o.optimize.on_round = progress.left_callback();
  };
  const CompareSink<Mesh, Quality> sink = [&](CompareRow& row, Mesh& m, std::vector<Quality>& q) {
    progress.clear();
    ModeResult r;
    static_cast<CompareRow&>(r) = std::move(row);
    fill_values(q, r);
    {
      std::vector<Quad> faces;
      std::vector<int> owner;
      boundary_faces(m, faces, owner);
      MeshPicture pic;
      pic.title = res.stem + ": " + r.mode;
      pic.points = &m.points();
      pic.faces = &faces;
      pic.face_element = &owner;
      pic.element_sj = &r.sj;
      for (const ElementQuality& e : r.worst) {
        pic.marked.push_back(e.id);
        pic.marked_centroids.push_back(e.centroid);
      }
      pic.fit = &input.points();  // every mode's picture is fitted to the input
      r.picture = svg_mesh_picture(pic);
    }
    set_quality_fields(m.cell_fields(), q);
    r.vtu = res.stem + "-" + r.mode + ".vtu";
    write_mesh((fs::path(dir) / r.vtu).string(), m, wo);
    res.modes.push_back(std::move(r));
  };
  compare_modes(input, co, sink);
}

std::string fixed3(double v) { return metric_text(v, "{:.3f}"); }
std::string g3(double v) { return std::abs(v) >= 1000 ? metric_text(v, "{:.3g}") : metric_text(v, "{:.3f}"); }
std::string full(double v) { return metric_text(v, "{:.6g}"); }

std::string triple(const MetricStats& s, bool sj) {
  auto f = sj ? fixed3 : g3;
  return f(s.best) + ", " + f(s.average) + ", " + f(s.worst);
}

std::string markdown_table(const std::vector<MeshResult>& meshes) {
  std::string t =
      "| mesh | mode | elements | inverted | degenerate | scaled Jacobian (best, avg, worst) | "
      "condition (best, avg, worst) | Oddy (best, avg, worst) | seconds |\n"
      "| --- | --- | ---: | ---: | ---: | --- | --- | --- | ---: |\n";
  for (const MeshResult& m : meshes)
    for (const ModeResult& r : m.modes) {
      std::string mode = r.mode;
      if (r.status != StageStatus::ok) mode += " (failed)";
      t += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {:.2f} |\n", m.stem, mode,
                       r.quality.elements, r.quality.inverted, r.quality.degenerate,
                       triple(r.quality.scaled_jacobian, true), triple(r.quality.condition, false),
                       triple(r.quality.oddy, false), r.seconds);
    }
  return t;
}

std::string csv_quote(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string csv_table(const std::vector<MeshResult>& meshes) {
  std::string t =
      "mesh,mode,elements,inverted,degenerate,scaled_jacobian_best,scaled_jacobian_average,"
      "scaled_jacobian_worst,condition_best,condition_average,condition_worst,oddy_best,"
      "oddy_average,oddy_worst,seconds,status\n";
  for (const MeshResult& m : meshes)
    for (const ModeResult& r : m.modes) {
      const QualitySummary& q = r.quality;
      t += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{:.3f},{}\n", csv_quote(m.stem),
                       r.mode, q.elements, q.inverted, q.degenerate, full(q.scaled_jacobian.best),
                       full(q.scaled_jacobian.average), full(q.scaled_jacobian.worst),
                       full(q.condition.best), full(q.condition.average), full(q.condition.worst),
                       full(q.oddy.best), full(q.oddy.average), full(q.oddy.worst), r.seconds,
                       csv_quote(r.status_text()));
    }
  return t;
}

nlohmann::json mesh_json(const MeshResult& m) {
  nlohmann::json j;
  j["input"] = m.input;
  j["name"] = m.stem;
  j["element"] = m.element;
  nlohmann::json modes = nlohmann::json::object();
  for (const ModeResult& r : m.modes) {
    nlohmann::json row = to_json(static_cast<const CompareRow&>(r));
    row["mesh"] = r.vtu;
    modes[r.mode] = std::move(row);
  }
  j["modes"] = std::move(modes);
  return j;
}

struct Plot {
  std::string file, svg;
};

// The optimiser's thresholds of a bad element, drawn on the histograms.
struct Thresholds {
  double min_scaled_jacobian = 0.2, max_condition = 8;
};

std::vector<Plot> make_plots(const MeshResult& m, const Thresholds& t) {
  std::vector<Plot> plots;
  const std::string el = m.element == "hex" ? "hexes" : "quads";
  const std::vector<HistogramMark> sj_marks = {
      {t.min_scaled_jacobian, fmt::format("threshold {:g}", t.min_scaled_jacobian)}};
  const std::vector<HistogramMark> cond_marks = {
      {t.max_condition, fmt::format("threshold {:g}", t.max_condition)}};
  // The condition axis reaches past the threshold (values beyond it are in the last bin).
  const double cond_hi = std::max(10.0, std::ceil(t.max_condition * 1.25));
  for (int k = 1; k < 4; ++k) {
    const ModeResult& o = m.modes[0];
    const ModeResult& r = m.modes[k];
    plots.push_back({m.stem + "-scaled_jacobian-" + r.mode + ".svg",
                     svg_histogram(m.stem + ": scaled Jacobian, original vs " + r.mode,
                                   "scaled Jacobian (" + el + ")", -1, 1, 40,
                                   {{"original", kColours[0], o.sj}, {r.mode, kColours[k], r.sj}},
                                   560, 300, sj_marks)});
    plots.push_back({m.stem + "-condition-" + r.mode + ".svg",
                     svg_histogram(m.stem + ": condition number, original vs " + r.mode,
                                   "condition number (" + el + ")", 1, cond_hi, 36,
                                   {{"original", kColours[0], o.cond}, {r.mode, kColours[k], r.cond}},
                                   560, 300, cond_marks)});
  }
  return plots;
}

// An option's value for the page: null is "none", booleans "yes" / "no", numbers as %g.
std::string option_text(const nlohmann::json& v) {
  if (v.is_null()) return "none";
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number()) return fmt::format("{:g}", v.get<double>());
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

std::string options_table(const nlohmann::json& options) {
  std::string h = "<table class=\"opts\">\n<tr><th class=\"l\">option</th><th class=\"l\">value</th></tr>\n";
  for (const auto& [key, value] : options.items()) {
    std::string name = key;
    for (char& c : name) c = c == '_' ? ' ' : c;
    h += "<tr><td class=\"l\">" + html_escape(name) + "</td><td class=\"l\">" +
         html_escape(option_text(value)) + "</td></tr>\n";
  }
  return h + "</table>\n";
}

std::string worst_table(const ModeResult& r) {
  std::string h = fmt::format(
      "<table class=\"worst\"><caption>{}: worst {}</caption>\n<tr><th>#</th><th>id</th>"
      "<th>scaled Jacobian</th><th>condition</th><th class=\"l\">inverted</th></tr>\n",
      html_escape(r.mode), r.worst.size());
  for (std::size_t i = 0; i < r.worst.size(); ++i) {
    const ElementQuality& e = r.worst[i];
    h += fmt::format("<tr{}><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"l\">{}</td></tr>\n",
                     e.inverted || e.degenerate ? " class=\"bad\"" : "", i + 1, e.id,
                     metric_text(e.scaled_jacobian, "{:.4f}"), g3(e.condition),
                     e.inverted ? "yes" : (e.degenerate ? "degenerate" : "no"));
  }
  return h + "</table>\n";
}

std::string change_table(const MeshResult& m) {
  const std::string measure = m.modes.size() > 1 ? m.modes[1].measure : "volume";
  std::string h = fmt::format(
      "<table>\n<tr><th class=\"l\">mode</th><th>{} change</th><th>largest distance from the "
      "input surface<br>(share of its diagonal)</th><th>boundary vertices<br>off the surface</th>"
      "<th class=\"l\">result</th></tr>\n",
      html_escape(measure));
  for (std::size_t k = 1; k < m.modes.size(); ++k) {
    const ModeResult& r = m.modes[k];
    const double p = 100 * r.measure_change;
    const std::string change = p == 0 ? "0 %" : (std::abs(p) < 0.01 ? fmt::format("{:+.2g} %", p)
                                                                      : fmt::format("{:+.4f} %", p));
    std::string dist = "-", off = "-";
    if (r.surface) {
      dist = fmt::format("{:.3g}", r.surface->max_surface_distance_diagonal);
      off = std::to_string(r.surface->boundary_vertices_off_surface);
    }
    h += fmt::format("<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"l\">{}</td></tr>\n",
                     html_escape(r.mode), change, dist, off,
                     html_escape(r.status != StageStatus::ok ? r.status_text() : (r.selected.empty() ? "ok" : "selected: " + r.selected)));
  }
  return h + "</table>\n";
}

std::string html_page(const std::vector<MeshResult>& meshes,
                      const std::vector<std::vector<Plot>>& plots, const nlohmann::json& options,
                      const Thresholds& t) {
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
      "<title>hexflow compare</title>\n<style>\n"
      "body{font-family:sans-serif;margin:1.5em;color:#222}\n"
      "table{border-collapse:collapse;font-size:13px;margin-bottom:0.6em}\n"
      "td,th{border:1px solid #ccc;padding:3px 7px;text-align:right}\n"
      "td.l,th.l{text-align:left}\ntr.first td{border-top:2px solid #666}\n"
      "tr.bad td{color:#b2182b;font-weight:bold}\ncaption{font-weight:bold;text-align:left;padding:2px}\n"
      ".plots,.pictures,.worsts{display:flex;flex-wrap:wrap;gap:8px;align-items:flex-start}\n"
      "code{background:#f3f3f3;padding:1px 3px}\n"
      "</style></head><body>\n<h1>hexflow compare</h1>\n"
      "<p>Quality of each mesh as read (<b>original</b>), after local optimisation alone "
      "(<b>optimize</b>), after geometric flow alone (<b>flow</b>) and after flow with "
      "optimisation where still needed (<b>combined</b>). Scaled Jacobian: 1 best, &le; 0 "
      "inverted; condition number: 1 best; Oddy: 0 best. Worst values are over all elements.</p>\n";
  h += "<table>\n<tr><th class=\"l\">mesh</th><th class=\"l\">mode</th><th>elements</th>"
       "<th>inverted</th><th>degenerate</th><th>scaled Jacobian<br>best, avg, worst</th>"
       "<th>condition<br>best, avg, worst</th><th>Oddy<br>best, avg, worst</th><th>seconds</th>"
       "<th class=\"l\">mesh file</th></tr>\n";
  for (const MeshResult& m : meshes)
    for (std::size_t k = 0; k < m.modes.size(); ++k) {
      const ModeResult& r = m.modes[k];
      std::string mode = r.mode;
      if (r.status != StageStatus::ok) mode += " (failed: " + r.status_text() + ")";
      h += fmt::format(
          "<tr{}><td class=\"l\">{}</td><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td>"
          "<td>{}</td><td>{}</td><td>{}</td><td>{:.2f}</td><td class=\"l\"><a href=\"{}\">{}</a></td></tr>\n",
          k == 0 ? " class=\"first\"" : "", html_escape(m.stem), html_escape(mode),
          r.quality.elements, r.quality.inverted, r.quality.degenerate,
          triple(r.quality.scaled_jacobian, true), triple(r.quality.condition, false),
          triple(r.quality.oddy, false), r.seconds, html_escape(r.vtu), html_escape(r.vtu));
    }
  h += "</table>\n";
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    const MeshResult& m = meshes[i];
    const char* el = m.element == "hex" ? "hexes" : "quads";
    h += "<h2>" + html_escape(m.stem) + "</h2>\n<p>" + html_escape(m.input) + ", " +
         std::to_string(m.elements) + " " + el + "</p>\n";
    h += fmt::format(
        "<h3>The boundary</h3>\n<p>Each face coloured by the scaled Jacobian of its {}, shaded "
        "by its direction; the faces of the {} worst {} outlined and their centres ringed and "
        "numbered in magenta (rings show through the surface).</p>\n<div class=\"pictures\">\n",
        m.element == "hex" ? "hex" : "quad", kWorstListed, el);
    for (const ModeResult& r : m.modes) h += r.picture;
    h += "</div>\n" + svg_colour_bar() + "\n";
    h += fmt::format("<h3>The {} worst {} of each mode</h3>\n<p>By scaled Jacobian (ids 0-based, "
                     "as in ParaView and the .vtu files).</p>\n<div class=\"worsts\">\n",
                     kWorstListed, el);
    for (const ModeResult& r : m.modes) h += worst_table(r);
    h += "</div>\n<h3>Shape kept</h3>\n" + change_table(m);
    h += fmt::format("<h3>Histograms</h3>\n<p>Dashed lines: the thresholds of a bad element "
                     "(scaled Jacobian below {:g}, condition number above {:g}), which the "
                     "optimiser works on.</p>\n<div class=\"plots\">\n",
                     t.min_scaled_jacobian, t.max_condition);
    for (const Plot& p : plots[i]) h += p.svg;
    h += "</div>\n";
  }
  h += "<h2>Options</h2>\n" + options_table(options);
  h += "<p>Made by hexflow compare. Meshes: open the .vtu files in ParaView (cell fields "
       "scaled_jacobian, condition, oddy, inverted, degenerate).</p>\n</body></html>\n";
  return h;
}

std::string unique_stem(const std::string& path, std::set<std::string>& used) {
  std::string stem = fs::path(path).stem().string();
  if (stem.empty()) stem = "mesh";
  std::string s = stem;
  for (int i = 2; used.count(s); ++i) s = stem + "-" + std::to_string(i);
  used.insert(s);
  return s;
}

// The files of one mesh in DIR (as make_plots and run_modes name them).
std::vector<std::string> mesh_files(const std::string& stem) {
  std::vector<std::string> f;
  for (const char* mode : kCompareModes) f.push_back(stem + "-" + mode + ".vtu");
  for (int k = 1; k < 4; ++k) {
    f.push_back(stem + "-scaled_jacobian-" + kCompareModes[k] + ".svg");
    f.push_back(stem + "-condition-" + kCompareModes[k] + ".svg");
  }
  return f;
}

void run(const CompareArgs& a) {
  const PipelineOptions base = pipeline_options(a.flags);
  // Every output is checked before any work: the folder, and no file in it is an input.
  check_output_folder("--out", a.out);
  std::vector<std::string> stems;
  {
    std::set<std::string> used;
    std::vector<Output> outputs;
    for (const std::string& in : a.inputs) {
      stems.push_back(unique_stem(in, used));
      for (const std::string& f : mesh_files(stems.back()))
        outputs.push_back({"--out", (fs::path(a.out) / f).string()});
    }
    for (const char* f : {"table.md", "table.csv", "table.json", "index.html"})
      outputs.push_back({"--out", (fs::path(a.out) / f).string()});
    check_outputs(a.inputs, outputs, false);
  }
  // Read everything first: bad input fails before any work or output.
  std::vector<ReadResult> inputs;
  for (const std::string& in : a.inputs) {
    ReadOptions ro;
    ro.validation.fix_orientation = true;
    inputs.push_back(read_mesh(in, ro));
    if (!a.quiet)
      for (const std::string& w : inputs.back().warnings) std::cerr << "hexflow: warning: " << w << "\n";
  }
  // Everything is written into a staging folder beside DIR and moved into DIR at the end; a run
  // that fails leaves DIR as it was.
  std::unique_ptr<StagedFolder> staged;
  try {
    staged = std::make_unique<StagedFolder>(a.out);
  } catch (const IoError& e) {
    throw WorkFailed(e.what());
  }
  const std::string dir = staged->path().string();
  // Messages name the files as they will be, in DIR.
  const auto in_dir = [&](std::string msg) {
    for (std::size_t at = msg.find(dir); at != std::string::npos; at = msg.find(dir, at + a.out.size()))
      msg.replace(at, dir.size(), a.out);
    return msg;
  };
  Progress progress(!a.quiet && !a.json, a.progress);
  std::vector<MeshResult> meshes;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    MeshResult res;
    res.input = a.inputs[i];
    res.stem = stems[i];
    try {
      PipelineOptions mo = base;
      SurfaceInputs si;  // target surface and pinned vertices of this mesh
      if (inputs[i].kind == MeshKind::hex) {
        load_surface_inputs(a.flags, &inputs[i].hex, si, mo);
        res.element = "hex";
        res.elements = inputs[i].hex.num_hexes();
        run_modes<HexMesh, HexQuality>(inputs[i].hex, mo, dir, res, progress);
      } else {
        load_surface_inputs(a.flags, nullptr, si, mo);
        res.element = "quad";
        res.elements = inputs[i].quad.num_quads();
        run_modes<QuadMesh, QuadQuality>(inputs[i].quad, mo, dir, res, progress);
      }
    } catch (const IoError& e) {
      throw WorkFailed(in_dir(e.what()));
    }
    inputs[i] = ReadResult{};  // free the input
    meshes.push_back(std::move(res));
  }
  Thresholds thresholds;
  thresholds.min_scaled_jacobian = base.optimize.min_scaled_jacobian;
  thresholds.max_condition = base.optimize.max_condition;
  std::vector<std::vector<Plot>> plots;
  for (const MeshResult& m : meshes) plots.push_back(make_plots(m, thresholds));

  nlohmann::json j;
  j["command"] = "compare";
  j["options"] = options_json(base);
  j["options"].erase("mode");
  nlohmann::json list = nlohmann::json::array();
  for (const MeshResult& m : meshes) list.push_back(mesh_json(m));
  if (meshes.size() == 1) {
    j["input"] = list[0]["input"];
    j["element"] = list[0]["element"];
    j["modes"] = list[0]["modes"];
  }
  j["meshes"] = std::move(list);

  const std::string md = markdown_table(meshes);
  try {
    const fs::path d(dir);
    for (const auto& ps : plots)
      for (const Plot& p : ps) write_text((d / p.file).string(), p.svg);
    write_text((d / "table.md").string(), md);
    write_text((d / "table.csv").string(), csv_table(meshes));
    write_text((d / "table.json").string(), j.dump(2) + "\n");
    write_text((d / "index.html").string(), html_page(meshes, plots, j["options"], thresholds));
    staged->commit();
  } catch (const IoError& e) {
    throw WorkFailed(in_dir(e.what()));
  }
  if (a.json) std::cout << j.dump(2) << "\n";
  else if (!a.quiet) std::cout << md << "\n" << "written to " << a.out << "/ (index.html, table.md, table.csv, table.json)\n";

  std::string failed;
  for (const MeshResult& m : meshes)
    for (const ModeResult& r : m.modes)
      if (r.status != StageStatus::ok) failed += (failed.empty() ? "" : "; ") + m.stem + " " + r.mode + ": " + r.status_text();
  if (!failed.empty()) throw WorkFailed("compare: " + failed);
}

void setup(CLI::App& root) {
  auto a = std::make_shared<CompareArgs>();
  CLI::App* cmd = root.add_subcommand(
      "compare",
      "Run original / optimize / flow / combined on each mesh and write the comparison table "
      "(markdown, CSV, JSON), the meshes (.vtu) and histograms (SVG, index.html)");
  cmd->add_option("IN", a->inputs, "input meshes (hex or quad); one block of rows per mesh")
      ->required();
  cmd->add_option("--out", a->out, "output folder")->capture_default_str();
  add_pipeline_flags(*cmd, a->flags, false);
  cmd->add_flag("--quiet", a->quiet, "print nothing but errors (no progress, no table)");
  cmd->add_flag("--json", a->json, "print table.json on stdout instead of the markdown table");
  cmd->add_flag("--progress", a->progress,
                "show progress on stderr even when it is not a terminal (one line a second)");
  cmd->callback([a] { run(*a); });
}

}  // namespace

HEXFLOW_COMMAND(50, setup);

}  // namespace hexflow::cli

// End-to-end tests of `hexflow generate`, `hexflow improve` and `hexflow compare`: they run the
// hexflow executable (HEXFLOW_EXE) and check its files and exit codes.
#include <catch2/catch.hpp>

#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/drivers/cli_support.h"

TEST_CASE("generate gives the same file for the same seed and another for another seed",
          "[drivers]") {
  const fs::path d = scratch("generate");
  for (const std::string kind : {"sphere", "ball", "grid", "graded", "box-hole"}) {
    REQUIRE(hexflow(d, "generate " + kind + " " + q(d / "a.vtu") + " --seed 3 --n 4") == 0);
    REQUIRE(hexflow(d, "generate " + kind + " " + q(d / "b.vtu") + " --seed 3 --n 4") == 0);
    CHECK(slurp(d / "a.vtu") == slurp(d / "b.vtu"));
  }
  REQUIRE(hexflow(d, "generate grid " + q(d / "c.vtu") + " --seed 4 --n 4") == 0);
  CHECK(slurp(d / "a.vtu") != slurp(d / "c.vtu"));  // a.vtu: box-hole; c: grid, other seed
  REQUIRE(hexflow(d, "generate grid " + q(d / "g3.vtu") + " --seed 3 --n 4") == 0);
  CHECK(slurp(d / "g3.vtu") != slurp(d / "c.vtu"));
  // molecule with its boundary surface
  REQUIRE(hexflow(d, "generate molecule " + q(d / "m.vtu") + " --atom-count 4 --spacing 0.6 --surface " +
                         q(d / "ms.vtu")) == 0);
  CHECK(fs::file_size(d / "m.vtu") > 1000);
  CHECK(fs::file_size(d / "ms.vtu") > 1000);
  CHECK(hexflow(d, "generate nonsense " + q(d / "x.vtu")) == 2);
  CHECK(hexflow(d, "generate grid " + q(d / "x.obj")) == 2);  // .obj cannot hold hexes
  fs::remove_all(d);
}

TEST_CASE("improve writes a mesh with no more inverted elements and a report with every stage",
          "[drivers]") {
  const fs::path d = scratch("improve");
  REQUIRE(hexflow(d, "generate grid " + q(d / "in.vtu") + " --n 4 --seed 2") == 0);
  REQUIRE(hexflow(d, "improve " + q(d / "in.vtu") + " " + q(d / "out.vtu") + " --report " +
                         q(d / "r.json") + kFast) == 0);
  REQUIRE(fs::exists(d / "out.vtu"));
  const auto r = nlohmann::json::parse(slurp(d / "r.json"));
  CHECK(r["mode"] == "combined");
  CHECK(r["written"] == true);
  CHECK(r["quality_after"]["inverted"].get<int>() <= r["quality_before"]["inverted"].get<int>());
  std::vector<std::string> names;
  for (const auto& s : r["stages"]) {
    names.push_back(s["name"]);
    CHECK(s.contains("seconds"));
    CHECK(s.contains("inverted_fixed"));
    CHECK(s["quality_after"].contains("scaled_jacobian"));
  }
  CHECK(names == std::vector<std::string>{"flow", "optimize", "smart"});  // one optimisation
  CHECK(r.contains("volume_change"));
  // --json prints the same report on stdout; single modes run one stage
  REQUIRE(hexflow(d, "improve " + q(d / "in.vtu") + " " + q(d / "flow.vtu") + " --mode flow --json" +
                         kFast) == 0);
  const auto j = nlohmann::json::parse(slurp(d / "stdout.txt"));
  CHECK(j["mode"] == "flow");
  CHECK(j["stages"].size() == 1u);
  fs::remove_all(d);
}

TEST_CASE("improve and compare exit 2 on a missing input or a bad option and write nothing",
          "[drivers]") {
  const fs::path d = scratch("improve_bad");
  CHECK(hexflow(d, "improve " + q(d / "missing.vtu") + " " + q(d / "out.vtu")) == 2);
  REQUIRE(hexflow(d, "generate grid " + q(d / "in.vtu") + " --n 3") == 0);
  CHECK(hexflow(d, "improve " + q(d / "in.vtu") + " " + q(d / "out.vtu") + " --mode bogus") == 2);
  CHECK(hexflow(d, "improve " + q(d / "in.vtu") + " " + q(d / "out.vtu") + " --interior-steps -3") == 2);
  CHECK_FALSE(fs::exists(d / "out.vtu"));
  CHECK(hexflow(d, "compare " + q(d / "missing.vtu") + " --out " + q(d / "cmp")) == 2);
  CHECK_FALSE(fs::exists(d / "cmp"));
  fs::remove_all(d);
}

TEST_CASE("compare writes the table of the four modes, their meshes and plots, and combined is never "
          "worse than the input, flow alone or optimize alone", "[drivers]") {
  const fs::path d = scratch("compare");
  REQUIRE(hexflow(d, "generate grid " + q(d / "small.vtu") + " --n 4 --seed 4 --perturb 0.45") == 0);
  const fs::path out = d / "cmp";
  REQUIRE(hexflow(d, "compare " + q(d / "small.vtu") + " --out " + q(out) + kFast) == 0);
  const auto t = nlohmann::json::parse(slurp(out / "table.json"));
  REQUIRE(t.contains("modes"));
  for (const char* mode : {"original", "optimize", "flow", "combined"}) {
    INFO(mode);
    const auto& row = t["modes"][mode];
    for (const char* key : {"elements", "inverted", "degenerate", "seconds"}) CHECK(row.contains(key));
    for (const char* metric : {"scaled_jacobian", "condition", "oddy"})
      for (const char* stat : {"best", "average", "worst"}) CHECK(row[metric].contains(stat));
    CHECK(row["elements"] == 64);
    CHECK(fs::exists(out / ("small-" + std::string(mode) + ".vtu")));
  }
  const auto& m = t["modes"];
  CHECK(m["original"]["inverted"].get<int>() > 0);  // the test mesh is tangled
  CHECK(m["combined"]["inverted"].get<int>() <= m["original"]["inverted"].get<int>());
  if (m["optimize"]["inverted"].get<int>() == 0) CHECK(m["combined"]["inverted"].get<int>() == 0);
  const double sj = m["combined"]["scaled_jacobian"]["worst"];
  CHECK(sj >= m["flow"]["scaled_jacobian"]["worst"].get<double>());
  CHECK(sj >= m["optimize"]["scaled_jacobian"]["worst"].get<double>());
  // CSV: header + one row per mode
  std::istringstream csv(slurp(out / "table.csv"));
  std::string line;
  int rows = 0;
  std::getline(csv, line);
  CHECK(line.rfind("mesh,mode,elements,inverted,degenerate,", 0) == 0);
  while (std::getline(csv, line)) ++rows;
  CHECK(rows == 4);
  CHECK(slurp(out / "table.md").find("| small | combined |") != std::string::npos);
  for (const char* f : {"small-scaled_jacobian-combined.svg", "small-condition-flow.svg"})
    CHECK(slurp(out / f).rfind("<svg", 0) == 0);
  const std::string html = slurp(out / "index.html");
  CHECK(html.find("<svg") != std::string::npos);
  CHECK(html.find("http://") == html.find("http://www.w3.org/2000/svg"));  // no external links
  fs::remove_all(d);
}

TEST_CASE("compare with two inputs gives one block of rows per mesh", "[drivers]") {
  const fs::path d = scratch("compare2");
  REQUIRE(hexflow(d, "generate grid " + q(d / "g.vtu") + " --n 3 --seed 1") == 0);
  REQUIRE(hexflow(d, "generate sphere " + q(d / "s.vtu") + " --n 4 --seed 1") == 0);
  const fs::path out = d / "cmp";
  REQUIRE(hexflow(d, "compare " + q(d / "g.vtu") + " " + q(d / "s.vtu") + " --out " + q(out) +
                         " --quiet" + kFast) == 0);
  const auto t = nlohmann::json::parse(slurp(out / "table.json"));
  REQUIRE(t["meshes"].size() == 2u);
  CHECK(t["meshes"][1]["element"] == "quad");
  CHECK(t["meshes"][1]["modes"].size() == 4u);
  std::istringstream csv(slurp(out / "table.csv"));
  std::string line;
  int rows = -1;
  while (std::getline(csv, line)) ++rows;
  CHECK(rows == 8);
  CHECK(slurp(d / "stdout.txt").empty());  // --quiet
  fs::remove_all(d);
}

TEST_CASE("improve --mode optimize on the bunny says that 44 inverted hexes cannot be fixed with "
          "the boundary held, and why",
          "[drivers]") {
  const fs::path d = scratch("unfixable");
  const std::string in = std::string(HEXFLOW_DATA_DIR) + "/bunny.vtk";
  // Inverted hexes left: OUT is written, each is named with its reason, exit 1 (0 with
  // --allow-inverted).
  REQUIRE(hexflow(d, "improve " + q(in) + " " + q(d / "out.vtk") +
                         " --mode optimize --fixed-boundary --report " + q(d / "r.json")) == 1);
  CHECK(fs::exists(d / "out.vtk"));
  const std::string out = slurp(d / "stdout.txt");
  CHECK(out.find("44 hexes cannot be fixed") != std::string::npos);
  CHECK(out.find("left inverted: hex ") != std::string::npos);
  CHECK(out.find("are fixed on the boundary") != std::string::npos);
  CHECK(out.find("try without --fixed-boundary") != std::string::npos);
  const auto r = nlohmann::json::parse(slurp(d / "r.json"));
  CHECK(r["stages"][0]["report"]["unfixable"].size() == 44u);
  CHECK(r["left_inverted"].size() == r["quality_after"]["inverted"].get<std::size_t>());
  CHECK(r["left_inverted"].size() >= 44u);
  CHECK(hexflow(d, "improve " + q(in) + " " + q(d / "out2.vtk") +
                       " --mode optimize --fixed-boundary --allow-inverted") == 0);
  fs::remove_all(d);
}

TEST_CASE("generate with an unsupported --surface extension exits 2 and writes neither file",
          "[drivers]") {
  const fs::path d = scratch("surface_ext");
  CHECK(hexflow(d, "generate ball " + q(d / "out.vtk") + " --n 4 --surface " + q(d / "s.xyz")) == 2);
  CHECK_FALSE(fs::exists(d / "out.vtk"));
  CHECK_FALSE(fs::exists(d / "s.xyz"));
  CHECK(slurp(d / "stderr.txt").find("unsupported surface extension") != std::string::npos);
  fs::remove_all(d);
}

TEST_CASE("a misspelt command or option is refused (exit 2) naming the nearest of the names: 3 typos, 3 suggestions",
          "[drivers][messages]") {
  const fs::path d = scratch("typos");
  CHECK(hexflow(d, "qualty x.vtk") == 2);
  CHECK(slurp(d / "stderr.txt").find("unknown command 'qualty', did you mean 'quality'?") !=
        std::string::npos);
  CHECK(hexflow(d, "quality x.vtk --fromat json") == 2);
  CHECK(slurp(d / "stderr.txt").find("unknown option '--fromat', did you mean '--format'?") !=
        std::string::npos);
  CHECK(slurp(d / "stderr.txt").find("'json'") == std::string::npos);  // taken as its value
  CHECK(hexflow(d, "improve a.vtk b.vtk --max-secnds 5") == 2);
  CHECK(slurp(d / "stderr.txt").find("did you mean '--max-seconds'?") != std::string::npos);
  fs::remove_all(d);
}

TEST_CASE("generate --n 0 is refused with exit 2 and writes 0 files, and the improve summary prints no negative 'fixed' count and no '-0.0000 %'",
          "[drivers][messages]") {
  const fs::path d = scratch("messages");
  CHECK(hexflow(d, "generate grid " + q(d / "g.vtk") + " --n 0") == 2);
  CHECK(slurp(d / "stderr.txt").find("--n must be >= 1") != std::string::npos);
  CHECK_FALSE(fs::exists(d / "g.vtk"));
  REQUIRE(hexflow(d, "generate grid " + q(d / "g.vtk") + " --n 4 --seed 3") == 0);
  REQUIRE(hexflow(d, "improve " + q(d / "g.vtk") + " " + q(d / "o.vtk") + kFast) == 0);
  const std::string out = slurp(d / "stdout.txt");
  CHECK(out.find("fixed -") == std::string::npos);
  CHECK(out.find("-0.0000 %") == std::string::npos);
  CHECK(out.find("volume change: ") != std::string::npos);
  fs::remove_all(d);
}

TEST_CASE("improve lists its worst 5 elements before and after: the ids and values of quality --worst 5 on IN and OUT, in the summary and the report",
          "[drivers][worst]") {
  const fs::path d = scratch("worst");
  REQUIRE(hexflow(d, "generate grid " + q(d / "in.vtk") + " --n 5 --seed 4 --perturb 0.45") == 0);
  REQUIRE(hexflow(d, "quality " + q(d / "in.vtk") + " --worst 5 --format json") == 0);
  const auto qin = nlohmann::json::parse(slurp(d / "stdout.txt"))["worst_elements"];
  REQUIRE(qin.size() == 5u);
  REQUIRE(hexflow(d, "improve " + q(d / "in.vtk") + " " + q(d / "out.vtk") + " --report " +
                         q(d / "r.json") + kFast) == 0);
  const std::string summary = slurp(d / "stdout.txt");
  REQUIRE(hexflow(d, "quality " + q(d / "out.vtk") + " --worst 5 --format json") == 0);
  const auto qout = nlohmann::json::parse(slurp(d / "stdout.txt"))["worst_elements"];
  REQUIRE(qout.size() == 5u);
  const auto r = nlohmann::json::parse(slurp(d / "r.json"));
  REQUIRE(r["worst_before"].size() == 5u);
  REQUIRE(r["worst_after"].size() == 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    CHECK(r["worst_before"][i]["id"] == qin[i]["id"]);
    CHECK(r["worst_before"][i]["scaled_jacobian"].get<double>() ==
          Approx(qin[i]["scaled_jacobian"].get<double>()).epsilon(1e-12));
    CHECK(r["worst_before"][i]["condition"].get<double>() ==
          Approx(qin[i]["condition"].get<double>()).epsilon(1e-12));
    CHECK(r["worst_before"][i]["inverted"] == qin[i]["inverted"]);
    CHECK(r["worst_after"][i]["id"] == qout[i]["id"]);
    CHECK(r["worst_after"][i]["scaled_jacobian"].get<double>() ==
          Approx(qout[i]["scaled_jacobian"].get<double>()).epsilon(1e-9));
  }
  // the worst before is the summary's worst, and is inverted here; after, none is
  CHECK(r["worst_before"][0]["scaled_jacobian"].get<double>() ==
        r["quality_before"]["scaled_jacobian"]["worst"].get<double>());
  CHECK(r["worst_before"][0]["inverted"] == true);
  CHECK(r["worst_after"][0]["inverted"] == false);
  CHECK(summary.find("worst 5 before   id (0-based)") != std::string::npos);
  CHECK(summary.find("worst 5 after    id (0-based)") != std::string::npos);
  // each id of the before list is on a line of the summary
  const std::size_t at = summary.find("worst 5 before");
  for (const auto& e : r["worst_before"])
    CHECK(summary.find(" " + std::to_string(e["id"].get<std::size_t>()) + " ", at) != std::string::npos);
  // --quiet prints nothing
  REQUIRE(hexflow(d, "improve " + q(d / "in.vtk") + " " + q(d / "out2.vtk") + " --quiet" + kFast) == 0);
  CHECK(slurp(d / "stdout.txt").empty());
  fs::remove_all(d);
}

TEST_CASE("validation errors name the option: 7 bad values, each refused with exit 2 naming its --option, no struct or field name, 0 files written",
          "[drivers][messages]") {
  const fs::path d = scratch("option_names");
  REQUIRE(hexflow(d, "generate grid " + q(d / "g.vtk") + " --n 3") == 0);
  const std::string in = q(d / "g.vtk") + " " + q(d / "o.vtk");
  const std::pair<const char*, const char*> cases[] = {
      {"--max-seconds -1", "--max-seconds must be > 0, got -1"},
      {"--tangent-steps=-3", "--tangent-steps must be >= 0, got -3"},
      {"--feature-angle 200", "--feature-angle must be in (0, 180] degrees, got 200"},
      {"--min-scaled-jacobian 2", "--min-scaled-jacobian must be in [-1, 1], got 2"},
      {"--max-condition 0.5", "--max-condition must be >= 1, got 0.5"},
      {"--final-pass-steps=-1", "--final-pass-steps must be >= 0, got -1"},
  };
  for (const auto& [args, message] : cases) {
    INFO(args);
    CHECK(hexflow(d, "improve " + in + " " + args) == 2);
    const std::string err = slurp(d / "stderr.txt");
    CHECK(err == std::string("hexflow: ") + message + "\n");
    CHECK(err.find("Options") == std::string::npos);
    CHECK_FALSE(fs::exists(d / "o.vtk"));
  }
  CHECK(hexflow(d, "generate molecule " + q(d / "m.vtk") + " --spacing 0") == 2);
  CHECK(slurp(d / "stderr.txt") == "hexflow: --spacing must be > 0, got 0\n");
  CHECK_FALSE(fs::exists(d / "m.vtk"));
  fs::remove_all(d);
}

TEST_CASE("improve --progress writes progress lines to stderr (not a terminal) with the summary's stage names, the optimiser's rounds and what is left, and the same OUT bytes",
          "[drivers][progress]") {
  const fs::path d = scratch("progress");
  REQUIRE(hexflow(d, "generate grid " + q(d / "in.vtk") + " --n 6 --seed 4 --perturb 0.45") == 0);
  // without --progress and stderr a file: no progress at all
  REQUIRE(hexflow(d, "improve " + q(d / "in.vtk") + " " + q(d / "plain.vtk") + kFast) == 0);
  CHECK(slurp(d / "stderr.txt").find("progress:") == std::string::npos);
  REQUIRE(hexflow(d, "improve " + q(d / "in.vtk") + " " + q(d / "shown.vtk") + " --progress" + kFast) == 0);
  const std::string err = slurp(d / "stderr.txt");
  CHECK(slurp(d / "plain.vtk") == slurp(d / "shown.vtk"));
  // one line per stage, named as in the summary's "stage flow / optimize / smart"
  for (const char* stage : {"progress: flow  ", "progress: optimize  ", "progress: smart  "}) {
    INFO(stage);
    CHECK(err.find(stage) != std::string::npos);
  }
  // the optimiser's last state: its round and the bad elements left, no ETA for rounds
  const std::size_t at = err.find("progress: optimize  round ");
  REQUIRE(at != std::string::npos);
  const std::string line = err.substr(at, err.find('\n', at) - at);
  CHECK(line.find(" inverted, ") != std::string::npos);
  CHECK(line.find(" bad left") != std::string::npos);
  CHECK(line.find("ETA") == std::string::npos);
  // --mode optimize alone: the same bytes with and without progress, the untangling's counts
  REQUIRE(hexflow(d, "improve " + q(d / "in.vtk") + " " + q(d / "o1.vtk") + " --mode optimize" + kFast) == 0);
  REQUIRE(hexflow(d, "improve " + q(d / "in.vtk") + " " + q(d / "o2.vtk") + " --mode optimize --progress --json" +
                         kFast) == 0);
  CHECK(slurp(d / "o1.vtk") == slurp(d / "o2.vtk"));
  CHECK(slurp(d / "stderr.txt").find(" inverted, ") != std::string::npos);
  CHECK(nlohmann::json::parse(slurp(d / "stdout.txt"))["mode"] == "optimize");  // stdout stays JSON
  fs::remove_all(d);
}

TEST_CASE("compare's page: a boundary picture per mode (4), the 10 worst elements of each mode as in table.json, the shape table, threshold lines at 0.2 and 8, the options as a table",
          "[drivers][html]") {
  const fs::path d = scratch("compare_html");
  REQUIRE(hexflow(d, "generate grid " + q(d / "g.vtk") + " --n 4 --seed 4 --perturb 0.45") == 0);
  const fs::path out = d / "cmp";
  REQUIRE(hexflow(d, "compare " + q(d / "g.vtk") + " --out " + q(out) + " --quiet" + kFast) == 0);
  const std::string html = slurp(out / "index.html");
  const auto t = nlohmann::json::parse(slurp(out / "table.json"));
  for (const char* mode : {"original", "optimize", "flow", "combined"}) {
    INFO(mode);
    CHECK(html.find(std::string("g: ") + mode + "</text>") != std::string::npos);  // picture title
    const auto& w = t["modes"][mode]["worst_elements"];
    REQUIRE(w.size() == 10u);
    // the page's worst table of this mode: "#1" row has the id of table.json's first
    const std::string caption = std::string("<caption>") + mode + ": worst 10</caption>";
    const std::size_t at = html.find(caption);
    REQUIRE(at != std::string::npos);
    CHECK(html.find("<td>1</td><td>" + std::to_string(w[0]["id"].get<int>()) + "</td>", at) !=
          std::string::npos);
    if (std::string(mode) != "original") {
      CHECK(t["modes"][mode].contains("volume_change"));
      CHECK(t["modes"][mode].contains("max_surface_distance_diagonal"));
    }
  }
  // the original is tangled: its worst is inverted, marked as such in the table
  CHECK(t["modes"]["original"]["worst_elements"][0]["inverted"] == true);
  CHECK(html.find("<tr class=\"bad\">") != std::string::npos);
  CHECK(html.find("<h3>Shape kept</h3>") != std::string::npos);
  CHECK(html.find("volume change") != std::string::npos);
  CHECK(html.find(">threshold 0.2</text>") != std::string::npos);
  CHECK(html.find(">threshold 8</text>") != std::string::npos);
  CHECK(html.find("<h2>Options</h2>") != std::string::npos);
  CHECK(html.find("<tr><td class=\"l\">max seconds</td><td class=\"l\">10</td></tr>") != std::string::npos);
  CHECK(html.find("&quot;") == std::string::npos);  // no raw JSON
  CHECK(html.find("http://") == html.find("http://www.w3.org/2000/svg"));  // nothing from the network
  fs::remove_all(d);
}

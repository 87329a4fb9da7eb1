// Nothing the user owns is overwritten, every output is checked before the work, and a failed
// write leaves nothing half-done: end-to-end runs of the hexflow executable.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/drivers/cli_support.h"

namespace {

// Runs hexflow as hexflow() does, with files limited to `kib` KiB (ulimit -f, SIGXFSZ ignored):
// a write beyond the limit fails as on a full disk.
int hexflow_file_limit(const fs::path& dir, const std::string& args, int kib) {
  const std::string inner = "trap '' XFSZ; ulimit -f " + std::to_string(kib) + "; exec \"" +
                            HEXFLOW_EXE + "\" " + args;
  std::string quoted;
  for (char c : inner) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  const std::string cmd = "sh -c '" + quoted + "' > \"" + (dir / "stdout.txt").string() +
                          "\" 2> \"" + (dir / "stderr.txt").string() + "\"";
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::size_t entries(const fs::path& dir) {
  std::size_t n = 0;
  for (auto it = fs::directory_iterator(dir); it != fs::directory_iterator(); ++it) ++n;
  return n;
}

}  // namespace

TEST_CASE("improve refuses all 6 same-file cases (IN IN, --report IN, --report OUT, through a symlink and hard links) with exit 2, every file unchanged",
          "[drivers][outputs]") {
  const fs::path d = scratch("same_file");
  REQUIRE(hexflow(d, "generate grid " + q(d / "in.vtu") + " --n 3 --seed 2") == 0);
  const std::string original = slurp(d / "in.vtu");
  fs::create_symlink(d / "in.vtu", d / "sym.vtu");
  fs::create_hard_link(d / "in.vtu", d / "hard.vtu");
  fs::create_directories(d / "sub");
  fs::create_symlink(d, d / "sub" / "up");  // d/sub/up/in.vtu is d/in.vtu
  const fs::path in = d / "in.vtu", out = d / "out.vtu";
  const std::vector<std::string> cases = {
      q(in) + " " + q(in),
      q(in) + " " + q(d / "sym.vtu"),
      q(in) + " " + q(d / "sub" / "up" / "in.vtu"),
      q(in) + " " + q(out) + " --report " + q(in),
      q(in) + " " + q(out) + " --report " + q(d / "hard.vtu"),
      q(in) + " " + q(out) + " --report " + q(out)};
  for (const std::string& c : cases) {
    INFO(c);
    CHECK(hexflow(d, "improve " + c + kFast) == 2);
    CHECK(slurp(d / "stdout.txt").empty());  // refused before any work
    const std::string err = slurp(d / "stderr.txt");
    CHECK((err.find("refusing to overwrite") != std::string::npos ||
           err.find("needs its own file") != std::string::npos));
    CHECK_FALSE(fs::exists(out));
    CHECK(slurp(in) == original);
    CHECK(fs::is_symlink(d / "sym.vtu"));
  }
  fs::remove_all(d);
}

TEST_CASE("convert, quality --cells, generate --surface and compare --out refuse their 5 same-file cases with exit 2",
          "[drivers][outputs]") {
  const fs::path d = scratch("same_file_all");
  REQUIRE(hexflow(d, "generate grid " + q(d / "in.vtu") + " --n 3 --seed 2") == 0);
  const std::string original = slurp(d / "in.vtu");
  fs::create_symlink(d / "in.vtu", d / "sym.vtu");
  fs::create_hard_link(d / "in.vtu", d / "hard.vtu");
  // Exit 2 for the refusal itself, not for anything else.
  const auto refused = [&](const std::string& args) {
    const int rc = hexflow(d, args);
    const std::string err = slurp(d / "stderr.txt");
    return rc == 2 && (err.find("refusing to overwrite") != std::string::npos ||
                       err.find("needs its own file") != std::string::npos);
  };
  CHECK(refused("convert " + q(d / "in.vtu") + " " + q(d / "sym.vtu")));
  CHECK(refused("quality " + q(d / "in.vtu") + " --cells " + q(d / "hard.vtu")));
  CHECK(refused("generate grid " + q(d / "g.vtu") + " --n 3 --surface " + q(d / "g.vtu")));
  CHECK_FALSE(fs::exists(d / "g.vtu"));
  // compare would write cmp/in-original.vtu and cmp2/in-flow.vtu: here they are the input.
  fs::create_directories(d / "cmp");
  fs::create_hard_link(d / "in.vtu", d / "cmp" / "in-original.vtu");
  CHECK(refused("compare " + q(d / "in.vtu") + " --out " + q(d / "cmp") + kFast));
  fs::create_directories(d / "cmp2");
  fs::create_symlink(d / "in.vtu", d / "cmp2" / "in-flow.vtu");
  CHECK(refused("compare " + q(d / "in.vtu") + " --out " + q(d / "cmp2") + kFast));
  CHECK(entries(d / "cmp") == 1);
  CHECK(entries(d / "cmp2") == 1);
  CHECK(slurp(d / "in.vtu") == original);
  fs::remove_all(d);
}

TEST_CASE("an output in a missing folder or onto a folder fails with exit 1 before any work, 0 files written",
          "[drivers][outputs]") {
  const fs::path d = scratch("folders");
  REQUIRE(hexflow(d, "generate grid " + q(d / "in.vtu") + " --n 3 --seed 2") == 0);
  const fs::path in = d / "in.vtu", out = d / "out.vtu";
  fs::create_directories(d / "afolder");
  for (const std::string& c :
       {"improve " + q(in) + " " + q(out) + " --report " + q(d / "nodir" / "r.json") + kFast,
        "improve " + q(in) + " " + q(d / "nodir" / "out.vtu") + kFast,
        "improve " + q(in) + " " + q(out) + " --report " + q(d / "afolder") + kFast,
        "convert " + q(in) + " " + q(d / "nodir" / "out.vtk"),
        "quality " + q(in) + " --cells " + q(d / "nodir" / "c.vtu"),
        "generate grid " + q(out) + " --n 3 --surface " + q(d / "nodir" / "s.vtu"),
        "compare " + q(in) + " --out " + q(d / "nodir" / "cmp") + kFast}) {
    INFO(c);
    CHECK(hexflow(d, c) == 1);
    CHECK(slurp(d / "stdout.txt").empty());
    const std::string err = slurp(d / "stderr.txt");
    CHECK(err.find("hexflow: ") == 0);
    CHECK((err.find("does not exist") != std::string::npos ||
           err.find("is a folder") != std::string::npos));
    CHECK_FALSE(fs::exists(out));
    CHECK_FALSE(fs::exists(d / "nodir"));
    CHECK(entries(d) == 4);  // in.vtu, afolder, stdout.txt, stderr.txt
  }
  fs::remove_all(d);
}

TEST_CASE("improve writes the report with written: false when writing OUT fails (64 KiB file limit), and exits 1",
          "[drivers][outputs]") {
  const fs::path d = scratch("report_on_failure");
  REQUIRE(hexflow(d, "generate grid " + q(d / "in.vtk") + " --n 14 --seed 2 --perturb 0.1") == 0);
  REQUIRE(fs::file_size(d / "in.vtk") > 64 * 1024);
  CHECK(hexflow_file_limit(d, "improve " + q(d / "in.vtk") + " " + q(d / "out.vtk") + " --report " +
                                  q(d / "r.json") + " --mode flow --tangent-steps 1 --interior-steps 1",
                           64) == 1);
  CHECK_FALSE(fs::exists(d / "out.vtk"));
  REQUIRE(fs::exists(d / "r.json"));
  const auto r = nlohmann::json::parse(slurp(d / "r.json"));
  CHECK(r["written"] == false);
  CHECK(r["error"].get<std::string>().find("out.vtk") != std::string::npos);
  CHECK(r.contains("quality_after"));
  fs::remove_all(d);
}

TEST_CASE("generate exits 1 (like every command) when OUT cannot be written (4 KiB file limit), and leaves 0 files",
          "[drivers][outputs]") {
  const fs::path d = scratch("generate_write_failure");
  CHECK(hexflow_file_limit(d, "generate grid " + q(d / "g.vtk") + " --n 8", 4) == 1);
  CHECK_FALSE(fs::exists(d / "g.vtk"));
  CHECK(entries(d) == 2);  // stdout.txt, stderr.txt: no temporary file left
  fs::remove_all(d);
}

TEST_CASE("compare that fails writing (48 KiB file limit) exits 1 and leaves neither DIR nor a staging folder: 0 new entries",
          "[drivers][outputs]") {
  const fs::path d = scratch("compare_failure");
  REQUIRE(hexflow(d, "generate grid " + q(d / "in.vtu") + " --n 4 --seed 4") == 0);
  const std::size_t before = entries(d);
  CHECK(hexflow_file_limit(d, "compare " + q(d / "in.vtu") + " --out " + q(d / "cmp") + kFast, 48) == 1);
  CHECK_FALSE(fs::exists(d / "cmp"));
  CHECK(entries(d) == before);
  // An existing DIR keeps its other files when a run fails, and gets all 14 outputs when it works.
  fs::create_directories(d / "cmp");
  { std::ofstream(d / "cmp" / "notes.txt") << "mine\n"; }
  CHECK(hexflow_file_limit(d, "compare " + q(d / "in.vtu") + " --out " + q(d / "cmp") + kFast, 48) == 1);
  CHECK(entries(d / "cmp") == 1);
  CHECK(hexflow(d, "compare " + q(d / "in.vtu") + " --out " + q(d / "cmp") + kFast) == 0);
  CHECK(entries(d / "cmp") == 15);
  CHECK(slurp(d / "cmp" / "notes.txt") == "mine\n");
  CHECK(entries(d) == before + 1);
  fs::remove_all(d);
}

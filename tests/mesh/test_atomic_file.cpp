// Stale temporaries of the atomic writer: what a killed writer left beside a target is removed by
// the next write to that target; a live writer's temporary, other targets' temporaries and files
// that merely look alike are kept.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>

#include "io_test_util.h"
#include "mesh/io/atomic_file.h"

using namespace hexflow;
using hexflow::test::TempDir;
using hexflow::test::write_text;
namespace fs = std::filesystem;

namespace {

// The id of a process that has exited (and been reaped).
long dead_pid() {
  const pid_t c = fork();
  if (c == 0) _exit(0);
  int st = 0;
  waitpid(c, &st, 0);
  return static_cast<long>(c);
}

void age(const std::string& p, std::chrono::minutes by) {
  fs::last_write_time(p, fs::file_time_type::clock::now() - by);
}

}  // namespace

TEST_CASE("temporary names: exactly .NAME.tmp<pid>_<8 hex>.EXT or the 8-digit form match", "[io][atomic]") {
  CHECK(parse_temp_name("out.vtu", ".out.vtu.tmp1234_0a1b2c3d.vtu").matches);
  CHECK(parse_temp_name("out.vtu", ".out.vtu.tmp1234_0a1b2c3d.vtu").pid == 1234);
  CHECK(parse_temp_name("out.vtu", ".out.vtu.tmp12345678.vtu").matches);
  CHECK(parse_temp_name("out.vtu", ".out.vtu.tmp12345678.vtu").pid == 0);
  CHECK_FALSE(parse_temp_name("out.vtu", ".out.vtu.tmp1234_0a1b2c3.vtu").matches);    // 7 hex digits
  CHECK_FALSE(parse_temp_name("out.vtu", ".out.vtu.tmp1234_0a1b2c3d.vtk").matches);   // other extension
  CHECK_FALSE(parse_temp_name("out.vtu", ".other.vtu.tmp1234_0a1b2c3d.vtu").matches); // other target
  CHECK_FALSE(parse_temp_name("out.vtu", ".out.vtu.tmp1234.vtu").matches);             // 4 digits, no pid
  CHECK_FALSE(parse_temp_name("out.vtu", ".out.vtu.tmpx234_0a1b2c3d.vtu").matches);
  CHECK_FALSE(parse_temp_name("out.vtu", "out.vtu").matches);
}

TEST_CASE("a write removes 3 stale temporaries of its target and keeps the 4 live or foreign ones",
          "[io][atomic]") {
  TempDir tmp;
  const std::string target = tmp.file("out.vtk");
  const long dead = dead_pid();
  const long live = static_cast<long>(getppid());  // the test runner's parent: alive
  auto tmpname = [&](const std::string& target_name, long pid, const char* tag, const char* ext) {
    return tmp.file("." + target_name + ".tmp" + (pid ? std::to_string(pid) + "_" : "") + tag + ext);
  };
  const std::string stale_dead = tmpname("out.vtk", dead, "0000beef", ".vtk");
  const std::string stale_old_live = tmpname("out.vtk", live, "0000cafe", ".vtk");  // 11 min old
  const std::string stale_legacy = tmpname("out.vtk", 0, "12345678", ".vtk");        // 11 min old
  const std::string live_recent = tmpname("out.vtk", live, "0000f00d", ".vtk");
  const std::string legacy_recent = tmpname("out.vtk", 0, "87654321", ".vtk");
  const std::string other_target = tmpname("other.vtk", dead, "0000beef", ".vtk");
  const std::string look_alike = tmp.file(".out.vtk.tmp" + std::to_string(dead) + "_beef.vtk");
  for (const auto& p : {stale_dead, stale_old_live, stale_legacy, live_recent, legacy_recent, other_target, look_alike})
    write_text(p, "partial");
  age(stale_old_live, std::chrono::minutes(11));
  age(stale_legacy, std::chrono::minutes(11));

  write_atomically(target, [](std::ostream& os) { os << "mesh\n"; });

  CHECK(hexflow::test::read_text(target) == "mesh\n");
  CHECK_FALSE(fs::exists(stale_dead));
  CHECK_FALSE(fs::exists(stale_old_live));
  CHECK_FALSE(fs::exists(stale_legacy));
  CHECK(fs::exists(live_recent));
  CHECK(fs::exists(legacy_recent));
  CHECK(fs::exists(other_target));
  CHECK(fs::exists(look_alike));
  // Nothing of this write is left beside the target.
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(tmp.path)) (void)e, ++files;
  CHECK(files == 5);  // target + the four kept
}

TEST_CASE("two concurrent writers to one target never remove each other's temporary (20 rounds)",
          "[io][atomic]") {
  TempDir tmp;
  const std::string target = tmp.file("out.msh");
  // The child holds a temporary open for writing (as a writer mid-write) while the parent writes
  // the same target 20 times; the child's temporary must survive and become the target at the end.
  int ready[2], go[2];
  REQUIRE(pipe(ready) == 0);
  REQUIRE(pipe(go) == 0);
  const pid_t c = fork();
  if (c == 0) {
    int status = 0;
    try {
      write_atomically(target, [&](std::ostream& os) {
        os << "child\n";
        os.flush();
        char x = 1;
        if (write(ready[1], &x, 1) != 1) status = 3;
        if (read(go[0], &x, 1) != 1) status = 4;
      });
    } catch (...) {
      status = 5;
    }
    _exit(status);
  }
  char x = 0;
  REQUIRE(read(ready[0], &x, 1) == 1);
  for (int i = 0; i < 20; ++i) write_atomically(target, [&](std::ostream& os) { os << "parent " << i << "\n"; });
  std::size_t temps = 0;
  for (const auto& e : fs::directory_iterator(tmp.path))
    if (parse_temp_name("out.msh", e.path().filename().string()).matches) ++temps;
  CHECK(temps == 1);  // the child's, alive
  CHECK(hexflow::test::read_text(target) == "parent 19\n");
  REQUIRE(write(go[1], &x, 1) == 1);
  int st = 0;
  waitpid(c, &st, 0);
  CHECK(WIFEXITED(st));
  CHECK(WEXITSTATUS(st) == 0);
  CHECK(hexflow::test::read_text(target) == "child\n");
}

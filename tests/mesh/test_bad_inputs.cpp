// Replays the regression files of data/bad-inputs/ through the hexflow binary: every malformed one
// (listed in malformed.txt) exits 2 with one line naming the file, in under 2 s of CPU and under
// 200 MB of peak memory, and writes nothing.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>
#include <vector>

#include "io_test_util.h"

using hexflow::test::TempDir;
namespace fs = std::filesystem;

namespace {

#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer)
#define HEXFLOW_TEST_SANITIZED 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define HEXFLOW_TEST_SANITIZED 1
#endif

struct Run {
  int exit_code = -1;  // -1: killed by a signal or by the watchdog
  std::string err;     // stderr
  double cpu_seconds = 0;
  double peak_mb = 0;
};

// Runs the hexflow binary with `args`, stderr captured, stdout discarded. A watchdog kills it after
// 60 s; outside sanitizer builds its address space is capped at 4 GB so that a regression cannot
// take the machine's memory while the test measures it.
Run run_hexflow(const std::vector<std::string>& args, const std::string& err_file) {
  Run r;
  const pid_t c = fork();
  if (c == 0) {
    const int devnull = open("/dev/null", O_WRONLY);
    const int err = open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (devnull < 0 || err < 0) _exit(120);
    dup2(devnull, 1);
    dup2(err, 2);
#ifndef HEXFLOW_TEST_SANITIZED
    rlimit lim{std::uint64_t{4} << 30, std::uint64_t{4} << 30};
    setrlimit(RLIMIT_AS, &lim);
#endif
    std::vector<char*> argv;
    std::string exe = HEXFLOW_EXE;
    argv.push_back(exe.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(exe.c_str(), argv.data());
    _exit(121);
  }
  const auto start = std::chrono::steady_clock::now();
  int st = 0;
  rusage ru{};
  while (true) {
    const pid_t w = wait4(c, &st, WNOHANG, &ru);
    if (w == c) break;
    if (std::chrono::steady_clock::now() - start > std::chrono::seconds(60)) {
      kill(c, SIGKILL);
      wait4(c, &st, 0, &ru);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (WIFEXITED(st)) r.exit_code = WEXITSTATUS(st);
  r.cpu_seconds = ru.ru_utime.tv_sec + ru.ru_utime.tv_usec * 1e-6 + ru.ru_stime.tv_sec + ru.ru_stime.tv_usec * 1e-6;
  r.peak_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;  // KiB on Linux
  r.err = hexflow::test::read_text(err_file);
  return r;
}

std::vector<std::string> listed(const std::string& list) {
  std::ifstream in(hexflow::test::data_file("bad-inputs/" + list));
  std::vector<std::string> names;
  std::string line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') names.push_back(line);
  return names;
}

void check_malformed(const Run& r, const std::string& path) {
  INFO(path << "\nstderr: " << r.err << "cpu " << r.cpu_seconds << " s, peak " << r.peak_mb << " MB");
  CHECK(r.exit_code == 2);
  CHECK(!r.err.empty());
  CHECK(r.err.find('\n') == r.err.size() - 1);  // one line
  CHECK(r.err.find(path) != std::string::npos);
  CHECK(r.cpu_seconds < 2.0);
  CHECK(r.peak_mb < 200.0);
}

}  // namespace

TEST_CASE("every file of data/bad-inputs is listed as malformed or valid (no file left untested)",
          "[io][bad-inputs]") {
  std::set<std::string> known;
  for (const auto& n : listed("malformed.txt")) known.insert(n);
  for (const auto& n : listed("valid.txt")) known.insert(n);
  CHECK(listed("malformed.txt").size() >= 15);
  for (const auto& e : fs::directory_iterator(hexflow::test::data_file("bad-inputs"))) {
    const std::string n = e.path().filename().string();
    if (n == "README.md" || n == "malformed.txt" || n == "valid.txt") continue;
    INFO(n);
    CHECK(known.count(n) == 1);
  }
}

TEST_CASE("each malformed regression file: hexflow info exits 2, one line naming it, < 2 s CPU, < 200 MB",
          "[io][bad-inputs]") {
  TempDir tmp;
  for (const std::string& name : listed("malformed.txt")) {
    const std::string path = hexflow::test::data_file("bad-inputs/" + name);
    REQUIRE(fs::exists(path));
    check_malformed(run_hexflow({"info", path}, tmp.file("err.txt")), path);
  }
}

TEST_CASE("each malformed regression file: hexflow convert exits 2 and writes no output (0 files)",
          "[io][bad-inputs]") {
  TempDir tmp;
  for (const std::string& name : listed("malformed.txt")) {
    const std::string path = hexflow::test::data_file("bad-inputs/" + name);
    const bool surface = name.size() > 4 && (name.substr(name.size() - 4) == ".ply" || name.substr(name.size() - 4) == ".off");
    const std::string out = tmp.file(surface ? "out/o.obj" : "out/o.vtu");
    fs::create_directories(tmp.file("out"));
    check_malformed(run_hexflow({"convert", path, out}, tmp.file("err.txt")), path);
    std::size_t files = 0;
    for (const auto& e : fs::directory_iterator(tmp.file("out"))) (void)e, ++files;
    INFO(name);
    CHECK(files == 0);
  }
}

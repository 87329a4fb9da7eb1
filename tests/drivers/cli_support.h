// Helpers of the end-to-end driver tests: a scratch folder per test case and a run of the hexflow
// executable (HEXFLOW_EXE).
#pragma once
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

// A fresh folder per test case.
fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() /
                     ("hexflow_test_drivers_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// Runs hexflow with `args` (stdout and stderr to files in `dir`); returns the exit code.
int hexflow(const fs::path& dir, const std::string& args) {
  const std::string cmd = std::string("\"") + HEXFLOW_EXE + "\" " + args + " > \"" +
                          (dir / "stdout.txt").string() + "\" 2> \"" +
                          (dir / "stderr.txt").string() + "\"";
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string q(const fs::path& p) { return "\"" + p.string() + "\""; }

// Fast flow settings for small meshes.
const std::string kFast = " --tangent-steps 5 --interior-steps 5 --max-seconds 10";

}  // namespace

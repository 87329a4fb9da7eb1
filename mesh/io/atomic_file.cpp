#include "mesh/io/atomic_file.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "mesh/errors.h"

namespace hexflow {

namespace {
std::string temp_name_for(const std::string& path) {
  namespace fs = std::filesystem;
  fs::path p(path);
  std::random_device rd;
  std::string tag = std::to_string(rd()) + std::to_string(rd());
  fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  return (dir / ("." + p.filename().string() + ".tmp" + tag.substr(0, 8) + p.extension().string()))
      .string();
}
}  // namespace

void write_atomically_to_path(const std::string& path,
                              const std::function<void(const std::string&)>& write) {
  namespace fs = std::filesystem;
  fs::path p(path);
  if (p.has_parent_path() && !fs::is_directory(p.parent_path()))
    throw IoError(path + ": cannot write: folder " + p.parent_path().string() + " does not exist");
  const std::string tmp = temp_name_for(path);
  try {
    write(tmp);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  std::error_code ec;
  fs::rename(tmp, p, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw IoError(path + ": cannot write: " + ec.message());
  }
}

void write_atomically(const std::string& path, const std::function<void(std::ostream&)>& write,
                      bool binary) {
  write_atomically_to_path(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, binary ? std::ios::binary | std::ios::out : std::ios::out);
    if (!out) throw IoError(path + ": cannot open for writing");
    write(out);
    out.flush();
    if (!out) throw IoError(path + ": write failed (disk full?)");
  });
}

}  // namespace hexflow

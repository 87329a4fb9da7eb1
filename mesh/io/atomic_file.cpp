#include "mesh/io/atomic_file.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "mesh/errors.h"

namespace hexflow {

namespace {

namespace fs = std::filesystem;

bool all_of(std::string_view s, bool (*ok)(char)) {
  if (s.empty()) return false;
  for (char c : s)
    if (!ok(c)) return false;
  return true;
}
bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_hex(char c) { return is_digit(c) || (c >= 'a' && c <= 'f'); }

// The temporary of a target "DIR/NAME.EXT": "DIR/.NAME.EXT.tmp<pid>_<8 hex digits>.EXT".
std::string temp_name_for(const fs::path& p) {
  std::random_device rd;
  char tag[9];
  std::snprintf(tag, sizeof tag, "%08x", static_cast<unsigned>(rd()));
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  return (dir / ("." + p.filename().string() + ".tmp" + std::to_string(::getpid()) + "_" + tag +
                 p.extension().string()))
      .string();
}

bool process_exists(long pid) {
  if (pid <= 0) return true;  // not a process we can ask about: treat as alive
  if (::kill(static_cast<pid_t>(pid), 0) == 0) return true;
  return errno != ESRCH;  // EPERM: it exists, owned by someone else
}

}  // namespace

TempFileInfo parse_temp_name(const std::string& target_filename, const std::string& name) {
  TempFileInfo r;
  const std::string prefix = "." + target_filename + ".tmp";
  const std::string ext = fs::path(target_filename).extension().string();
  if (name.size() < prefix.size() + ext.size() || name.compare(0, prefix.size(), prefix) != 0 ||
      name.compare(name.size() - ext.size(), ext.size(), ext) != 0)
    return r;
  const std::string_view tag =
      std::string_view(name).substr(prefix.size(), name.size() - prefix.size() - ext.size());
  const std::size_t us = tag.find('_');
  if (us == std::string_view::npos) {
    // The writer of HexFlow 0.1.0: eight decimal digits, no process id.
    if (tag.size() == 8 && all_of(tag, is_digit)) r.matches = true;
    return r;
  }
  const std::string_view pid = tag.substr(0, us), rnd = tag.substr(us + 1);
  if (pid.size() > 9 || !all_of(pid, is_digit) || rnd.size() != 8 || !all_of(rnd, is_hex)) return r;
  r.matches = true;
  r.pid = std::stol(std::string(pid));
  return r;
}

std::size_t remove_stale_temporaries(const std::string& path, std::chrono::seconds max_age) {
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  const std::string target = p.filename().string();
  if (target.empty()) return 0;
  std::size_t removed = 0;
  std::error_code ec;
  fs::directory_iterator it(dir, ec), end;
  if (ec) return 0;
  const auto now = fs::file_time_type::clock::now();
  for (; it != end; it.increment(ec)) {
    if (ec) break;
    const std::string name = it->path().filename().string();
    const TempFileInfo info = parse_temp_name(target, name);
    if (!info.matches) continue;
    std::error_code e2;
    if (!it->is_regular_file(e2) || e2) continue;
    const auto mtime = fs::last_write_time(it->path(), e2);
    if (e2) continue;
    const bool old = now - mtime > max_age;
    // Our own process's temporaries belong to a write in progress (another thread).
    const bool own = info.pid == static_cast<long>(::getpid());
    const bool dead_owner = info.pid > 0 && !own && !process_exists(info.pid);
    if (old || dead_owner) {
      if (fs::remove(it->path(), e2)) ++removed;
    }
  }
  return removed;
}

void write_atomically_to_path(const std::string& path,
                              const std::function<void(const std::string&)>& write) {
  fs::path p(path);
  if (p.has_parent_path() && !fs::is_directory(p.parent_path()))
    throw IoError(path + ": cannot write: folder " + p.parent_path().string() + " does not exist");
  // Before writing: the space a killed writer left behind may be what this write needs.
  remove_stale_temporaries(path);
  const std::string tmp = temp_name_for(p);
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

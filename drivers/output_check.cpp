#include "drivers/output_check.h"

#include <sys/stat.h>
#include <unistd.h>

#include "drivers/command.h"

namespace hexflow::cli {
namespace fs = std::filesystem;

namespace {

fs::path canonical_of(const std::string& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(fs::absolute(p, ec), ec);
  return ec ? fs::absolute(p).lexically_normal() : c;
}

// The folder an output is written into ("." for a bare file name).
fs::path folder_of(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

void check_writable_folder(const std::string& option, const std::string& path,
                           const fs::path& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    throw WorkFailed(option + " " + path + ": folder " + folder.string() + " does not exist");
  if (access(folder.c_str(), W_OK | X_OK) != 0)
    throw WorkFailed(option + " " + path + ": folder " + folder.string() + " is not writable");
}

}  // namespace

bool same_file(const std::string& a, const std::string& b) {
  struct stat sa, sb;
  if (stat(a.c_str(), &sa) == 0 && stat(b.c_str(), &sb) == 0)
    return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
  return canonical_of(a) == canonical_of(b);
}

void check_outputs(const std::vector<std::string>& inputs, const std::vector<Output>& outputs,
                   bool check_folders) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const Output& o = outputs[i];
    if (o.path.empty()) continue;
    for (const std::string& in : inputs)
      if (!in.empty() && same_file(o.path, in))
        throw UsageError(o.option + " " + o.path + " is the input " + in +
                         "; refusing to overwrite it");
    for (std::size_t k = 0; k < i; ++k)
      if (!outputs[k].path.empty() && same_file(o.path, outputs[k].path))
        throw UsageError(o.option + " " + o.path + " is the same file as " + outputs[k].option +
                         " " + outputs[k].path + "; each output needs its own file");
    std::error_code ec;
    if (fs::is_directory(o.path, ec))
      throw WorkFailed(o.option + " " + o.path + " is a folder, not a file");
    if (check_folders) check_writable_folder(o.option, o.path, folder_of(o.path));
  }
}

void check_output_folder(const std::string& option, const std::string& dir) {
  std::error_code ec;
  const fs::path d = fs::absolute(dir, ec).lexically_normal();
  if (fs::exists(d, ec)) {
    if (!fs::is_directory(d, ec)) throw WorkFailed(option + " " + dir + " exists and is not a folder");
    check_writable_folder(option, dir, d);
  }
  const fs::path parent = (d.has_filename() ? d : d.parent_path()).parent_path();
  check_writable_folder(option, dir, parent);
}

StagedFolder::StagedFolder(const std::string& dir) {
  std::error_code ec;
  target_ = fs::absolute(dir, ec).lexically_normal();
  if (!target_.has_filename()) target_ = target_.parent_path();
  const fs::path base = target_.parent_path() / ("." + target_.filename().string() + ".tmp");
  for (int i = 0;; ++i) {
    staging_ = base.string() + std::to_string(getpid()) + (i ? "-" + std::to_string(i) : "");
    if (fs::create_directory(staging_, ec)) break;
    if (ec || i > 100)
      throw IoError("cannot create a folder beside " + dir + ": " +
                    (ec ? ec.message() : std::string("too many stale temporary folders")));
  }
}

StagedFolder::~StagedFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void StagedFolder::commit() {
  std::error_code ec;
  if (!fs::exists(target_, ec)) {
    fs::rename(staging_, target_, ec);
    if (ec) throw IoError("cannot move the results into " + target_.string() + ": " + ec.message());
  } else {
    std::vector<fs::path> files;
    for (const fs::directory_entry& e : fs::directory_iterator(staging_)) files.push_back(e.path());
    for (const fs::path& f : files) {
      fs::rename(f, target_ / f.filename(), ec);
      if (ec)
        throw IoError("cannot move " + f.filename().string() + " into " + target_.string() +
                      ": " + ec.message());
    }
    fs::remove(staging_, ec);
  }
  committed_ = true;
}

}  // namespace hexflow::cli

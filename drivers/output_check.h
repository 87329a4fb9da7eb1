// The checks every command makes on the files it will write, before any work: nothing the user
// owns is overwritten and no long run ends on an output that cannot be written.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace hexflow::cli {

// An output file and the option that names it ("OUT", "--report", "--cells", ...).
struct Output {
  std::string option;
  std::string path;
};

// True when `a` and `b` name the same file: by device and inode when both exist (so also
// through symbolic and hard links), otherwise by their canonical paths.
bool same_file(const std::string& a, const std::string& b);

// Throws UsageError (exit 2) when an output (those with an empty path are skipped) is one of
// `inputs` or another output; WorkFailed (exit 1: it cannot be written) when it is an existing
// folder or (with check_folders) its folder does not exist or is not writable.
void check_outputs(const std::vector<std::string>& inputs, const std::vector<Output>& outputs,
                   bool check_folders = true);

// An output folder (`compare --out`): an existing writable folder, or a new one whose parent
// folder exists and is writable. Throws WorkFailed.
void check_output_folder(const std::string& option, const std::string& dir);

// A folder written as a whole: the files go into a fresh hidden folder beside `dir`, which
// commit() moves into place (renamed to `dir`, or its files moved into an existing `dir`). Left
// uncommitted (an exception, a failed write) the staging folder is removed and `dir` is as
// before. Throws IoError.
class StagedFolder {
 public:
  explicit StagedFolder(const std::string& dir);
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;
  const std::filesystem::path& path() const { return staging_; }
  void commit();

 private:
  std::filesystem::path target_, staging_;
  bool committed_ = false;
};

}  // namespace hexflow::cli

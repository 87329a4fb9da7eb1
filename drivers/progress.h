// Progress of long CLI runs on stderr: "stage  step/total  elapsed", rewritten in place, only when
// stderr is a terminal and not --quiet. Library code reports through a ProgressFn callback
// (stage, step 1-based, total steps); this turns it into a throttled status line.
#pragma once
#include <chrono>
#include <functional>
#include <string>

namespace hexflow::cli {

class Progress {
 public:
  // enabled: show anything at all (false for --quiet, --json); the line is shown only when
  // stderr is also a terminal.
  explicit Progress(bool enabled);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  bool active() const { return active_; }
  // Prefix shown before the stage name (e.g. the mode in `compare`).
  void set_prefix(std::string prefix) { prefix_ = std::move(prefix); }
  void update(const std::string& stage, int step, int total);
  // A callback for the library's options structs (empty when inactive).
  std::function<void(const std::string&, int, int)> callback();
  // Clears the status line (before printing anything else on stderr or at the end).
  void clear();

 private:
  bool active_ = false;
  bool shown_ = false;
  std::string prefix_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace hexflow::cli

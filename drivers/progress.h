// Progress of long CLI runs on stderr. Library code reports through callbacks: ProgressFn
// (stage, step 1-based, total steps; step = total = 0 announces one of the pipeline's stages:
// "flow", "optimize", "fallback", "smart", the names of the summary) and the optimiser's
// per-round counts of what is left (OptimizeOptions::on_round). This turns them into one status
// line:
//
//   combined optimize  round 12  3 inverted, 41 bad left  worst SJ -0.12   4.2 s
//   combined flow  step 14/20  ETA 1.3 s   2.8 s
//
// A background ticker redraws the line at least every second, so the elapsed time moves while a
// stage works between callbacks. On a terminal the line is rewritten in place (at most ten
// redraws a second); when stderr is not a terminal nothing is shown unless asked (--progress),
// and then one line is printed per second and per stage. The ETA is shown only where the total
// is known (flow steps); the optimiser's rounds have a cap, not a total, so none is shown there.
// Showing progress never changes a result.
#pragma once
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace hexflow::cli {

class Progress {
 public:
  // enabled: show progress on a terminal (false for --quiet, --json); forced: show it even when
  // stderr is not a terminal (--progress), as plain lines.
  explicit Progress(bool enabled, bool forced = false);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  bool active() const { return active_; }
  // Prefix shown before the stage name (e.g. the mode in `compare`).
  void set_prefix(std::string prefix);
  void update(const std::string& stage, int step, int total);
  // What the optimiser has left after a round (inverted or degenerate, bad, worst scaled Jacobian).
  void left(long broken, long bad, double worst_sj);
  // Callbacks for the library's options structs (empty when inactive).
  std::function<void(const std::string&, int, int)> callback();
  std::function<void(long, long, double)> left_callback();
  // Clears the status line (before printing anything else on stderr or at the end) and forgets
  // the stage.
  void clear();

 private:
  using Clock = std::chrono::steady_clock;
  std::string line_locked(Clock::time_point now) const;
  void draw_locked(bool force);
  void finish_locked();
  void tick();

  bool active_ = false;
  bool terminal_ = false;
  bool shown_ = false;
  std::string prefix_;
  std::string stage_;                    // the pipeline's stage ("" until one is announced)
  std::string step_name_;                // the library's inner stage ("flow", "normal", ...)
  int step_ = 0, total_ = 0;
  int first_step_ = 0;                   // the first step seen of this inner stage, and when
  Clock::time_point first_step_at_;
  bool have_left_ = false;
  long broken_ = 0, bad_ = 0;
  double worst_sj_ = 0;
  Clock::time_point start_, last_draw_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread ticker_;
};

}  // namespace hexflow::cli

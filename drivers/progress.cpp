#include "drivers/progress.h"

#include <cmath>
#include <cstdio>
#include <unistd.h>

#include <fmt/format.h>

namespace hexflow::cli {

namespace {
// The library's inner stage names, as the summary calls them.
std::string step_text(const std::string& name) {
  if (name == "normal" || name == "denoise") return "denoise step";
  if (name == "tangent") return "tangent step";
  return "step";
}
}  // namespace

Progress::Progress(bool enabled, bool forced)
    : terminal_(isatty(2) != 0), start_(Clock::now()), last_draw_(start_ - std::chrono::seconds(1)) {
  active_ = forced || (enabled && terminal_);
  if (active_) ticker_ = std::thread([this] { tick(); });
}

Progress::~Progress() {
  if (ticker_.joinable()) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    ticker_.join();
  }
  clear();
}

void Progress::set_prefix(std::string prefix) {
  std::lock_guard<std::mutex> lock(mutex_);
  prefix_ = std::move(prefix);
}

void Progress::update(const std::string& stage, int step, int total) {
  if (!active_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  const auto now = Clock::now();
  if (step == 0 && total == 0) {  // a pipeline stage begins
    finish_locked();
    stage_ = stage;
    step_name_.clear();
    step_ = total_ = 0;
    have_left_ = false;
    draw_locked(true);
    return;
  }
  if (stage_.empty()) stage_ = stage;  // called by a library function directly
  if (stage != step_name_ || step < step_ || total != total_) {
    step_name_ = stage;
    first_step_ = step;
    first_step_at_ = now;
  }
  step_ = step;
  total_ = total;
  // On a terminal: at most ten redraws a second, but always the last step.
  draw_locked(terminal_ && step == total);
}

void Progress::left(long broken, long bad, double worst_sj) {
  if (!active_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  have_left_ = true;
  broken_ = broken;
  bad_ = bad;
  worst_sj_ = worst_sj;
}

std::string Progress::line_locked(Clock::time_point now) const {
  std::string line = prefix_.empty() ? stage_ : prefix_ + " " + stage_;
  const bool rounds = step_name_ == "optimize";  // a cap (max_rounds), not a total
  if (step_ > 0) {
    if (rounds) line += fmt::format("  round {}", step_);
    else if (total_ > 0) line += fmt::format("  {} {}/{}", step_text(step_name_), step_, total_);
    else line += fmt::format("  {} {}", step_text(step_name_), step_);
  }
  if (have_left_) {
    line += fmt::format("  {} inverted, {} bad left", broken_, bad_);
    if (std::isfinite(worst_sj_)) line += fmt::format("  worst SJ {:.3g}", worst_sj_);
  }
  if (!rounds && total_ > 0 && step_ > first_step_ && step_ < total_) {
    const double per = std::chrono::duration<double>(now - first_step_at_).count() /
                       (step_ - first_step_);
    line += fmt::format("  ETA {:.1f} s", per * (total_ - step_));
  }
  line += fmt::format("  {:.1f} s", std::chrono::duration<double>(now - start_).count());
  return line;
}

void Progress::draw_locked(bool force) {
  if (!active_ || stage_.empty()) return;
  const auto now = Clock::now();
  if (terminal_) {
    if (!force && now - last_draw_ < std::chrono::milliseconds(100)) return;
    std::fprintf(stderr, "\r\033[K%s", line_locked(now).c_str());
  } else {
    // Plain lines for logs: one per stage and one per second.
    if (!force && now - last_draw_ < std::chrono::seconds(1)) return;
    std::fprintf(stderr, "progress: %s\n", line_locked(now).c_str());
  }
  std::fflush(stderr);
  last_draw_ = now;
  shown_ = terminal_;
}

void Progress::tick() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    wake_.wait_for(lock, std::chrono::milliseconds(250));
    if (stop_) break;
    // At least one redraw a second, whatever the library reports.
    if (Clock::now() - last_draw_ >= std::chrono::milliseconds(terminal_ ? 500 : 1000))
      draw_locked(true);
  }
}

std::function<void(const std::string&, int, int)> Progress::callback() {
  if (!active_) return {};
  return [this](const std::string& stage, int step, int total) { update(stage, step, total); };
}

std::function<void(long, long, double)> Progress::left_callback() {
  if (!active_) return {};
  return [this](long broken, long bad, double worst_sj) { left(broken, bad, worst_sj); };
}

void Progress::finish_locked() {
  // In a log, the last state of the stage that ends (its rounds and what was left).
  if (terminal_ || stage_.empty() || (step_ == 0 && !have_left_)) return;
  std::fprintf(stderr, "progress: %s  done\n", line_locked(Clock::now()).c_str());
  std::fflush(stderr);
  last_draw_ = Clock::now();
}

void Progress::clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (active_) finish_locked();
  stage_.clear();
  step_name_.clear();
  step_ = total_ = 0;
  have_left_ = false;
  if (!shown_) return;
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
  shown_ = false;
}

}  // namespace hexflow::cli

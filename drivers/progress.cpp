#include "drivers/progress.h"

#include <cstdio>
#include <unistd.h>

namespace hexflow::cli {

Progress::Progress(bool enabled)
    : active_(enabled && isatty(2) != 0),
      start_(std::chrono::steady_clock::now()),
      last_(start_ - std::chrono::seconds(1)) {}

Progress::~Progress() { clear(); }

void Progress::update(const std::string& stage, int step, int total) {
  if (!active_) return;
  const auto now = std::chrono::steady_clock::now();
  // At most ten redraws a second, but always the last step of a stage.
  if (step != total && now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  std::string line = prefix_.empty() ? stage : prefix_ + " " + stage;
  char buf[96];
  if (total > 0)
    std::snprintf(buf, sizeof buf, "  %d/%d  %.1f s", step, total, elapsed);
  else
    std::snprintf(buf, sizeof buf, "  %.1f s", elapsed);
  line += buf;
  std::fprintf(stderr, "\r\033[K%s", line.c_str());
  std::fflush(stderr);
  shown_ = true;
}

std::function<void(const std::string&, int, int)> Progress::callback() {
  if (!active_) return {};
  return [this](const std::string& stage, int step, int total) { update(stage, step, total); };
}

void Progress::clear() {
  if (!shown_) return;
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
  shown_ = false;
}

}  // namespace hexflow::cli

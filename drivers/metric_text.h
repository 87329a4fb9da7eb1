// Text of a quality value in the CLI's tables: Verdict's unbounded values (|v| >= 1e29, e.g. the
// condition number 1e30 / 3 of an inverted hex) print as "inf" / "-inf", others with `spec`.
#pragma once
#include <cmath>
#include <string>

#include <fmt/format.h>

namespace hexflow::cli {

inline std::string metric_text(double v, fmt::format_string<double> spec) {
  if (std::abs(v) >= 1e29) return v > 0 ? "inf" : "-inf";
  return fmt::format(spec, v);
}

}  // namespace hexflow::cli

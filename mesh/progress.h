// The progress callback every long-running step of the library takes (flow, optimisation, the
// pipeline): stage name, step (1-based), total steps; step = total = 0 announces a stage.
#pragma once
#include <functional>
#include <string>

namespace hexflow {

using ProgressFn = std::function<void(const std::string& stage, int step, int total)>;

}  // namespace hexflow

// Command-line flags shared by `hexflow improve` and `hexflow compare`: they fill the pipeline
// options of improve/pipeline.h.
#pragma once
// ---- command-line flags shared by `improve` and `compare` ----
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "improve/pipeline.h"

namespace hexflow::cli {

struct PipelineFlags {
  PipelineOptions options;
  std::string mode = "combined";
  double feature_angle = -1;  // < 0: each module's default
  bool no_tangent = false;
  bool no_fallback = false;
  bool no_keep_grading = false;
};

// Adds --denoise, --normal-steps, --tangent-steps, --interior-steps, --dt, --feature-angle,
// --no-tangent, --free-boundary, --max-seconds, --min-scaled-jacobian, --max-condition,
// --target-scaled-jacobian, --final-pass-steps, --no-fallback (a no-op), --no-keep-grading (and
// --mode when with_mode).
void add_pipeline_flags(CLI::App& app, PipelineFlags& flags, bool with_mode);
// The options after parsing (validated; throws OptionsError).
PipelineOptions pipeline_options(const PipelineFlags& flags);
// The options as JSON, for reports.
nlohmann::json options_json(const PipelineOptions& options);

}  // namespace hexflow::cli

// Command-line flags shared by `hexflow improve` and `hexflow compare`: they fill the pipeline
// options of improve/pipeline.h.
#pragma once
// ---- command-line flags shared by `improve` and `compare` ----
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "improve/pipeline.h"
#include "mesh/io/triangle_surface.h"

namespace hexflow::cli {

struct PipelineFlags {
  PipelineOptions options;
  std::string mode = "combined";
  double feature_angle = -1;  // < 0: each module's default
  bool no_tangent = false;
  bool all_normal_steps = false;     // --all-normal-steps: no noise-level stopping rule
  bool no_fallback = false;
  bool no_keep_grading = false;
  bool free_boundary = false;        // --free-boundary: the default; accepted, changes nothing
  std::string surface;               // --surface FILE: target surface of the boundary
  std::string fixed_field = "fixed"; // --fixed-field NAME: point field of pinned vertices
  std::string fixed_ids;             // --fixed-ids FILE: pinned vertex ids, one per line
};

// What load_surface_inputs() found, kept alive for the options that point into it.
struct SurfaceInputs {
  TargetSurface target;
  std::string pinned_from;  // "field NAME", "file PATH" or "" (none)
  std::size_t pinned = 0;
};

// Adds --denoise, --normal-steps, --tangent-steps, --interior-steps, --dt, --feature-angle,
// --no-tangent, --fixed-boundary, --free-boundary (a no-op alias), --surface-tolerance, --surface,
// --fixed-field, --fixed-ids, --max-seconds, --min-scaled-jacobian, --max-condition,
// --target-scaled-jacobian, --final-pass-steps, --no-fallback (a no-op), --no-keep-grading (and
// --mode when with_mode).
void add_pipeline_flags(CLI::App& app, PipelineFlags& flags, bool with_mode);
// The options after parsing (validated; throws OptionsError).
PipelineOptions pipeline_options(const PipelineFlags& flags);
// The surface domain's inputs for `mesh` (a hex mesh; null for a quad surface): the target
// surface (--surface, read with read_triangle_surface) and the pinned vertices (--fixed-ids,
// else the point field --fixed-field when the mesh has it). Fills options.surface_domain,
// whose target points into `inputs`. Throws ParseError / IoError / OptionsError.
void load_surface_inputs(const PipelineFlags& flags, const HexMesh* mesh, SurfaceInputs& inputs,
                         PipelineOptions& options);
// The options as JSON, for reports.
nlohmann::json options_json(const PipelineOptions& options);

}  // namespace hexflow::cli

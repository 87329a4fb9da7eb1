// The command-line names of the library's option fields. The library's validate() functions
// throw OptionsError naming the struct and the field ("OptimizeOptions", "max_seconds"); the CLI
// (and the Python module, with its keyword names) tells the user the name they typed
// ("--max-seconds must be > 0, got -1"). The library knows nothing of these names.
#pragma once
#include <string>

#include "mesh/errors.h"

namespace hexflow::cli {

// "--max-seconds" for ("OptimizeOptions", "max_seconds"); "" when no option sets that field.
inline std::string option_for_field(const std::string& owner, const std::string& field) {
  struct Name {
    const char *owner, *field, *option;
  };
  static const Name kNames[] = {
      {"OptimizeOptions", "min_scaled_jacobian", "--min-scaled-jacobian"},
      {"OptimizeOptions", "max_condition", "--max-condition"},
      {"OptimizeOptions", "feature_angle_deg", "--feature-angle"},
      {"OptimizeOptions", "surface_tolerance", "--surface-tolerance"},
      {"OptimizeOptions", "target_scaled_jacobian", "--target-scaled-jacobian"},
      {"OptimizeOptions", "max_seconds", "--max-seconds"},
      {"SurfaceFlowOptions", "normal_steps", "--normal-steps"},
      {"SurfaceFlowOptions", "tangent_steps", "--tangent-steps"},
      {"SurfaceFlowOptions", "dt", "--dt"},
      {"SurfaceFlowOptions", "feature_angle_deg", "--feature-angle"},
      {"HexFlowOptions", "interior_steps", "--interior-steps"},
      {"SurfaceDomainOptions", "feature_angle_deg", "--feature-angle"},
      {"SurfaceDomainOptions", "target", "--surface"},
      {"PipelineOptions", "final_pass_steps", "--final-pass-steps"},
      {"MoleculeOptions", "spacing", "--spacing"},
      {"MoleculeOptions", "blobbiness", "--blobbiness"},
  };
  for (const Name& n : kNames)
    if (owner == n.owner && field == n.field) return n.option;
  return "";
}

// The error as the user should read it: "--max-seconds must be > 0, got -1" when an option sets
// the field, else the library's own message.
inline std::string option_error_text(const OptionsError& e) {
  const std::string option = option_for_field(e.owner(), e.field());
  return option.empty() ? std::string(e.what()) : option + " " + e.problem();
}

}  // namespace hexflow::cli

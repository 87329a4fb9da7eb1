#include "drivers/pipeline_flags.h"

#include <cmath>

#include "mesh/errors.h"

namespace hexflow::cli {

void add_pipeline_flags(CLI::App& app, PipelineFlags& flags, bool with_mode) {
  PipelineOptions& o = flags.options;
  if (with_mode)
    app.add_option("--mode", flags.mode,
                   "combined (flow, then optimisation where still bad; default), flow, optimize")
        ->check(CLI::IsMember({"combined", "flow", "optimize"}))
        ->capture_default_str();
  app.add_flag("--denoise", o.flow.surface.denoise,
               "smooth the surface first (surface diffusion along the normals); otherwise the "
               "input surface is kept");
  app.add_option("--normal-steps", o.flow.surface.normal_steps, "surface diffusion steps (--denoise)")
      ->capture_default_str();
  app.add_option("--tangent-steps", o.flow.surface.tangent_steps,
                 "tangent mass-centre steps on the surface")
      ->capture_default_str();
  app.add_option("--interior-steps", o.flow.interior_steps,
                 "interior mass-centre relaxation steps (hex meshes)")
      ->capture_default_str();
  app.add_option("--dt", o.flow.surface.dt, "surface diffusion time step; 0 = automatic (h^4/2)")
      ->capture_default_str();
  app.add_option("--feature-angle", flags.feature_angle,
                 "dihedral angle (degrees) above which an edge is a sharp feature (default: flow " +
                     std::to_string(static_cast<int>(o.flow.surface.feature_angle_deg)) +
                     ", optimisation " + std::to_string(static_cast<int>(o.optimize.feature_angle)) +
                     ")");
  app.add_flag("--no-tangent", flags.no_tangent, "no tangent movement of surface vertices");
  app.add_flag("--free-boundary", o.optimize.free_boundary,
               "optimisation may slide boundary vertices on the input surface");
  app.add_option("--max-seconds", o.optimize.max_seconds,
                 "time budget of the optimisation (seconds; default: none, the run ends by itself "
                 "and its result does not depend on the machine)");
  app.add_option("--target-scaled-jacobian", o.optimize.target_scaled_jacobian,
                 "stop raising the worst scaled Jacobian once it reaches this (default: raise it "
                 "until no move improves it)");
  app.add_option("--min-scaled-jacobian", o.optimize.min_scaled_jacobian,
                 "elements with a smaller scaled Jacobian are bad (optimised)")
      ->capture_default_str();
  app.add_option("--max-condition", o.optimize.max_condition,
                 "elements with a larger condition number are bad (optimised)")
      ->capture_default_str();
  app.add_option("--final-pass-steps", o.final_pass_steps,
                 "combined: steps of the final smart flow pass (0 = none)")
      ->capture_default_str();
  app.add_flag("--no-fallback", flags.no_fallback,
               "accepted for old scripts: combined optimises once (no second, optimise-alone run)");
  app.add_flag("--no-keep-grading", flags.no_keep_grading,
               "hex flow: plain mass-centre relaxation as in the paper (evens out cell sizes); "
               "by default the input's grading is kept");
}

PipelineOptions pipeline_options(const PipelineFlags& flags) {
  PipelineOptions o = flags.options;
  o.mode = parse_pipeline_mode(flags.mode);
  if (flags.feature_angle >= 0) {
    o.flow.surface.feature_angle_deg = flags.feature_angle;
    o.optimize.feature_angle = flags.feature_angle;
  }
  if (flags.no_tangent) o.flow.surface.tangent = false;
  if (flags.no_fallback) o.fallback = false;
  if (flags.no_keep_grading) o.flow.keep_grading = false;
  o.validate();
  return o;
}

nlohmann::json options_json(const PipelineOptions& o) {
  nlohmann::json j;
  j["mode"] = to_string(o.mode);
  j["denoise"] = o.flow.surface.denoise;
  j["normal_steps"] = o.flow.surface.normal_steps;
  j["tangent_steps"] = o.flow.surface.tangent_steps;
  j["interior_steps"] = o.flow.interior_steps;
  j["dt"] = o.flow.surface.dt;
  j["feature_angle_flow"] = o.flow.surface.feature_angle_deg;
  j["feature_angle_optimize"] = o.optimize.feature_angle;
  j["tangent"] = o.flow.surface.tangent;
  j["free_boundary"] = o.optimize.free_boundary;
  j["max_seconds"] = std::isfinite(o.optimize.max_seconds) ? nlohmann::json(o.optimize.max_seconds)
                                                            : nlohmann::json(nullptr);
  j["target_scaled_jacobian"] = std::isfinite(o.optimize.target_scaled_jacobian)
                                    ? nlohmann::json(o.optimize.target_scaled_jacobian)
                                    : nlohmann::json(nullptr);
  j["min_scaled_jacobian"] = o.optimize.min_scaled_jacobian;
  j["max_condition"] = o.optimize.max_condition;
  j["fallback"] = o.fallback;
  j["keep_grading"] = o.flow.keep_grading;
  j["final_pass_steps"] = o.final_pass_steps;
  return j;
}

}  // namespace hexflow::cli

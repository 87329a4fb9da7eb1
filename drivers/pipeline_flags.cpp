#include "drivers/pipeline_flags.h"

#include <algorithm>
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
  app.add_flag("--all-normal-steps", flags.all_normal_steps,
               "run every --normal-steps step (by default the steps end, that step undone, at one "
               "that moves the shape itself rather than noise: docs/METHOD.md 4.1)");
  app.add_option("--tangent-steps", o.flow.surface.tangent_steps,
                 "tangent mass-centre steps on the surface")
      ->capture_default_str();
  app.add_option("--interior-steps", o.flow.interior_steps,
                 "interior mass-centre relaxation steps (hex meshes)")
      ->capture_default_str();
  app.add_option("--dt", o.flow.surface.dt, "surface diffusion time step; 0 = automatic (h^4/2)")
      ->capture_default_str();
  app.add_option("--feature-angle", flags.feature_angle,
                 "dihedral angle (degrees) above which an edge is a sharp feature, for the flow "
                 "and the optimiser alike (default " +
                     std::to_string(static_cast<int>(o.surface_domain.feature_angle_deg)) + ")");
  app.add_flag("--no-tangent", flags.no_tangent, "no tangent movement of surface vertices");
  app.add_flag("--fixed-boundary", o.optimize.fixed_boundary,
               "the optimiser holds boundary vertices (by default they slide on the surface: "
               "corners fixed, curve vertices on their curves, face vertices on the surface)");
  app.add_flag("--free-boundary", flags.free_boundary,
               "boundary vertices slide on the surface (the default; kept for old scripts)");
  app.add_option("--surface-tolerance", o.optimize.surface_tolerance,
                 "distance (mesh units) a boundary vertex may keep from the surface when that "
                 "untangles; 0 = exactly on it")
      ->capture_default_str();
  app.add_option("--surface", flags.surface,
                 "target surface of the boundary instead of the input's own (.obj .stl .ply .off "
                 ".vtk, triangles or quads); features detected on it by angle");
  app.add_option("--fixed-field", flags.fixed_field,
                 "point field whose nonzero values pin vertices (never moved)")
      ->capture_default_str();
  app.add_option("--fixed-ids", flags.fixed_ids,
                 "file of vertex ids to pin (one 0-based id per line); replaces --fixed-field");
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
  // One feature angle for the domain, the flow of quad surfaces and the optimiser.
  if (flags.feature_angle >= 0) o.surface_domain.feature_angle_deg = flags.feature_angle;
  o.flow.surface.feature_angle_deg = o.surface_domain.feature_angle_deg;
  o.optimize.feature_angle_deg = o.surface_domain.feature_angle_deg;
  if (flags.no_tangent) o.flow.surface.tangent = false;
  if (flags.all_normal_steps) o.flow.surface.stop_at_shape = false;
  if (flags.no_fallback) o.fallback = false;
  if (flags.no_keep_grading) o.flow.keep_grading = false;
  o.validate();
  return o;
}

void load_surface_inputs(const PipelineFlags& flags, const HexMesh* mesh, SurfaceInputs& in,
                         PipelineOptions& options) {
  SurfaceDomainOptions& d = options.surface_domain;
  if (!mesh) {
    if (!flags.surface.empty() || !flags.fixed_ids.empty())
      throw OptionsError("--surface and --fixed-ids apply to hex meshes only");
    return;
  }
  if (!flags.surface.empty()) {
    in.target = read_triangle_surface(flags.surface);
    d.target = &in.target;
  }
  if (!flags.fixed_ids.empty()) {
    d.pinned = read_vertex_ids(flags.fixed_ids, mesh->num_vertices());
    in.pinned_from = "file " + flags.fixed_ids;
  } else {
    d.pinned = pinned_from_field(*mesh, flags.fixed_field);
    if (!d.pinned.empty()) in.pinned_from = "field " + flags.fixed_field;
    else if (flags.fixed_field != "fixed")
      throw OptionsError("--fixed-field: the mesh has no point field '" + flags.fixed_field + "'");
  }
  in.pinned = static_cast<std::size_t>(std::count(d.pinned.begin(), d.pinned.end(), 1));
}

nlohmann::json options_json(const PipelineOptions& o) {
  nlohmann::json j;
  j["mode"] = to_string(o.mode);
  j["denoise"] = o.flow.surface.denoise;
  j["normal_steps"] = o.flow.surface.normal_steps;
  j["all_normal_steps"] = !o.flow.surface.stop_at_shape;
  j["tangent_steps"] = o.flow.surface.tangent_steps;
  j["interior_steps"] = o.flow.interior_steps;
  j["dt"] = o.flow.surface.dt;
  j["feature_angle"] = o.surface_domain.feature_angle_deg;
  j["tangent"] = o.flow.surface.tangent;
  j["fixed_boundary"] = o.optimize.fixed_boundary;
  j["surface_tolerance"] = o.optimize.surface_tolerance;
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

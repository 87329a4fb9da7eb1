// Geometric flow on a quad surface (MATH.md §2-5): optional surface diffusion (normal movement,
// denoising) followed by feature-preserving tangent mass-centre relaxation, vertices projected
// back onto the input surface. Owner: flow (issue 4). Fields may be added; names are used by
// drivers/cmd_improve.cpp.
#pragma once
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "mesh/quad_mesh.h"

namespace hexflow {

// Progress callback: stage name, step (1-based), total steps.
using ProgressFn = std::function<void(const std::string& stage, int step, int total)>;

struct SurfaceFlowOptions {
  bool denoise = false;            // --denoise: surface diffusion (normal movement) first
  int normal_steps = 20;           // --normal-steps
  int tangent_steps = 20;          // --tangent-steps
  double dt = 0;                   // --dt; 0 = automatic from the mean edge length (h^4 / 2)
  double feature_angle_deg = 30;   // --feature-angle: dihedral angle that makes a feature edge
  bool tangent = true;             // --no-tangent sets it false
  bool smart = true;               // smart acceptance of tangent moves (MATH.md §6)
  ProgressFn progress;
  void validate() const;           // throws OptionsError saying what is wrong
};

struct SurfaceFlowReport {
  nlohmann::json to_json() const;
  nlohmann::json data;  // filled by the implementation (per-step volume, area, largest move...)
};

SurfaceFlowReport flow_surface(QuadMesh& mesh, const SurfaceFlowOptions& options);

}  // namespace hexflow

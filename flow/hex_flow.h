// Geometric flow on a hex mesh (MATH.md §6): boundary vertices follow the surface flow of the
// boundary quad surface, interior vertices relax toward the volume-weighted mass centre of their
// hexes; every move is accepted smartly. Owner: flow (issue 5). Fields may be added.
#pragma once
#include <nlohmann/json.hpp>

#include "flow/surface_flow.h"
#include "mesh/hex_mesh.h"

namespace hexflow {

struct HexFlowOptions {
  SurfaceFlowOptions surface;  // boundary movement (denoise, steps, dt, feature angle, tangent)
  int interior_steps = 20;     // --interior-steps
  bool smart = true;
  ProgressFn progress;
  void validate() const;
};

struct HexFlowReport {
  nlohmann::json to_json() const;
  nlohmann::json data;
};

HexFlowReport flow_hex(HexMesh& mesh, const HexFlowOptions& options);

}  // namespace hexflow

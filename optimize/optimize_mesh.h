// Local optimisation with Ceres Solver: untangle inverted elements and minimise the worst
// condition number on patches around bad elements. Owner: optimize (issue 6). Fields may be added.
#pragma once
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "mesh/hex_mesh.h"
#include "mesh/quad_mesh.h"

namespace hexflow {

struct OptimizeOptions {
  double min_scaled_jacobian = 0.2;  // elements below this are bad (patch seeds)
  double max_condition = 8.0;        // elements above this are bad
  int rings = 2;                     // patch = bad elements grown by this many vertex rings
  bool free_boundary = false;        // --free-boundary: boundary vertices slide on the surface
  double max_seconds = 60;           // --max-seconds: budget for the whole run
  int max_rounds = 20;               // select -> solve rounds
  std::function<void(const std::string& stage, int step, int total)> progress;
  void validate() const;
};

struct OptimizeReport {
  nlohmann::json to_json() const;
  nlohmann::json data;
};

OptimizeReport optimize_hex(HexMesh& mesh, const OptimizeOptions& options);
OptimizeReport optimize_quads(QuadMesh& mesh, const OptimizeOptions& options);

}  // namespace hexflow

// Temporary definitions until optimize/ is implemented (issue 6); replaced by the real ones.
#include "mesh/errors.h"
#include "optimize/optimize_mesh.h"

namespace hexflow {
void OptimizeOptions::validate() const {}
nlohmann::json OptimizeReport::to_json() const { return data; }
OptimizeReport optimize_hex(HexMesh&, const OptimizeOptions&) {
  throw Error("optimisation is not implemented yet");
}
OptimizeReport optimize_quads(QuadMesh&, const OptimizeOptions&) {
  throw Error("optimisation is not implemented yet");
}
}  // namespace hexflow

// Temporary definitions until flow/ is implemented (issues 4 and 5); replaced by the real ones.
#include "flow/hex_flow.h"
#include "flow/surface_flow.h"
#include "mesh/errors.h"

namespace hexflow {
void SurfaceFlowOptions::validate() const {}
nlohmann::json SurfaceFlowReport::to_json() const { return data; }
SurfaceFlowReport flow_surface(QuadMesh&, const SurfaceFlowOptions&) {
  throw Error("surface flow is not implemented yet");
}
void HexFlowOptions::validate() const {}
nlohmann::json HexFlowReport::to_json() const { return data; }
HexFlowReport flow_hex(HexMesh&, const HexFlowOptions&) {
  throw Error("hex flow is not implemented yet");
}
}  // namespace hexflow

// Temporary definitions until the surface flow (issue 4) lands; delete when replaced.
#include "flow/surface_flow.h"
#include "mesh/errors.h"

namespace hexflow {
void SurfaceFlowOptions::validate() const {}
nlohmann::json SurfaceFlowReport::to_json() const { return data; }
SurfaceFlowReport flow_surface(QuadMesh&, const SurfaceFlowOptions&) {
  throw Error("surface flow is not implemented yet");
}
}  // namespace hexflow

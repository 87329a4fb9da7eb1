// Temporary definitions until the hex flow (issue 5) lands; delete when replaced.
#include "flow/hex_flow.h"
#include "mesh/errors.h"

namespace hexflow {
void HexFlowOptions::validate() const {}
nlohmann::json HexFlowReport::to_json() const { return data; }
HexFlowReport flow_hex(HexMesh&, const HexFlowOptions&) {
  throw Error("hex flow is not implemented yet");
}
}  // namespace hexflow

// A hex mesh's boundary as a quad surface that keeps its link to the volume mesh (what
// `hexflow boundary` writes): the boundary faces (faces of exactly one hex, outward, in
// HexTopology::boundary_faces order) with
//   point fields  "hex_vertex_id" (the vertex's id in the hex mesh, 0-based) and every point
//                 field of the hex mesh restricted to the boundary vertices;
//   cell fields   "hex_id" (owning hex, 0-based), "hex_face" (its side 0..5 in kHexFaces order)
//                 and every cell field of the hex mesh, taken from the owning hex.
// The surface's vertices are the boundary vertices in increasing hex-mesh id order.
#pragma once
#include "mesh/hex_mesh.h"
#include "mesh/quad_mesh.h"

namespace hexflow {

QuadMesh boundary_quad_mesh(const HexMesh& mesh);

}  // namespace hexflow

// Quad surfaces and OpenMesh: QuadMesh <-> OpenMesh PolyMesh conversion lives in the library's
// .cpp files (OpenMesh types never appear in a public header). This header gives what other
// code needs from OpenMesh without its types: a cross-check of the native QuadMesh topology
// against OpenMesh's halfedge structure, used by the tests.
#pragma once
#include <string>

#include "mesh/quad_mesh.h"

namespace hexflow {

// Converts `mesh` to an OpenMesh PolyMesh and compares, for every vertex, the ordered one-ring
// (QuadTopology::ordered_ring: counter-clockwise seen from outside, an open ring of a boundary
// vertex starting at its boundary edge) with OpenMesh's counter-clockwise vertex circulator,
// and the boundary loops (as cyclic vertex sequences in the direction of the quads) with
// OpenMesh's boundary halfedges. Returns true when all match; otherwise false with the first
// difference in `why`. Throws MeshError when OpenMesh rejects a quad (non-manifold input).
bool openmesh_topology_matches(const QuadMesh& mesh, std::string* why = nullptr);

// Converts `mesh` to an OpenMesh PolyMesh and back; true when points (bitwise) and quads are
// unchanged.
bool openmesh_round_trip_matches(const QuadMesh& mesh);

}  // namespace hexflow

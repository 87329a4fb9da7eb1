// Worst quality of the elements around one vertex: what smart acceptance (docs/METHOD.md §6, after
// Freitag) in flow and optimize calls to decide whether a vertex move is kept.
// Values are Verdict's (metrics/hex_quality.h, metrics/quad_quality.h).
#pragma once
#include <vector>

#include "mesh/hex_mesh.h"
#include "mesh/quad_mesh.h"

namespace hexflow {

struct LocalQuality {
  double worst_scaled_jacobian = 1;  // min over the ring
  double worst_condition = 1;        // max over the ring
  int inverted = 0;                  // elements of the ring with a corner Jacobian <= 0
};

// Hexes around vertex v (mesh.topology().vertex_hexes). Call mesh.topology() once before any
// parallel use. The second form evaluates as if v were at x (the mesh is not changed).
LocalQuality hex_vertex_quality(const HexMesh& mesh, int v);
LocalQuality hex_vertex_quality(const HexMesh& mesh, int v, const Vec3& x);

// Quads around vertex v (mesh.topology().vertex_quads) with v at x, inversion judged against
// quad_normals[q], the surface orientation of quad q (e.g. quad_reference_normals(mesh) or the
// normals of the input surface).
LocalQuality quad_vertex_quality(const QuadMesh& mesh, int v, const Vec3& x,
                                 const std::vector<Vec3>& quad_normals);

}  // namespace hexflow

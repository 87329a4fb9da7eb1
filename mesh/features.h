// Sharp features of a quad surface: feature edges, the curves they form, and what each vertex is
// allowed to do when vertices are moved (free on the surface, sliding along a feature curve, or
// fixed). Used by the tangent movement of the geometric flow (MATH.md §5) and by optimize's
// --free-boundary.
//
// An edge is a feature edge when
//   - it is a boundary edge of an open surface (one quad) or a non-manifold edge (three or more),
//   - or the angle between the unit normals of its two quads (each quad's normal from its
//     diagonals, quad_normal()) exceeds FeatureOptions::angle_deg (the dihedral angle measured as
//     the deviation from flat: 0 for a flat pair, 90 for a cube edge).
// Vertex kinds:
//   kFree   (0): no feature edge; moves on the surface.
//   kCurve  (1): exactly two feature edges and the curve turns there by no more than
//                corner_angle_deg (angle between the directions of the incoming and outgoing
//                feature edges); slides along its curve.
//   kCorner (2): three or more feature edges, exactly one (a curve ends), a sharp turn, or a
//                non-manifold vertex; stays fixed.
// Curves: maximal chains of feature edges between corners (or closed loops without a corner),
// numbered 0..num_curves-1.
#pragma once
#include <cstddef>
#include <vector>

#include "mesh/quad_mesh.h"

namespace hexflow {

struct FeatureOptions {
  double angle_deg = 30;         // dihedral angle (degrees) above which an edge is a feature
  double corner_angle_deg = 45;  // turn of a feature curve (degrees) above which a vertex is fixed
  void validate() const;         // throws OptionsError: angles must lie in (0, 180]
};

enum VertexKind : signed char { kFree = 0, kCurve = 1, kCorner = 2 };

struct Features {
  std::vector<char> edge_is_feature;     // per QuadTopology edge
  std::vector<signed char> vertex_kind;  // per vertex: kFree, kCurve or kCorner
  std::vector<int> edge_curve;           // curve of each feature edge, -1 for other edges
  std::vector<int> vertex_curve;         // curve of each kCurve vertex, -1 for other vertices
  int num_curves = 0;

  std::size_t num_feature_edges() const;
  std::size_t count(VertexKind kind) const;
};

Features detect_features(const QuadMesh& mesh, const FeatureOptions& options = {});

}  // namespace hexflow

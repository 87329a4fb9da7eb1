// Closest points on a reference (input) quad surface or on a target triangle surface, used to keep
// moved vertices on the input shape (docs/METHOD.md §5, §10) and to measure how far a mesh has
// moved from it. The exact projector of the surface domain (mesh/surface_domain.h).
//
// Representation of the reference surface: each quad is split into two triangles along its
// shorter diagonal (the diagonal 0-2 when both are equally long). The same triangles are used by
// project(), closest_point() and distance(), so a distance reported here is the distance to the
// surface that vertices were projected onto. For planar quads this is the quad exactly; for a
// non-planar quad it differs from the bilinear patch by at most the quad's out-of-plane bulge.
// Feature curves are the polylines of the reference's feature edges (mesh/features.h).
//
// Spatial index: two bounding-volume hierarchies (axis-aligned boxes, median split), one over the
// triangles and one over the feature edges; a query costs O(log n) for a well-shaped mesh.
// All queries are const and safe to run from several threads at once. Lengths are in the mesh's
// unit.
#pragma once
#include <array>
#include <memory>
#include <vector>

#include "mesh/features.h"
#include "mesh/quad_mesh.h"

namespace hexflow {

// A surface to project onto that is not the reference quads themselves: triangles over `points`
// and feature curves as polylines of point ids (curve c is curves[c]).
struct TargetSurface {
  std::vector<Vec3> points;
  std::vector<std::array<int, 3>> triangles;
  std::vector<std::vector<int>> curves;
};

class SurfaceProjector {
 public:
  // Where one reference vertex belongs: kCorner at `position`, kCurve on target curve `curve`,
  // kFree on the triangles.
  struct VertexTarget {
    signed char kind = kFree;
    int curve = -1;
    Vec3 position = Vec3::Zero();
  };

  // Copies the reference surface (positions and quads) and its features; the reference is its
  // own target (each vertex's target: its kind and curve in `features`, its own position).
  SurfaceProjector(const QuadMesh& reference, const Features& features);
  // Vertex ids and features of `reference`, positions onto `target`, one VertexTarget per
  // reference vertex. Throws MeshError on sizes or ids that do not match.
  SurfaceProjector(const QuadMesh& reference, const Features& features, const TargetSurface& target,
                   std::vector<VertexTarget> vertex_targets);
  ~SurfaceProjector();
  SurfaceProjector(SurfaceProjector&&) noexcept;
  SurfaceProjector& operator=(SurfaceProjector&&) noexcept;

  // Where vertex `vertex` (a vertex id of the reference surface) at position x belongs, by its
  // target's kind (vertex_target()):
  //   kFree:   the closest point on the triangles that face the same side as the vertex's
  //            reference normal (normal . n_ref > 0; so a thin sheet's other side is never
  //            chosen); the closest point on any triangle if none does;
  //   kCurve:  the closest point on the vertex's own feature curve;
  //   kCorner: the target's position (the vertex's reference position unless a target is given).
  Vec3 project(int vertex, const Vec3& x) const;
  // Closest point on the whole reference surface.
  Vec3 closest_point(const Vec3& x) const;
  // Distance to the whole reference surface.
  double distance(const Vec3& x) const;
  // Closest point on feature curve `curve` (0..features().num_curves-1).
  Vec3 closest_point_on_curve(int curve, const Vec3& x) const;
  // The surface's unit normal where `vertex` at x projects (kFree): the mean of the unit
  // normals of the triangles that project() may choose and that lie within 1e-9 of the
  // diagonal of the closest point (several at an edge or a vertex of the triangles); zero
  // when there is none or they cancel. The tangent plane of a sliding vertex at its current
  // position (docs/METHOD.md §10).
  Vec3 normal_at(int vertex, const Vec3& x) const;
  // Unit direction of feature curve `curve` where x projects onto it: the mean of its
  // segments' directions within 1e-9 of the diagonal of the closest point, oriented along
  // the first; zero when there is none.
  Vec3 curve_tangent_at(int curve, const Vec3& x) const;

  const QuadMesh& reference() const;
  const Features& features() const;
  // Length of the bounding-box diagonal of the surface projected onto (reference or target).
  double diagonal() const;
  const VertexTarget& vertex_target(int vertex) const;
  // Reverses the target triangles' orientation (their normals select the side of a vertex).
  void flip_target_orientation();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hexflow

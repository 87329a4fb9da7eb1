// Closest points on a reference (input) quad surface, used to keep moved vertices on the input
// shape (MATH.md §5) and to measure how far a mesh has moved from it.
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
#include <memory>
#include <vector>

#include "mesh/features.h"
#include "mesh/quad_mesh.h"

namespace hexflow {

class SurfaceProjector {
 public:
  // Copies the reference surface (positions and quads) and its features.
  SurfaceProjector(const QuadMesh& reference, const Features& features);
  ~SurfaceProjector();
  SurfaceProjector(SurfaceProjector&&) noexcept;
  SurfaceProjector& operator=(SurfaceProjector&&) noexcept;

  // Where vertex `vertex` (a vertex id of the reference surface) at position x belongs, by its
  // kind in features():
  //   kFree:   the closest point on the triangles that face the same side as the vertex's
  //            reference normal (normal . n_ref > 0; so a thin sheet's other side is never
  //            chosen); the closest point on any triangle if none does;
  //   kCurve:  the closest point on the vertex's own feature curve;
  //   kCorner: the vertex's reference position.
  Vec3 project(int vertex, const Vec3& x) const;
  // Closest point on the whole reference surface.
  Vec3 closest_point(const Vec3& x) const;
  // Distance to the whole reference surface.
  double distance(const Vec3& x) const;
  // Closest point on feature curve `curve` (0..features().num_curves-1).
  Vec3 closest_point_on_curve(int curve, const Vec3& x) const;

  const QuadMesh& reference() const;
  const Features& features() const;
  // Length of the reference's bounding-box diagonal.
  double diagonal() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hexflow

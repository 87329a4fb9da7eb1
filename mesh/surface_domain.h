// The surface domain of a hex mesh (docs/METHOD.md §10): the one notion of "the surface" that the
// geometric flow and the optimiser share. Built once per run from the mesh and passed to both.
//
// It holds
//   - the reference surface: the triangles vertices are put back onto. By default the mesh's own
//     boundary quads, each split along its shorter diagonal (mesh/surface_projection.h); with a
//     target (SurfaceDomainOptions::target, e.g. a CAD part's triangulated surface read with
//     read_triangle_surface()) that target's triangles;
//   - its features: corners and feature curves (polylines). On the mesh's own boundary they are
//     detect_features() of mesh/features.h with feature_angle_deg and corner_angle_deg; on a
//     target they are detect_triangle_features() below, and each boundary feature of the mesh
//     (found on its boundary quads with the same angles) is matched to the target's: a mesh
//     corner to the nearest target corner, a vertex of a mesh curve (most of whose vertices lie
//     near target curves) to its nearest target curve, each within one local edge length (else
//     the vertex slides on the faces);
//   - an exact projector (closest point on the triangles, or on the vertex's curve; bounding-
//     volume hierarchies; deterministic and thread-safe);
//   - each mesh vertex's freedom: interior (free), face (slides on the surface), curve (slides
//     along its curve), corner (fixed at the corner), pinned (fixed by the user where it is).
// Lengths are in the mesh's unit.
#pragma once
#include <array>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "mesh/features.h"
#include "mesh/hex_mesh.h"
#include "mesh/quad_mesh.h"
#include "mesh/surface_projection.h"

namespace hexflow {

// Features of a triangle surface, by the angle between the unit normals of the two triangles at
// an edge: an edge is sharp when that angle exceeds feature_angle_deg, or when it has one
// triangle (open boundary) or three or more. Sharp edges chain into polylines between nodes
// (vertices with other than two sharp edges, or where the chain turns by more than
// corner_angle_deg). A chain is kept as a feature curve only when it is long enough, at least
// min_curve_fraction of the bounding-box diagonal or min_curve_edges edges (isolated sharp edges
// of a noisy scan are not features), and consistently sharp: the median of its edges' angles
// exceeds feature_angle_deg + 5 degrees, or it is an open boundary. The kept chains are joined
// again where a dropped one left a smooth pass-through. Corners: the nodes of the kept curves
// where other than one curve edge meets (three or more curves, a sharp turn); ends: where a
// curve fades out (one curve edge), which fixes nothing (a vertex there slides along the
// curve).
struct TriangleFeatureOptions {
  double feature_angle_deg = 30;
  double corner_angle_deg = 45;
  double min_curve_fraction = 0.02;
  int min_curve_edges = 4;
};
struct TriangleFeatures {
  std::vector<int> corners;              // point ids, ascending
  std::vector<int> ends;                 // point ids, ascending: curve ends that are no corner
  std::vector<std::vector<int>> curves;  // point ids along each curve (closed: first == last)
};
TriangleFeatures detect_triangle_features(const TargetSurface& surface,
                                          const TriangleFeatureOptions& options = {});

enum class Freedom : signed char { interior = 0, face = 1, curve = 2, corner = 3, pinned = 4 };

struct SurfaceDomainOptions {
  double feature_angle_deg = 30;  // --feature-angle (degrees): dihedral angle of a feature edge
  double corner_angle_deg = 45;   // a feature curve turning more than this has a corner there
  const TargetSurface* target = nullptr;  // --surface: the boundary's target surface
  std::vector<char> pinned;      // per mesh vertex, nonzero = fixed by the user; empty = none
  void validate() const;         // throws OptionsError
};

class SurfaceDomain {
 public:
  // Throws MeshError when pinned has another size than the mesh's vertex count.
  SurfaceDomain(const HexMesh& mesh, const SurfaceDomainOptions& options);

  // The mesh's boundary as a quad surface: its vertex i is mesh vertex surface_to_mesh()[i].
  const QuadMesh& surface() const { return surface_; }
  const std::vector<int>& surface_to_mesh() const { return surface_to_mesh_; }
  const std::vector<int>& mesh_to_surface() const { return mesh_to_surface_; }
  // Features of the boundary quads (mesh/features.h): the curve topology flow walks along.
  const Features& features() const { return features_; }
  // Exact projector, indexed by surface vertex; a pinned vertex projects to its own position.
  const SurfaceProjector& projector() const { return *projector_; }

  Freedom freedom(int mesh_vertex) const { return freedom_[mesh_vertex]; }
  bool pinned(int mesh_vertex) const { return freedom_[mesh_vertex] == Freedom::pinned; }
  const std::vector<char>& pinned_flags() const { return pinned_; }
  // Where mesh vertex v at x belongs: x itself for an interior vertex, its position for a
  // pinned one, else the projector's point.
  Vec3 project(int mesh_vertex, const Vec3& x) const;
  // Distance from x to the reference surface (all triangles).
  double distance(const Vec3& x) const { return projector_->distance(x); }
  // Bounding-box diagonal of the reference surface.
  double diagonal() const { return projector_->diagonal(); }

  bool has_target() const { return has_target_; }
  // The options' angles the domain's features were detected with (degrees).
  double feature_angle_deg() const { return feature_angle_deg_; }
  double corner_angle_deg() const { return corner_angle_deg_; }
  std::size_t count(Freedom f) const { return counts_[static_cast<int>(f)]; }
  // Features of the reference: corners and curves (a target's, or the boundary's own).
  std::size_t reference_corners() const { return reference_corners_; }
  std::size_t reference_curves() const { return reference_curves_; }

 private:
  QuadMesh surface_;
  std::vector<int> surface_to_mesh_, mesh_to_surface_;
  Features features_;
  std::unique_ptr<SurfaceProjector> projector_;
  std::vector<Freedom> freedom_;
  std::vector<char> pinned_;
  std::vector<Vec3> pinned_position_;  // per mesh vertex (zero where not pinned)
  std::array<std::size_t, 5> counts_{};
  std::size_t reference_corners_ = 0, reference_curves_ = 0;
  bool has_target_ = false;
  double feature_angle_deg_ = 30, corner_angle_deg_ = 45;
};

// Pinned vertices from a point field (nonzero = fixed; Mesquite's convention is the field
// "fixed"): empty when the mesh has no such field.
std::vector<char> pinned_from_field(const HexMesh& mesh, const std::string& field);

}  // namespace hexflow

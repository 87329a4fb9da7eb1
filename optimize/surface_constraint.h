// Where boundary vertices may go in the optimiser (docs/METHOD.md §10): each vertex is fixed,
// slides along a line (a feature curve or the boundary curve of an open surface) or in a plane
// (the tangent plane of the surface); after a move it is put back onto the surface by project().
// Hex meshes: built on the surface domain (mesh/surface_domain.h), the same surface, features
// and projector as the flow's: corners and pinned vertices are fixed, curve vertices slide along
// their curve, face vertices on the reference triangles (the boundary's own or a target's).
// Quad surfaces: built on the surface itself with reference normals (the folds of a tangled
// surface are not features): the closest point of the input surface near the vertex (quads
// split into four triangles around their centroid) or of the input feature / boundary curve.
// Internal to optimize/.
#pragma once
#include <memory>
#include <utility>

#include <vector>

#include "mesh/quad_mesh.h"
#include "mesh/surface_domain.h"
#include "mesh/surface_projection.h"
#include "mesh/types.h"

namespace hexflow {

struct VertexFreedom {
  int dofs = 0;                   // 0 fixed, 1 line, 2 plane, 3 free
  Vec3 a = Vec3::Zero(), b = Vec3::Zero();  // orthonormal directions (a for dofs >= 1, b for 2)
};

// The freedom of every vertex of a mesh, held compactly (docs/METHOD.md §9.5): one byte of
// dofs per vertex, and directions only for the vertices that slide (dofs 1 or 2, the
// boundary), 5 bytes per vertex instead of 56 on a mesh that is mostly interior. A new table
// has every vertex fixed.
class FreedomTable {
 public:
  FreedomTable() = default;
  explicit FreedomTable(std::size_t num_vertices)
      : dofs_(num_vertices, 0), slot_(num_vertices, -1) {}
  std::size_t size() const { return dofs_.size(); }
  int dofs(std::size_t v) const { return dofs_[v]; }
  // 1 for every vertex that may move (dofs > 0), else 0: the patches' `movable` flags.
  std::vector<char> movable() const {
    std::vector<char> m(dofs_.size());
    for (std::size_t v = 0; v < m.size(); ++v) m[v] = dofs_[v] > 0;
    return m;
  }
  // Vertex v's freedom; its directions are zero unless it has 1 or 2 dofs.
  VertexFreedom operator[](std::size_t v) const {
    VertexFreedom f;
    f.dofs = dofs_[v];
    if ((f.dofs == 1 || f.dofs == 2) && slot_[v] >= 0) {
      f.a = dirs_[slot_[v]].first;
      f.b = dirs_[slot_[v]].second;
    }
    return f;
  }
  void set(std::size_t v, const VertexFreedom& f) {
    dofs_[v] = static_cast<signed char>(f.dofs);
    if (f.dofs != 1 && f.dofs != 2) return;
    if (slot_[v] < 0) {
      slot_[v] = static_cast<int>(dirs_.size());
      dirs_.emplace_back();
    }
    dirs_[slot_[v]] = {f.a, f.b};
  }
  void set_dofs(std::size_t v, int dofs) {  // 0 or 3 (no directions)
    dofs_[v] = static_cast<signed char>(dofs);
  }

 private:
  std::vector<signed char> dofs_;
  std::vector<int> slot_;                    // index into dirs_, -1: none
  std::vector<std::pair<Vec3, Vec3>> dirs_;  // (a, b) of the sliding vertices
};

class SurfaceConstraint {
 public:
  // Hex meshes: indexed by the domain's surface vertex (mesh_to_surface()); keeps a pointer to
  // the domain, which must outlive the constraint.
  explicit SurfaceConstraint(const SurfaceDomain& domain);
  // `surface`: the input surface (kept as a copy). move_boundary_curve: vertices on the open
  // boundary of the surface slide along it (else they are fixed). quad_normals: the orientation
  // of each quad used for dihedral angles and tangent planes (e.g. quad_reference_normals, so
  // that the folds of a tangled surface are not taken for features); null: each quad's own
  // normal; then features and projections are those of mesh/features.h and
  // mesh/surface_projection.h (feature_angle_deg as FeatureOptions::feature_angle_deg). A planar
  // surface (all points within 1e-9 of the bounding-box diagonal from the best-fit plane)
  // projects exactly onto its plane.
  SurfaceConstraint(const QuadMesh& surface, double feature_angle_deg, bool move_boundary_curve,
                    const std::vector<Vec3>* quad_normals = nullptr);

  const VertexFreedom& freedom(int v) const { return freedom_[v]; }
  // Closest point to x on the input surface near surface vertex v (on its curve for a curve
  // vertex; its input position for a fixed one).
  Vec3 project(int v, const Vec3& x) const;
  // The freedom of surface vertex v at position x (docs/METHOD.md §10): the directions are
  // those of the surface where x projects (the tangent plane of a face vertex, the direction of
  // a curve vertex's curve) rather than at the input position, so that a vertex that has slid
  // far on a curved surface moves in its present tangent plane. With no surface domain (quad
  // surfaces) and where the surface gives no direction: freedom(v).
  VertexFreedom freedom_at(int v, const Vec3& x) const;
  // Distance from x to the input surface (near surface vertex v when there is no projector).
  double distance(int v, const Vec3& x) const;
  int num_feature_vertices() const { return num_curve_; }
  int num_corner_vertices() const { return num_corner_; }

 private:
  const SurfaceDomain* domain_ = nullptr;
  QuadMesh input_;
  std::unique_ptr<SurfaceProjector> projector_;
  std::vector<VertexFreedom> freedom_;
  std::vector<std::vector<int>> curve_nbrs_;  // the two curve neighbours of a curve vertex
  std::vector<Vec3> quad_centre_;
  int num_curve_ = 0, num_corner_ = 0;
  bool planar_ = false;
  Vec3 plane_point_ = Vec3::Zero(), plane_normal_ = Vec3::UnitZ();
};

struct ElementMeshView;


// Puts every boundary vertex (view.surface_index >= 0, dofs < 3) that is farther than
// `tolerance` from where project() puts it (a fixed vertex: its corner or pinned position) there, one vertex at a time in id order, wherever that adds no
// broken (inverted, degenerate) element around the vertex and keeps the worst scaled Jacobian
// around it at least min(its value, 0.1); up to `sweeps` sweeps. Returns the
// number of vertices left farther than `tolerance`. Used after a soft-surface run and to put a
// boundary onto a target surface (--surface) before optimising.
std::size_t settle_on_surface(const ElementMeshView& view, std::vector<Vec3>& points,
                              const Csr& vertex_elements, double tolerance, int sweeps = 4);

// Moves every boundary vertex (as settle_on_surface) that is farther than `tolerance` > 0 from
// where project() puts it to the point of that segment a little within `tolerance` of it,
// whatever that does to the elements around it: the last step of a soft-surface run, so that no
// vertex is left farther from the surface than the user allowed. Returns the number moved.
std::size_t clamp_to_surface(const ElementMeshView& view, std::vector<Vec3>& points,
                             double tolerance);

}  // namespace hexflow

// QuadMesh: a quadrilateral surface in 3D (closed or open), vertex positions in double, quads in
// VTK order, optional named per-vertex and per-cell scalar fields, and its topology built once
// and cached (connectivity only: positions may change freely without invalidating it).
#pragma once
#include <memory>
#include <vector>

#include "mesh/types.h"

namespace hexflow {

// Connectivity of a quad surface. Edges are numbered 0..E-1, each stored with its smaller vertex
// first. An edge is a boundary edge when exactly one quad has it, non-manifold when more than two.
struct QuadTopology {
  Csr vertex_quads;     // quads around each vertex
  Csr vertex_vertices;  // edge neighbours of each vertex (sorted by id)
  // Ordered one-ring of each vertex: edge neighbours in the cyclic order of the quads around it
  // (counter-clockwise seen from outside for a consistently oriented surface). For a boundary
  // vertex the ring starts at a boundary edge and is open. Empty for non-manifold vertices.
  Csr ordered_ring;
  std::vector<std::array<int, 2>> edges;
  std::vector<std::array<int, 2>> edge_quads;  // the first two quads of each edge, -1 if none
  std::vector<int> edge_quad_count;
  std::vector<std::array<int, 4>> quad_edges;  // edge id of quad side k (vertices k, k+1)
  std::vector<char> is_boundary_vertex;
  std::vector<int> boundary_edges;       // ids of edges with one quad
  std::vector<int> nonmanifold_edges;    // ids of edges with three or more quads
  std::vector<int> nonmanifold_vertices; // vertices whose quads do not form one fan
  // Interior edges that both quads traverse in the same direction (inconsistent orientation).
  std::vector<int> misoriented_edges;
  // Boundary curves of an open surface: closed loops of vertex ids, in the direction of the quads.
  std::vector<std::vector<int>> boundary_loops;

  bool closed() const { return boundary_edges.empty(); }
  bool manifold() const { return nonmanifold_edges.empty() && nonmanifold_vertices.empty(); }
};

// Builds the topology of `quads` over `num_vertices` vertices. Indices must be in range.
QuadTopology build_quad_topology(std::size_t num_vertices, const std::vector<Quad>& quads);

class QuadMesh {
 public:
  QuadMesh() = default;
  QuadMesh(std::vector<Vec3> points, std::vector<Quad> quads)
      : points_(std::move(points)), quads_(std::move(quads)) {}

  std::vector<Vec3>& points() { return points_; }
  const std::vector<Vec3>& points() const { return points_; }
  const Vec3& point(int i) const { return points_[i]; }
  const std::vector<Quad>& quads() const { return quads_; }
  const Quad& quad(int q) const { return quads_[q]; }
  void set_quads(std::vector<Quad> quads) {
    quads_ = std::move(quads);
    topology_.reset();
  }
  std::size_t num_vertices() const { return points_.size(); }
  std::size_t num_quads() const { return quads_.size(); }

  Fields& point_fields() { return point_fields_; }
  const Fields& point_fields() const { return point_fields_; }
  Fields& cell_fields() { return cell_fields_; }
  const Fields& cell_fields() const { return cell_fields_; }

  // Built on first use and cached until set_quads(). Not safe to call for the first time from
  // several threads at once; call it once before a parallel region.
  const QuadTopology& topology() const;

 private:
  std::vector<Vec3> points_;
  std::vector<Quad> quads_;
  Fields point_fields_, cell_fields_;
  mutable std::shared_ptr<const QuadTopology> topology_;
};

// Unit normal of each vertex: the normalised sum of the corner normals
// (p_next - p_i) x (p_prev - p_i) of the quads around it (docs/METHOD.md §3; each corner normal has the
// length of twice the corner triangle's area, so this is an area-weighted normal). Outward for a
// surface whose quads are counter-clockwise seen from outside. Zero for an isolated vertex.
std::vector<Vec3> vertex_normals(const QuadMesh& mesh);

// Unit normal of a quad from its diagonals, (p2 - p0) x (p3 - p1), normalised.
Vec3 quad_normal(const QuadMesh& mesh, int q);
// Per vertex, the sum over the quads around it of their diagonal normals (p2 - p0) x (p3 - p1)
// (twice the vector area of a planar quad), not normalised; `points` indexed by the quads'
// vertex ids. Zero for a vertex of no quad.
std::vector<Vec3> quad_normal_sums(const std::vector<Vec3>& points, const std::vector<Quad>& quads);

// Signed volume enclosed by a closed surface (divergence theorem on the quads split along their
// diagonals into triangles averaged over both splits); positive for outward orientation.
double enclosed_volume(const QuadMesh& mesh);

// The common offset d along the vertex normals that moves the vertices with free[v] set so that
// the enclosed volume becomes `target` to first order: (target - enclosed_volume) / A, A the area
// of those vertices (a quarter of each quad's diagonal-cross area per corner). 0 when A is 0.
double volume_restoring_offset(const QuadMesh& mesh, double target, const std::vector<char>& free);

// Total area, each quad as the average of its two diagonal triangulations.
double surface_area(const QuadMesh& mesh);

// Axis-aligned bounding box.
void bounding_box(const std::vector<Vec3>& points, Vec3& lo, Vec3& hi);

// Mean length of the surface's edges, each edge counted once (length unit); 0 without edges.
// The second form measures `points` (one per vertex) over the topology's edges.
double mean_edge_length(const QuadMesh& mesh);
double mean_edge_length(const std::vector<Vec3>& points, const QuadTopology& topology);

}  // namespace hexflow

// HexMesh: hexahedral mesh with vertex positions in double, hexes in VTK node order (docs/METHOD.md §1),
// optional named per-vertex and per-cell scalar fields, and its topology built once and cached.
#pragma once
#include <memory>
#include <vector>

#include "mesh/other_cells.h"
#include "mesh/quad_mesh.h"
#include "mesh/types.h"

namespace hexflow {

// Connectivity of a hex mesh (independent of positions).
struct HexTopology {
  Csr vertex_hexes;     // hexes around each vertex
  Csr vertex_vertices;  // edge neighbours of each vertex (sorted)
  // Boundary faces: faces of exactly one hex, oriented outward for a positively oriented hex
  // (kHexFaces order), in hex-mesh vertex ids.
  std::vector<Quad> boundary_faces;
  std::vector<int> boundary_face_hex;    // owning hex of each boundary face
  std::vector<char> boundary_face_side;  // which of kHexFaces (0..5)
  std::vector<char> is_boundary_vertex;
  std::vector<int> boundary_vertices;    // sorted ids of boundary vertices
  // The boundary as a quad surface: its vertex i is hex-mesh vertex surface_to_mesh[i];
  // mesh_to_surface[v] is -1 for interior vertices.
  std::vector<Quad> surface_quads;  // boundary_faces in surface vertex ids
  std::vector<int> surface_to_mesh;
  std::vector<int> mesh_to_surface;
  // Faces shared by three or more hexes (non-manifold), as hex ids of the first such face's owner.
  std::vector<int> nonmanifold_face_hexes;
  // Faces of two hexes that both run around it in the same direction: one of the two has its
  // node order mirrored against the other (mirrored_hexes() says which). 0 in a consistently
  // ordered mesh.
  std::size_t mirrored_faces = 0;
};

HexTopology build_hex_topology(std::size_t num_vertices, const std::vector<Hex>& hexes);

class HexMesh {
 public:
  HexMesh() = default;
  HexMesh(std::vector<Vec3> points, std::vector<Hex> hexes)
      : points_(std::move(points)), hexes_(std::move(hexes)) {}

  std::vector<Vec3>& points() { return points_; }
  const std::vector<Vec3>& points() const { return points_; }
  const Vec3& point(int i) const { return points_[i]; }
  const std::vector<Hex>& hexes() const { return hexes_; }
  const Hex& hex(int h) const { return hexes_[h]; }
  // A new hex count also clears other_cells().order (the other cells then follow the hexes).
  void set_hexes(std::vector<Hex> hexes) {
    if (hexes.size() != hexes_.size()) other_cells_.order.clear();
    hexes_ = std::move(hexes);
    topology_.reset();
  }
  std::size_t num_vertices() const { return points_.size(); }
  std::size_t num_hexes() const { return hexes_.size(); }

  Fields& point_fields() { return point_fields_; }
  const Fields& point_fields() const { return point_fields_; }
  Fields& cell_fields() { return cell_fields_; }
  const Fields& cell_fields() const { return cell_fields_; }

  // The mesh's cells that are not hexes (mesh/other_cells.h): carried unchanged from reading to
  // writing. Quality metrics, flow and optimisation see the hexes only.
  OtherCells& other_cells() { return other_cells_; }
  const OtherCells& other_cells() const { return other_cells_; }
  std::size_t num_other_cells() const { return other_cells_.size(); }
  // 1 for each vertex used by a non-hex cell (those vertices must stay where they are, or the
  // other cells change), else 0; num_vertices() entries.
  std::vector<char> other_cell_vertex_mask() const;
  // Forgets the other cells and their field values (a hex-only mesh).
  void drop_other_cells() { other_cells_ = OtherCells(); }

  // Built on first use and cached until set_hexes(). Call once before a parallel region.
  const HexTopology& topology() const;

  // The boundary as a quad surface with the current positions (vertex i of the surface is
  // hex-mesh vertex topology().surface_to_mesh[i]).
  QuadMesh boundary_surface() const;

 private:
  std::vector<Vec3> points_;
  std::vector<Hex> hexes_;
  Fields point_fields_, cell_fields_;
  OtherCells other_cells_;
  mutable std::shared_ptr<const HexTopology> topology_;
};

// Hex corner c as the 3x3 matrix of its edge vectors (columns to kHexCornerNeighbors[c]).
Eigen::Matrix3d hex_corner_frame(const std::array<Vec3, 8>& p, int c);

// The eight corner positions of hex h.
std::array<Vec3, 8> hex_points(const HexMesh& mesh, int h);

// Volume of a hex by the trilinear map and the 2x2x2 Gauss rule (docs/METHOD.md §6); negative for an
// inverted hex.
double hex_volume(const std::array<Vec3, 8>& p);

// Mean length of the mesh's edges, each edge counted once however many hexes share it (length
// unit); 0 without edges. The second form measures `points` (one per vertex) over the topology.
double mean_edge_length(const HexMesh& mesh);
double mean_edge_length(const std::vector<Vec3>& points, const HexTopology& topology);

// Hexes whose node order is mirrored against the hexes around them (docs/METHOD.md §1), sorted:
// reordering them (bottom and top faces swapped) makes every face shared by two hexes run
// opposite ways in the two. Each set of hexes connected through shared faces keeps the
// orientation in which its signed volumes (hex_volume) sum to more (on a tie, that of its
// lowest-numbered hex). A set that no reordering makes consistent is left as it is and counted
// in *unresolved. Empty when topology().mirrored_faces is 0.
std::vector<int> mirrored_hexes(const HexMesh& mesh, std::size_t* unresolved = nullptr);

// Boundary faces turned against the surface around them, one flag per topology().boundary_faces
// entry: the face's outward normal (its bilinear centre normal, (p2 - p0) x (p3 - p1)) points
// against the sum of the normals of the other boundary faces that share a vertex with it. There
// the surface folds over itself (a pleat), and a hex on such a face is inverted unless its
// interior vertices cross the surface or the face's vertices move off the fold.
std::vector<char> reversed_boundary_faces(const HexMesh& mesh);

}  // namespace hexflow

// Checks run when a mesh is loaded. Errors throw MeshError (naming the element); warnings are
// returned. What is which (documented in README "Input checks"):
//   errors:   vertex index out of range, non-finite coordinate, an element with a repeated vertex,
//             duplicate elements (same vertex set), a mesh with no elements;
//   warnings: non-manifold boundary edges / faces (ids listed), non-manifold vertices (hexes
//             that meet only at a vertex), unused vertices, groups of coincident vertices (points
//             never merged: the elements there are not connected), hex orientation mixed (counts
//             of positive, negative, tangled and degenerate hexes), all hexes negatively oriented
//             (flipped when ValidationOptions::fix_orientation), hexes whose node order is
//             mirrored against their face neighbours (reordered when fix_orientation; needs
//             topology), quads whose orientation is inconsistent with their neighbours.
#pragma once
#include <string>
#include <vector>

#include "mesh/hex_mesh.h"
#include "mesh/quad_mesh.h"

namespace hexflow {

struct ValidationOptions {
  // When every non-degenerate hex is negatively oriented, reorder each hex to positive
  // orientation (swap the bottom and top faces) instead of only warning; and (with topology)
  // reorder the hexes whose node order is mirrored against their face neighbours.
  bool fix_orientation = false;
  // Name of the file, used in messages ("file: hex 12: ...").
  std::string source;
  // Hex meshes: also check the connectivity (points never merged: groups of coincident vertices;
  // faces shared by three or more hexes, non-manifold boundary edges and vertices), which builds
  // the mesh's topology (cached in the mesh, so a caller that uses it later pays nothing twice).
  // False skips it, for a caller that only measures elements (`hexflow quality`). Quad surfaces
  // are always checked.
  bool topology = true;
};

// Orientation of hexes by the signs of their 8 corner Jacobians.
struct OrientationCounts {
  std::size_t positive = 0;    // all corner Jacobians > 0
  std::size_t negative = 0;    // all < 0 (mirrored element)
  std::size_t tangled = 0;     // mixed signs
  std::size_t degenerate = 0;  // some corner Jacobian == 0 exactly, or a zero-length edge
};

struct ValidationReport {
  std::vector<std::string> warnings;
  OrientationCounts orientation;
  bool flipped = false;                  // fix_orientation was applied to all (all negative)
  // Hexes whose node order was mirrored against their face neighbours (mirrored_hexes) and
  // were reordered by fix_orientation; without it, the number found (left as they are).
  std::size_t mirrored = 0;
  bool reoriented = false;
  std::vector<int> nonmanifold_edges;    // boundary edges (surface edge ids) not shared by 2 faces
  // Hex meshes: vertices where hexes meet only at that vertex (the boundary surface around it
  // is not one fan) and on no non-manifold edge. Mesh vertex ids.
  std::vector<int> nonmanifold_vertices;
  std::size_t unused_vertices = 0;
  // Places where two or more vertices have exactly the same coordinates, and the vertices there
  // (hex meshes: 0 when ValidationOptions::topology is false, which skips that check).
  std::size_t coincident_vertex_groups = 0, coincident_vertices = 0;
};

// Groups of vertices with bitwise-equal coordinates (-0 and +0 equal), found by hashing in O(n):
// the number of groups with two or more vertices, their vertex count, and up to `max_examples`
// vertex ids (the first vertex of each group, in id order).
struct CoincidentVertices {
  std::size_t groups = 0, vertices = 0;
  std::vector<int> examples;
};
CoincidentVertices coincident_vertices(const std::vector<Vec3>& points, std::size_t max_examples = 10);

ValidationReport validate(HexMesh& mesh, const ValidationOptions& options = {});
ValidationReport validate(QuadMesh& mesh, const ValidationOptions& options = {});

OrientationCounts hex_orientation(const HexMesh& mesh);

}  // namespace hexflow

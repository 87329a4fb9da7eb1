// Interior vertex relaxation of a hex mesh (MATH.md §6, paper §4.2): each interior vertex moves
// toward the volume-weighted mass centre of the hexes around it,
//   m(i) = sum_j V_j c_j / sum_j V_j,
// V_j the trilinear volume of hex j (2x2x2 Gauss, hex_volume in mesh/hex_mesh.h), c_j the average
// of its eight corners; explicit Euler in pseudo-time, x <- x + step (m - x), every move accepted
// smartly (flow/smart_move.h). An inverted hex enters with |V_j| (its centre still pulls); if the
// ring's total weight is zero the plain average of the centres is used.
// Positions and m in the mesh's length unit; `step` is dimensionless (1 = jump to m).
#pragma once
#include <vector>

#include "flow/smart_move.h"
#include "mesh/hex_mesh.h"

namespace hexflow {

// Volume-weighted mass centre of the hexes around vertex v.
Vec3 hex_ring_mass_centre(const HexMesh& mesh, int v);

struct InteriorRelaxationOptions {
  double step = 0.5;        // relaxation factor in (0, 1]
  SmartMoveOptions smart;   // acceptance of each move
  void validate() const;    // throws OptionsError
};

// One relaxation step of the vertices in `colouring` (rows = colours, from colour_vertices over
// the interior vertices), colour by colour, OpenMP-parallel inside a colour. Returns the tallies.
MoveCounts interior_relaxation_step(HexMesh& mesh, const Csr& colouring,
                                    const InteriorRelaxationOptions& options);

// The interior (non-boundary) vertices of the mesh that belong to at least one hex, ascending.
std::vector<int> interior_vertices(const HexMesh& mesh);

}  // namespace hexflow

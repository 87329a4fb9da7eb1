// Interior vertex relaxation of a hex mesh (docs/METHOD.md §6, paper §4.2): each interior vertex moves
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

// Grading offsets (an addition to the paper, to keep graded meshes graded): the mass centre of a
// vertex in a smoothly graded mesh sits off the vertex toward the larger hexes, so plain
// relaxation evens the sizes out. r(i) = m(i) - x(i) on the input mesh, smoothed `passes` times
// (each pass: the average of r over the vertex and its interior edge neighbours) so that the
// random part (noise, distortion) averages out and the smooth part (grading) stays; relaxation
// then aims at m(i) - r(i). A uniform mesh gets r close to 0 (the paper's flow). Per mesh
// vertex, zero for vertices not in `interior`.
std::vector<Vec3> grading_offsets(const HexMesh& mesh, const std::vector<int>& interior,
                                  int passes);

struct InteriorRelaxationOptions {
  double step = 0.5;        // relaxation factor in (0, 1]
  SmartMoveOptions smart;   // acceptance of each move
  // Per mesh vertex, subtracted from the mass centre (grading_offsets); null = none.
  const std::vector<Vec3>* offsets = nullptr;
  void validate() const;    // throws OptionsError
};

// One relaxation step of the vertices in `colouring` (rows = colours, from colour_vertices over
// the interior vertices), colour by colour, OpenMP-parallel inside a colour. Returns the tallies.
MoveCounts interior_relaxation_step(HexMesh& mesh, const Csr& colouring,
                                    const InteriorRelaxationOptions& options);

// The interior (non-boundary) vertices of the mesh that belong to at least one hex, ascending.
std::vector<int> interior_vertices(const HexMesh& mesh);

}  // namespace hexflow

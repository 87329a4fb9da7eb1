// Per-element quality of a quadrilateral in 3D, exactly as Verdict (VTK 9.1's vtkMeshQuality)
// defines it, plus inversion judged against a surface's orientation. docs/METHOD.md §7.
//
// Edges L_i = P_{i+1} - P_i (VTK order, counter-clockwise seen from outside). Verdict measures
// the signed corner areas alpha_k = n_c . (L_{k-1} x L_k) against the quad's centre unit normal
// n_c = normalise((L0 - L2) x (L1 - L3)):
//   scaled Jacobian  min_k alpha_k / (|L_{k-1}||L_k|), 0 when an edge has zero length;
//   condition        max_k (|L_{k-1}|^2 + |L_k|^2) / (2 alpha_k); a corner with alpha_k < 1e-30
//                    gives kVerdictMax / 2 = 5e29 (VTK 9.1 halves Verdict's 1e30 with the rest;
//                    later Verdict versions return 1e30);
//   Oddy             max_k ((g11 - g22)^2 + 4 g12^2) / (2 g), g = g11 g22 - g12^2 the unsigned Gram
//                    determinant of the corner (so an inverted corner still has a finite Oddy);
//                    g <= 1e-30 gives kVerdictMax.
// A quad whose last two points coincide is treated as a triangle, as Verdict does (triangle
// scaled Jacobian and condition). A degenerate quad (zero-length edge or zero corner area) is
// also `inverted` (a corner area <= 0).
// Reference: data/verdict-reference/quad.csv (VTK 9.1 on double points): all values agree to
// 1e-13 relative, every 1e30 and 5e29 exactly. The unit square gives 1, 1, 0. Dimensionless;
// invariant under translation, rotation, scaling (a quad far from unit size is measured scaled
// by a power of two, as hexes are: hex_quality.h).
//
// Surface orientation: the centre normal flips with a quad that is folded over as a whole, so
// Verdict's value cannot see that fold. quad_quality(p, surface_normal) measures against the
// surface: when n_c points against `surface_normal` the quad's frame is flipped (its scaled
// Jacobian becomes negative, condition kVerdictMax), otherwise the values are Verdict's.
// min_corner_jacobian there is the smallest corner area against the unit surface normal.
#pragma once
#include <array>

#include "mesh/types.h"
#include "metrics/hex_quality.h"

namespace hexflow {

struct QuadQuality {
  double scaled_jacobian = 1, condition = 1, oddy = 0;
  // Smallest signed corner area n . (L_{k-1} x L_k) (length^2), n the centre normal or the
  // surface normal.
  double min_corner_jacobian = 1;
  bool inverted = false;    // some corner area <= 0
  bool degenerate = false;  // a zero-length edge, or a corner with zero area (relative 1e-12)
};

QuadQuality quad_quality(const std::array<Vec3, 4>& p);                              // Verdict
QuadQuality quad_quality(const std::array<Vec3, 4>& p, const Vec3& surface_normal);  // vs surface

}  // namespace hexflow

// Per-element quality of a hexahedron, exactly as Verdict (the copy inside VTK 9.1 that
// vtkMeshQuality runs) defines it. docs/METHOD.md §7.
//
// Corners are in VTK order (docs/METHOD.md §1). Frames: the 8 corner frames (edge triples
// kHexCornerNeighbors) and the centre frame whose columns are the principal axes, each the sum of
// the four parallel edges. Verdict's conventions, kept bit for bit where they decide a value:
//   scaled Jacobian  min over the 9 frames of det[a b c] / (|a||b||c|); a zero-length edge or
//                    principal axis (|x|^2 <= 1e-30) gives kVerdictMax (a quirk of Verdict: the
//                    element is flagged `degenerate`, never treat it as good);
//   condition        max over the 8 corners only of |A||adj A| / (3 det A); a corner with
//                    det <= 1e-30 gives kVerdictMax / 3 (Verdict divides its 1e30 by 3);
//   Oddy             max over the 9 frames of (|A^T A|^2 - |A|^4/3) / det(A)^{4/3}; a frame with
//                    det <= 1e-30 gives kVerdictMax.
// Results are clamped to [-kVerdictMax, kVerdictMax] as VTK does. Reference:
// data/verdict-reference/hex.csv (VTK 9.1 on double points: all values agree to 1e-13 relative
// and every 1e30 / 1e30/3 exactly). No fused multiply-add (the library is built with
// -ffp-contract=off), so the vectorised mesh pass equals hex_quality bit for bit. All values are
// dimensionless and invariant under translation, rotation and uniform scaling; the unit cube
// gives 1, 1, 0. An element whose extent (largest coordinate difference from corner 0) is
// outside [2^-16, 2^16] is measured scaled by a power of two into [1, 2) (exact), so that tiny
// and huge elements neither underflow nor fall under the 1e-30 thresholds: a grid at 1e-200
// spacing has the unit grid's values. Inside that range the element is measured as given.
#pragma once
#include <array>
#include <cstdint>

#include "mesh/hex_mesh.h"
#include "mesh/types.h"

namespace hexflow {

// VTK's VERDICT_DBL_MAX ("infinite" quality) and VERDICT_DBL_MIN (the zero threshold).
inline constexpr double kVerdictMax = 1.0e30;
inline constexpr double kVerdictMin = 1.0e-30;

struct HexQuality {
  double scaled_jacobian = 1, condition = 1, oddy = 0;
  // Minimum of the 8 corner determinants det[e1 e2 e3] (length^3; not normalised; may underflow
  // to 0 for elements far below unit size, whose `inverted` is still decided on the scaled one).
  double min_corner_jacobian = 1;
  bool inverted = false;    // some corner Jacobian <= 0
  bool degenerate = false;  // a zero-length edge or principal axis, or a corner whose
                            // determinant is zero (|scaled det| <= 1e-12)
};

// All three metrics and the flags in one pass (Verdict-exact values).
HexQuality hex_quality(const std::array<Vec3, 8>& p);

// Cheap pieces for inner loops (smart acceptance, optimisation); same values as hex_quality.
double hex_scaled_jacobian(const std::array<Vec3, 8>& p);
double hex_condition(const std::array<Vec3, 8>& p);
double hex_oddy(const std::array<Vec3, 8>& p);
double hex_min_corner_jacobian(const std::array<Vec3, 8>& p);  // min over the 8 corner dets

// Many hexes at once (vectorised over blocks of 8; same values as hex_quality):
// hexes begin..end-1 of `mesh` into out[0 .. end-begin).
void hex_quality_range(const HexMesh& mesh, std::size_t begin, std::size_t end, HexQuality* out);
// The same on raw arrays: hexes[0..n) (vertex ids into `points`, not checked) into out[0..n).
void hex_quality_range(const Vec3* points, const Hex* hexes, std::size_t n, HexQuality* out);
// The same with 64-bit vertex ids, 8 per hex (hexes[8 i .. 8 i + 8) is hex i; e.g. a numpy int64
// array read in place).
void hex_quality_range(const Vec3* points, const std::int64_t* hexes, std::size_t n,
                       HexQuality* out);
// The hexes ids[0..n) into out[0..n), with vertex `moved_vertex` (-1: none) at `moved_to`.
void hex_quality_of(const HexMesh& mesh, const int* ids, std::size_t n, int moved_vertex,
                    const Vec3& moved_to, HexQuality* out);

}  // namespace hexflow

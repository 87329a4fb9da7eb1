// Smart acceptance of vertex moves on a hex mesh (docs/METHOD.md §11, after Freitag) and the vertex
// colouring that lets moves run in parallel.
//
// A move of vertex v from x to a target t is tried at t, then shortened by halving toward x
// (x + s (t - x), s = 1/2, 1/4, ...) up to `max_halvings` times; the first candidate that passes
// is kept, otherwise the vertex stays. A candidate passes when, over the hexes around v
// (metrics/local_quality.h, Verdict values), every coordinate is finite and
//   - the number of inverted hexes (a corner Jacobian <= 0) falls, or
//   - it stays the same, the worst scaled Jacobian does not drop (an inverted hex has a negative
//     one, so a move that raises it is accepted next to inverted hexes) and, if no hex of the
//     ring is inverted (and check_condition), the worst condition number does not rise.
//   - or, with floors set (SmartMoveOptions::ring_floors; the hex flow's denoising normal steps
//     set them, docs/METHOD.md §6.1), no hex of the ring is inverted before or after and its
//     worst stays within the vertex's floors.
// So the inverted count never rises, and on a mesh without inverted hexes neither the worst
// scaled Jacobian nor the worst condition number of the mesh can get worse (with floors: worse
// than the floors).
// With `smart` off every finite candidate is kept (plain flow). Positions are in the mesh's
// length unit; qualities are dimensionless.
//
// Parallel use: vertices of one colour of colour_vertices() share no hex, so their moves (and
// the quality evaluations they need) are independent; process colour by colour.
#pragma once
#include <cstddef>
#include <functional>
#include <vector>

#include "mesh/hex_mesh.h"
#include "metrics/local_quality.h"

namespace hexflow {

struct SmartMoveOptions {
  bool smart = true;     // false: keep every finite move unchanged (plain flow)
  int max_halvings = 3;  // shorten a rejected move by halving at most this many times
  bool check_condition = true;  // also require the worst condition number not to rise
  // Floors in place of "may not drop" (indexed by mesh vertex; null, the default: none): a
  // candidate for vertex v whose ring has no inverted hex before and after, a worst scaled
  // Jacobian >= (*ring_floors)[v].worst_scaled_jacobian and (if check_condition) a worst
  // condition <= (*ring_floors)[v].worst_condition passes even where the ring's worst got worse.
  const std::vector<LocalQuality>* ring_floors = nullptr;
  void validate() const;  // throws OptionsError
};

// Tallies of move outcomes. A proposed move shorter than 1e-14 (relative to the vertex's
// distance from the origin, at least 1) is not counted.
struct MoveCounts {
  std::size_t kept = 0;       // accepted at full length
  std::size_t shortened = 0;  // accepted after halving
  std::size_t dropped = 0;    // rejected: the vertex stays
  double largest_move = 0;    // longest accepted displacement (length unit)
  MoveCounts& operator+=(const MoveCounts& o);
  std::size_t attempted() const { return kept + shortened + dropped; }
};

enum class MoveOutcome { kept, shortened, dropped, none };

// Whether `after` passes against `before` under the rule above (smart on).
bool smart_accepts(const LocalQuality& before, const LocalQuality& after,
                   bool check_condition = true);

// Maps a candidate position of v to the position actually tried (e.g. the closest point on the
// input surface for a boundary vertex); empty = the candidate itself.
using CandidateMap = std::function<Vec3(int v, const Vec3& candidate)>;

// Moves mesh vertex v toward `target` under smart acceptance; writes only points()[v]. `map` is
// applied to every candidate (full and shortened). Returns what happened; `moved` (if not null)
// gets the accepted displacement length.
MoveOutcome smart_move(HexMesh& mesh, int v, const Vec3& target, const SmartMoveOptions& options,
                       const CandidateMap& map = {}, double* moved = nullptr);

// Greedy colouring of `vertices` such that two of them sharing a hex get different colours
// (visited in the given order, smallest free colour). Row c of the result lists the vertices of
// colour c in the given order. Connectivity only: compute once per run.
Csr colour_vertices(const HexMesh& mesh, const std::vector<int>& vertices);

// One sweep: for each colour in turn, OpenMP-parallel over its vertices, asks `target(v, t)` for
// the proposed position (return false: no move) and applies it with smart_move. A vertex's
// target is computed after the previous colours moved, so it sees the newest positions of its
// ring (Gauss-Seidel by colour; the result does not depend on the thread count). `target` must
// only read the mesh. `map` as in smart_move.
MoveCounts smart_sweep(HexMesh& mesh, const Csr& colouring,
                       const std::function<bool(int v, Vec3& target)>& target,
                       const SmartMoveOptions& options, const CandidateMap& map = {});

}  // namespace hexflow

#include "flow/smart_move.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "mesh/colouring.h"
#include "mesh/errors.h"

namespace hexflow {

void SmartMoveOptions::validate() const {
  if (max_halvings < 0 || max_halvings > 30)
    throw OptionsError("smart move: max_halvings must be in [0, 30], got " +
                       std::to_string(max_halvings));
}

MoveCounts& MoveCounts::operator+=(const MoveCounts& o) {
  kept += o.kept;
  shortened += o.shortened;
  dropped += o.dropped;
  largest_move = std::max(largest_move, o.largest_move);
  return *this;
}

bool smart_accepts(const LocalQuality& before, const LocalQuality& after,
                   bool check_condition) {
  if (after.inverted > before.inverted) return false;
  // Fewer inverted hexes is better whatever the rest (a tangled ring's worst may dip on the way).
  if (after.inverted < before.inverted) return true;
  // Same inverted count: the worst must not drop (written so that a NaN fails).
  if (!(after.worst_scaled_jacobian >= before.worst_scaled_jacobian)) return false;
  if (check_condition && before.inverted == 0 && after.inverted == 0 &&
      !(after.worst_condition <= before.worst_condition))
    return false;
  return true;
}

namespace {
bool finite(const Vec3& x) { return std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]); }
}  // namespace

MoveOutcome smart_move(HexMesh& mesh, int v, const Vec3& target, const SmartMoveOptions& options,
                       const CandidateMap& map, double* moved) {
  if (moved) *moved = 0;
  const Vec3 x = mesh.points()[v];
  const Vec3 d = target - x;
  if (!finite(target)) return MoveOutcome::dropped;
  if (d.norm() <= 1e-14 * std::max(1.0, x.norm())) return MoveOutcome::none;
  LocalQuality before;
  if (options.smart) before = hex_vertex_quality(mesh, v);
  double s = 1;
  for (int k = 0; k <= options.max_halvings; ++k, s *= 0.5) {
    Vec3 c = x + s * d;
    if (map) c = map(v, c);
    if (!finite(c)) continue;
    const LocalQuality after = options.smart ? hex_vertex_quality(mesh, v, c) : LocalQuality{};
    bool above_floors = false;
    if (options.smart && options.ring_floors && after.inverted == 0 && before.inverted == 0) {
      const LocalQuality& f = (*options.ring_floors)[static_cast<std::size_t>(v)];
      above_floors = after.worst_scaled_jacobian >= f.worst_scaled_jacobian &&
                     (!options.check_condition || after.worst_condition <= f.worst_condition);
    }
    if (!options.smart || above_floors || smart_accepts(before, after, options.check_condition)) {
      mesh.points()[v] = c;
      if (moved) *moved = (c - x).norm();
      return k == 0 ? MoveOutcome::kept : MoveOutcome::shortened;
    }
    if (!options.smart) break;
  }
  return MoveOutcome::dropped;
}

Csr colour_vertices(const HexMesh& mesh, const std::vector<int>& vertices) {
  return colour_vertices_by_elements(mesh.num_vertices(), mesh.topology().vertex_hexes, mesh.hexes(),
                                     vertices);
}

MoveCounts smart_sweep(HexMesh& mesh, const Csr& colouring,
                       const std::function<bool(int v, Vec3& target)>& target,
                       const SmartMoveOptions& options, const CandidateMap& map) {
  mesh.topology();  // built before the parallel region
  std::size_t kept = 0, shortened = 0, dropped = 0;
  double largest = 0;
  for (std::size_t c = 0; c < colouring.rows(); ++c) {
    const int b = colouring.offsets[c], e = colouring.offsets[c + 1];
    // Small colours run on one thread: a parallel region costs more than it saves there.
#pragma omp parallel for schedule(static) reduction(+ : kept, shortened, dropped) \
    reduction(max : largest) if (e - b > 512)
    for (int i = b; i < e; ++i) {
      const int v = colouring.indices[i];
      Vec3 t;
      if (!target(v, t)) continue;
      double moved = 0;
      switch (smart_move(mesh, v, t, options, map, &moved)) {
        case MoveOutcome::kept: ++kept; break;
        case MoveOutcome::shortened: ++shortened; break;
        case MoveOutcome::dropped: ++dropped; break;
        case MoveOutcome::none: break;
      }
      largest = std::max(largest, moved);
    }
  }
  MoveCounts m;
  m.kept = kept;
  m.shortened = shortened;
  m.dropped = dropped;
  m.largest_move = largest;
  return m;
}

}  // namespace hexflow

// Worst quality around a vertex (see local_quality.h).
#include "metrics/local_quality.h"

#include <algorithm>

#include "metrics/hex_quality.h"
#include "metrics/quad_quality.h"

namespace hexflow {
namespace {

// One element of the ring into the worst values; a degenerate element counts with scaled
// Jacobian min(value, 0) (Verdict's 1e30 for a zero-length edge is not good).
template <class Q>
inline void add(LocalQuality& lq, const Q& q) {
  const double sj = q.degenerate ? std::min(q.scaled_jacobian, 0.0) : q.scaled_jacobian;
  lq.worst_scaled_jacobian = std::min(lq.worst_scaled_jacobian, sj);
  lq.worst_condition = std::max(lq.worst_condition, q.condition);
  lq.inverted += q.inverted;
}

LocalQuality hex_ring(const HexMesh& mesh, int v, const Vec3* x) {
  LocalQuality lq;
  const Csr& vh = mesh.topology().vertex_hexes;
  const int* ids = vh.begin(v);
  const std::size_t n = static_cast<std::size_t>(vh.size(v));
  constexpr std::size_t kBatch = 16;  // rings are small; no allocation
  HexQuality q[kBatch];
  for (std::size_t s = 0; s < n; s += kBatch) {
    const std::size_t m = std::min(kBatch, n - s);
    hex_quality_of(mesh, ids + s, m, x ? v : -1, x ? *x : Vec3::Zero(), q);
    for (std::size_t i = 0; i < m; ++i) add(lq, q[i]);
  }
  return lq;
}

}  // namespace

LocalQuality hex_vertex_quality(const HexMesh& mesh, int v) { return hex_ring(mesh, v, nullptr); }

LocalQuality hex_vertex_quality(const HexMesh& mesh, int v, const Vec3& x) {
  return hex_ring(mesh, v, &x);
}

LocalQuality quad_vertex_quality(const QuadMesh& mesh, int v, const Vec3& x,
                                 const std::vector<Vec3>& quad_normals) {
  LocalQuality lq;
  const auto& pts = mesh.points();
  std::array<Vec3, 4> p;
  for (int qi : mesh.topology().vertex_quads.row(v)) {
    const Quad& Q = mesh.quad(qi);
    for (int k = 0; k < 4; ++k) p[k] = Q[k] == v ? x : pts[Q[k]];
    add(lq, quad_quality(p, quad_normals[qi]));
  }
  return lq;
}

}  // namespace hexflow

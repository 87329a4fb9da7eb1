#include "mesh/features.h"

#include <algorithm>
#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "mesh/errors.h"

namespace hexflow {

void FeatureOptions::validate() const {
  if (!(angle_deg > 0 && angle_deg <= 180))
    throw OptionsError("feature angle must be in (0, 180] degrees, got " + std::to_string(angle_deg));
  if (!(corner_angle_deg > 0 && corner_angle_deg <= 180))
    throw OptionsError("feature corner angle must be in (0, 180] degrees, got " +
                       std::to_string(corner_angle_deg));
}

std::size_t Features::num_feature_edges() const {
  return static_cast<std::size_t>(std::count(edge_is_feature.begin(), edge_is_feature.end(), 1));
}

std::size_t Features::count(VertexKind kind) const {
  return static_cast<std::size_t>(std::count(vertex_kind.begin(), vertex_kind.end(), kind));
}

Features detect_features(const QuadMesh& mesh, const FeatureOptions& options) {
  options.validate();
  const double pi = std::acos(-1.0);
  const double cos_feature = std::cos(options.angle_deg * pi / 180.0);
  const double cos_corner = std::cos(options.corner_angle_deg * pi / 180.0);
  const QuadTopology& t = mesh.topology();
  const int ne = static_cast<int>(t.edges.size());
  const int nv = static_cast<int>(mesh.num_vertices());
  Features f;
  f.edge_is_feature.assign(ne, 0);
  f.edge_curve.assign(ne, -1);
  f.vertex_kind.assign(nv, kFree);
  f.vertex_curve.assign(nv, -1);

  std::vector<Vec3> qn(mesh.num_quads());
  for (std::size_t q = 0; q < qn.size(); ++q) qn[q] = quad_normal(mesh, static_cast<int>(q));
  for (int e = 0; e < ne; ++e) {
    if (t.edge_quad_count[e] != 2) {
      f.edge_is_feature[e] = 1;
      continue;
    }
    const Vec3& a = qn[t.edge_quads[e][0]];
    const Vec3& b = qn[t.edge_quads[e][1]];
    // A degenerate quad (zero normal) makes its edges features: nothing is known of its shape.
    if (a.squaredNorm() == 0 || b.squaredNorm() == 0 || a.dot(b) < cos_feature) f.edge_is_feature[e] = 1;
  }

  // Feature edges around each vertex.
  std::vector<std::vector<int>> vfe(nv);
  for (int e = 0; e < ne; ++e)
    if (f.edge_is_feature[e]) {
      vfe[t.edges[e][0]].push_back(e);
      vfe[t.edges[e][1]].push_back(e);
    }
  for (int v = 0; v < nv; ++v) {
    const std::size_t k = vfe[v].size();
    if (k == 0) continue;
    if (k != 2) {
      f.vertex_kind[v] = kCorner;
      continue;
    }
    auto other = [&](int e) { return t.edges[e][0] == v ? t.edges[e][1] : t.edges[e][0]; };
    const Vec3 din = mesh.point(v) - mesh.point(other(vfe[v][0]));
    const Vec3 dout = mesh.point(other(vfe[v][1])) - mesh.point(v);
    const double l = din.norm() * dout.norm();
    f.vertex_kind[v] = (l > 0 && din.dot(dout) >= cos_corner * l) ? kCurve : kCorner;
  }
  for (int v : t.nonmanifold_vertices) f.vertex_kind[v] = kCorner;

  // Curves: walk from each unassigned feature edge through kCurve vertices in both directions.
  int curve = 0;
  for (int e0 = 0; e0 < ne; ++e0) {
    if (!f.edge_is_feature[e0] || f.edge_curve[e0] >= 0) continue;
    f.edge_curve[e0] = curve;
    for (int side = 0; side < 2; ++side) {
      int e = e0, v = t.edges[e0][side];
      while (f.vertex_kind[v] == kCurve && f.vertex_curve[v] < 0) {
        f.vertex_curve[v] = curve;
        const int next = vfe[v][0] == e ? vfe[v][1] : vfe[v][0];
        if (f.edge_curve[next] >= 0) break;  // closed loop
        f.edge_curve[next] = curve;
        v = t.edges[next][0] == v ? t.edges[next][1] : t.edges[next][0];
        e = next;
      }
    }
    ++curve;
  }
  f.num_curves = curve;
  return f;
}

}  // namespace hexflow

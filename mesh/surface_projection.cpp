#include "mesh/surface_projection.h"

#include <algorithm>
#include <Eigen/Geometry>
#include <array>
#include <limits>
#include <numeric>

#include "mesh/closest_point_detail.h"
#include "mesh/errors.h"

namespace hexflow {

using detail::Bvh;
using detail::closest_on_segment;
using detail::closest_on_triangle;


struct SurfaceProjector::Impl {
  QuadMesh reference;
  Features features;
  std::vector<Vec3> target;             // points of the triangles (the reference's own, or a target's)
  std::vector<std::array<int, 3>> tri;  // ids into target
  std::vector<Vec3> tri_normal;
  std::vector<std::array<Vec3, 2>> seg;
  std::vector<int> seg_curve;
  std::vector<Vec3> vertex_normal;
  std::vector<VertexTarget> vertex_target;  // per reference vertex
  Bvh tri_bvh, seg_bvh;
  double diagonal = 0;

  void build();  // normals, boxes, hierarchies and diagonal from target, tri, seg
  // A copy of the reference (it shares the cached topology; the fields are not needed).
  void set_reference(const QuadMesh& r, const Features& f) {
    reference = r;
    reference.point_fields().clear();
    reference.cell_fields().clear();
    features = f;
  }

  // Closest point among triangles accepted by `ok`; false when none is.
  template <class Ok>
  bool closest_tri(const Vec3& x, Ok&& ok, Vec3& out) const {
    double best2 = std::numeric_limits<double>::infinity();
    bool found = false;
    tri_bvh.nearest(x, best2, [&](int t, double& b2) {
      if (!ok(t)) return;
      const auto& P = target;
      const Vec3 c = closest_on_triangle(x, P[tri[t][0]], P[tri[t][1]], P[tri[t][2]]);
      const double d2 = (c - x).squaredNorm();
      if (d2 < b2) {
        b2 = d2;
        out = c;
        found = true;
      }
    });
    return found;
  }
};

SurfaceProjector::SurfaceProjector(const QuadMesh& reference, const Features& features)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.set_reference(reference, features);
  const QuadTopology& t = m.reference.topology();
  if (features.vertex_kind.size() != reference.num_vertices() ||
      features.edge_is_feature.size() != t.edges.size())
    throw MeshError("SurfaceProjector: the features were detected on another surface (" +
                    std::to_string(features.vertex_kind.size()) + " vertices, " +
                    std::to_string(features.edge_is_feature.size()) + " edges; the surface has " +
                    std::to_string(reference.num_vertices()) + " and " +
                    std::to_string(t.edges.size()) + ")");
  const auto& P = m.reference.points();
  m.target = P;
  const int nq = static_cast<int>(m.reference.num_quads());
  m.tri.resize(2 * static_cast<std::size_t>(nq));
  for (int q = 0; q < nq; ++q) {
    const Quad& Q = m.reference.quad(q);
    if ((P[Q[2]] - P[Q[0]]).squaredNorm() <= (P[Q[3]] - P[Q[1]]).squaredNorm()) {
      m.tri[2 * q] = {Q[0], Q[1], Q[2]};
      m.tri[2 * q + 1] = {Q[0], Q[2], Q[3]};
    } else {
      m.tri[2 * q] = {Q[0], Q[1], Q[3]};
      m.tri[2 * q + 1] = {Q[1], Q[2], Q[3]};
    }
  }
  for (std::size_t e = 0; e < t.edges.size(); ++e)
    if (features.edge_is_feature[e]) {
      m.seg.push_back({P[t.edges[e][0]], P[t.edges[e][1]]});
      m.seg_curve.push_back(features.edge_curve[e]);
    }
  m.vertex_target.resize(P.size());
  for (std::size_t v = 0; v < P.size(); ++v)
    m.vertex_target[v] = {features.vertex_kind[v], features.vertex_curve[v], P[v]};
  m.build();
}

SurfaceProjector::SurfaceProjector(const QuadMesh& reference, const Features& features,
                                   const TargetSurface& target,
                                   std::vector<VertexTarget> vertex_targets)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.set_reference(reference, features);
  if (vertex_targets.size() != reference.num_vertices())
    throw MeshError("SurfaceProjector: " + std::to_string(vertex_targets.size()) +
                    " vertex targets for a surface of " + std::to_string(reference.num_vertices()) +
                    " vertices");
  m.target = target.points;
  m.tri = target.triangles;
  for (const auto& t : m.tri)
    for (int k = 0; k < 3; ++k)
      if (t[k] < 0 || t[k] >= static_cast<int>(m.target.size()))
        throw MeshError("SurfaceProjector: a target triangle names vertex " +
                        std::to_string(t[k]) + " of " + std::to_string(m.target.size()));
  for (std::size_t c = 0; c < target.curves.size(); ++c)
    for (std::size_t k = 1; k < target.curves[c].size(); ++k) {
      m.seg.push_back({m.target[target.curves[c][k - 1]], m.target[target.curves[c][k]]});
      m.seg_curve.push_back(static_cast<int>(c));
    }
  m.vertex_target = std::move(vertex_targets);
  m.build();
}

void SurfaceProjector::Impl::build() {
  const auto& P = target;
  tri_normal.resize(tri.size());
  std::vector<Vec3> lo(tri.size()), hi(tri.size());
  for (std::size_t i = 0; i < tri.size(); ++i) {
    const Vec3 &a = P[tri[i][0]], &b = P[tri[i][1]], &c = P[tri[i][2]];
    lo[i] = a.cwiseMin(b).cwiseMin(c);
    hi[i] = a.cwiseMax(b).cwiseMax(c);
    Vec3 n = (b - a).cross(c - a);
    const double l = n.norm();
    tri_normal[i] = l > 0 ? Vec3(n / l) : Vec3::Zero();
  }
  tri_bvh.build(lo, hi);
  lo.resize(seg.size());
  hi.resize(seg.size());
  for (std::size_t i = 0; i < seg.size(); ++i) {
    lo[i] = seg[i][0].cwiseMin(seg[i][1]);
    hi[i] = seg[i][0].cwiseMax(seg[i][1]);
  }
  seg_bvh.build(lo, hi);
  vertex_normal = vertex_normals(reference);
  Vec3 blo, bhi;
  bounding_box(P, blo, bhi);
  diagonal = P.empty() ? 0 : (bhi - blo).norm();
}

SurfaceProjector::~SurfaceProjector() = default;
SurfaceProjector::SurfaceProjector(SurfaceProjector&&) noexcept = default;
SurfaceProjector& SurfaceProjector::operator=(SurfaceProjector&&) noexcept = default;

Vec3 SurfaceProjector::project(int vertex, const Vec3& x) const {
  const Impl& m = *impl_;
  const VertexTarget& vt = m.vertex_target[vertex];
  switch (vt.kind) {
    case kCorner:
      return vt.position;
    case kCurve:
      return closest_point_on_curve(vt.curve, x);
    default: {
      const Vec3& n = m.vertex_normal[vertex];
      Vec3 out = x;
      if (n.squaredNorm() > 0 && m.closest_tri(x, [&](int t) { return m.tri_normal[t].dot(n) > 0; }, out))
        return out;
      return closest_point(x);
    }
  }
}

Vec3 SurfaceProjector::closest_point(const Vec3& x) const {
  Vec3 out = x;
  impl_->closest_tri(x, [](int) { return true; }, out);
  return out;
}

double SurfaceProjector::distance(const Vec3& x) const { return (closest_point(x) - x).norm(); }

Vec3 SurfaceProjector::closest_point_on_curve(int curve, const Vec3& x) const {
  const Impl& m = *impl_;
  double best2 = std::numeric_limits<double>::infinity();
  Vec3 out = x;
  m.seg_bvh.nearest(x, best2, [&](int s, double& b2) {
    if (m.seg_curve[s] != curve) return;
    const Vec3 c = closest_on_segment(x, m.seg[s][0], m.seg[s][1]);
    const double d2 = (c - x).squaredNorm();
    if (d2 < b2) {
      b2 = d2;
      out = c;
    }
  });
  return out;
}

Vec3 SurfaceProjector::normal_at(int vertex, const Vec3& x) const {
  const Impl& m = *impl_;
  const Vec3& n = m.vertex_normal[vertex];
  auto same_side = [&](int t) { return n.squaredNorm() == 0 || m.tri_normal[t].dot(n) > 0; };
  Vec3 on = x;
  bool any_side = false;  // as project(): any triangle when none faces the vertex's side
  if (!m.closest_tri(x, same_side, on)) {
    any_side = true;
    if (!m.closest_tri(x, [](int) { return true; }, on)) return Vec3::Zero();
  }
  const double r = (on - x).norm() + 1e-9 * m.diagonal;
  double r2 = r * r;
  Vec3 sum = Vec3::Zero();
  m.tri_bvh.nearest(x, r2, [&](int t, double&) {
    if (!any_side && !same_side(t)) return;
    const auto& P = m.target;
    const Vec3 c = closest_on_triangle(x, P[m.tri[t][0]], P[m.tri[t][1]], P[m.tri[t][2]]);
    if ((c - x).squaredNorm() <= r * r) sum += m.tri_normal[t];
  });
  const double l = sum.norm();
  return l > 1e-6 ? Vec3(sum / l) : Vec3::Zero();
}

Vec3 SurfaceProjector::curve_tangent_at(int curve, const Vec3& x) const {
  const Impl& m = *impl_;
  const Vec3 on = closest_point_on_curve(curve, x);
  const double r = (on - x).norm() + 1e-9 * m.diagonal;
  double r2 = r * r;
  Vec3 sum = Vec3::Zero();
  // Segments in id order (the hierarchy's visiting order is fixed, but the sum's orientation
  // should not depend on it): collect, sort, then add.
  std::vector<int> near;
  m.seg_bvh.nearest(x, r2, [&](int s, double&) {
    if (m.seg_curve[s] != curve) return;
    if ((closest_on_segment(x, m.seg[s][0], m.seg[s][1]) - x).squaredNorm() <= r * r)
      near.push_back(s);
  });
  std::sort(near.begin(), near.end());
  for (int s : near) {
    Vec3 d = m.seg[s][1] - m.seg[s][0];
    const double l = d.norm();
    if (!(l > 0)) continue;
    d /= l;
    if (sum.squaredNorm() > 0 && d.dot(sum) < 0) d = -d;
    sum += d;
  }
  const double l = sum.norm();
  return l > 0 ? Vec3(sum / l) : Vec3::Zero();
}

const QuadMesh& SurfaceProjector::reference() const { return impl_->reference; }
const Features& SurfaceProjector::features() const { return impl_->features; }
double SurfaceProjector::diagonal() const { return impl_->diagonal; }
const SurfaceProjector::VertexTarget& SurfaceProjector::vertex_target(int vertex) const {
  return impl_->vertex_target[vertex];
}
void SurfaceProjector::flip_target_orientation() {
  for (auto& t : impl_->tri) std::swap(t[1], t[2]);
  for (Vec3& n : impl_->tri_normal) n = -n;
}

}  // namespace hexflow

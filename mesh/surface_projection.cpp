#include "mesh/surface_projection.h"

#include <algorithm>
#include <Eigen/Geometry>
#include <array>
#include <limits>
#include <numeric>

#include "mesh/errors.h"

namespace hexflow {

namespace {

// Bounding-volume hierarchy over primitives given by their boxes (median split on the longest
// axis of the centroids' box, up to kLeaf primitives per leaf).
class Bvh {
 public:
  void build(const std::vector<Vec3>& lo, const std::vector<Vec3>& hi) {
    const int n = static_cast<int>(lo.size());
    prims_.resize(n);
    std::iota(prims_.begin(), prims_.end(), 0);
    centre_.resize(n);
    for (int i = 0; i < n; ++i) centre_[i] = 0.5 * (lo[i] + hi[i]);
    nodes_.clear();
    nodes_.reserve(n > 0 ? 2 * (n / kLeaf + 1) : 1);
    if (n > 0) build_node(lo, hi, 0, n);
    centre_.clear();
    centre_.shrink_to_fit();
  }

  bool empty() const { return nodes_.empty(); }

  // Visits primitives in an order that lets `visit(prim, best2)` shrink best2 (the squared
  // distance of the best candidate so far); skips every subtree farther than best2.
  template <class Visit>
  void nearest(const Vec3& x, double& best2, Visit&& visit) const {
    if (nodes_.empty()) return;
    std::array<std::pair<int, double>, 128> stack;
    int top = 0;
    stack[top++] = {0, box_dist2(nodes_[0], x)};
    while (top > 0) {
      const auto [ni, d2] = stack[--top];
      if (d2 >= best2) continue;
      const Node& nd = nodes_[ni];
      if (nd.count > 0) {
        for (int k = nd.start; k < nd.start + nd.count; ++k) visit(prims_[k], best2);
        continue;
      }
      const int a = ni + 1, b = nd.right;
      const double da = box_dist2(nodes_[a], x), db = box_dist2(nodes_[b], x);
      // Depth of a median-split tree is log2(n / kLeaf) + 1, so the stack cannot overflow.
      if (da <= db) {
        if (db < best2) stack[top++] = {b, db};
        if (da < best2) stack[top++] = {a, da};
      } else {
        if (da < best2) stack[top++] = {a, da};
        if (db < best2) stack[top++] = {b, db};
      }
    }
  }

 private:
  static constexpr int kLeaf = 4;
  struct Node {
    Vec3 lo, hi;
    int start = 0, count = 0;  // leaf: primitives prims_[start .. start+count)
    int right = -1;            // inner node: left child is the next node, right child here
  };

  static double box_dist2(const Node& n, const Vec3& x) {
    double s = 0;
    for (int k = 0; k < 3; ++k) {
      const double d = std::max({n.lo[k] - x[k], 0.0, x[k] - n.hi[k]});
      s += d * d;
    }
    return s;
  }

  int build_node(const std::vector<Vec3>& lo, const std::vector<Vec3>& hi, int b, int e) {
    const int id = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
    Vec3 blo = lo[prims_[b]], bhi = hi[prims_[b]];
    Vec3 clo = centre_[prims_[b]], chi = clo;
    for (int k = b + 1; k < e; ++k) {
      const int p = prims_[k];
      blo = blo.cwiseMin(lo[p]);
      bhi = bhi.cwiseMax(hi[p]);
      clo = clo.cwiseMin(centre_[p]);
      chi = chi.cwiseMax(centre_[p]);
    }
    nodes_[id].lo = blo;
    nodes_[id].hi = bhi;
    if (e - b <= kLeaf) {
      nodes_[id].start = b;
      nodes_[id].count = e - b;
      return id;
    }
    int axis = 0;
    const Vec3 ext = chi - clo;
    if (ext[1] > ext[axis]) axis = 1;
    if (ext[2] > ext[axis]) axis = 2;
    const int mid = (b + e) / 2;
    std::nth_element(prims_.begin() + b, prims_.begin() + mid, prims_.begin() + e,
                     [&](int p, int q) { return centre_[p][axis] < centre_[q][axis]; });
    build_node(lo, hi, b, mid);
    const int r = build_node(lo, hi, mid, e);
    nodes_[id].right = r;
    return id;
  }

  std::vector<Node> nodes_;
  std::vector<int> prims_;
  std::vector<Vec3> centre_;
};

// Closest point to x on triangle (a, b, c), by the Voronoi region of x (vertices, edges, face).
Vec3 closest_on_triangle(const Vec3& x, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ax = x - a;
  const double d1 = ab.dot(ax), d2 = ac.dot(ax);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bx = x - b;
  const double d3 = ab.dot(bx), d4 = ac.dot(bx);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double den = d1 - d3;
    return den > 0 ? Vec3(a + (d1 / den) * ab) : a;
  }
  const Vec3 cx = x - c;
  const double d5 = ab.dot(cx), d6 = ac.dot(cx);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double den = d2 - d6;
    return den > 0 ? Vec3(a + (d2 / den) * ac) : a;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double den = (d4 - d3) + (d5 - d6);
    return den > 0 ? Vec3(b + ((d4 - d3) / den) * (c - b)) : b;
  }
  const double sum = va + vb + vc;
  if (!(sum > 0)) {  // degenerate triangle: best of its three edges
    auto seg = [&](const Vec3& p, const Vec3& q) {
      const Vec3 d = q - p;
      const double l2 = d.squaredNorm();
      const double s = l2 > 0 ? std::clamp((x - p).dot(d) / l2, 0.0, 1.0) : 0.0;
      return Vec3(p + s * d);
    };
    Vec3 best = seg(a, b);
    for (const Vec3& cand : {seg(b, c), seg(c, a)})
      if ((cand - x).squaredNorm() < (best - x).squaredNorm()) best = cand;
    return best;
  }
  const double v = vb / sum, w = vc / sum;
  return a + v * ab + w * ac;
}

Vec3 closest_on_segment(const Vec3& x, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double l2 = d.squaredNorm();
  const double s = l2 > 0 ? std::clamp((x - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return a + s * d;
}

}  // namespace

struct SurfaceProjector::Impl {
  QuadMesh reference;
  Features features;
  std::vector<std::array<int, 3>> tri;  // vertex ids of the reference
  std::vector<Vec3> tri_normal;
  std::vector<std::array<Vec3, 2>> seg;
  std::vector<int> seg_curve;
  std::vector<Vec3> vertex_normal;
  Bvh tri_bvh, seg_bvh;
  double diagonal = 0;

  // Closest point among triangles accepted by `ok`; false when none is.
  template <class Ok>
  bool closest_tri(const Vec3& x, Ok&& ok, Vec3& out) const {
    double best2 = std::numeric_limits<double>::infinity();
    bool found = false;
    tri_bvh.nearest(x, best2, [&](int t, double& b2) {
      if (!ok(t)) return;
      const auto& P = reference.points();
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
  // A copy shares the cached topology; the fields are not needed.
  m.reference = reference;
  m.reference.point_fields().clear();
  m.reference.cell_fields().clear();
  m.features = features;
  const QuadTopology& t = m.reference.topology();
  if (features.vertex_kind.size() != reference.num_vertices() ||
      features.edge_is_feature.size() != t.edges.size())
    throw MeshError("SurfaceProjector: the features were detected on another surface (" +
                    std::to_string(features.vertex_kind.size()) + " vertices, " +
                    std::to_string(features.edge_is_feature.size()) + " edges; the surface has " +
                    std::to_string(reference.num_vertices()) + " and " +
                    std::to_string(t.edges.size()) + ")");
  const auto& P = m.reference.points();
  const int nq = static_cast<int>(m.reference.num_quads());
  m.tri.resize(2 * static_cast<std::size_t>(nq));
  m.tri_normal.resize(m.tri.size());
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
  std::vector<Vec3> lo(m.tri.size()), hi(m.tri.size());
  for (std::size_t i = 0; i < m.tri.size(); ++i) {
    const Vec3 &a = P[m.tri[i][0]], &b = P[m.tri[i][1]], &c = P[m.tri[i][2]];
    lo[i] = a.cwiseMin(b).cwiseMin(c);
    hi[i] = a.cwiseMax(b).cwiseMax(c);
    Vec3 n = (b - a).cross(c - a);
    const double l = n.norm();
    m.tri_normal[i] = l > 0 ? Vec3(n / l) : Vec3::Zero();
  }
  m.tri_bvh.build(lo, hi);
  lo.clear();
  hi.clear();
  for (std::size_t e = 0; e < t.edges.size(); ++e)
    if (features.edge_is_feature[e]) {
      const Vec3 &a = P[t.edges[e][0]], &b = P[t.edges[e][1]];
      m.seg.push_back({a, b});
      m.seg_curve.push_back(features.edge_curve[e]);
      lo.push_back(a.cwiseMin(b));
      hi.push_back(a.cwiseMax(b));
    }
  m.seg_bvh.build(lo, hi);
  m.vertex_normal = vertex_normals(m.reference);
  Vec3 blo, bhi;
  bounding_box(P, blo, bhi);
  m.diagonal = P.empty() ? 0 : (bhi - blo).norm();
}

SurfaceProjector::~SurfaceProjector() = default;
SurfaceProjector::SurfaceProjector(SurfaceProjector&&) noexcept = default;
SurfaceProjector& SurfaceProjector::operator=(SurfaceProjector&&) noexcept = default;

Vec3 SurfaceProjector::project(int vertex, const Vec3& x) const {
  const Impl& m = *impl_;
  switch (m.features.vertex_kind[vertex]) {
    case kCorner:
      return m.reference.point(vertex);
    case kCurve:
      return closest_point_on_curve(m.features.vertex_curve[vertex], x);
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

const QuadMesh& SurfaceProjector::reference() const { return impl_->reference; }
const Features& SurfaceProjector::features() const { return impl_->features; }
double SurfaceProjector::diagonal() const { return impl_->diagonal; }

}  // namespace hexflow

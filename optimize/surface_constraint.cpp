#include "optimize/surface_constraint.h"

#include "mesh/features.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace hexflow {
namespace {

// Closest point to p on the triangle (a, b, c), by the Voronoi regions of its vertices, edges
// and face (barycentric tests).
Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

Vec3 closest_on_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double l2 = d.squaredNorm();
  if (l2 <= 0) return a;
  const double t = std::clamp((p - a).dot(d) / l2, 0.0, 1.0);
  return a + t * d;
}

}  // namespace

SurfaceConstraint::SurfaceConstraint(const QuadMesh& surface, double feature_angle_deg,
                                     bool move_boundary_curve,
                                     const std::vector<Vec3>* quad_normals)
    : input_(surface) {
  const QuadTopology& topo = input_.topology();
  const std::size_t nv = input_.num_vertices();
  const auto& pts = input_.points();
  freedom_.assign(nv, VertexFreedom{});
  curve_nbrs_.assign(nv, {});
  quad_centre_.resize(input_.num_quads());
  for (std::size_t q = 0; q < input_.num_quads(); ++q) {
    const Quad& Q = input_.quad(static_cast<int>(q));
    quad_centre_[q] = 0.25 * (pts[Q[0]] + pts[Q[1]] + pts[Q[2]] + pts[Q[3]]);
  }
  if (!quad_normals) {
    // Features and projection of mesh/: kFree slides in the tangent plane, kCurve along its
    // curve, kCorner is fixed.
    FeatureOptions fo;
    fo.angle_deg = feature_angle_deg;
    fo.smoothing_passes = 0;   // the raw dihedral rule: every sharp edge of the input is kept
    fo.min_feature_edges = 1;
    Features features = detect_features(input_, fo);
    std::vector<std::vector<int>> nbrs(nv);
    for (std::size_t e = 0; e < topo.edges.size(); ++e)
      if (features.edge_is_feature[e]) {
        nbrs[topo.edges[e][0]].push_back(topo.edges[e][1]);
        nbrs[topo.edges[e][1]].push_back(topo.edges[e][0]);
      }
    const std::vector<Vec3> vn = vertex_normals(input_);
    for (std::size_t v = 0; v < nv; ++v) {
      VertexFreedom& f = freedom_[v];
      if (topo.vertex_quads.size(v) == 0) continue;
      if (features.vertex_kind[v] == kFree && vn[v].squaredNorm() > 0) {
        f.dofs = 2;
        f.a = vn[v].unitOrthogonal();
        f.b = vn[v].cross(f.a).normalized();
      } else if (features.vertex_kind[v] == kCurve && nbrs[v].size() == 2 &&
                 (pts[nbrs[v][1]] - pts[nbrs[v][0]]).squaredNorm() > 0) {
        f.dofs = 1;
        f.a = (pts[nbrs[v][1]] - pts[nbrs[v][0]]).normalized();
        ++num_curve_;
      } else {
        ++num_corner_;
      }
    }
    projector_ = std::make_unique<SurfaceProjector>(input_, features);
    return;
  }
  const double cos_limit = std::cos(feature_angle_deg * M_PI / 180.0);
  std::vector<int> feature_count(nv, 0);
  std::vector<char> open_curve(nv, 0);
  for (std::size_t e = 0; e < topo.edges.size(); ++e) {
    bool feature = false;
    bool open = false;
    if (topo.edge_quad_count[e] == 1) {
      feature = true;
      open = true;
    } else if (topo.edge_quad_count[e] == 2) {
      const int q0 = topo.edge_quads[e][0], q1 = topo.edge_quads[e][1];
      const Vec3 n0 = quad_normals ? (*quad_normals)[q0] : quad_normal(input_, q0);
      const Vec3 n1 = quad_normals ? (*quad_normals)[q1] : quad_normal(input_, q1);
      feature = n0.dot(n1) < cos_limit;
    } else {
      feature = true;  // non-manifold edge: keep it
    }
    if (!feature) continue;
    for (int s = 0; s < 2; ++s) {
      const int v = topo.edges[e][s], w = topo.edges[e][1 - s];
      ++feature_count[v];
      curve_nbrs_[v].push_back(w);
      if (open) open_curve[v] = 1;
    }
  }
  std::vector<Vec3> normals;
  if (quad_normals) {
    normals.assign(nv, Vec3::Zero());
    for (std::size_t q = 0; q < input_.num_quads(); ++q)
      for (int k = 0; k < 4; ++k) normals[input_.quad(static_cast<int>(q))[k]] += (*quad_normals)[q];
    for (Vec3& n : normals)
      if (n.squaredNorm() > 0) n.normalize();
  } else {
    normals = vertex_normals(input_);
  }
  // Planar input?
  if (nv > 0) {
    Vec3 lo, hi;
    bounding_box(pts, lo, hi);
    Vec3 c = Vec3::Zero();
    for (const Vec3& p : pts) c += p;
    c /= static_cast<double>(nv);
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const Vec3& p : pts) cov += (p - c) * (p - c).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    const Vec3 n = eig.eigenvectors().col(0).normalized();
    double dmax = 0;
    for (const Vec3& p : pts) dmax = std::max(dmax, std::abs(n.dot(p - c)));
    if (dmax <= 1e-9 * (hi - lo).norm()) {
      planar_ = true;
      plane_point_ = c;
      plane_normal_ = n;
      for (Vec3& vn : normals)
        if (vn.squaredNorm() > 0) vn = vn.dot(n) >= 0 ? n : Vec3(-n);
    }
  }
  for (std::size_t v = 0; v < nv; ++v) {
    VertexFreedom& f = freedom_[v];
    if (feature_count[v] == 0) {
      const Vec3 n = normals[v];
      if (n.squaredNorm() == 0) continue;
      Vec3 t = n.unitOrthogonal();
      f.dofs = 2;
      f.a = t;
      f.b = n.cross(t).normalized();
    } else if (feature_count[v] == 2 && (move_boundary_curve || !open_curve[v])) {
      const Vec3 d = pts[curve_nbrs_[v][1]] - pts[curve_nbrs_[v][0]];
      if (d.squaredNorm() == 0) continue;
      f.dofs = 1;
      f.a = d.normalized();
      ++num_curve_;
    } else {
      ++num_corner_;
    }
  }
}

Vec3 SurfaceConstraint::project(int v, const Vec3& x) const {
  const VertexFreedom& f = freedom_[v];
  const auto& pts = input_.points();
  if (f.dofs == 0) return pts[v];
  if (projector_) return projector_->project(v, x);
  if (f.dofs == 1) {
    Vec3 best = pts[v];
    double bd = std::numeric_limits<double>::infinity();
    for (int w : curve_nbrs_[v]) {
      const Vec3 c = closest_on_segment(x, pts[v], pts[w]);
      const double d = (c - x).squaredNorm();
      if (d < bd) bd = d, best = c;
    }
    return best;
  }
  if (planar_) return x - plane_normal_.dot(x - plane_point_) * plane_normal_;
  // Plane vertex: the quads of its two-ring on the input surface.
  const QuadTopology& topo = input_.topology();
  Vec3 best = pts[v];
  double bd = std::numeric_limits<double>::infinity();
  auto try_quad = [&](int q) {
    const Quad& Q = input_.quad(q);
    for (int k = 0; k < 4; ++k) {
      const Vec3 c = closest_on_triangle(x, pts[Q[k]], pts[Q[(k + 1) % 4]], quad_centre_[q]);
      const double d = (c - x).squaredNorm();
      if (d < bd) bd = d, best = c;
    }
  };
  for (int q : topo.vertex_quads.row(v)) try_quad(q);
  for (int w : topo.vertex_vertices.row(v))
    for (int q : topo.vertex_quads.row(w)) try_quad(q);
  return best;
}

double SurfaceConstraint::distance(int v, const Vec3& x) const {
  if (projector_) return projector_->distance(x);
  if (freedom_[v].dofs == 0) return (x - input_.point(v)).norm();
  return (project(v, x) - x).norm();
}

}  // namespace hexflow

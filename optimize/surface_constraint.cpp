#include "optimize/surface_constraint.h"

#include "optimize/optimize_mesh.h"

#include "mesh/closest_point_detail.h"
#include "mesh/features.h"
#include "optimize/optimize_patches.h"

#include <Eigen/Geometry>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace hexflow {
using detail::closest_on_segment;
using detail::closest_on_triangle;

SurfaceConstraint::SurfaceConstraint(const SurfaceDomain& domain) : domain_(&domain) {
  const QuadMesh& s = domain.surface();
  const Features& f = domain.features();
  const QuadTopology& topo = s.topology();
  const std::size_t nv = s.num_vertices();
  freedom_.assign(nv, VertexFreedom{});
  std::vector<std::vector<int>> nbrs(nv);
  for (std::size_t e = 0; e < topo.edges.size(); ++e)
    if (f.edge_is_feature[e]) {
      nbrs[topo.edges[e][0]].push_back(topo.edges[e][1]);
      nbrs[topo.edges[e][1]].push_back(topo.edges[e][0]);
    }
  const std::vector<Vec3> vn = vertex_normals(s);
  const auto& pts = s.points();
  for (std::size_t v = 0; v < nv; ++v) {
    VertexFreedom& fr = freedom_[v];
    if (topo.vertex_quads.size(v) == 0) continue;
    const Freedom kind = domain.freedom(domain.surface_to_mesh()[v]);
    if (kind == Freedom::face && vn[v].squaredNorm() > 0) {
      fr.dofs = 2;
      fr.a = vn[v].unitOrthogonal();
      fr.b = vn[v].cross(fr.a).normalized();
    } else if (kind == Freedom::curve && nbrs[v].size() == 2 &&
               (pts[nbrs[v][1]] - pts[nbrs[v][0]]).squaredNorm() > 0) {
      fr.dofs = 1;
      fr.a = (pts[nbrs[v][1]] - pts[nbrs[v][0]]).normalized();
      ++num_curve_;
    } else if (kind == Freedom::curve && nbrs[v].size() == 1 &&
               (pts[nbrs[v][0]] - pts[v]).squaredNorm() > 0) {
      // A mesh corner that sits on a target curve: it slides along the curve.
      fr.dofs = 1;
      fr.a = (pts[nbrs[v][0]] - pts[v]).normalized();
      ++num_curve_;
    } else {
      ++num_corner_;
    }
  }
}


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
    fo.feature_angle_deg = feature_angle_deg;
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
  if (domain_) {
    if (freedom_[v].dofs == 0) return domain_->project(domain_->surface_to_mesh()[v], domain_->surface().point(v));
    return domain_->projector().project(v, x);
  }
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

VertexFreedom SurfaceConstraint::freedom_at(int v, const Vec3& x) const {
  VertexFreedom f = freedom_[v];
  if (!domain_ || f.dofs == 0 || f.dofs == 3) return f;
  const SurfaceProjector& p = domain_->projector();
  const SurfaceProjector::VertexTarget& vt = p.vertex_target(v);
  if (f.dofs == 2 && vt.kind == kFree) {
    const Vec3 n = p.normal_at(v, x);
    if (n.squaredNorm() > 0) {
      f.a = n.unitOrthogonal();
      f.b = n.cross(f.a).normalized();
    }
  } else if (f.dofs == 1 && vt.kind == kCurve) {
    const Vec3 t = p.curve_tangent_at(vt.curve, x);
    if (t.squaredNorm() > 0) f.a = t;
  }
  return f;
}

double SurfaceConstraint::distance(int v, const Vec3& x) const {
  if (domain_) return domain_->distance(x);
  if (projector_) return projector_->distance(x);
  if (freedom_[v].dofs == 0) return (x - input_.point(v)).norm();
  return (project(v, x) - x).norm();
}

}  // namespace hexflow

namespace hexflow {

SurfaceDomainCounts surface_domain_counts(const SurfaceDomain& d) {
  SurfaceDomainCounts c;
  c.corners = d.count(Freedom::corner);
  c.curve_vertices = d.count(Freedom::curve);
  c.face_vertices = d.count(Freedom::face);
  c.pinned = d.count(Freedom::pinned);
  c.interior_vertices = d.count(Freedom::interior);
  c.reference_corners = d.reference_corners();
  c.reference_curves = d.reference_curves();
  c.target = d.has_target();
  c.feature_angle = d.feature_angle_deg();
  c.diagonal = d.diagonal();
  return c;
}

namespace {
// A boundary vertex of the view (a fixed one goes to its corner of a target surface, or stays).
bool on_surface(const ElementMeshView& view, std::size_t v) {
  return view.freedom->dofs(v) < 3 && (*view.surface_index)[v] >= 0;
}
}  // namespace

std::size_t settle_on_surface(const ElementMeshView& view, std::vector<Vec3>& points,
                              const Csr& vertex_elements, double tolerance, int sweeps) {
  if (!view.surface) return 0;
  const std::size_t nv = points.size();
  // Broken elements and worst scaled Jacobian around v.
  auto around = [&](int v, int& broken, double& sj) {
    broken = 0;
    sj = 1;
    for (int e : vertex_elements.row(v)) {
      const ElementJudgement j = judge_element(view, points, e);
      broken += j.broken;
      sj = std::min(sj, j.sj);
    }
  };
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    bool changed = false;
    for (std::size_t v = 0; v < nv; ++v) {
      if (!on_surface(view, v)) continue;
      const int s = (*view.surface_index)[v];
      const Vec3 old = points[v];
      const Vec3 on = view.surface->project(s, old);
      if (on == old || (on - old).norm() <= tolerance) continue;
      int b0, b1;
      double s0, s1;
      around(static_cast<int>(v), b0, s0);
      points[v] = on;
      around(static_cast<int>(v), b1, s1);
      if (b1 > b0 || s1 < std::min(s0, 0.1)) points[v] = old;
      else changed = true;
    }
    if (!changed) break;
  }
  std::size_t off = 0;
  for (std::size_t v = 0; v < nv; ++v)
    if (on_surface(view, v) &&
        view.surface->distance((*view.surface_index)[v], points[v]) > tolerance)
      ++off;
  return off;
}

std::size_t clamp_to_surface(const ElementMeshView& view, std::vector<Vec3>& points,
                             double tolerance) {
  if (!view.surface || !(tolerance > 0)) return 0;
  std::size_t moved = 0;
  for (std::size_t v = 0; v < points.size(); ++v) {
    if (!on_surface(view, v)) continue;
    const Vec3 on = view.surface->project((*view.surface_index)[v], points[v]);
    const double d = (points[v] - on).norm();
    if (!(d > tolerance)) continue;
    // The closest point of the surface is at most as far as `on`, so the vertex ends within
    // the tolerance whatever rounding does to the last digit.
    points[v] = on + (points[v] - on) * ((1 - 1e-9) * tolerance / d);
    ++moved;
  }
  return moved;
}

}  // namespace hexflow

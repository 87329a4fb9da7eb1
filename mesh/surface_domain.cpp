#include "mesh/surface_domain.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "mesh/closest_point_detail.h"
#include "mesh/errors.h"

namespace hexflow {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Edge {
  int a = 0, b = 0;     // a < b
  int count = 0;        // triangles at the edge
  double angle = 0;     // degrees between the normals of its two triangles (180 if not two)
};

// Chains of the edges in `on` (per edge flag): polylines between nodes, then closed loops.
// Node: a vertex with other than two such edges, or a turn of more than cos_corner.
struct Chains {
  std::vector<std::vector<int>> verts, edges;
  std::vector<char> node;  // per vertex
};
Chains make_chains(const std::vector<Vec3>& P, const std::vector<Edge>& E,
                   const std::vector<char>& on, double cos_corner) {
  const int nv = static_cast<int>(P.size());
  std::vector<std::vector<int>> ve(nv);
  for (int e = 0; e < static_cast<int>(E.size()); ++e)
    if (on[e]) {
      ve[E[e].a].push_back(e);
      ve[E[e].b].push_back(e);
    }
  auto other = [&](int e, int v) { return E[e].a == v ? E[e].b : E[e].a; };
  Chains c;
  c.node.assign(nv, 0);
  for (int v = 0; v < nv; ++v) {
    if (ve[v].empty()) continue;
    if (ve[v].size() != 2) {
      c.node[v] = 1;
      continue;
    }
    const Vec3 din = P[v] - P[other(ve[v][0], v)], dout = P[other(ve[v][1], v)] - P[v];
    const double l = din.norm() * dout.norm();
    c.node[v] = !(l > 0 && din.dot(dout) >= cos_corner * l);
  }
  std::vector<char> used(E.size(), 0);
  auto walk = [&](int v, int e) {
    std::vector<int> vs{v}, es;
    while (true) {
      used[e] = 1;
      es.push_back(e);
      v = other(e, v);
      vs.push_back(v);
      if (c.node[v]) break;
      const int next = ve[v][0] == e ? ve[v][1] : ve[v][0];
      if (used[next]) break;  // closed loop
      e = next;
    }
    c.verts.push_back(std::move(vs));
    c.edges.push_back(std::move(es));
  };
  for (int v = 0; v < nv; ++v)
    if (c.node[v])
      for (int e : ve[v])
        if (!used[e]) walk(v, e);
  for (int e = 0; e < static_cast<int>(E.size()); ++e)
    if (on[e] && !used[e]) walk(E[e].a, e);
  return c;
}

// Local sizes at each surface vertex: its longest and its shortest surface edge.
void local_sizes(const QuadMesh& s, std::vector<double>& longest, std::vector<double>& shortest) {
  const QuadTopology& t = s.topology();
  longest.assign(s.num_vertices(), 0);
  shortest.assign(s.num_vertices(), std::numeric_limits<double>::infinity());
  for (const auto& e : t.edges) {
    const double l = (s.point(e[0]) - s.point(e[1])).norm();
    for (int k = 0; k < 2; ++k) {
      longest[e[k]] = std::max(longest[e[k]], l);
      shortest[e[k]] = std::min(shortest[e[k]], l);
    }
  }
}

}  // namespace

TriangleFeatures detect_triangle_features(const TargetSurface& s,
                                          const TriangleFeatureOptions& o) {
  const std::vector<Vec3>& P = s.points;
  std::vector<Vec3> tn(s.triangles.size());
  for (std::size_t t = 0; t < tn.size(); ++t) {
    const auto& T = s.triangles[t];
    const Vec3 n = (P[T[1]] - P[T[0]]).cross(P[T[2]] - P[T[0]]);
    const double l = n.norm();
    tn[t] = l > 0 ? Vec3(n / l) : Vec3::Zero();
  }
  // Edges with their triangles, sorted by (a, b): deterministic.
  std::vector<std::array<int, 3>> half;
  half.reserve(3 * s.triangles.size());
  for (std::size_t t = 0; t < s.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = s.triangles[t][k], b = s.triangles[t][(k + 1) % 3];
      if (a != b) half.push_back({std::min(a, b), std::max(a, b), static_cast<int>(t)});
    }
  std::sort(half.begin(), half.end());
  std::vector<Edge> E;
  for (std::size_t i = 0; i < half.size();) {
    std::size_t j = i;
    while (j < half.size() && half[j][0] == half[i][0] && half[j][1] == half[i][1]) ++j;
    Edge e;
    e.a = half[i][0];
    e.b = half[i][1];
    e.count = static_cast<int>(j - i);
    e.angle = 180;
    if (e.count == 2) {
      const Vec3 &n0 = tn[half[i][2]], &n1 = tn[half[i + 1][2]];
      if (n0.squaredNorm() > 0 && n1.squaredNorm() > 0)
        e.angle = std::acos(std::clamp(n0.dot(n1), -1.0, 1.0)) * 180 / kPi;
    }
    E.push_back(e);
    i = j;
  }
  const double cos_corner = std::cos(o.corner_angle_deg * kPi / 180);
  std::vector<char> sharp(E.size(), 0);
  for (std::size_t e = 0; e < E.size(); ++e)
    sharp[e] = E[e].count != 2 || E[e].angle > o.feature_angle_deg;
  Vec3 lo, hi;
  bounding_box(P, lo, hi);
  const double min_len = P.empty() ? 0 : o.min_curve_fraction * (hi - lo).norm();
  // Pass 1: keep the chains that are long and consistently sharp.
  const Chains first = make_chains(P, E, sharp, cos_corner);
  std::vector<char> keep(E.size(), 0);
  for (std::size_t c = 0; c < first.edges.size(); ++c) {
    const auto& es = first.edges[c];
    double len = 0;
    bool open = false;
    std::vector<double> ang;
    for (int e : es) {
      len += (P[E[e].a] - P[E[e].b]).norm();
      open = open || E[e].count != 2;
      ang.push_back(E[e].angle);
    }
    std::nth_element(ang.begin(), ang.begin() + ang.size() / 2, ang.end());
    const bool sharp_enough = open || ang[ang.size() / 2] > o.feature_angle_deg + 5;
    const bool long_enough = len >= min_len || static_cast<int>(es.size()) >= o.min_curve_edges;
    if (sharp_enough && long_enough)
      for (int e : es) keep[e] = 1;
  }
  // Pass 2: the kept edges chained again.
  const Chains kept = make_chains(P, E, keep, cos_corner);
  TriangleFeatures f;
  f.curves = kept.verts;
  std::vector<int> degree(P.size(), 0);
  for (std::size_t e = 0; e < E.size(); ++e)
    if (keep[e]) ++degree[E[e].a], ++degree[E[e].b];
  for (std::size_t v = 0; v < P.size(); ++v)
    if (kept.node[v]) (degree[v] == 1 ? f.ends : f.corners).push_back(static_cast<int>(v));
  return f;
}

void SurfaceDomainOptions::validate() const {
  if (!(feature_angle_deg > 0 && feature_angle_deg <= 180))
    throw OptionsError("SurfaceDomainOptions", "feature_angle_deg",
                       "must be in (0, 180] degrees, got " + option_value_text(feature_angle_deg));
  if (!(corner_angle_deg > 0 && corner_angle_deg <= 180))
    throw OptionsError("SurfaceDomainOptions", "corner_angle_deg",
                       "must be in (0, 180] degrees, got " + option_value_text(corner_angle_deg));
  if (target && target->triangles.empty())
    throw OptionsError("SurfaceDomainOptions", "target", "has no triangles");
}

SurfaceDomain::SurfaceDomain(const HexMesh& mesh, const SurfaceDomainOptions& options) {
  options.validate();
  const std::size_t nv = mesh.num_vertices();
  if (!options.pinned.empty() && options.pinned.size() != nv)
    throw MeshError("surface domain: " + std::to_string(options.pinned.size()) +
                    " pinned flags for a mesh of " + std::to_string(nv) + " vertices");
  pinned_.assign(nv, 0);
  for (std::size_t v = 0; v < options.pinned.size(); ++v) pinned_[v] = options.pinned[v] != 0;
  feature_angle_deg_ = options.feature_angle_deg;
  corner_angle_deg_ = options.corner_angle_deg;
  has_target_ = options.target != nullptr;
  const HexTopology& topo = mesh.topology();
  surface_to_mesh_ = topo.surface_to_mesh;
  mesh_to_surface_ = topo.mesh_to_surface;
  surface_ = mesh.boundary_surface();
  surface_.point_fields().clear();
  surface_.cell_fields().clear();
  surface_.topology();
  FeatureOptions fo;
  fo.feature_angle_deg = options.feature_angle_deg;
  fo.corner_angle_deg = options.corner_angle_deg;
  // With a target as without one, the boundary's creases are those of detect_features (its
  // noise filter included), kept below only where they match the target's features: the
  // plain dihedral rule took the folds of a tangled boundary for creases (the bunny's 47
  // corners became 159, each fixed, and 14 elements stayed inverted instead of 2).
  features_ = detect_features(surface_, fo);
  const int ns = static_cast<int>(surface_.num_vertices());
  // The end of a curve that fades out (a corner of detect_features with one feature edge, not
  // a non-manifold vertex) slides along its curve in the optimiser instead of being fixed
  // (docs/METHOD.md §10): no other curve pins it there, and on an organic or tangled boundary
  // most "corners" are such ends (HexOpt's bunny: 30 of 47), each one holding its elements.
  // With a target, the target decides: such an end that lies at a corner of the target (where
  // the noise filter dropped one of the mesh's creases) is matched to it and fixed there.
  std::vector<int> end_curve(ns, -1);
  {
    const QuadTopology& st = surface_.topology();
    std::vector<int> count(ns, 0), last(ns, -1);
    for (std::size_t e = 0; e < st.edges.size(); ++e)
      if (features_.edge_is_feature[e] && features_.edge_curve[e] >= 0)
        for (int k = 0; k < 2; ++k) ++count[st.edges[e][k]], last[st.edges[e][k]] = static_cast<int>(e);
    std::vector<char> nonmanifold(ns, 0);
    for (int v : st.nonmanifold_vertices) nonmanifold[v] = 1;
    for (int i = 0; i < ns; ++i)
      if (features_.vertex_kind[i] == kCorner && count[i] == 1 && !nonmanifold[i])
        end_curve[i] = features_.edge_curve[last[i]];
  }

  if (!options.target) {
    // The boundary is its own reference; a pinned vertex is a corner of the projector.
    Features pf = features_;
    for (int i = 0; i < ns; ++i)
      if (end_curve[i] >= 0) pf.vertex_kind[i] = kCurve, pf.vertex_curve[i] = end_curve[i];
    for (int i = 0; i < ns; ++i)
      if (pinned_[surface_to_mesh_[i]]) pf.vertex_kind[i] = kCorner;
    projector_ = std::make_unique<SurfaceProjector>(surface_, pf);
    reference_corners_ = features_.count(kCorner);
    reference_curves_ = static_cast<std::size_t>(features_.num_curves);
  } else {
    const TargetSurface& target = *options.target;
    TriangleFeatureOptions to;
    to.feature_angle_deg = options.feature_angle_deg;
    to.corner_angle_deg = options.corner_angle_deg;
    const TriangleFeatures tf = detect_triangle_features(target, to);
    TargetSurface ref = target;
    ref.curves = tf.curves;
    reference_corners_ = tf.corners.size();
    reference_curves_ = tf.curves.size();
    std::vector<double> r, r_short;
    local_sizes(surface_, r, r_short);
    // Nearest target curve of a point (segments in a hierarchy).
    std::vector<std::array<Vec3, 2>> seg;
    std::vector<int> seg_curve;
    for (std::size_t c = 0; c < ref.curves.size(); ++c)
      for (std::size_t k = 1; k < ref.curves[c].size(); ++k) {
        seg.push_back({ref.points[ref.curves[c][k - 1]], ref.points[ref.curves[c][k]]});
        seg_curve.push_back(static_cast<int>(c));
      }
    std::vector<Vec3> lo(seg.size()), hi(seg.size());
    for (std::size_t i = 0; i < seg.size(); ++i) {
      lo[i] = seg[i][0].cwiseMin(seg[i][1]);
      hi[i] = seg[i][0].cwiseMax(seg[i][1]);
    }
    detail::Bvh seg_bvh;
    seg_bvh.build(lo, hi);
    auto nearest_curve = [&](const Vec3& x, double radius) {
      double best2 = radius * radius;
      int best = -1;
      seg_bvh.nearest(x, best2, [&](int s, double& b2) {
        const double d2 = (detail::closest_on_segment(x, seg[s][0], seg[s][1]) - x).squaredNorm();
        if (d2 < b2 || (d2 == b2 && best >= 0 && seg_curve[s] < best)) {
          b2 = d2;
          best = seg_curve[s];
        }
      });
      return best;
    };
    std::vector<SurfaceProjector::VertexTarget> vt(ns);
    // Corners: each target corner takes the nearest mesh corner within its local size.
    std::vector<int> corner_of(ns, -1);
    std::vector<std::pair<double, std::pair<int, int>>> pairs;  // (distance, (vertex, corner))
    for (int i = 0; i < ns; ++i) {
      if (features_.vertex_kind[i] != kCorner) continue;
      for (std::size_t c = 0; c < tf.corners.size(); ++c) {
        const double d = (ref.points[tf.corners[c]] - surface_.point(i)).norm();
        if (d <= r[i]) pairs.push_back({d, {i, static_cast<int>(c)}});
      }
    }
    std::sort(pairs.begin(), pairs.end());
    std::vector<char> corner_taken(tf.corners.size(), 0);
    for (const auto& [d, vc] : pairs) {
      if (corner_of[vc.first] >= 0 || corner_taken[vc.second]) continue;
      corner_of[vc.first] = vc.second;
      corner_taken[vc.second] = 1;
    }
    // Curves: a mesh curve whose vertices mostly lie near target curves is a feature of the
    // target; each of its vertices goes onto its nearest target curve (a mesh curve may run
    // across several target curves where the target splits it at a corner). Near: within a
    // tenth of the vertex's shortest edge (the boundary lies on the target; within its longest
    // edge, vertices half-way up a wall one element high, 0.5 from its edges, were put onto
    // them).
    std::vector<int> near_curve(ns, -1), curve_size(features_.num_curves, 0),
        curve_near(features_.num_curves, 0);
    for (int i = 0; i < ns; ++i) {
      const int c = features_.vertex_curve[i];
      if (features_.vertex_kind[i] != kCurve || c < 0) continue;
      ++curve_size[c];
      near_curve[i] = nearest_curve(surface_.point(i), 0.1 * r_short[i]);
      curve_near[c] += near_curve[i] >= 0;
    }
    // ... or a vertex whose neighbour along its mesh curve lies near the same target curve (a
    // mesh curve may run on past where the target's ends: on HexOpt's mount2 a curve along a
    // 45-degree chamfer went on along creases the target does not have, lost its majority, and
    // its vertices became face vertices, which could not leave the chamfer's edge).
    const QuadTopology& st = surface_.topology();
    std::vector<std::vector<int>> curve_nbrs(ns);
    for (std::size_t e = 0; e < st.edges.size(); ++e)
      if (features_.edge_curve[e] >= 0) {
        curve_nbrs[st.edges[e][0]].push_back(st.edges[e][1]);
        curve_nbrs[st.edges[e][1]].push_back(st.edges[e][0]);
      }
    auto neighbour_near = [&](int i) {
      for (int j : curve_nbrs[i])
        if (near_curve[j] == near_curve[i]) return true;
      return false;
    };
    for (int i = 0; i < ns; ++i) {
      auto& t = vt[i];
      t.position = surface_.point(i);
      if (corner_of[i] >= 0) {
        t.kind = kCorner;
        t.position = ref.points[tf.corners[corner_of[i]]];
      } else if (near_curve[i] >= 0 &&
                 (2 * curve_near[features_.vertex_curve[i]] >= curve_size[features_.vertex_curve[i]] ||
                  neighbour_near(i))) {
        t.kind = kCurve;
        t.curve = near_curve[i];
      } else if (features_.vertex_kind[i] == kCorner) {
        const int tc = nearest_curve(surface_.point(i), 0.1 * r_short[i]);
        t.kind = tc >= 0 ? kCurve : kFree;
        t.curve = tc;
      }
      if (pinned_[surface_to_mesh_[i]]) {
        t.kind = kCorner;
        t.curve = -1;
        t.position = surface_.point(i);
      }
    }
    projector_ = std::make_unique<SurfaceProjector>(surface_, features_, ref, std::move(vt));
    // Orientation of the target: a face vertex projects onto the triangles facing its outward
    // normal; when most face vertices find their closest point only on triangles facing away,
    // the target is oriented the other way round.
    long same = 0, other = 0;
    for (int i = 0; i < ns; ++i) {
      if (projector_->vertex_target(i).kind != kFree) continue;
      const Vec3& x = surface_.point(i);
      const double d_side = (projector_->project(i, x) - x).norm();
      const double d_all = projector_->distance(x);
      if (d_side <= d_all + 1e-12 * (r[i] + d_all)) ++same;
      else ++other;
    }
    if (other > same) projector_->flip_target_orientation();
  }
  freedom_.assign(nv, Freedom::interior);
  for (int i = 0; i < ns; ++i) {
    const signed char k = projector_->vertex_target(i).kind;
    freedom_[surface_to_mesh_[i]] =
        k == kCorner ? Freedom::corner : (k == kCurve ? Freedom::curve : Freedom::face);
  }
  pinned_position_.assign(nv, Vec3::Zero());
  for (std::size_t v = 0; v < nv; ++v)
    if (pinned_[v]) {
      freedom_[v] = Freedom::pinned;
      pinned_position_[v] = mesh.point(static_cast<int>(v));
    }
  for (Freedom f : freedom_) ++counts_[static_cast<int>(f)];
}

Vec3 SurfaceDomain::project(int v, const Vec3& x) const {
  switch (freedom_[v]) {
    case Freedom::interior:
      return x;
    case Freedom::pinned:
      return pinned_position_[v];
    default:
      return projector_->project(mesh_to_surface_[v], x);
  }
}

std::vector<char> pinned_from_field(const HexMesh& mesh, const std::string& field) {
  const auto it = mesh.point_fields().find(field);
  if (it == mesh.point_fields().end()) return {};
  std::vector<char> p(mesh.num_vertices(), 0);
  for (std::size_t v = 0; v < p.size() && v < it->second.size(); ++v) p[v] = it->second[v] != 0;
  return p;
}

}  // namespace hexflow

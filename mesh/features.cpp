#include "mesh/features.h"

#include <algorithm>
#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "mesh/errors.h"

namespace hexflow {

void FeatureOptions::validate() const {
  if (!(feature_angle_deg > 0 && feature_angle_deg <= 180))
    throw OptionsError("feature angle must be in (0, 180] degrees, got " +
                       std::to_string(feature_angle_deg));
  if (!(corner_angle_deg > 0 && corner_angle_deg <= 180))
    throw OptionsError("feature corner angle must be in (0, 180] degrees, got " +
                       std::to_string(corner_angle_deg));
  if (smoothing_passes < 0 || smoothing_passes > 100)
    throw OptionsError("feature smoothing passes must be in [0, 100], got " +
                       std::to_string(smoothing_passes));
  if (!(smoothing_angle_deg > 0 && smoothing_angle_deg <= 180))
    throw OptionsError("feature smoothing angle must be in (0, 180] degrees, got " +
                       std::to_string(smoothing_angle_deg));
  if (min_feature_edges < 1)
    throw OptionsError("feature min edges must be >= 1, got " + std::to_string(min_feature_edges));
  if (corner_window < 1)
    throw OptionsError("feature corner window must be >= 1, got " + std::to_string(corner_window));
}

std::size_t Features::num_feature_edges() const {
  return static_cast<std::size_t>(std::count(edge_is_feature.begin(), edge_is_feature.end(), 1));
}

std::size_t Features::count(VertexKind kind) const {
  return static_cast<std::size_t>(std::count(vertex_kind.begin(), vertex_kind.end(), kind));
}

std::vector<Vec3> filtered_quad_normals(const QuadMesh& mesh, const FeatureOptions& options) {
  options.validate();
  const int nq = static_cast<int>(mesh.num_quads());
  std::vector<Vec3> n(nq), next(nq);
  std::vector<double> area(nq);
  for (int q = 0; q < nq; ++q) {
    const Quad& Q = mesh.quad(q);
    const Vec3 a = 0.5 * (mesh.point(Q[2]) - mesh.point(Q[0])).cross(mesh.point(Q[3]) - mesh.point(Q[1]));
    area[q] = a.norm();
    n[q] = area[q] > 0 ? Vec3(a / area[q]) : Vec3::Zero();
  }
  const QuadTopology& t = mesh.topology();
  const double pi = std::acos(-1.0);
  const double s = 2 * std::sin(options.smoothing_angle_deg * pi / 360.0);
  const double inv2s2 = 1.0 / (2 * s * s);
  // Quads sharing a vertex with q (q included), each once.
  Csr ring;
  ring.offsets.assign(nq + 1, 0);
  {
    std::vector<int> mark(nq, -1), list;
    for (int q = 0; q < nq; ++q) {
      for (int k = 0; k < 4; ++k)
        for (int p : t.vertex_quads.row(mesh.quad(q)[k]))
          if (mark[p] != q) {
            mark[p] = q;
            list.push_back(p);
          }
      ring.offsets[q + 1] = static_cast<int>(list.size());
    }
    ring.indices = std::move(list);
  }
  // A quad folded over inside a smooth part of the surface (a pleat of a tangled surface)
  // counts with its normal turned back, so that the fold is not taken for a sharp edge
  // (docs/METHOD.md §5): the quads around it agree on a direction (the sum of their area
  // vectors is at least half the sum of their areas) and its normal is more than 120 degrees
  // from that direction. Where the quads around disagree (a thin plate's rim, a sharp edge),
  // nothing is turned.
  {
    std::vector<char> flip(nq, 0);
    for (int q = 0; q < nq; ++q) {
      Vec3 around = Vec3::Zero();
      double total = 0;
      for (int p : ring.row(q))
        if (p != q) {
          around += area[p] * n[p];
          total += area[p];
        }
      const double l = around.norm();
      flip[q] = l > 0 && l >= 0.5 * total && n[q].dot(around) < -0.5 * l;
    }
    for (int q = 0; q < nq; ++q)
      if (flip[q]) n[q] = -n[q];
  }
  if (options.smoothing_passes == 0) return n;
  for (int pass = 0; pass < options.smoothing_passes; ++pass) {
#pragma omp parallel for schedule(static) if (nq > 4096)
    for (int q = 0; q < nq; ++q) {
      if (n[q].squaredNorm() == 0) {
        next[q] = n[q];
        continue;
      }
      Vec3 sum = Vec3::Zero();
      for (int p : ring.row(q)) {
        if (n[p].squaredNorm() == 0) continue;
        sum += area[p] * std::exp(-(n[p] - n[q]).squaredNorm() * inv2s2) * n[p];
      }
      const double l = sum.norm();
      next[q] = l > 0 ? Vec3(sum / l) : n[q];
    }
    n.swap(next);
  }
  return n;
}

Features detect_features(const QuadMesh& mesh, const FeatureOptions& options) {
  options.validate();
  const double pi = std::acos(-1.0);
  const double cos_feature = std::cos(options.feature_angle_deg * pi / 180.0);
  const double cos_corner = std::cos(options.corner_angle_deg * pi / 180.0);
  const QuadTopology& t = mesh.topology();
  const int ne = static_cast<int>(t.edges.size());
  const int nv = static_cast<int>(mesh.num_vertices());
  Features f;
  f.edge_is_feature.assign(ne, 0);
  f.edge_curve.assign(ne, -1);
  f.vertex_kind.assign(nv, kFree);
  f.vertex_curve.assign(nv, -1);

  FeatureOptions raw_options = options;
  raw_options.smoothing_passes = 0;
  const std::vector<Vec3> raw = filtered_quad_normals(mesh, raw_options);
  const std::vector<Vec3> filtered =
      options.smoothing_passes > 0 ? filtered_quad_normals(mesh, options) : raw;
  const double cos_filtered = options.smoothing_passes > 0
                                  ? std::cos(0.5 * options.feature_angle_deg * pi / 180.0)
                                  : cos_feature;
  std::vector<char> sharp(ne, 0);  // judged by angle (not boundary / non-manifold)
  for (int e = 0; e < ne; ++e) {
    if (t.edge_quad_count[e] != 2) {
      f.edge_is_feature[e] = 1;
      continue;
    }
    const int qa = t.edge_quads[e][0], qb = t.edge_quads[e][1];
    // A degenerate quad (zero normal) makes its edges features: nothing is known of its shape.
    if (raw[qa].squaredNorm() == 0 || raw[qb].squaredNorm() == 0) {
      sharp[e] = 1;
      continue;
    }
    sharp[e] = raw[qa].dot(raw[qb]) < cos_feature && filtered[qa].dot(filtered[qb]) < cos_filtered;
  }

  // Small connected sets of sharp edges are noise (union-find over their vertices).
  if (options.min_feature_edges > 1) {
    std::vector<int> parent(nv);
    for (int v = 0; v < nv; ++v) parent[v] = v;
    auto find = [&](int v) {
      while (parent[v] != v) v = parent[v] = parent[parent[v]];
      return v;
    };
    for (int e = 0; e < ne; ++e)
      if (sharp[e]) {
        const int a = find(t.edges[e][0]), b = find(t.edges[e][1]);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
    std::vector<int> size(nv, 0);
    for (int e = 0; e < ne; ++e)
      if (sharp[e]) ++size[find(t.edges[e][0])];
    for (int e = 0; e < ne; ++e)
      if (sharp[e] && size[find(t.edges[e][0])] < options.min_feature_edges) sharp[e] = 0;
  }
  for (int e = 0; e < ne; ++e)
    if (sharp[e]) f.edge_is_feature[e] = 1;

  // Feature edges around each vertex.
  std::vector<std::vector<int>> vfe(nv);
  for (int e = 0; e < ne; ++e)
    if (f.edge_is_feature[e]) {
      vfe[t.edges[e][0]].push_back(e);
      vfe[t.edges[e][1]].push_back(e);
    }
  auto other = [&](int e, int v) { return t.edges[e][0] == v ? t.edges[e][1] : t.edges[e][0]; };
  // The curve vertices up to `window` edges from v through edge e (stops early after a vertex
  // that does not have exactly two feature edges, or back at v on a short closed loop).
  auto walk = [&](int v, int e, std::vector<int>& out) {
    out.clear();
    int u = other(e, v);
    out.push_back(u);
    for (int k = 1; k < options.corner_window && vfe[u].size() == 2; ++k) {
      const int next = vfe[u][0] == e ? vfe[u][1] : vfe[u][0];
      const int w = other(next, u);
      if (w == v) break;
      e = next;
      u = w;
      out.push_back(u);
    }
  };
  // Turn of the curve at each two-edge vertex (cosine of the angle between the chords).
  // turn: over the window; turn1: between the vertex's own two feature edges.
  std::vector<double> turn(nv, 1.0), turn1(nv, 1.0);
  std::vector<int> back, ahead;
  auto cos_between = [&](int a, int v, int b) {
    const Vec3 din = mesh.point(v) - mesh.point(a);
    const Vec3 dout = mesh.point(b) - mesh.point(v);
    const double l = din.norm() * dout.norm();
    return l > 0 ? din.dot(dout) / l : -1.0;
  };
  for (int v = 0; v < nv; ++v) {
    if (vfe[v].size() != 2) continue;
    walk(v, vfe[v][0], back);
    walk(v, vfe[v][1], ahead);
    turn[v] = cos_between(back.back(), v, ahead.back());
    turn1[v] = cos_between(back.front(), v, ahead.front());
  }
  for (int v = 0; v < nv; ++v) {
    const std::size_t k = vfe[v].size();
    if (k == 0) continue;
    if (k != 2) {
      f.vertex_kind[v] = kCorner;
      continue;
    }
    f.vertex_kind[v] = kCurve;
    // A corner turns sharply both over the window (so a noisy zigzag is not a corner) and at the
    // vertex itself (so the wide chords next to a corner, which span it, do not make more
    // corners). Of two such neighbours (a corner rounded over two vertices) the sharper is kept
    // (ties: the smaller id); two corners further apart (a short step of a CAD part) both stay.
    if (turn[v] >= cos_corner || turn1[v] >= cos_corner) continue;
    bool sharpest = true;
    for (int e : vfe[v]) {
      const int u = other(e, v);
      if (vfe[u].size() == 2 && turn[u] < cos_corner && turn1[u] < cos_corner &&
          (turn1[u] < turn1[v] || (turn1[u] == turn1[v] && u < v)))
        sharpest = false;
    }
    if (sharpest) f.vertex_kind[v] = kCorner;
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
        v = other(next, v);
        e = next;
      }
    }
    ++curve;
  }
  f.num_curves = curve;
  return f;
}

std::vector<std::vector<int>> feature_polylines(const QuadMesh& mesh, const Features& f) {
  const QuadTopology& t = mesh.topology();
  const int ne = static_cast<int>(t.edges.size());
  std::vector<std::vector<int>> edges_of(f.num_curves), out(f.num_curves);
  for (int e = 0; e < ne; ++e)
    if (f.edge_curve[e] >= 0) edges_of[f.edge_curve[e]].push_back(e);
  for (int c = 0; c < f.num_curves; ++c) {
    const std::vector<int>& es = edges_of[c];
    if (es.empty()) continue;
    // Edges of the curve at each of its vertices (one or two).
    std::vector<std::pair<int, int>> at;  // (vertex, edge), sorted by vertex
    for (int e : es) at.push_back({t.edges[e][0], e}), at.push_back({t.edges[e][1], e});
    std::sort(at.begin(), at.end());
    auto edges_at = [&](int v, int* list) {
      auto it = std::lower_bound(at.begin(), at.end(), std::make_pair(v, -1));
      int n = 0;
      for (; it != at.end() && it->first == v; ++it) list[n < 2 ? n : 1] = it->second, ++n;
      return n;
    };
    // Start at an end (a vertex with one curve edge), else anywhere on the loop.
    int start = t.edges[es[0]][0], first_edge = es[0];
    for (const auto& p : at) {
      int l[2];
      if (edges_at(p.first, l) == 1) {
        start = p.first;
        first_edge = l[0];
        break;
      }
    }
    std::vector<int>& line = out[c];
    line.push_back(start);
    int v = start, e = first_edge;
    for (std::size_t k = 0; k < es.size(); ++k) {
      v = t.edges[e][0] == v ? t.edges[e][1] : t.edges[e][0];
      line.push_back(v);
      int l[2] = {-1, -1};
      if (edges_at(v, l) < 2) break;
      e = l[0] == e ? l[1] : l[0];
    }
  }
  return out;
}

}  // namespace hexflow

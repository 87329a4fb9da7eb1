// Closest-point primitives of the surface projector and the surface domain (docs/METHOD.md §10):
// a bounding-volume hierarchy over boxes and the closest point on a triangle or a segment.
// Internal to mesh/ (not installed).
#pragma once
#include <algorithm>
#include <array>
#include <numeric>
#include <utility>
#include <vector>

#include "mesh/types.h"

namespace hexflow::detail {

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
inline Vec3 closest_on_triangle(const Vec3& x, const Vec3& a, const Vec3& b, const Vec3& c) {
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

inline Vec3 closest_on_segment(const Vec3& x, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double l2 = d.squaredNorm();
  const double s = l2 > 0 ? std::clamp((x - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return a + s * d;
}


}  // namespace hexflow::detail

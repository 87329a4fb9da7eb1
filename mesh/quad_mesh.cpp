#include "mesh/quad_mesh.h"

#include <Eigen/Dense>  // determinant(), cross()
#include <algorithm>
#include <limits>

#include "mesh/errors.h"

namespace hexflow {

QuadTopology build_quad_topology(std::size_t nv, const std::vector<Quad>& quads) {
  QuadTopology t;
  const int nq = static_cast<int>(quads.size());
  for (int q = 0; q < nq; ++q)
    for (int v : quads[q])
      if (v < 0 || static_cast<std::size_t>(v) >= nv)
        throw MeshError("quad " + std::to_string(q) + ": vertex index " + std::to_string(v) +
                        " out of range (" + std::to_string(nv) + " vertices)");

  t.vertex_quads = build_csr(nv, [&](auto&& put) {
    for (int q = 0; q < nq; ++q)
      for (int k = 0; k < 4; ++k) put(quads[q][k], q);
  });

  // Edges: for each vertex, the neighbours with a larger id found in its quads.
  t.quad_edges.assign(nq, {-1, -1, -1, -1});
  std::vector<int> lo_offsets(nv + 1, 0);
  {
    // Half-edges grouped by their smaller vertex.
    struct Half {
      int other, quad, side;
      bool forward;  // traversed lo -> hi by the quad
    };
    Csr by_lo = build_csr(nv, [&](auto&& put) {
      for (int q = 0; q < nq; ++q)
        for (int k = 0; k < 4; ++k) {
          int a = quads[q][k], b = quads[q][(k + 1) % 4];
          put(std::min(a, b), q * 4 + k);
        }
    });
    std::vector<std::pair<int, int>> local;  // (other vertex, half id)
    for (std::size_t v = 0; v < nv; ++v) {
      local.clear();
      for (int h : by_lo.row(v)) {
        const int q = h / 4, k = h % 4;
        int a = quads[q][k], b = quads[q][(k + 1) % 4];
        local.emplace_back(a == static_cast<int>(v) ? b : a, h);
      }
      std::sort(local.begin(), local.end());
      for (std::size_t i = 0; i < local.size();) {
        std::size_t j = i;
        while (j < local.size() && local[j].first == local[i].first) ++j;
        const int e = static_cast<int>(t.edges.size());
        t.edges.push_back({static_cast<int>(v), local[i].first});
        std::array<int, 2> eq{-1, -1};
        int count = 0, forward = 0;
        for (std::size_t k = i; k < j; ++k) {
          const int h = local[k].second, q = h / 4, s = h % 4;
          t.quad_edges[q][s] = e;
          if (count < 2) eq[count] = q;
          ++count;
          if (quads[q][s] == static_cast<int>(v)) ++forward;
        }
        t.edge_quads.push_back(eq);
        t.edge_quad_count.push_back(count);
        if (count == 1) t.boundary_edges.push_back(e);
        if (count > 2) t.nonmanifold_edges.push_back(e);
        if (count == 2 && forward != 1) t.misoriented_edges.push_back(e);
        i = j;
      }
    }
  }
  (void)lo_offsets;

  t.vertex_vertices = build_csr(nv, [&](auto&& put) {
    for (const auto& e : t.edges) {
      put(e[0], e[1]);
      put(e[1], e[0]);
    }
  });
  for (std::size_t v = 0; v < nv; ++v)
    std::sort(t.vertex_vertices.indices.begin() + t.vertex_vertices.offsets[v],
              t.vertex_vertices.indices.begin() + t.vertex_vertices.offsets[v + 1]);

  t.is_boundary_vertex.assign(nv, 0);
  for (int e : t.boundary_edges) {
    t.is_boundary_vertex[t.edges[e][0]] = 1;
    t.is_boundary_vertex[t.edges[e][1]] = 1;
  }
  for (int e : t.nonmanifold_edges) {
    t.is_boundary_vertex[t.edges[e][0]] = 1;
    t.is_boundary_vertex[t.edges[e][1]] = 1;
  }

  // Ordered rings: each quad around v gives (next, prev) of v; chain prev -> next.
  t.ordered_ring.offsets.assign(nv + 1, 0);
  std::vector<std::vector<int>> rings(nv);
  std::vector<std::pair<int, int>> fan;  // (next, prev) per quad
  for (std::size_t v = 0; v < nv; ++v) {
    fan.clear();
    for (int q : t.vertex_quads.row(v)) {
      const Quad& Q = quads[q];
      int k = 0;
      while (Q[k] != static_cast<int>(v)) ++k;
      fan.emplace_back(Q[(k + 1) % 4], Q[(k + 3) % 4]);
    }
    if (fan.empty()) continue;
    // Start at a quad whose 'prev' neighbour is not some other quad's 'next' (boundary start).
    std::size_t start = 0;
    for (std::size_t i = 0; i < fan.size(); ++i) {
      bool found = false;
      for (std::size_t j = 0; j < fan.size() && !found; ++j) found = fan[j].first == fan[i].second;
      if (!found) {
        start = i;
        break;
      }
    }
    std::vector<char> used(fan.size(), 0);
    std::vector<int>& ring = rings[v];
    std::size_t cur = start;
    ring.push_back(fan[cur].second);
    std::size_t visited = 0;
    while (true) {
      used[cur] = 1;
      ++visited;
      ring.push_back(fan[cur].first);
      int want = fan[cur].first;
      std::size_t nxt = fan.size();
      for (std::size_t j = 0; j < fan.size(); ++j)
        if (!used[j] && fan[j].second == want) {
          nxt = j;
          break;
        }
      if (nxt == fan.size()) break;
      cur = nxt;
    }
    bool closed_fan = ring.size() > 2 && ring.front() == ring.back();
    if (closed_fan) ring.pop_back();
    // The chain above runs clockwise seen from outside (from each quad's 'prev' to its 'next');
    // reverse it to the documented counter-clockwise order. An open ring then starts at the
    // boundary edge that its first quad traverses away from v.
    std::reverse(ring.begin(), ring.end());
    if (visited != fan.size()) {
      t.nonmanifold_vertices.push_back(static_cast<int>(v));
      ring.clear();
    }
  }
  for (std::size_t v = 0; v < nv; ++v)
    t.ordered_ring.offsets[v + 1] = t.ordered_ring.offsets[v] + static_cast<int>(rings[v].size());
  t.ordered_ring.indices.reserve(t.ordered_ring.offsets[nv]);
  for (auto& r : rings) t.ordered_ring.indices.insert(t.ordered_ring.indices.end(), r.begin(), r.end());

  // Boundary loops: follow boundary half-edges (in quad direction) from vertex to vertex.
  if (!t.boundary_edges.empty()) {
    std::vector<int> next_of(nv, -1);
    for (int e : t.boundary_edges) {
      const int q = t.edge_quads[e][0];
      for (int k = 0; k < 4; ++k)
        if (t.quad_edges[q][k] == e) next_of[quads[q][k]] = quads[q][(k + 1) % 4];
    }
    std::vector<char> done(nv, 0);
    for (int e : t.boundary_edges) {
      int s = -1;
      const int q = t.edge_quads[e][0];
      for (int k = 0; k < 4; ++k)
        if (t.quad_edges[q][k] == e) s = quads[q][k];
      if (done[s]) continue;
      std::vector<int> loop;
      int v = s;
      while (v >= 0 && !done[v]) {
        done[v] = 1;
        loop.push_back(v);
        v = next_of[v];
      }
      t.boundary_loops.push_back(std::move(loop));
    }
  }
  return t;
}

const QuadTopology& QuadMesh::topology() const {
  if (!topology_)
    topology_ = std::make_shared<const QuadTopology>(build_quad_topology(points_.size(), quads_));
  return *topology_;
}

std::vector<Vec3> vertex_normals(const QuadMesh& mesh) {
  std::vector<Vec3> n(mesh.num_vertices(), Vec3::Zero());
  const auto& P = mesh.points();
  for (const Quad& q : mesh.quads())
    for (int k = 0; k < 4; ++k) {
      const Vec3& p = P[q[k]];
      n[q[k]] += (P[q[(k + 1) % 4]] - p).cross(P[q[(k + 3) % 4]] - p);
    }
  for (auto& v : n) {
    const double len = v.norm();
    if (len > 0) v /= len;
  }
  return n;
}

std::vector<Vec3> quad_normal_sums(const std::vector<Vec3>& points, const std::vector<Quad>& quads) {
  std::vector<Vec3> n(points.size(), Vec3::Zero());
  for (const Quad& q : quads) {
    const Vec3 d = (points[q[2]] - points[q[0]]).cross(points[q[3]] - points[q[1]]);
    for (int k = 0; k < 4; ++k) n[q[k]] += d;
  }
  return n;
}

Vec3 quad_normal(const QuadMesh& mesh, int q) {
  const Quad& Q = mesh.quad(q);
  const auto& P = mesh.points();
  Vec3 n = (P[Q[2]] - P[Q[0]]).cross(P[Q[3]] - P[Q[1]]);
  const double len = n.norm();
  return len > 0 ? Vec3(n / len) : n;
}

double enclosed_volume(const QuadMesh& mesh) {
  const auto& P = mesh.points();
  double v = 0;
  for (const Quad& q : mesh.quads()) {
    const Vec3 &a = P[q[0]], &b = P[q[1]], &c = P[q[2]], &d = P[q[3]];
    v += 0.5 * (a.dot(b.cross(c)) + a.dot(c.cross(d)) + b.dot(c.cross(d)) + b.dot(d.cross(a)));
  }
  return v / 6.0;
}

double volume_restoring_offset(const QuadMesh& mesh, double target, const std::vector<char>& free) {
  std::vector<double> area(mesh.num_vertices(), 0.0);
  for (const Quad& q : mesh.quads()) {
    const double a = 0.125 * (mesh.point(q[2]) - mesh.point(q[0])).cross(mesh.point(q[3]) - mesh.point(q[1])).norm();
    for (int k = 0; k < 4; ++k) area[static_cast<std::size_t>(q[k])] += a;
  }
  double free_area = 0;
  for (std::size_t v = 0; v < area.size(); ++v)
    if (free[v]) free_area += area[v];
  return free_area > 0 ? (target - enclosed_volume(mesh)) / free_area : 0.0;
}

double surface_area(const QuadMesh& mesh) {
  const auto& P = mesh.points();
  double s = 0;
  for (const Quad& q : mesh.quads()) {
    const Vec3 &a = P[q[0]], &b = P[q[1]], &c = P[q[2]], &d = P[q[3]];
    s += 0.25 * ((b - a).cross(c - a).norm() + (c - a).cross(d - a).norm() +
                 (c - b).cross(d - b).norm() + (d - b).cross(a - b).norm());
  }
  return s;
}

void bounding_box(const std::vector<Vec3>& points, Vec3& lo, Vec3& hi) {
  const double inf = std::numeric_limits<double>::infinity();
  lo = Vec3::Constant(inf);
  hi = Vec3::Constant(-inf);
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
}

double mean_edge_length(const std::vector<Vec3>& points, const QuadTopology& topology) {
  if (topology.edges.empty()) return 0;
  double sum = 0;
  for (const auto& e : topology.edges) sum += (points[e[1]] - points[e[0]]).norm();
  return sum / static_cast<double>(topology.edges.size());
}

double mean_edge_length(const QuadMesh& mesh) { return mean_edge_length(mesh.points(), mesh.topology()); }

}  // namespace hexflow

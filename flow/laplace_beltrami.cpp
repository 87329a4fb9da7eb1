#include "flow/laplace_beltrami.h"

#include <algorithm>
#include <Eigen/Geometry>
#include <cmath>

#include "mesh/errors.h"

namespace hexflow {

QuadAreaGradient quad_area_gradient(const std::array<Vec3, 4>& p) {
  // Paper labels relative to corner c: p1 = c, p2 = c+1, p4 = c+2 (opposite), p3 = c+3.
  static const double qn[2] = {0.5 - std::sqrt(3.0) / 6.0, 0.5 + std::sqrt(3.0) / 6.0};
  QuadAreaGradient out;
  for (int c = 0; c < 4; ++c) {
    const int i2 = (c + 1) % 4, i4 = (c + 2) % 4, i3 = (c + 3) % 4;
    const Vec3 d2 = p[i2] - p[c], d3 = p[i3] - p[c], d4 = p[i4] - p[c];
    double a2 = 0, a3 = 0, a4 = 0, area = 0;
    for (double u : qn)
      for (double v : qn) {
        const Vec3 su = (1 - v) * d2 - v * d3 + v * d4;
        const Vec3 sv = -u * d2 + (1 - u) * d3 + u * d4;
        const double X = sv.squaredNorm(), Y = su.squaredNorm(), Z = su.dot(sv);
        const double g2 = X * Y - Z * Z;
        if (!(g2 > 0)) continue;  // degenerate Gauss point: no area, no gradient
        const double g = std::sqrt(g2);
        const double P = (Z * (1 - u) - X * (1 - v)) / g;
        const double Q = (Z * (1 - v) - Y * (1 - u)) / g;
        a2 += P * (1 - v) - Q * u;
        a3 += Q * (1 - u) - P * v;
        a4 += P * v + Q * u;
        area += g;
      }
    out.w[c][i2] = 0.25 * a2;
    out.w[c][i3] = 0.25 * a3;
    out.w[c][i4] = 0.25 * a4;
    if (c == 0) out.area = 0.25 * area;
  }
  return out;
}

double quad_area(const std::array<Vec3, 4>& p) {
  static const double qn[2] = {0.5 - std::sqrt(3.0) / 6.0, 0.5 + std::sqrt(3.0) / 6.0};
  const Vec3 d2 = p[1] - p[0], d3 = p[3] - p[0], d4 = p[2] - p[0];
  double area = 0;
  for (double u : qn)
    for (double v : qn) {
      const Vec3 su = (1 - v) * d2 - v * d3 + v * d4;
      const Vec3 sv = -u * d2 + (1 - u) * d3 + u * d4;
      area += su.cross(sv).norm();
    }
  return 0.25 * area;
}

LaplaceBeltrami::LaplaceBeltrami(const QuadMesh& mesh) : quads_(mesh.quads()) {
  const QuadTopology& t = mesh.topology();
  const int nv = static_cast<int>(mesh.num_vertices());
  const int nq = static_cast<int>(quads_.size());
  // Stencil rows: i and every vertex of the quads around i, sorted; counted, then filled.
  auto ring_of = [&](int i, std::vector<int>& r) {
    r.clear();
    for (int q : t.vertex_quads.row(i))
      for (int k : quads_[q]) r.push_back(k);
    if (r.empty()) r.push_back(i);
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
  };
  stencil_.offsets.assign(nv + 1, 0);
#pragma omp parallel if (nv > kParallelMin)
  {
    std::vector<int> r;
#pragma omp for schedule(static)
    for (int i = 0; i < nv; ++i) {
      ring_of(i, r);
      stencil_.offsets[i + 1] = static_cast<int>(r.size());
    }
  }
  for (int i = 0; i < nv; ++i) stencil_.offsets[i + 1] += stencil_.offsets[i];
  stencil_.indices.resize(stencil_.offsets[nv]);
  diag_.resize(nv);
#pragma omp parallel if (nv > kParallelMin)
  {
    std::vector<int> r;
#pragma omp for schedule(static)
    for (int i = 0; i < nv; ++i) {
      ring_of(i, r);
      std::copy(r.begin(), r.end(), stencil_.indices.begin() + stencil_.offsets[i]);
      diag_[i] = stencil_.offsets[i] +
                 static_cast<int>(std::lower_bound(r.begin(), r.end(), i) - r.begin());
    }
  }
  auto slot = [&](int row, int col) {
    const int* b = stencil_.begin(row);
    const int* e = stencil_.end(row);
    return static_cast<int>(std::lower_bound(b, e, col) - stencil_.indices.data());
  };
  quad_slots_.assign(static_cast<std::size_t>(nq) * 16, -1);
#pragma omp parallel for schedule(static) if (nq > kParallelMin)
  for (int q = 0; q < nq; ++q)
    for (int c = 0; c < 4; ++c)
      for (int k = 0; k < 4; ++k) quad_slots_[q * 16 + c * 4 + k] = slot(quads_[q][c], quads_[q][k]);
  vertex_quad_corner_.offsets = t.vertex_quads.offsets;
  vertex_quad_corner_.indices.resize(t.vertex_quads.indices.size());
#pragma omp parallel for schedule(static) if (nv > kParallelMin)
  for (int i = 0; i < nv; ++i)
    for (int j = t.vertex_quads.offsets[i]; j < t.vertex_quads.offsets[i + 1]; ++j) {
      const int q = t.vertex_quads.indices[j];
      int c = 0;
      while (quads_[q][c] != i) ++c;
      vertex_quad_corner_.indices[j] = q * 4 + c;
    }
  coef_.assign(stencil_.indices.size(), 0.0);
  ring_area_.assign(nv, 0.0);
  quad_area_.assign(nq, 0.0);
  grad_.resize(nq);
  update(mesh.points());
}

void LaplaceBeltrami::update(const std::vector<Vec3>& points) {
  if (points.size() != ring_area_.size())
    throw MeshError("LaplaceBeltrami::update: " + std::to_string(points.size()) +
                    " points for a surface of " + std::to_string(ring_area_.size()) + " vertices");
  points_ = points;
  const int nq = static_cast<int>(quads_.size());
  const int nv = static_cast<int>(ring_area_.size());
#pragma omp parallel for schedule(static) if (nq > kParallelMin)
  for (int q = 0; q < nq; ++q) {
    const Quad& Q = quads_[q];
    grad_[q] = quad_area_gradient({points[Q[0]], points[Q[1]], points[Q[2]], points[Q[3]]});
    quad_area_[q] = grad_[q].area;
  }
#pragma omp parallel for schedule(static) if (nv > kParallelMin)
  for (int i = 0; i < nv; ++i) {
    for (int s = stencil_.offsets[i]; s < stencil_.offsets[i + 1]; ++s) coef_[s] = 0;
    double a = 0;
    for (int j = vertex_quad_corner_.offsets[i]; j < vertex_quad_corner_.offsets[i + 1]; ++j) {
      const int qc = vertex_quad_corner_.indices[j], q = qc / 4, c = qc % 4;
      const QuadAreaGradient& g = grad_[q];
      a += g.area;
      for (int k = 0; k < 4; ++k)
        if (k != c) coef_[quad_slots_[q * 16 + c * 4 + k]] -= g.w[c][k];
    }
    ring_area_[i] = a;
  }
}

std::vector<double> LaplaceBeltrami::apply(const std::vector<double>& f) const {
  const int nv = static_cast<int>(ring_area_.size());
  std::vector<double> out(nv, 0.0);
#pragma omp parallel for schedule(static) if (nv > kParallelMin)
  for (int i = 0; i < nv; ++i) {
    if (!(ring_area_[i] > 0)) continue;
    double s = 0;
    for (int j = stencil_.offsets[i]; j < stencil_.offsets[i + 1]; ++j)
      s += coef_[j] * (f[stencil_.indices[j]] - f[i]);
    out[i] = 4.0 / ring_area_[i] * s;
  }
  return out;
}

std::vector<Vec3> LaplaceBeltrami::mean_curvature_normals() const {
  const int nv = static_cast<int>(ring_area_.size());
  std::vector<Vec3> out(nv, Vec3::Zero());
#pragma omp parallel for schedule(static) if (nv > kParallelMin)
  for (int i = 0; i < nv; ++i) {
    if (!(ring_area_[i] > 0)) continue;
    Vec3 s = Vec3::Zero();
    for (int j = stencil_.offsets[i]; j < stencil_.offsets[i + 1]; ++j)
      s += coef_[j] * (points_[stencil_.indices[j]] - points_[i]);
    out[i] = -2.0 / ring_area_[i] * s;
  }
  return out;
}

Eigen::SparseMatrix<double, Eigen::RowMajor> LaplaceBeltrami::scalar_matrix() const {
  const int nv = static_cast<int>(ring_area_.size());
  Eigen::SparseMatrix<double, Eigen::RowMajor> L(nv, nv);
  L.resizeNonZeros(static_cast<Eigen::Index>(stencil_.indices.size()));
  std::copy(stencil_.offsets.begin(), stencil_.offsets.end(), L.outerIndexPtr());
  std::copy(stencil_.indices.begin(), stencil_.indices.end(), L.innerIndexPtr());
  double* val = L.valuePtr();
#pragma omp parallel for schedule(static) if (nv > kParallelMin)
  for (int i = 0; i < nv; ++i) {
    const double s = ring_area_[i] > 0 ? 4.0 / ring_area_[i] : 0.0;
    double diag = 0;
    for (int j = stencil_.offsets[i]; j < stencil_.offsets[i + 1]; ++j) {
      val[j] = s * coef_[j];
      diag -= s * coef_[j];
    }
    val[diag_[i]] = diag;
  }
  return L;
}

}  // namespace hexflow

// Discrete Laplace–Beltrami operator on a quad surface (docs/METHOD.md §2-3).
//
// Each quad is the bilinear patch of its four corners. Its area A and the gradient of A with
// respect to each corner are integrated with the 2x2 Gauss rule (docs/METHOD.md §2). For corner c
// (local VTK index) the gradient is a linear combination of the edge and diagonal vectors:
//   grad_{p_c} A = sum_{k != c} w[c][k] (p_k - p_c).
// Summed over the ring of quads around vertex i, with c_ik = -sum of the w's of vertex k,
//   A(i)       = total area of the ring,
//   (Delta f)(i) = (4 / A(i)) sum_k c_ik (f(k) - f(i))        (scalar Laplacian L_s),
//   H n (i)      = -(Delta x)(i) / 2 = (2 / A(i)) grad_{p_i} A_ring   (mean-curvature normal).
// Sign: with outward normals a sphere of radius r has H = +1/r. Units: Delta f has the unit of f
// per length^2; H is 1/length. On a planar mesh the operator is exact (zero) for linear f.
// A vertex whose ring area is zero (isolated or degenerate) gets Delta f = 0 and H n = 0.
#pragma once
#include <array>
#include <vector>

#include <Eigen/SparseCore>

#include "mesh/quad_mesh.h"

namespace hexflow {

// Loops over fewer items than this run on one thread: a parallel region costs more than it saves
// there, and far more on a loaded machine.
inline constexpr int kParallelMin = 4096;

// Area of one bilinear quad and its area-gradient coefficients (docs/METHOD.md §2, 2x2 Gauss rule).
struct QuadAreaGradient {
  double area = 0;
  // w[c][k]: coefficient of (p_k - p_c) in grad_{p_c} area; w[c][c] = 0. Dimensionless.
  double w[4][4] = {};
};

// `p` in VTK order (counter-clockwise); the result does not depend on the orientation.
QuadAreaGradient quad_area_gradient(const std::array<Vec3, 4>& p);

// Area of the bilinear quad `p` alone (same Gauss rule; length^2).
double quad_area(const std::array<Vec3, 4>& p);

// The operator of one surface: its sparsity pattern is built once from the topology; update()
// recomputes the coefficients for new positions (OpenMP-parallel: first per quad, then per
// vertex row, so no two threads write the same entry). Rows include the vertex itself.
class LaplaceBeltrami {
 public:
  explicit LaplaceBeltrami(const QuadMesh& mesh);

  // Recomputes areas and coefficients from `points` (same vertex count as the mesh).
  void update(const std::vector<Vec3>& points);

  std::size_t size() const { return ring_area_.size(); }
  // Row i: vertex i, its edge neighbours and its diagonal neighbours (sorted by id).
  const Csr& stencil() const { return stencil_; }
  // c_ik aligned with stencil().indices; the entry of i itself is 0.
  const std::vector<double>& coefficients() const { return coef_; }
  // Position of vertex i itself in its stencil row (absolute index into coefficients()).
  const std::vector<int>& diagonal_slot() const { return diag_; }
  // A(i): area of the ring of quads around each vertex (length^2).
  const std::vector<double>& ring_areas() const { return ring_area_; }
  // Area of each quad (Gauss rule), from the last update().
  const std::vector<double>& quad_areas() const { return quad_area_; }

  // (Delta f)(i) for a scalar per vertex.
  std::vector<double> apply(const std::vector<double>& f) const;
  // H n (i) = -(Delta x)(i) / 2 at the positions of the last update().
  std::vector<Vec3> mean_curvature_normals() const;
  // L_s as a sparse matrix: (L_s f)_i = (Delta f)(i).
  Eigen::SparseMatrix<double, Eigen::RowMajor> scalar_matrix() const;

 private:
  std::vector<Quad> quads_;
  Csr stencil_;
  std::vector<int> diag_;
  std::vector<int> quad_slots_;      // 16 per quad: slot of (row quad[c], column quad[k])
  Csr vertex_quad_corner_;           // per vertex: q * 4 + c for each quad around it
  std::vector<double> coef_, ring_area_, quad_area_;
  std::vector<QuadAreaGradient> grad_;
  std::vector<Vec3> points_;
};

}  // namespace hexflow

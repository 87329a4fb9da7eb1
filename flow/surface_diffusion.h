// Surface diffusion flow dx/dt = (Delta H) n (docs/METHOD.md §4): normal movement that removes noise,
// keeps the enclosed volume and keeps a sphere a sphere. Sign: with outward normals a bump (a
// local maximum of H) moves inward.
//
// One semi-implicit Euler step with time step tau (unit: length^4): with the Laplace–Beltrami
// coefficients, ring areas and vertex normals n_i frozen at the current positions
// (flow/laplace_beltrami.h; n_i the normalised sum of the corner normals, vertex_normals()),
// every vertex moves along its normal, x_i <- x_i + delta_i n_i, with delta solving
//   (I - tau L_s L_H) delta = tau L_s H,
//   H(k)            = n_k . (H n)(k)                                   (current mean curvature),
//   (L_H delta)_k   = -(2 / A(k)) sum_l c_kl n_k . (delta_l n_l - delta_k n_k)  (its linearisation),
//   L_s             the scalar Laplacian.
// The matrix is not symmetric: it is solved with BiCGSTAB and a diagonal (Jacobi)
// preconditioner, starting from delta = 0. Fixed vertices (by default the boundary vertices of an
// open surface and non-manifold vertices; feature_diffusion_fixed() adds sharp feature vertices)
// get delta = 0. With SurfaceDiffusionSolverOptions::insulate_fixed the L_s applied to H couples
// free vertices only (rows of free vertices drop their fixed neighbours, diagonal included), so
// the large curvature of a fixed sharp edge does not flow into the smooth parts next to it: a
// flat face bounded by fixed feature vertices is then a steady state. The flow is fourth order:
// a stable step scales with h^4 (h the mean edge length); default_diffusion_dt() = h^4 / 2.
#pragma once
#include <memory>
#include <vector>

#include "flow/laplace_beltrami.h"
#include "mesh/features.h"
#include "mesh/quad_mesh.h"

namespace hexflow {

// What one step did.
struct SurfaceDiffusionStep {
  double dt = 0;            // time step used (length^4)
  double volume = 0;        // enclosed volume after the step (enclosed_volume(); closed surfaces)
  double area = 0;          // surface area after the step (surface_area())
  double largest_move = 0;  // max |delta_i| (length)
  int solver_iterations = 0;
  double solver_error = 0;  // relative residual |b - M delta| / |b| reported by BiCGSTAB
  bool solver_converged = true;
};

// How one normal step moved a surface (docs/METHOD.md §4.1): over the vertices not held, the
// root mean square of their displacements along their normals before the step, and the
// correlation of those displacements across the edges between two such vertices,
// sum d_i d_j / sum (d_i^2 + d_j^2) / 2: about 0 (or below) when the step took out per-vertex
// noise, near 1 when neighbours moved alike (the step moved the shape itself).
struct NormalStepShape {
  double rms = 0;               // length
  double edge_correlation = 0;  // in [-1, 1]
};
// `surface`: its quads and edges; `before`, `after`: its positions as the step started and
// after it; `held`: vertices that do not take part (empty: none). The normals are those of
// `before`: at each vertex the normalised sum of its quads' (p2 - p0) x (p3 - p1).
NormalStepShape normal_step_shape(const QuadMesh& surface, const std::vector<Vec3>& before,
                                  const std::vector<Vec3>& after, const std::vector<char>& held);
// The noise-level stopping rule of the normal steps (docs/METHOD.md §4.1): true for a step
// after the first whose displacements are coherent (edge correlation above 0.5) and not small
// (rms above a quarter of the first step's): it removes shape, not noise, and is undone.
bool removes_shape(const NormalStepShape& step, const NormalStepShape& first);

struct SurfaceDiffusionSolverOptions {
  double tolerance = 1e-10;  // relative residual of the linear solve
  int max_iterations = 500;  // BiCGSTAB iterations per step
  // Fixed vertices' curvature stays out of their free neighbours' Laplacian of H (see the top of
  // this file); off (the default) keeps the plain docs/METHOD.md §4 operator on every free row.
  bool insulate_fixed = false;
  void validate() const;     // throws OptionsError
};

// The time step h^4 / 2 with h = mean_edge_length(mesh) (docs/METHOD.md §4); 0 for an empty mesh.
double default_diffusion_dt(const QuadMesh& mesh);

// Vertices that the diffusion keeps fixed by default: boundary vertices of an open surface
// (including those of non-manifold edges) and non-manifold vertices.
std::vector<char> default_diffusion_fixed(const QuadMesh& mesh);
// default_diffusion_fixed() plus sharp feature vertices of `features` (detect_features() on
// `mesh`): with min_curve_edges <= 1 every feature vertex (vertex_kind kCurve or kCorner); else
// the vertices of the feature curves of at least min_curve_edges edges, their end corners
// included. The normal movement then keeps sharp features sharp, while the short feature chains
// that noise makes are smoothed. Throws MeshError when `features` belongs to another mesh size.
std::vector<char> feature_diffusion_fixed(const QuadMesh& mesh, const Features& features,
                                          int min_curve_edges = 1);

// What the local fold safeguard of SurfaceDiffusion::step_guarded() did in one step.
struct FoldRepair {
  std::size_t folding_quads = 0;  // quads the full step would have folded
  std::size_t halved = 0;         // vertices whose move was shortened (halved, once or more)
  std::size_t held = 0;           // vertices held in place for the step (halved max times)
  std::size_t unfolded = 0;       // quads folded before the step and not after it
  std::size_t folded_after = 0;   // quads folded after the step (never more than before)
  FoldRepair& operator+=(const FoldRepair& o);
};

// Runs steps on one surface, keeping the sparsity patterns (built once, linear in the mesh size)
// between steps. Connectivity must not change between calls; positions may.
class SurfaceDiffusion {
 public:
  // `fixed`: per vertex, nonzero keeps the vertex in place; empty = default_diffusion_fixed().
  explicit SurfaceDiffusion(const QuadMesh& mesh, std::vector<char> fixed = {},
                            SurfaceDiffusionSolverOptions solver = {});
  ~SurfaceDiffusion();

  // Solves one step at the mesh's current positions without moving it: delta_i (length) and the
  // frozen unit normals n_i, so that the new position of vertex i is x_i + delta_i n_i.
  // The returned step's volume and area are those of the unmoved mesh.
  SurfaceDiffusionStep solve(const QuadMesh& mesh, double dt, std::vector<double>& delta,
                             std::vector<Vec3>& normals);
  // solve() and move the mesh.
  SurfaceDiffusionStep step(QuadMesh& mesh, double dt);
  // solve() and move the mesh with a local safeguard against folds (docs/METHOD.md §4): a quad
  // that would fold against `quad_normals` (one unit normal per quad, the orientation of the input
  // surface) and was not folded before the step gets the moves of its four vertices halved, up to
  // max_halvings times, then those vertices are held for this step; repeated until no quad newly
  // folds (a shortened vertex can fold a neighbouring quad, which is then repaired in turn). All
  // other vertices take their full move, so one bad quad never stops the step elsewhere. Quads
  // folded before the step may unfold; no quad is folded after the step that was not before.
  SurfaceDiffusionStep step_guarded(QuadMesh& mesh, double dt, const std::vector<Vec3>& quad_normals,
                                    int max_halvings, FoldRepair* repair = nullptr);
  // Proposed new positions x_i + delta_i n_i (the mesh is not changed); for callers that apply
  // moves themselves (e.g. the boundary of a hex mesh under smart acceptance).
  std::vector<Vec3> targets(const QuadMesh& mesh, double dt, SurfaceDiffusionStep* info = nullptr);

  const std::vector<char>& fixed() const { return fixed_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<char> fixed_;
};

// Moves every vertex of `mesh` from its position x_i to to[i] under the fold safeguard of
// SurfaceDiffusion::step_guarded(): vertices of quads that would newly fold against
// `quad_normals` go to x_i + 2^-k (to[i] - x_i), k = 1..max_halvings, then stay at x_i.
FoldRepair apply_moves_guarded(QuadMesh& mesh, const std::vector<Vec3>& to,
                               const std::vector<Vec3>& quad_normals, int max_halvings);

// One step on `mesh` with the default fixed vertices (builds the patterns each call; use
// SurfaceDiffusion for many steps). dt <= 0 means default_diffusion_dt(mesh).
SurfaceDiffusionStep surface_diffusion_step(QuadMesh& mesh, double dt);

}  // namespace hexflow

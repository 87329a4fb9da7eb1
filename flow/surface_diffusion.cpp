#include "flow/surface_diffusion.h"

#include <algorithm>
#include <Eigen/Geometry>
#include <cmath>

#include <Eigen/IterativeLinearSolvers>
#include <omp.h>

#include "mesh/errors.h"
#include "metrics/quad_quality.h"

namespace hexflow {

void SurfaceDiffusionSolverOptions::validate() const {
  if (!(tolerance > 0 && tolerance < 1))
    throw OptionsError("surface diffusion: solver tolerance must be in (0, 1), got " +
                       std::to_string(tolerance));
  if (max_iterations < 1)
    throw OptionsError("surface diffusion: solver iterations must be >= 1, got " +
                       std::to_string(max_iterations));
}

double default_diffusion_dt(const QuadMesh& mesh) {
  const double h = mean_edge_length(mesh);
  return 0.5 * h * h * h * h;
}

std::vector<char> default_diffusion_fixed(const QuadMesh& mesh) {
  const QuadTopology& t = mesh.topology();
  std::vector<char> fixed(t.is_boundary_vertex.begin(), t.is_boundary_vertex.end());
  for (int v : t.nonmanifold_vertices) fixed[v] = 1;
  return fixed;
}

std::vector<char> feature_diffusion_fixed(const QuadMesh& mesh, const Features& features,
                                          int min_curve_edges) {
  std::vector<char> fixed = default_diffusion_fixed(mesh);
  const QuadTopology& t = mesh.topology();
  if (features.vertex_kind.size() != fixed.size() || features.edge_curve.size() != t.edges.size())
    throw MeshError("surface diffusion: features of " + std::to_string(features.vertex_kind.size()) +
                    " vertices and " + std::to_string(features.edge_curve.size()) +
                    " edges for a surface of " + std::to_string(fixed.size()) + " vertices and " +
                    std::to_string(t.edges.size()) + " edges");
  if (min_curve_edges <= 1) {
    for (std::size_t v = 0; v < fixed.size(); ++v)
      if (features.vertex_kind[v] != kFree) fixed[v] = 1;
    return fixed;
  }
  // Both ends of every edge of a long enough curve: its curve vertices and its end corners.
  std::vector<int> curve_edges(features.num_curves, 0);
  for (int c : features.edge_curve)
    if (c >= 0) ++curve_edges[c];
  for (std::size_t e = 0; e < t.edges.size(); ++e) {
    const int c = features.edge_curve[e];
    if (c >= 0 && curve_edges[c] >= min_curve_edges) fixed[t.edges[e][0]] = fixed[t.edges[e][1]] = 1;
  }
  return fixed;
}

using RowMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor>;

struct SurfaceDiffusion::Impl {
  LaplaceBeltrami lb;
  SurfaceDiffusionSolverOptions solver;
  // Pattern of M = I - tau L_s L_H: row i holds every l in the stencil of a k in the stencil of i.
  RowMatrix M;
  std::vector<double> ls, lh;  // L_s and L_H on the stencil of lb
  explicit Impl(const QuadMesh& mesh) : lb(mesh) {}
};

SurfaceDiffusion::SurfaceDiffusion(const QuadMesh& mesh, std::vector<char> fixed,
                                   SurfaceDiffusionSolverOptions solver)
    : impl_(std::make_unique<Impl>(mesh)), fixed_(std::move(fixed)) {
  solver.validate();
  impl_->solver = solver;
  const int nv = static_cast<int>(mesh.num_vertices());
  if (fixed_.empty()) fixed_ = default_diffusion_fixed(mesh);
  if (static_cast<int>(fixed_.size()) != nv)
    throw MeshError("surface diffusion: " + std::to_string(fixed_.size()) +
                    " fixed flags for a surface of " + std::to_string(nv) + " vertices");
  const Csr& S = impl_->lb.stencil();
  // Two-ring pattern, counted then filled; per-thread marker arrays (no allocation per row).
  std::vector<int> count(nv + 1, 0);
#pragma omp parallel if (nv > kParallelMin)
  {
    std::vector<int> mark(nv, -1);
#pragma omp for schedule(static)
    for (int i = 0; i < nv; ++i) {
      int c = 0;
      for (int k : S.row(i))
        for (int l : S.row(k))
          if (mark[l] != i) {
            mark[l] = i;
            ++c;
          }
      count[i + 1] = c;
    }
  }
  for (int i = 0; i < nv; ++i) count[i + 1] += count[i];
  RowMatrix& M = impl_->M;
  M.resize(nv, nv);
  M.resizeNonZeros(static_cast<Eigen::Index>(count[nv]));
  std::copy(count.begin(), count.end(), M.outerIndexPtr());
  int* indices = M.innerIndexPtr();
#pragma omp parallel if (nv > kParallelMin)
  {
    std::vector<int> mark(nv, -1);
#pragma omp for schedule(static)
    for (int i = 0; i < nv; ++i) {
      int* out = indices + count[i];
      int c = 0;
      for (int k : S.row(i))
        for (int l : S.row(k))
          if (mark[l] != i) {
            mark[l] = i;
            out[c++] = l;
          }
      std::sort(out, out + c);
    }
  }
  impl_->ls.assign(S.indices.size(), 0.0);
  impl_->lh.assign(S.indices.size(), 0.0);
}

SurfaceDiffusion::~SurfaceDiffusion() = default;

SurfaceDiffusionStep SurfaceDiffusion::solve(const QuadMesh& mesh, double dt, std::vector<double>& delta,
                                             std::vector<Vec3>& normals) {
  Impl& m = *impl_;
  const int nv = static_cast<int>(mesh.num_vertices());
  if (static_cast<std::size_t>(nv) != m.lb.size())
    throw MeshError("surface diffusion: the mesh has " + std::to_string(nv) +
                    " vertices, the operator was built for " + std::to_string(m.lb.size()));
  if (!(dt > 0) || !std::isfinite(dt))
    throw OptionsError("surface diffusion: time step must be > 0, got " + std::to_string(dt));
  SurfaceDiffusionStep info;
  info.dt = dt;
  info.volume = enclosed_volume(mesh);
  info.area = surface_area(mesh);

  // Frozen geometry of step m: coefficients, ring areas, normals.
  m.lb.update(mesh.points());
  normals = vertex_normals(mesh);
  const Csr& S = m.lb.stencil();
  const std::vector<double>& c = m.lb.coefficients();
  const std::vector<double>& A = m.lb.ring_areas();
  const std::vector<int>& diag = m.lb.diagonal_slot();
  const std::vector<Vec3> hn = m.lb.mean_curvature_normals();

  // H^m, L_s and L_H on the one-ring stencil. Insulated: a free row of L_s leaves out its fixed
  // neighbours (their weights and their share of the diagonal).
  Eigen::VectorXd H(nv);
  const bool insulate = m.solver.insulate_fixed;
#pragma omp parallel for schedule(static) if (nv > kParallelMin)
  for (int i = 0; i < nv; ++i) {
    H[i] = normals[i].dot(hn[i]);
    const bool ok = A[i] > 0;
    const double s4 = ok ? 4.0 / A[i] : 0.0, s2 = ok ? 2.0 / A[i] : 0.0;
    double dls = 0, dlh = 0;
    for (int j = S.offsets[i]; j < S.offsets[i + 1]; ++j) {
      const int l = S.indices[j];
      const bool cut = insulate && l != i && fixed_[l] && !fixed_[i];
      m.ls[j] = cut ? 0.0 : s4 * c[j];
      m.lh[j] = -s2 * c[j] * normals[i].dot(normals[l]);
      if (!cut) dls -= s4 * c[j];
      dlh += s2 * c[j];
    }
    m.ls[diag[i]] = dls;
    m.lh[diag[i]] = dlh;
  }

  // M = I - dt L_s L_H and b = dt L_s H; fixed rows: delta_i = 0.
  Eigen::VectorXd b(nv);
  double* val = m.M.valuePtr();
  const int* outer = m.M.outerIndexPtr();
  const int* inner = m.M.innerIndexPtr();
#pragma omp parallel if (nv > kParallelMin)
  {
    std::vector<int> pos(nv, -1);
#pragma omp for schedule(static)
    for (int i = 0; i < nv; ++i) {
      for (int j = outer[i]; j < outer[i + 1]; ++j) {
        val[j] = 0;
        pos[inner[j]] = j;
      }
      if (fixed_[i]) {
        val[pos[i]] = 1;
        b[i] = 0;
      } else {
        double bi = 0;
        for (int jk = S.offsets[i]; jk < S.offsets[i + 1]; ++jk) {
          const int k = S.indices[jk];
          const double a = dt * m.ls[jk];
          bi += a * H[k];
          for (int jl = S.offsets[k]; jl < S.offsets[k + 1]; ++jl) val[pos[S.indices[jl]]] -= a * m.lh[jl];
        }
        val[pos[i]] += 1;
        b[i] = bi;
      }
      for (int j = outer[i]; j < outer[i + 1]; ++j) pos[inner[j]] = -1;
    }
  }

  delta.assign(nv, 0.0);
  if (b.lpNorm<Eigen::Infinity>() > 0) {
    // Eigen parallelises its row-major products with OpenMP, one parallel region per product (two
    // per iteration); below 100000 rows their overhead outweighs the gain, by far on a loaded
    // machine, so the solve runs on one thread there.
    // (Restored when the block ends, also if the solve throws.)
    struct ThreadCount {
      int saved = omp_get_max_threads();
      ~ThreadCount() { omp_set_num_threads(saved); }
    } restore;
    if (nv < 100000) omp_set_num_threads(1);
    Eigen::BiCGSTAB<RowMatrix, Eigen::DiagonalPreconditioner<double>> bicg;
    bicg.setTolerance(m.solver.tolerance);
    bicg.setMaxIterations(m.solver.max_iterations);
    bicg.compute(m.M);
    Eigen::VectorXd x0 = Eigen::VectorXd::Zero(nv);
    Eigen::VectorXd x = bicg.solveWithGuess(b, x0);
    info.solver_iterations = static_cast<int>(bicg.iterations());
    info.solver_error = bicg.error();
    info.solver_converged = bicg.info() == Eigen::Success;
    for (int i = 0; i < nv; ++i) {
      delta[i] = fixed_[i] ? 0.0 : x[i];
      info.largest_move = std::max(info.largest_move, std::abs(delta[i]));
    }
    if (!std::isfinite(info.largest_move)) {
      info.solver_converged = false;
      std::fill(delta.begin(), delta.end(), 0.0);
      info.largest_move = 0;
    }
  }
  return info;
}

SurfaceDiffusionStep SurfaceDiffusion::step(QuadMesh& mesh, double dt) {
  std::vector<double> delta;
  std::vector<Vec3> normals;
  SurfaceDiffusionStep info = solve(mesh, dt, delta, normals);
  auto& P = mesh.points();
  const int nv = static_cast<int>(P.size());
#pragma omp parallel for schedule(static) if (nv > kParallelMin)
  for (int i = 0; i < nv; ++i) P[i] += delta[i] * normals[i];
  info.volume = enclosed_volume(mesh);
  info.area = surface_area(mesh);
  return info;
}

FoldRepair& FoldRepair::operator+=(const FoldRepair& o) {
  folding_quads += o.folding_quads;
  halved += o.halved;
  held += o.held;
  unfolded += o.unfolded;
  folded_after = o.folded_after;
  return *this;
}

namespace {

bool quad_folded(const std::vector<Vec3>& P, const Quad& Q, const Vec3& n) {
  return quad_quality({P[Q[0]], P[Q[1]], P[Q[2]], P[Q[3]]}, n).inverted;
}

}  // namespace

FoldRepair apply_moves_guarded(QuadMesh& mesh, const std::vector<Vec3>& to,
                               const std::vector<Vec3>& quad_normals, int max_halvings) {
  const int nq = static_cast<int>(mesh.num_quads());
  auto& P = mesh.points();
  const int nv = static_cast<int>(P.size());
  if (static_cast<int>(quad_normals.size()) != nq || static_cast<int>(to.size()) != nv)
    throw MeshError("fold safeguard: " + std::to_string(to.size()) + " targets and " +
                    std::to_string(quad_normals.size()) + " quad normals for a surface of " +
                    std::to_string(nv) + " vertices and " + std::to_string(nq) + " quads");
  if (max_halvings < 0)
    throw OptionsError("fold safeguard: max halvings must be >= 0, got " + std::to_string(max_halvings));
  const std::vector<Vec3> x0 = P;
  const std::vector<Quad>& quads = mesh.quads();
  std::vector<char> before(nq), bad(nq), seen(nq, 0), lower(nv);
#pragma omp parallel for schedule(static) if (nq > kParallelMin)
  for (int q = 0; q < nq; ++q) before[q] = quad_folded(x0, quads[q], quad_normals[q]);
  // Level of each vertex: 0 full move, k halved k times, max_halvings + 1 held.
  std::vector<int> level(nv, 0);
  auto place = [&](int v) {
    const int k = level[v];
    P[v] = k > max_halvings ? x0[v] : Vec3(x0[v] + std::ldexp(1.0, -k) * (to[v] - x0[v]));
  };
  for (int v = 0; v < nv; ++v) place(v);
  FoldRepair r;
  for (;;) {
    std::size_t nbad = 0;
#pragma omp parallel for schedule(static) reduction(+ : nbad) if (nq > kParallelMin)
    for (int q = 0; q < nq; ++q) {
      bad[q] = !before[q] && quad_folded(P, quads[q], quad_normals[q]);
      nbad += bad[q];
    }
    if (nbad == 0) break;
    // Each bad quad's vertices go one level down (a vertex shared by several bad quads once).
    // Terminates: a quad whose four vertices are held is as it was, so not newly folded.
    std::fill(lower.begin(), lower.end(), 0);
    for (int q = 0; q < nq; ++q)
      if (bad[q]) {
        r.folding_quads += !seen[q];
        seen[q] = 1;
        for (int k = 0; k < 4; ++k) lower[quads[q][k]] = 1;
      }
    for (int v = 0; v < nv; ++v)
      if (lower[v] && level[v] <= max_halvings) {
        ++level[v];
        place(v);
      }
  }
  for (int v = 0; v < nv; ++v) {
    if (level[v] > max_halvings)
      ++r.held;
    else if (level[v] > 0)
      ++r.halved;
  }
  for (int q = 0; q < nq; ++q) {
    const bool after = quad_folded(P, quads[q], quad_normals[q]);
    r.folded_after += after;
    r.unfolded += before[q] && !after;
  }
  return r;
}

SurfaceDiffusionStep SurfaceDiffusion::step_guarded(QuadMesh& mesh, double dt,
                                                    const std::vector<Vec3>& quad_normals,
                                                    int max_halvings, FoldRepair* repair) {
  const std::vector<Vec3> x0 = mesh.points();
  SurfaceDiffusionStep info;
  const std::vector<Vec3> to = targets(mesh, dt, &info);
  const FoldRepair r = apply_moves_guarded(mesh, to, quad_normals, max_halvings);
  info.largest_move = 0;
  for (std::size_t v = 0; v < x0.size(); ++v)
    info.largest_move = std::max(info.largest_move, (mesh.point(static_cast<int>(v)) - x0[v]).norm());
  info.volume = enclosed_volume(mesh);
  info.area = surface_area(mesh);
  if (repair) *repair = r;
  return info;
}

std::vector<Vec3> SurfaceDiffusion::targets(const QuadMesh& mesh, double dt, SurfaceDiffusionStep* info) {
  std::vector<double> delta;
  std::vector<Vec3> normals;
  SurfaceDiffusionStep s = solve(mesh, dt, delta, normals);
  std::vector<Vec3> out(mesh.points());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] += delta[i] * normals[i];
  if (info) *info = s;
  return out;
}

SurfaceDiffusionStep surface_diffusion_step(QuadMesh& mesh, double dt) {
  if (!(dt > 0)) dt = default_diffusion_dt(mesh);
  SurfaceDiffusion sd(mesh);
  return sd.step(mesh, dt);
}

NormalStepShape normal_step_shape(const QuadMesh& surface, const std::vector<Vec3>& before,
                                  const std::vector<Vec3>& after, const std::vector<char>& held) {
  const std::size_t nv = surface.num_vertices();
  if (before.size() != nv || after.size() != nv || (!held.empty() && held.size() != nv))
    throw MeshError("normal_step_shape: positions or held flags of another surface");
  std::vector<Vec3> normals = quad_normal_sums(before, surface.quads());
  for (Vec3& n : normals)
    if (n.squaredNorm() > 0) n.normalize();
  std::vector<double> d(nv, 0.0);
  double sum2 = 0;
  std::size_t counted = 0;
  for (std::size_t v = 0; v < nv; ++v) {
    if (!held.empty() && held[v]) continue;
    d[v] = (after[v] - before[v]).dot(normals[v]);
    sum2 += d[v] * d[v];
    ++counted;
  }
  NormalStepShape out;
  out.rms = counted ? std::sqrt(sum2 / static_cast<double>(counted)) : 0.0;
  double cross = 0, squares = 0;
  for (const std::array<int, 2>& e : surface.topology().edges) {
    const int a = e[0], b = e[1];
    if (!held.empty() && (held[a] || held[b])) continue;
    cross += d[a] * d[b];
    squares += 0.5 * (d[a] * d[a] + d[b] * d[b]);
  }
  out.edge_correlation = squares > 0 ? cross / squares : 0.0;
  return out;
}

bool removes_shape(const NormalStepShape& step, const NormalStepShape& first) {
  constexpr double kCoherent = 0.5;   // halfway between white noise (0) and a rigid move (1)
  constexpr double kNotSmall = 0.25;  // of the first step's rms
  return step.edge_correlation > kCoherent && step.rms > kNotSmall * first.rms;
}

}  // namespace hexflow

// Tangent movement of a quad surface (docs/METHOD.md §5): each vertex moves toward the area-weighted
// mass centre of its ring of quads, restricted to the tangent plane, then back onto the input
// surface, so that the aspect ratio improves while the shape and its sharp features stay.
//
//   m(i) = sum_j A_j c_j / sum_j A_j   over the quads j around i (A_j the Gauss-rule area of
//          docs/METHOD.md §2, c_j the average of the quad's four vertices),
//   free vertex (kFree):    x + s [(m - x) - (n . (m - x)) n], n the current vertex normal;
//   curve vertex (kCurve):  x + s ((m - x) . t) t, t the unit direction between the vertex's two
//                           feature-edge neighbours (the curve's tangent);
//   corner (kCorner):       stays.
// s in (0, 1] is the step (fraction of the way to the tangential mass centre). The moved point is
// then mapped by SurfaceProjector::project(): onto the input surface, onto the vertex's input
// feature curve, or back to the corner's input position.
//
// Applying the moves (relax_tangent): vertices are processed colour by colour (two vertices of one
// colour share no quad), OpenMP-parallel within a colour, so the result does not depend on the
// thread count. With smart acceptance (docs/METHOD.md §11, the rule of flow/smart_move.h on the
// quads around the vertex, surface_vertex_quality()) a move that would raise the number of folded
// quads (against the input surface's quad normals), lower the worst corner scaled Jacobian or
// (with no folded quad) raise the worst corner condition number of the ring is halved (each
// shortened candidate projected again) up to max_halvings times, then dropped. Verdict's own
// values (quad_vertex_quality()) must hold too: no more folded quads in the ring, and its worst
// scaled Jacobian and condition number no worse than both their value before the move and the
// mesh's worst at the start of the run, so the mesh's worst Verdict values never get worse.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "flow/smart_move.h"
#include "mesh/features.h"
#include "mesh/quad_mesh.h"
#include "mesh/surface_projection.h"

namespace hexflow {

// Area-weighted mass centre of the ring of quads around v (docs/METHOD.md §5); x_v for an isolated or
// zero-area ring.
Vec3 ring_mass_centre(const QuadMesh& surface, int v);

// Unit normal of vertex v from its own ring (same definition as vertex_normals()).
Vec3 vertex_normal(const QuadMesh& surface, int v);

// Worst quality of the quads around vertex v with v at x, for smart acceptance on a curved
// surface. Inverted: quads folded against quad_normals[q] (quad_quality(p, n).inverted, as the
// report counts them). The worst scaled Jacobian and condition number are taken over the quads'
// corners, each corner measured in its own plane: with a = P_{k+1} - P_k, b = P_{k-1} - P_k and
// its area alpha = +-|a x b| (sign of (a x b) . quad_normals[q]),
//   scaled Jacobian alpha / (|a| |b|),   condition (|a|^2 + |b|^2) / (2 alpha) (5e29 for alpha <= 0).
// For a planar quad these are Verdict's corner values. Verdict measures all four corners against
// the quad's centre normal, which moves with every vertex of a non-planar quad, so on a curved
// surface a move of v changes the corner opposite v, which it does not touch, by a small random
// amount, and the ring's worst (often such a corner) drops for about half of all moves, however
// good they are. Here a corner's value depends on its own vertex and its two edge neighbours only.
LocalQuality surface_vertex_quality(const QuadMesh& surface, int v, const Vec3& x,
                                    const std::vector<Vec3>& quad_normals);

// Proposed new position of vertex v (formula above, projected back); the vertex's current
// position for a corner. `features` and `projector` belong to the input surface, whose vertex
// ids are the surface's.
Vec3 tangent_target(const QuadMesh& surface, const Features& features,
                    const SurfaceProjector& projector, double step, int v);

// tangent_target() of every vertex at the current positions (Jacobi: all from the same
// positions), OpenMP-parallel; the surface is not changed. For callers that apply the moves
// under their own acceptance (e.g. the boundary of a hex mesh judged by hex quality).
std::vector<Vec3> tangent_targets(const QuadMesh& surface, const Features& features,
                                  const SurfaceProjector& projector, double step);

// How many feature edges, curves, curve vertices and corner vertices `features` has (the flow
// reports' features).
struct FeatureCounts {
  std::size_t feature_edges = 0;
  int curves = 0;
  std::size_t curve_vertices = 0, corner_vertices = 0;
};
FeatureCounts feature_counts(const Features& features);

// Greedy colouring of the vertices such that two vertices of one quad get different colours;
// row c lists the vertices of colour c. Connectivity only.
Csr colour_quad_vertices(const QuadMesh& surface);

struct TangentRelaxationOptions {
  int steps = 20;           // sweeps over all vertices
  double step = 1.0;        // s, fraction of the way to the tangential mass centre, in (0, 1]
  bool smart = true;        // smart acceptance (docs/METHOD.md §11)
  int max_halvings = 3;     // shortening of a rejected move
  // false: the paper's Fig. 6(b) comparison: every vertex goes to its plain mass centre m
  // (normal and tangent parts, no projection, features ignored). Erodes the shape.
  bool tangent_only = true;
  // Stop when a sweep's largest accepted move is below this times the mean edge length.
  double stop_tolerance = 1e-6;
  // Called after each sweep with (sweep, steps), 1-based.
  std::function<void(int sweep, int total)> progress;
  void validate() const;    // throws OptionsError
};

struct TangentSweep {
  MoveCounts moves;
};

// Why the tangent movement stopped: all its steps ran, a sweep's largest move fell below
// stop_tolerance, it had no steps, or it was not asked for (a caller's "off").
enum class TangentStop { steps, converged, no_steps, off };
const char* to_string(TangentStop stop);  // "steps", "converged", "no steps", "off"

struct TangentRelaxationReport {
  std::vector<TangentSweep> sweeps;
  MoveCounts moves;          // all sweeps together
  TangentStop stop_reason = TangentStop::steps;
};

// Runs options.steps sweeps on `surface` (positions change, connectivity not).
TangentRelaxationReport relax_tangent(QuadMesh& surface, const Features& features,
                                      const SurfaceProjector& projector,
                                      const TangentRelaxationOptions& options);

}  // namespace hexflow

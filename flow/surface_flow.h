// Geometric flow on a quad surface (docs/METHOD.md §2-5): optional surface diffusion (normal movement,
// denoising; flow/surface_diffusion.h) followed by feature-preserving tangent mass-centre
// relaxation (flow/tangent_relaxation.h), vertices projected back onto the input surface.
// Fields may be added; names are used by drivers/cmd_improve.cpp.
//
// By default the shape is kept: only tangent movement, every vertex projected back onto the
// input surface (mesh/surface_projection.h: two triangles per quad), feature curves and corners
// of the input kept (mesh/features.h, whose detection ignores the sharp edges that noise makes).
// With `denoise` the surface diffusion runs first and the tangent movement then keeps the
// denoised surface:
//   - the input's feature curves and corners (detected with feature_angle_deg) are held in the
//     diffusion, so features stay sharp; after each step the held sharp curves (not an open
//     surface's boundary) are smoothed along themselves (a quadratic fit over three edges on
//     each side), so a noisy edge gets straight and a corner stays where it is;
//   - every step is fold-guarded locally (SurfaceDiffusion::step_guarded(): the vertices of a
//     quad that would fold against the input's orientation get their move halved, up to
//     max_halvings times, then are held for that step); all other vertices move and all
//     normal_steps run; a quad folded in the input may unfold, none folds anew;
//   - with the automatic dt the time step adapts: it starts at h^4 / 2, doubles after each step
//     whose repairs touched at most 1 % of the vertices (up to 4x) and halves otherwise;
//   - a closed surface gets its input volume back at the end (one common offset of the free
//     vertices along their normals, fold-guarded): the discrete steps and the tangent movement
//     on flat triangles each change it by a few 1e-4.
//
// Report (SurfaceFlowReport below; all lengths in the mesh's unit): counts, quality before and
// after (metrics' summarize(quad_mesh_quality())), volume (closed surfaces only meaningful) and
// area before and after, folded quads (against the input surface's orientation) before and
// after, one record per normal step and per tangent sweep, the stop reasons, the features, and
// the largest distance of the result from the input surface.
#pragma once
#include <functional>
#include <string>

#include <optional>
#include <vector>

#include "flow/surface_diffusion.h"
#include "flow/tangent_relaxation.h"
#include "mesh/features.h"
#include "mesh/progress.h"
#include "mesh/quad_mesh.h"
#include "metrics/mesh_quality.h"

namespace hexflow {

struct SurfaceFlowOptions {
  bool denoise = false;            // --denoise: surface diffusion (normal movement) first
  int normal_steps = 20;           // --normal-steps
  int tangent_steps = 20;          // --tangent-steps
  double dt = 0;                   // --dt; 0 = automatic from the mean edge length (h^4 / 2)
  double feature_angle_deg = 30;   // --feature-angle: dihedral angle that makes a feature edge
  bool tangent = true;             // --no-tangent sets it false
  bool smart = true;               // smart acceptance of tangent moves (docs/METHOD.md §11)
  double tangent_step = 1.0;       // fraction of the way to the tangential mass centre, (0, 1]
  double corner_angle_deg = 45;    // a feature curve turning more than this has a fixed corner
  int max_halvings = 3;            // a rejected tangent move is halved this often before dropped
  // With denoise, the input's feature curves of at least this many edges (and their end
  // corners) are held during the normal steps; shorter chains are taken for noise and smoothed
  // (feature_diffusion_fixed()). 1 holds every feature vertex.
  int denoise_min_feature_edges = 4;
  // A stage stops early when a step's largest move is below stop_tolerance * mean edge length.
  double stop_tolerance = 1e-6;
  // The noise-level stopping rule of the normal steps (docs/METHOD.md §4.1, removes_shape()):
  // a step after the first that moves the surface coherently and by more than a quarter of the
  // first step is undone and the normal steps end. --all-normal-steps sets it false.
  bool stop_at_shape = true;
  ProgressFn progress;
  void validate() const;           // throws OptionsError saying what is wrong
  // feature_angle_deg and corner_angle_deg as the options of detect_features().
  FeatureOptions feature_options() const;
};

// Why the normal movement (surface diffusion) stopped: not asked for (no denoise or no normal
// steps), all its steps ran, a step's largest move fell below stop_tolerance, the linear solve
// failed (that step undone), or a step removed shape rather than noise (stop_at_shape; that
// step undone).
enum class NormalStop { off, steps, converged, solver_failed, shape };
// "off", "steps", "converged", "solver failed", "shape"
const char* to_string(NormalStop stop);

// One normal step: the diffusion step, its fold repairs and, when held sharp curves were
// smoothed along themselves after it, the largest move of that smoothing (length).
struct SurfaceNormalStep {
  SurfaceDiffusionStep diffusion;
  FoldRepair repair;
  std::optional<double> largest_curve_move;
  NormalStepShape shape;  // how the step moved the surface (normal_step_shape())
  bool undone = false;    // stop_at_shape undid it
};

struct SurfaceFlowReport {
  std::size_t vertices = 0, quads = 0;
  bool closed = false;                 // volumes are meaningful for closed surfaces only
  QualitySummary quality_before, quality_after;
  double volume_before = 0, volume_after = 0, volume_change_relative = 0;
  double area_before = 0, area_after = 0;
  std::size_t inverted_before = 0, inverted_after = 0;  // folded against the input's orientation
  double dt = 0;                       // the diffusion's base time step (length^4)
  double mean_edge_length = 0;
  std::vector<SurfaceNormalStep> normal_steps;
  NormalStop normal_stop_reason = NormalStop::off;
  // Set when the normal movement ran (denoise with normal steps): the repairs over all steps
  // (diffusion, curve smoothing) and the number of sharp curves smoothed.
  bool normal_ran = false;
  FoldRepair normal_repair, curve_repair;
  std::size_t smoothed_curves = 0;
  // With denoise on a closed surface, the common normal offset that restored the volume.
  double volume_offset = 0;
  // Vertices the normal steps held (boundary, non-manifold, the input's feature curves and
  // corners, see denoise_min_feature_edges); 0 without denoise.
  std::size_t denoise_fixed_vertices = 0;
  std::vector<MoveCounts> tangent_steps;  // one per tangent sweep
  TangentStop tangent_stop_reason = TangentStop::off;
  MoveCounts moves;                    // all tangent sweeps together
  FeatureCounts features;              // of the surface the tangent movement keeps
  double max_distance_to_input = 0, max_distance_to_input_relative = 0;  // relative: to the
  double bounding_box_diagonal = 0;                                     // input's diagonal
  // A few lines: counts, steps and why they stopped, moves, quality and volume change.
  std::string brief_report() const;
};

SurfaceFlowReport flow_surface(QuadMesh& mesh, const SurfaceFlowOptions& options);

}  // namespace hexflow

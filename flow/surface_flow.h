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
// Report (SurfaceFlowReport::to_json(), all lengths in the mesh's unit):
//   vertices, quads, closed (volumes are meaningful for closed surfaces only),
//   quality_before, quality_after      metrics' summarize(quad_mesh_quality()).to_json(),
//   volume_before, volume_after, volume_change_relative, area_before, area_after,
//   inverted_before, inverted_after    quads folded against the input surface's orientation,
//   dt, mean_edge_length,
//   normal_steps    [{dt, volume, area, largest_move, solver_iterations, solver_error, ...,
//                   repair {folding_quads, halved, held, unfolded, folded_after},
//                   largest_curve_move}],
//   normal_stop_reason  "steps", "converged", "solver failed", "off",
//   normal_repair, curve_repair  the repairs over all steps (diffusion, curve smoothing), as above,
//   smoothed_curves  sharp curves smoothed in the normal steps, volume_offset (length; with
//                   denoise on a closed surface, the common normal offset that restored the volume),
//   denoise_fixed_vertices  vertices the normal steps held (boundary, non-manifold, and the
//                   input's feature-curve and corner vertices, see denoise_min_feature_edges;
//                   0 without --denoise),
//   tangent_steps   [{kept, shortened, dropped, largest_move}], tangent_stop_reason,
//   moves           {kept, shortened, dropped, largest_move} over all tangent sweeps,
//   features        {feature_edges, curves, curve_vertices, corner_vertices},
//   max_distance_to_input, max_distance_to_input_relative (to the input's bounding-box
//   diagonal), bounding_box_diagonal.
#pragma once
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "mesh/features.h"
#include "mesh/quad_mesh.h"

namespace hexflow {

// Progress callback: stage name, step (1-based), total steps.
using ProgressFn = std::function<void(const std::string& stage, int step, int total)>;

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
  ProgressFn progress;
  void validate() const;           // throws OptionsError saying what is wrong
  // feature_angle_deg and corner_angle_deg as the options of detect_features().
  FeatureOptions feature_options() const;
};

struct SurfaceFlowReport {
  nlohmann::json to_json() const;
  nlohmann::json data;  // filled by the implementation (per-step volume, area, largest move...)
};

SurfaceFlowReport flow_surface(QuadMesh& mesh, const SurfaceFlowOptions& options);

}  // namespace hexflow

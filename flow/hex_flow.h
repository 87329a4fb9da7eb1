// Geometric flow on a hex mesh (docs/METHOD.md §6, paper §4): boundary vertices follow the surface flow
// of the boundary quad surface, interior vertices relax toward the volume-weighted mass centre of
// their hexes; every move is accepted smartly. Fields may be added.
//
// One run:
//   1. (surface.denoise) surface.normal_steps steps of surface diffusion (docs/METHOD.md §4) on a copy of
//      the boundary surface; each boundary vertex's new position is a proposal to the hex mesh;
//      with the automatic dt the time step starts at h^4 / 2 and doubles after each step up to
//      4x (smart acceptance shortens or drops what the hexes refuse);
//   2. max(surface.tangent_steps, interior_steps) full steps, each: a tangent step of the boundary
//      vertices (docs/METHOD.md §5: mass centre of the boundary ring, tangential part, projected back
//      onto the boundary surface as it was after step 1, feature curves kept, feature corners
//      fixed) while tangent steps remain, then an interior relaxation step
//      (flow/interior_relaxation.h) while interior steps remain.
// Every proposal (normal, tangent, interior) goes through smart acceptance against the hexes
// around the vertex (flow/smart_move.h): kept, shortened by halving, or dropped. With denoise,
// feature curves of two or more edges and their corners stay fixed during the diffusion.
// keep_grading (default) subtracts the smoothed offsets the input's grading implies from the
// interior and tangent targets, so a graded mesh stays graded (an addition to the paper).
// Guarantee, checked at the end: no coordinate is NaN or infinite and the number of inverted hexes
// did not rise; otherwise the mesh is restored to its input positions and FlowGuaranteeError is
// thrown (the CLI exits 1 and writes nothing).
// Lengths in the mesh's unit; the enclosed volume is that of the boundary surface (cubic units).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "flow/smart_move.h"
#include "flow/surface_flow.h"
#include "flow/tangent_relaxation.h"
#include "mesh/errors.h"
#include "mesh/hex_mesh.h"
#include "mesh/surface_domain.h"
#include "metrics/mesh_quality.h"

namespace hexflow {

// The end-of-run guarantee (no NaN, inverted hexes not increased) failed: a bug. The mesh was
// restored to its input positions.
class FlowGuaranteeError : public Error {
 public:
  using Error::Error;
};

struct HexFlowOptions {
  // Boundary movement: denoise, normal_steps, tangent_steps, dt, feature_angle_deg,
  // corner_angle_deg, tangent, tangent_step; also max_halvings, the shortening of every rejected
  // move (boundary and interior), and smart (below). With a domain, feature_angle_deg and
  // corner_angle_deg are not what finds the features (the domain's features are used, found
  // with the domain's own angles), so they must equal domain->feature_angle_deg() and
  // domain->corner_angle_deg(): validate() throws OptionsError naming surface.feature_angle_deg
  // or surface.corner_angle_deg when one differs, rather than ignoring it. Not read by the hex
  // flow in any case (surface flow only, flow_surface()): stop_tolerance,
  // denoise_min_feature_edges (the hex flow holds feature curves of two or more edges) and
  // progress (the hex flow reports through progress below).
  SurfaceFlowOptions surface;
  int interior_steps = 20;     // --interior-steps; 0 = boundary only
  double interior_step = 0.5;  // relaxation factor of the interior step, in (0, 1]
  // Keep a graded mesh graded: interior relaxation aims at the mass centre minus the smoothed
  // offset the input's grading implies (grading_offsets in flow/interior_relaxation.h, smoothed
  // grading_passes times). false: the paper's plain volume-weighted mass centre.
  bool keep_grading = true;
  int grading_passes = 6;
  bool move_boundary = true;   // false: boundary vertices stay where they are
  // The run's surface domain (docs/METHOD.md §10; not owned, built for this mesh): its boundary
  // features and exact projector replace the flow's own (surface.feature_angle_deg and
  // surface.corner_angle_deg must then equal the domain's, see above), and its pinned vertices
  // never move. Null: features detected here with surface.feature_options().
  const SurfaceDomain* domain = nullptr;
  // Smart acceptance of every move. Off when either this or surface.smart is false (plain flow;
  // the end-of-run guarantee still holds and throws if the plain flow inverts a hex).
  bool smart = true;
  // Smart acceptance also requires the ring's worst condition number not to rise (when none of
  // its hexes is inverted); false: the worst scaled Jacobian and the inverted count only.
  bool check_condition = true;
  ProgressFn progress;         // stages "normal", "flow"
  void validate() const;       // throws OptionsError (also for the domain's angles, above)
};

// One normal (surface diffusion) step of the boundary: the smart moves, the time step used
// (length^4) and the linear solve's iterations and convergence.
struct HexNormalStep {
  MoveCounts moves;
  double dt = 0;
  int solver_iterations = 0;
  bool solver_converged = true;
  NormalStepShape shape;  // how the step moved the boundary (normal_step_shape())
  bool undone = false;    // surface.stop_at_shape undid it
};

struct HexFlowReport {
  std::size_t vertices = 0, hexes = 0, boundary_vertices = 0, interior_vertices = 0;
  std::size_t colours = 0;       // colours of the interior vertices' colouring
  FeatureCounts features;        // of the boundary
  double dt = 0;                 // diffusion base time step (length^4); 0 without denoise
  int normal_steps_done = 0, tangent_steps_done = 0, interior_steps_done = 0;
  std::vector<HexNormalStep> normal_steps;  // the undone one included (its `undone` set)
  // off (no denoise), steps (all ran) or shape (surface.stop_at_shape undid the last)
  NormalStop normal_stop_reason = NormalStop::off;
  std::vector<MoveCounts> tangent_steps, interior_steps;  // one per step
  MoveCounts normal_moves, tangent_moves, interior_moves;  // totals
  // Denoising on a closed boundary: the common normal offset that restored the enclosed volume
  // at the end (length unit; 0 without denoise) and the moves it made.
  double volume_offset = 0;
  MoveCounts volume_moves;
  // Enclosed by the boundary surface (cubic units).
  double volume_before = 0, volume_after = 0, volume_change_relative = 0;
  double max_distance_to_input = 0;  // boundary vertices to the input boundary surface
  double bounding_box_diagonal = 0;
  std::size_t inverted_before = 0, inverted_after = 0;
  QualitySummary quality_before, quality_after;
  double seconds = 0;
  // A few lines: counts, steps, moves per kind, inverted and quality before and after.
  std::string brief_report() const;
};

// The whole run described above.
HexFlowReport flow_hex(HexMesh& mesh, const HexFlowOptions& options);

// flow_hex() in its parts, for benchmarks and callers that step themselves:
//   HexFlowRun run(mesh, options);            // set-up: topology, colourings, features,
//                                             // projector, quality before (validates options)
//   while (run.normal_steps_left()) run.normal_step();
//   while (run.full_steps_left()) run.full_step();
//   report = run.finish();                    // the guarantee check (throws), then the report
// The mesh must outlive the run and must not be changed by others in between.
class HexFlowRun {
 public:
  HexFlowRun(HexMesh& mesh, const HexFlowOptions& options);
  ~HexFlowRun();
  HexFlowRun(const HexFlowRun&) = delete;
  HexFlowRun& operator=(const HexFlowRun&) = delete;

  int normal_steps_left() const;  // 0 unless surface.denoise
  int full_steps_left() const;
  void normal_step();  // one surface diffusion step of the boundary, moves accepted smartly;
                       // none once normal_steps_left() is 0 (the stopping rule may end them)
  void full_step();    // one boundary tangent step (while left) and one interior step (while left)
  HexFlowReport finish();
  void restore_input();  // puts the input positions back

 private:
  void restore_volume();  // at the end of a denoising run (hex_flow.cpp)
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace hexflow

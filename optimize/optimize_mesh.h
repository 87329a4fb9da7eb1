// Local optimisation with Ceres Solver: remove every inverted element and lower the
// worst condition number, working only on patches around the bad elements.
//
// What it computes (quality values are Verdict's, metrics/, docs/METHOD.md §7):
//   1. Seeds: elements that are inverted (a corner Jacobian <= 0, or a centre-frame / scaled
//      Jacobian <= 0), degenerate, with scaled Jacobian < min_scaled_jacobian or with condition
//      number > max_condition. Patches: the seeds grown by `rings` vertex rings, merged into
//      connected patches (optimize/patches.h). Free variables: the patch's vertices whose every
//      element is in the patch and that may move (interior vertices, and unless fixed_boundary
//      the boundary ones, which slide in the tangent plane of the surface, or along a feature
//      line, and are then put back onto the surface domain; corners and pinned vertices stay).
//   2. Untangling (patches with an inverted frame): a regularised foldover-free barrier on every
//      frame, with its regularisation eps lowered between solves until no frame determinant is
//      <= 0 (optimize/untangle_cost.h; after Garanzha et al. 2021). Each solve is Ceres'
//      L-BFGS (GradientProblemSolver) on analytic gradients (optimize/frame_energy.h).
//      Patches grown from inverted elements are not size-capped: a tangled region is untangled
//      as a whole, at a cost linear in its size. With surface_tolerance > 0, boundary vertices may
//      leave the surface during untangling, held by a penalty on their squared distance to it; after
//      the solve each is put back onto the surface (or half way) wherever that breaks nothing,
//      so only the vertices that a fold of the input boundary needs stay off it (reported as
//      boundary_vertices_off_surface).
//   3. Shape: a smooth maximum (p-norm, p = 4, 8, 16) of the corner condition numbers, with a
//      guard keeping each frame's scaled Jacobian above the patch's worst, minimised with L-BFGS
//      on analytic gradients; the objective is undefined at any point that inverts a frame, so
//      the line search never steps there (optimize/condition_cost.h, frame_energy.h).
//   4. A patch's result is kept only when the patch's quality improves: fewer broken
//      (inverted, degenerate) elements; or as many, none of them newly broken, the worst broken
//      one not worse, the worst scaled Jacobian and worst condition number of the valid
//      elements not worse, and one of these three, or a smooth measure of all condition
//      numbers (sum of (kappa / kappa_worst)^8), better. Patches share no element and no free
//      vertex and are solved in parallel (OpenMP); a patch of more than max_patch_elements
//      (an untangling region) is solved alone with all threads.
//      Select -> solve is repeated. A round that improves nothing over the whole mesh (count
//      of inverted or of bad elements, worst scaled Jacobian, worst condition number) ends the
//      shape work; after it only inverted elements are worked on, with rings growing up to
//      max_rings for seeds that did not improve; a seed that failed with max_rings, and an
//      unfixable element (below), is never solved again, and is from then on judged only by its
//      count of bad corners (which may not grow); if some were given up so, the shape work runs
//      once more around them. Folds given up so are then untangled with the whole mesh as one
//      patch, and those still left by their scaled Jacobians (the guard alone on every frame,
//      inverted ones included: docs/METHOD.md §8.7). Also stops at max_rounds, max_seconds.
//      At the end, an inverted hex left with a corner whose boundary face is not convex there
//      (its Jacobian is positive only if an interior vertex crosses the boundary's plane) is
//      listed as unfixable, with that reason (only when the run ended by itself).
// Every patch is translated to its centroid and divided by its mean edge length before solving,
// and every bound is relative to the local element size, so the result does not depend on the
// mesh's units (the same mesh scaled by s gives the same result scaled by s: bit for bit when
// s is a power of two; otherwise rounding steers the non-convex solves to nearby points).
// Quads: corner Jacobians are measured against the input surface's orientation
// (quad_reference_normals, metrics/mesh_quality.h), vertices slide in the input surface's
// tangent planes (exact for a planar mesh); boundary-curve vertices slide along the boundary
// curve unless fixed_boundary.
#pragma once
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "mesh/hex_mesh.h"
#include "mesh/progress.h"
#include "mesh/quad_mesh.h"
#include "mesh/surface_domain.h"
#include "metrics/mesh_quality.h"

namespace hexflow {

struct OptimizeOptions {
  double min_scaled_jacobian = 0.2;  // elements below this are bad (patch seeds)
  double max_condition = 8.0;        // elements above this are bad
  int rings = 2;                     // patch = bad elements grown by this many vertex rings
  int max_rings = 6;                 // rings grow up to this for seeds that do not improve
  int max_patch_elements = 500;      // shape patches are not merged beyond this size
                                     // (optimize/patches.h); untangling patches have no cap
  // Boundary (docs/METHOD.md §10): by default boundary vertices slide on the surface domain
  // (corners and pinned vertices fixed, curve vertices on their curves, face vertices on the
  // surface) and every accepted position is projected exactly.
  bool fixed_boundary = false;       // --fixed-boundary: boundary vertices do not move
  double surface_tolerance = 0;      // --surface-tolerance: distance (mesh units) a boundary
                                     // vertex may keep from the surface (untangling may then
                                     // lift it off, held by a penalty); 0: exactly on it
  // --feature-angle (degrees). With a domain the domain's features are used, so it must equal
  // domain->feature_angle_deg() (validate() throws OptionsError otherwise, rather than ignoring
  // it); without one, the domain built from the mesh's own boundary uses it.
  double feature_angle_deg = 30.0;
  const SurfaceDomain* domain = nullptr;  // the run's surface domain (not owned); null: built
                                          // from the mesh's own boundary with feature_angle_deg
  // The mesh's positions as the call starts, when the caller already holds a copy of them (the
  // pipeline does): the run compares against it instead of making its own (24 bytes per
  // vertex). Must equal the mesh's points (checked; MeshError otherwise). Not owned.
  const std::vector<Vec3>* start_points = nullptr;
  // --max-seconds: budget for the whole run; none by default (infinite), so the result depends
  // only on the input and the options. A finite budget is opt-in and makes the result depend on
  // the machine's speed.
  double max_seconds = std::numeric_limits<double>::infinity();
  int max_rounds = 200;              // select -> solve rounds (a safety net: runs end by the
                                     // stopping rule long before)
  int solver_iterations = 200;       // L-BFGS iterations per solve (one eps or p value)
  bool untangle = true;              // run the untangling stage on patches with inverted frames
  // Every untangling solve patient (PatchSettings::patient, docs/METHOD.md §8.4): the patient
  // attempt of the stage with the boundary held (§8.5) sets it.
  bool patient_untangle = false;
  bool shape = true;                 // run the worst-condition stage
  // After the bad elements: raise the worst scaled Jacobian of the whole mesh until no move
  // raises it (the max-min stage, docs/METHOD.md §9), or until target_scaled_jacobian.
  bool max_min = true;
  double target_scaled_jacobian = std::numeric_limits<double>::infinity();  // none by default
  // Last: raise the average shape of the whole mesh without lowering its worst element (the
  // average stage, docs/METHOD.md §9.4).
  bool average = true;
  int threads = 0;                   // OpenMP threads (0: OpenMP's default)
  ProgressFn progress;               // stage "optimize", step = round (mesh/progress.h)
  // Called after progress at every round with what is left among the elements that can still
  // change: inverted or degenerate ones, bad ones (those included) and the worst scaled
  // Jacobian. For progress displays; it never changes the result.
  std::function<void(long broken, long bad, double worst_scaled_jacobian)> on_round;
  void validate() const;  // throws OptionsError naming the bad field
  // Is an element bad (a patch seed)? broken: inverted or degenerate.
  bool bad(bool broken, double scaled_jacobian, double condition) const {
    return broken || scaled_jacobian < min_scaled_jacobian || condition > max_condition;
  }
};

// An element that cannot be fixed with the given freedom (e.g. an inverted corner whose four
// vertices are all fixed on the boundary).
struct UnfixableElement {
  int element = -1;
  int corner = -1;
  std::string reason;
};

// Why the optimisation stopped: no bad element left that can be fixed; a round improved
// nothing; max_rounds; max_seconds; no bad element at the start.
enum class OptimizeStop { converged, no_improvement, max_rounds, max_seconds, nothing_to_do };
// "converged", "no_improvement", "max_rounds", "max_seconds", "nothing to do"
const char* to_string(OptimizeStop stop);

// Why the max-min stage (docs/METHOD.md §9) stopped: no move raised the worst, the target was
// reached, the worst is 1, a round lost too much average scaled Jacobian, or the run's limits.
enum class MaxMinStop { no_improvement, target, optimal, average, max_rounds, max_seconds };
// "no_improvement", "target", "optimal", "average", "max_rounds", "max_seconds"
const char* to_string(MaxMinStop stop);

// The surface domain's vertex counts (docs/METHOD.md §10) and settings.
struct SurfaceDomainCounts {
  std::size_t corners = 0, curve_vertices = 0, face_vertices = 0, pinned = 0,
              interior_vertices = 0;
  std::size_t reference_corners = 0, reference_curves = 0;
  bool target = false;         // a target surface (--surface) was given
  double feature_angle = 0;    // degrees
  double diagonal = 0;         // of the surface's bounding box (mesh units)
};
SurfaceDomainCounts surface_domain_counts(const SurfaceDomain& domain);

// The whole-mesh untangling of given-up folds (pass: 0 in each run of the rounds): broken
// (inverted, degenerate) elements before and after.
struct GlobalUntangle {
  int pass = 0;
  int broken_before = 0, broken_after = 0;
};

// One solve of the average stage (docs/METHOD.md §9.4).
struct AverageRun {
  enum class Objective { condition, scaled_jacobian };
  Objective objective = Objective::condition;
  bool accepted = false;
  int vertices_moved = 0;
  int pair = 1;  // the pair of solves (1, 2, ...) it belongs to
  // The mesh's average scaled Jacobian after it (as the optimiser judges elements: a
  // degenerate one counts min(sj, 0)).
  double average_scaled_jacobian = 0;
};
const char* to_string(AverageRun::Objective objective);  // "condition", "scaled_jacobian"

struct OptimizeReport {
  std::string element = "hex";  // "hex" or "quad"
  QualitySummary before, after;  // of the whole mesh
  std::size_t inverted_before = 0, inverted_after = 0;
  double worst_scaled_jacobian_before = 0, worst_scaled_jacobian_after = 0;
  double worst_condition_before = 0, worst_condition_after = 0;  // over non-inverted elements
  int rounds = 0;
  std::size_t patches_solved = 0, patches_accepted = 0;
  std::size_t vertices_moved = 0;
  double seconds = 0;
  OptimizeStop stop_reason = OptimizeStop::converged;
  std::vector<UnfixableElement> unfixable;
  // Largest distance of a moved boundary vertex from the surface (mesh units) and the same
  // relative to the mean edge length.
  double max_surface_distance = 0, max_surface_distance_relative = 0;

  // What the stages did; empty where a stage did not run.
  std::vector<GlobalUntangle> global_untangle;   // in the order they ran
  int sj_untangle_fixed = 0;  // broken elements the scaled-Jacobian untangling fixed (§8.7)
  std::optional<double> max_min_worst_before;    // worst valid scaled Jacobian at its start
  std::optional<int> max_min_rounds;             // over both passes
  std::optional<MaxMinStop> max_min_stop;        // of the last pass
  std::optional<int> passes;                     // 2 when the second pass ran
  std::optional<std::vector<AverageRun>> average_stage;
  std::optional<int> held_boundary_rounds;       // hex: the untangling with the boundary held
  // hex: "kept" or "undone" when folds were left and the patient attempt ran (docs/METHOD.md §8.5)
  std::optional<std::string> patient_attempt;
  std::optional<int> boundary_unfold_rounds;     // hex: the boundary untangled as quads first
  // Hex, surface_tolerance > 0: the soft-surface run left vertices that could not go back
  // within the tolerance without breaking elements, so the run was redone from the start with
  // the boundary exactly on the surface (docs/METHOD.md §10.2).
  std::optional<bool> exact_surface_rerun;
  // Vertices on feature curves and feature corners of the surface constraint (sliding
  // boundary; quads always).
  std::optional<int> feature_curve_vertices, feature_corner_vertices;
  // Hex meshes: the domain's counts, the moved boundary vertices, and where the boundary is:
  // boundary_vertices_off_surface (farther than max(surface_tolerance, 1e-9 of the surface's
  // diagonal)) and max_surface_distance_diagonal (relative to that diagonal).
  std::optional<SurfaceDomainCounts> surface_domain;
  std::optional<long> boundary_vertices_moved;
  std::optional<long> boundary_vertices_off_surface;
  std::optional<double> max_surface_distance_diagonal;

  // A few lines: stop reason, rounds and patches, inverted and worst values before and after.
  std::string brief_report() const;
};

OptimizeReport optimize_hex(HexMesh& mesh, const OptimizeOptions& options);
OptimizeReport optimize_quads(QuadMesh& mesh, const OptimizeOptions& options);

}  // namespace hexflow

// The patch solver behind optimize_hex / optimize_quads (optimize/optimize_mesh.h): one patch,
// untangled then shape-optimised with Ceres, judged with metrics/. Internal to optimize/;
// exposed for the tests and benchmarks of this module.
#pragma once
#include <limits>
#include <vector>

#include "mesh/types.h"
#include "optimize/patches.h"
#include "optimize/surface_constraint.h"

namespace hexflow {

// A mesh seen as elements with a fixed node count (8: hex, 4: quad on a surface).
struct ElementMeshView {
  ElementList elements;                                // hexes (8 nodes) or quads (4)
  const std::vector<Vec3>* quad_normals = nullptr;     // quads: reference normal per element
  const FreedomTable* freedom = nullptr;               // per vertex (dofs 3: free interior)
  const SurfaceConstraint* surface = nullptr;          // projects vertices with dofs 1 or 2
  const std::vector<int>* surface_index = nullptr;     // mesh vertex -> surface vertex (or -1)
  // Untangling may move surface vertices (dofs 1 and 2) off the surface, held by a penalty on
  // their distance to it; afterwards each is put back onto the surface (or part of the way)
  // wherever that adds no broken element around it and keeps the worst scaled Jacobian there
  // above min(its value, 0.1), and the result is kept only when the patch improves (hex
  // --free-boundary: a fold of the boundary itself can only be undone by leaving the surface a
  // little).
  bool soft_surface = false;
};

// Quality of one element as the judge sees it: Verdict's values; `broken` when inverted,
// degenerate or with scaled Jacobian <= 0; sj is min(sj, 0) for a degenerate element.
struct ElementJudgement {
  double sj = 1, cond = 1;
  bool broken = false;
};

ElementJudgement judge_element(const ElementMeshView& view, const std::vector<Vec3>& points,
                               int e);

// Signed Jacobian (determinant) of corner c of element e whose nodes are at p[0 .. nodes):
// hex, det of the corner's edge triple (kHexCornerNeighbors); quad, n . (e1 x e2) with n the
// element's reference normal.
double corner_jacobian(const ElementMeshView& view, int e, const Vec3* p, int c);

// Quality of a patch as the acceptance rule sees it (elements with a free vertex).
struct PatchStats {
  int broken = 0;
  int skipped_bad_corners = 0;  // non-positive corners of the elements left out of the comparison
  double sj = std::numeric_limits<double>::infinity();
  double sj_valid = std::numeric_limits<double>::infinity();  // over elements that are not broken
  double cond = 0;  // over elements that are not broken
  double sj_sum = 0;  // sum of the scaled Jacobians (of the elements that are compared)
  std::vector<double> conds;  // condition number of each element that is not broken
  std::vector<char> broken_flags;  // per local element
};

// Smooth measure of the condition numbers relative to a reference worst value k:
// sum (kappa_e / k)^8 (dominated by the worst elements, but it still sees a gain when the worst
// element itself cannot change).
double condition_measure(const PatchStats& s, double k);

struct AcceptanceRule {
  bool max_min = false;       // the max-min stage (docs/METHOD.md §9)
  double condition_cap = 0;   // max_min: the worst condition number may rise up to this
  double sj_sum_loss = 0;     // how much the sum of the scaled Jacobians may fall
  bool average = false;       // the average stage (docs/METHOD.md §9.4)
};

// The acceptance rule: is a patch's new state `a` better than its old state `b`?
// Fewer broken elements; or as many, none newly broken, the worst broken one not worse, and
//   classic: the worst valid scaled Jacobian and worst condition number not worse and one of
//            them, the worst broken element, or condition_measure better;
//   max_min: the worst valid (or broken) scaled Jacobian higher, the worst condition number at
//            most max(its old value, condition_cap);
//   average: the worst valid scaled Jacobian not lower, the worst condition number at most
//            max(its old value, condition_cap), and the sum of the scaled Jacobians higher;
//   all:     the sum of the scaled Jacobians lower by at most sj_sum_loss (the average is not
//            traded for the worst element or the condition numbers: docs/METHOD.md §9).
// Never: more non-positive corners of the skipped (unfixable) elements.
bool patch_improves(const PatchStats& a, const PatchStats& b, const AcceptanceRule& rule);

struct PatchSettings {
  bool untangle = true, shape = true;
  int untangle_iterations = 200;   // L-BFGS iterations per untangling solve (one eps value)
  int shape_iterations = 200;      // L-BFGS iterations per shape solve (one p value)
  int ceres_threads = 1;           // threads evaluating the patch's energy (large patches)
  // Budget for this patch; infinite (the default): no clock is read, the solve depends only on
  // its input.
  double seconds = std::numeric_limits<double>::infinity();
  // Soft surface (ElementMeshView::soft_surface): weight w of the penalty 1/2 w^2 d^2 on a
  // surface vertex's distance d to the surface, in the patch's normalised units (mean edge
  // length 1).
  double surface_weight = 30;
  // Max-min stage (docs/METHOD.md §9) when > 0: the shape solve's scaled-Jacobian floor is the
  // patch's worst plus this, and the acceptance rule is AcceptanceRule::max_min with
  // condition_cap.
  double sj_raise = 0;
  // The patch is the whole mesh (docs/METHOD.md §8): the untangling continuation runs until its
  // worst determinant stops rising, without the early exit of large regions (which leaves the
  // last folds to small patches).
  bool whole_mesh = false;
  double condition_cap = 0;
  double sj_average_loss = 0;  // per compared element: AcceptanceRule::sj_sum_loss / elements
  bool guard_only = false;     // max-min: the objective is the raised guard alone (no condition)
  // The average stage (docs/METHOD.md §9.4): the shape objective with p = average_p (2: the
  // sum of the squared corner condition numbers; optimize_detail::kSjAverageP: the sum of
  // 1/2 (1 - sj)^2 over the frames) under the guard at the patch's worst, up to four solves
  // (projected onto the surface between them; two without sliding vertices) while each lowers
  // its objective by 1e-3, accepted by AcceptanceRule::average.
  bool average = false;
  double average_p = 2;
  // Scaled-Jacobian untangling (docs/METHOD.md §8.7), for folds that the barrier could not
  // undo: no barrier solve; an element with an inverted frame takes the guard alone, sum over
  // its frames of 1/2 (w max(0, t - sj))^2 with t = sj_untangle_floor, which is smooth through
  // sj = 0; every other element its condition numbers and the guard, which keep its frames
  // positive; up to four solves, projected onto the surface between them. Accepted by the usual
  // rule (fewer broken elements).
  bool sj_untangle = false;
  double sj_untangle_floor = 0.1;
  // Patient untangling (docs/METHOD.md §8.4; the held stage's patient attempt, §8.5): the
  // barrier's continuation stops after 10 solves without a larger worst determinant than the
  // best solve's (the start's does not count), and a large patch does not stop early when its
  // count of non-positive frames stalls.
  bool patient = false;
};

struct PatchOutcome {
  bool solved = false;    // solve_patch ran on it
  bool accepted = false;
  int broken_before = 0, broken_after = 0;
  double sj_before = 1, sj_after = 1, cond_before = 1, cond_after = 1;
  bool small_gain = false;  // accepted but the gain is negligible
  int moved = 0;
};

// Solves one patch; on acceptance writes the new positions of its free vertices into `points`
// (the only entries it writes). `skip[e]` excludes element e from the comparison (elements
// known to be unfixable).
PatchOutcome solve_patch(const ElementMeshView& view, const Patch& patch,
                         std::vector<Vec3>& points, const std::vector<char>& skip,
                         const PatchSettings& settings);

}  // namespace hexflow

#include "optimize/optimize_mesh.h"

#include <omp.h>

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <utility>

#include "mesh/errors.h"
#include "metrics/hex_quality.h"
#include "metrics/mesh_quality.h"
#include "metrics/quad_quality.h"
#include "optimize/frame_energy.h"
#include "optimize/optimize_patches.h"
#include "optimize/patches.h"
#include "optimize/surface_constraint.h"

namespace hexflow {

void OptimizeOptions::validate() const {
  auto fail = [](const char* field, const std::string& problem, double got) {
    throw OptionsError("OptimizeOptions", field, problem + ", got " + option_value_text(got));
  };
  if (!(min_scaled_jacobian >= -1 && min_scaled_jacobian <= 1))
    fail("min_scaled_jacobian", "must be in [-1, 1]", min_scaled_jacobian);
  if (!(max_condition >= 1)) fail("max_condition", "must be >= 1", max_condition);
  if (rings < 0) fail("rings", "must be >= 0", rings);
  if (max_patch_elements < 1) fail("max_patch_elements", "must be >= 1", max_patch_elements);
  if (max_rings < rings) fail("max_rings", "must be >= rings", max_rings);
  if (!(feature_angle_deg > 0 && feature_angle_deg < 180))
    fail("feature_angle_deg", "must be in (0, 180) degrees", feature_angle_deg);
  if (!(surface_tolerance >= 0)) fail("surface_tolerance", "must be >= 0", surface_tolerance);
  if (!(target_scaled_jacobian > -1))
    fail("target_scaled_jacobian", "must be > -1", target_scaled_jacobian);
  if (!(max_seconds > 0)) fail("max_seconds", "must be > 0", max_seconds);
  if (max_rounds < 1) fail("max_rounds", "must be >= 1", max_rounds);
  if (solver_iterations < 1) fail("solver_iterations", "must be >= 1", solver_iterations);
  if (threads < 0) fail("threads", "must be >= 0", threads);
  if (domain && feature_angle_deg != domain->feature_angle_deg())
    throw OptionsError("OptimizeOptions", "feature_angle_deg",
                       "must equal the surface domain's feature_angle_deg (" +
                           option_value_text(domain->feature_angle_deg()) +
                           ") when a domain is given (its features are used), got " +
                           option_value_text(feature_angle_deg));
}

const char* to_string(OptimizeStop stop) {
  switch (stop) {
    case OptimizeStop::converged: return "converged";
    case OptimizeStop::no_improvement: return "no_improvement";
    case OptimizeStop::max_rounds: return "max_rounds";
    case OptimizeStop::max_seconds: return "max_seconds";
    case OptimizeStop::nothing_to_do: return "nothing to do";
  }
  return "converged";
}

const char* to_string(MaxMinStop stop) {
  switch (stop) {
    case MaxMinStop::no_improvement: return "no_improvement";
    case MaxMinStop::target: return "target";
    case MaxMinStop::optimal: return "optimal";
    case MaxMinStop::average: return "average";
    case MaxMinStop::max_rounds: return "max_rounds";
    case MaxMinStop::max_seconds: return "max_seconds";
  }
  return "no_improvement";
}

const char* to_string(AverageRun::Objective objective) {
  return objective == AverageRun::Objective::condition ? "condition" : "scaled_jacobian";
}

std::string OptimizeReport::brief_report() const {
  std::string s = "optimize (" + element + "): " + to_string(stop_reason) + " after " +
                  std::to_string(rounds) + " rounds, " + std::to_string(patches_accepted) + " of " +
                  std::to_string(patches_solved) + " patches kept, " +
                  std::to_string(vertices_moved) + " vertices moved\n";
  s += "  inverted: " + std::to_string(inverted_before) + " -> " + std::to_string(inverted_after) +
       ", unfixable: " + std::to_string(unfixable.size()) + "\n";
  s += "  before: " + before.brief_report() + "\n  after:  " + after.brief_report() + "\n";
  return s;
}

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Which corners' frames (corner vertex and its edge neighbours) an element has.
int corner_vertex_count(int nodes) { return nodes == 8 ? 4 : 3; }
int corner_vertex(int nodes, int c, int k) {
  if (k == 0) return c;
  if (nodes == 8) return kHexCornerNeighbors[c][k - 1];
  return k == 1 ? (c + 1) % 4 : (c + 3) % 4;
}

// Signed corner Jacobian of element e's corner c.
double corner_det(const ElementMeshView& view, const std::vector<Vec3>& pts, int e, int c) {
  const int n = view.elements.nodes;
  const int* ev = view.elements.element(e);
  Vec3 p[8];
  for (int k = 0; k < n; ++k) p[k] = pts[ev[k]];
  return corner_jacobian(view, e, p, c);
}

// Every element of the view judged, in parallel (each entry depends on its own element only).
void judge_elements(const ElementMeshView& view, const std::vector<Vec3>& points, int threads,
                    std::vector<ElementJudgement>& judged) {
  const long ne = static_cast<long>(view.elements.size);
  judged.resize(ne);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (long e = 0; e < ne; ++e) judged[e] = judge_element(view, points, static_cast<int>(e));
}

// Mean of the judged scaled Jacobians (degenerate elements at min(sj, 0)), summed in element
// order, so the same bits on any thread count.
double mean_judged_sj(const std::vector<ElementJudgement>& judged) {
  double sum = 0;
  for (const ElementJudgement& j : judged) sum += j.sj;
  return judged.empty() ? 0.0 : sum / static_cast<double>(judged.size());
}

// One round's solves (docs/METHOD.md §12): the seeds' patches (optimize/patches.h) in batches of
// disjoint patches. `first` (broken seeds) go first, in patches of any size (untangling with
// L-BFGS costs time linear in the patch size, and a tangled region can only be untangled as a
// whole); then `second`, in patches of at most max_patch_elements (small patches, so that one
// element that cannot improve does not block the gains around others). Seeds whose patch would
// overlap a full one wait for the next batch (and are solved then if still_seed says so).
// Patches of a batch share no element and no free vertex: the small ones are solved in
// parallel, one per thread, and each writes only its own free vertices, so the result does not
// depend on the number of threads or on the order in which the threads finish. The large ones
// (untangling regions) are solved one after the other, each by all threads, untangled only
// (their bad elements then get small shape patches of their own, which cost far less than a
// shape solve over the whole region). `outcome` is called for every solved patch, in patch
// order, after its batch.
void solve_batches(const ElementMeshView& view, std::vector<Vec3>& points,
                   const Csr& vertex_elements, const std::vector<char>& movable,
                   std::vector<int> first, std::vector<int> second, int rings,
                   const OptimizeOptions& options, const PatchSettings& settings, int threads,
                   Clock::time_point t0, const std::vector<char>& skip,
                   const std::function<bool(int)>& still_seed,
                   const std::function<void(const Patch&, const PatchOutcome&)>& outcome,
                   OptimizeReport& report) {
  const ElementList& ev = view.elements;
  std::vector<int> pending = std::move(first);
  bool untangle_batch = !pending.empty();
  if (pending.empty()) pending.swap(second);
  const std::size_t large = static_cast<std::size_t>(options.max_patch_elements);
  while (!pending.empty() && seconds_since(t0) < options.max_seconds) {
    const std::size_t cap = untangle_batch ? std::numeric_limits<std::size_t>::max() : large;
    PatchSelection sel = build_patches(ev, vertex_elements, movable, pending, rings, cap);
    std::vector<Patch>& patches = sel.patches;
    std::stable_sort(patches.begin(), patches.end(), [](const Patch& a, const Patch& b) {
      return a.elements.size() > b.elements.size();
    });
    std::vector<PatchOutcome> outcomes(patches.size());
    const long np = static_cast<long>(patches.size());
    for (long i = 0; i < np; ++i) {
      if (patches[i].elements.size() <= large) continue;
      PatchSettings s = settings;
      s.shape = false;
      s.ceres_threads = threads;
      s.seconds = options.max_seconds - seconds_since(t0);
      if (s.seconds > 0) outcomes[i] = solve_patch(view, patches[i], points, skip, s);
    }
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (long i = 0; i < np; ++i) {
      if (patches[i].elements.size() > large) continue;
      PatchSettings s = settings;
      s.ceres_threads = 1;
      s.seconds = options.max_seconds - seconds_since(t0);
      if (s.seconds > 0) outcomes[i] = solve_patch(view, patches[i], points, skip, s);
    }
    for (long i = 0; i < np; ++i) {
      if (!outcomes[i].solved) continue;  // not reached within the time budget
      ++report.patches_solved;
      if (outcomes[i].accepted) ++report.patches_accepted;
      outcome(patches[i], outcomes[i]);
    }
    pending.clear();
    for (int e : sel.deferred)
      if (still_seed(e)) pending.push_back(e);
    if (pending.empty() && untangle_batch) {
      untangle_batch = false;
      for (int e : second)
        if (still_seed(e)) pending.push_back(e);
    }
  }
}

// The whole mesh as one patch: every element with a movable vertex, its vertices, the movable
// ones free (the global untangling and the average stage).
Patch whole_mesh_patch(const ElementMeshView& view, const std::vector<char>& movable) {
  const int n = view.elements.nodes;
  const ElementList& ev = view.elements;
  const long ne = static_cast<long>(ev.size);
  Patch whole;
  std::vector<char> in(movable.size(), 0);
  for (long e = 0; e < ne; ++e) {
    bool any = false;
    for (int k = 0; k < n; ++k) any = any || movable[ev(e, k)];
    if (!any) continue;
    whole.elements.push_back(static_cast<int>(e));
    for (int k = 0; k < n; ++k) in[ev(e, k)] = 1;
  }
  for (std::size_t v = 0; v < movable.size(); ++v)
    if (in[v]) {
      whole.vertices.push_back(static_cast<int>(v));
      if (movable[v]) whole.free_vertices.push_back(static_cast<int>(v));
    }
  return whole;
}

// Scaled-Jacobian untangling (docs/METHOD.md §8.7): the folds in `folds` (broken elements that
// neither local patches nor the whole mesh's barrier could undo) as seeds of patches of 1, 2,
// ..., max_rings vertex rings (overlapping ones merged; disjoint ones solved in parallel, so the
// result does not depend on the thread count), solved with the guard alone on every frame,
// inverted ones included; a seed is solved again with one ring more while it is broken.
// Returns how many broken elements fewer there are.
int untangle_by_scaled_jacobian(const ElementMeshView& view, std::vector<Vec3>& points,
                                const Csr& vertex_elements, const std::vector<char>& movable,
                                const std::vector<char>& skip, const std::vector<char>& folds,
                                const OptimizeOptions& options, int threads,
                                Clock::time_point t0, OptimizeReport& report) {
  const long ne = static_cast<long>(view.elements.size);
  auto broken = [&](int e) { return judge_element(view, points, e).broken; };
  std::vector<ElementJudgement> judged;
  auto count = [&]() {
    judge_elements(view, points, threads, judged);
    return static_cast<int>(std::count_if(judged.begin(), judged.end(),
                                          [](const ElementJudgement& j) { return j.broken; }));
  };
  // The folds are in the comparison (and their frames in the objective).
  std::vector<char> local_skip = skip;
  for (long e = 0; e < ne; ++e)
    if (folds[e]) local_skip[e] = 0;
  PatchSettings settings;
  settings.untangle = false;
  settings.sj_untangle = true;
  settings.shape_iterations = options.solver_iterations;
  const int before = count();
  for (int rings = 1; rings <= options.max_rings; ++rings) {
    std::vector<int> seeds;
    for (long e = 0; e < ne; ++e)
      if (folds[e] && broken(static_cast<int>(e))) seeds.push_back(static_cast<int>(e));
    if (seeds.empty() || seconds_since(t0) >= options.max_seconds) break;
    solve_batches(view, points, vertex_elements, movable, std::move(seeds), {}, rings, options,
                  settings, threads, t0, local_skip, broken, [](const Patch&, const PatchOutcome&) {},
                  report);
  }
  return before - count();
}

// The largest patch solved as one problem by the average stage and the global max-min rounds
// (docs/METHOD.md §9.5); larger ones are solved in blocks, so that the solver's memory (about
// 2.5 kB per element) stops growing with the mesh.
constexpr std::size_t kMaxSolveElements = 65536;
// The average stage's pairs of solves (docs/METHOD.md §9.4): another pair while the last one
// raised the average scaled Jacobian by more than kAverageRepeatGain, at most kMaxAveragePairs.
constexpr double kAverageRepeatGain = 5e-4;
constexpr int kMaxAveragePairs = 10;

// The main loop shared by hexes and quads; `report` gets rounds, patches, stop reason. The
// global max-min rounds may let the worst condition number rise up to global_condition_factor
// times max(max_condition, its value when they start).
void run_rounds(const ElementMeshView& view, std::vector<Vec3>& points, const Csr& vertex_elements,
                const OptimizeOptions& options, OptimizeReport& report, Clock::time_point t0,
                double global_condition_factor) {
  const int n = view.elements.nodes;
  const ElementList& ev = view.elements;
  const long ne = static_cast<long>(ev.size);
  const std::vector<char> movable = view.freedom->movable();

  // Elements that no move can fix: a non-positive corner whose vertices are all fixed.
  std::vector<char> skip(ne, 0), frozen(ne, 0);
  for (long e = 0; e < ne; ++e) {
    bool any = false;
    for (int k = 0; k < n; ++k) any = any || movable[ev(e, k)];
    frozen[e] = !any;
    const int corners = n;
    for (int c = 0; c < corners; ++c) {
      bool fixed = true;
      for (int k = 0; k < corner_vertex_count(n); ++k)
        fixed = fixed && !movable[ev(e, corner_vertex(n, c, k))];
      if (fixed && corner_det(view, points, static_cast<int>(e), c) <= 0) {
        skip[e] = 1;
        UnfixableElement u;
        u.element = static_cast<int>(e);
        u.corner = c;
        std::string ids;
        for (int k = 0; k < corner_vertex_count(n); ++k)
          ids += (k ? ", " : "") + std::to_string(ev(e, corner_vertex(n, c, k)));
        u.reason = std::string(n == 8 ? "hex " : "quad ") + std::to_string(e) + ": corner " +
                   std::to_string(c) + " has a Jacobian <= 0 and all its vertices (" + ids +
                   ") are fixed" + (options.fixed_boundary ? " on the boundary" : "") +
                   ", so no move of the free vertices can fix it" +
                   (options.fixed_boundary ? " (try without --fixed-boundary)" : "");
        report.unfixable.push_back(u);
        break;
      }
    }
  }

  const int threads = options.threads > 0 ? options.threads : omp_get_max_threads();
  auto is_bad = [&](const ElementJudgement& j) { return options.bad(j.broken, j.sj, j.cond); };
  std::vector<int> stalled_at(ne, -1);
  int rings = options.rings;
  report.stop_reason = OptimizeStop::converged;
  std::vector<ElementJudgement> judged(ne);
  // Global state after each round, over the elements that can change (not frozen, not
  // unfixable): a round that improves none of these ends the shape work.
  struct RoundState {
    int broken = 0;
    long bad = 0;
    double sj = std::numeric_limits<double>::infinity(), cond = 0;
  };
  auto state_of = [&]() {
    RoundState s;
    for (long e = 0; e < ne; ++e) {
      if (frozen[e] || skip[e]) continue;
      const ElementJudgement& j = judged[e];
      s.broken += j.broken;
      s.bad += is_bad(j);
      s.sj = std::min(s.sj, j.sj);
      if (!j.broken) s.cond = std::max(s.cond, j.cond);
    }
    return s;
  };
  auto improved = [](const RoundState& a, const RoundState& b) {
    return a.broken < b.broken || a.bad < b.bad || a.sj > b.sj + 1e-4 ||
           a.cond < b.cond * (1 - 1e-3);
  };
  // After a round without improvement only broken (inverted) elements are worked on, with
  // growing rings; a seed that failed with max_rings is never solved again.
  bool broken_only = false;
  bool round_done = false;
  long given_up = 0;            // broken seeds given up at max_rings (then judged as skip)
  bool shape_reopened = false;
  RoundState last;
  int round = 0;
  std::vector<char> gave_up(ne, 0);  // skip set because max_rings failed (not proven unfixable)
  for (int global_pass = 0;; ++global_pass) {
  while (true) {
    if (round >= options.max_rounds) {
      report.stop_reason = OptimizeStop::max_rounds;
      break;
    }
    if (seconds_since(t0) >= options.max_seconds) {
      report.stop_reason = OptimizeStop::max_seconds;
      break;
    }
    judge_elements(view, points, threads, judged);
    const RoundState state = state_of();
    auto broken_left = [&]() {  // broken elements that may still be solved (at some ring)
      for (long e = 0; e < ne; ++e)
        if (judged[e].broken && !frozen[e] && !skip[e] && stalled_at[e] < options.max_rings)
          return true;
      return false;
    };
    // When folds were given up during the broken-only phase (skip set at max_rings), the shape
    // work around them runs once more: they no longer block it.
    auto reopen_shape = [&]() {
      if (shape_reopened || given_up == 0 || !options.shape) return false;
      shape_reopened = true;
      broken_only = false;
      rings = options.rings;
      for (long e = 0; e < ne; ++e)
        if (!judged[e].broken) stalled_at[e] = -1;
      return true;
    };
    if (round_done) {
      round_done = false;
      if (!improved(state, last)) {
        broken_only = true;
        if (!broken_left()) {
          if (reopen_shape()) continue;
          report.stop_reason = OptimizeStop::no_improvement;
          break;
        }
      }
    }
    last = state;
    std::vector<int> seeds;
    bool any_candidate = false;
    for (long e = 0; e < ne; ++e) {
      const ElementJudgement& j = judged[e];
      if (!is_bad(j) || frozen[e] || skip[e]) continue;
      if (broken_only && !j.broken) continue;
      any_candidate = true;
      if (stalled_at[e] < rings) seeds.push_back(static_cast<int>(e));
    }
    if (!any_candidate) {
      if (broken_only && reopen_shape()) continue;
      if (report.rounds == 0) report.stop_reason = OptimizeStop::nothing_to_do;
      else if (broken_only) report.stop_reason = OptimizeStop::no_improvement;
      break;
    }
    if (seeds.empty()) {
      // Every candidate failed with the current rings: larger patches, for broken ones only.
      if (rings >= options.max_rings || !broken_left()) {
        if (reopen_shape()) continue;
        report.stop_reason = OptimizeStop::no_improvement;
        break;
      }
      ++rings;
      broken_only = true;
      continue;
    }
    ++round;
    round_done = true;
    report.rounds = round;
    if (options.progress) options.progress("optimize", round, options.max_rounds);
    if (options.on_round) options.on_round(state.broken, state.bad, state.sj);
    // Worst first: broken elements, then by scaled Jacobian, then by condition number.
    std::sort(seeds.begin(), seeds.end(), [&](int a, int b) {
      const ElementJudgement &ja = judged[a], &jb = judged[b];
      if (ja.broken != jb.broken) return ja.broken > jb.broken;
      const bool sa = ja.sj < options.min_scaled_jacobian, sb = jb.sj < options.min_scaled_jacobian;
      if (sa != sb) return sa;
      if (sa && ja.sj != jb.sj) return ja.sj < jb.sj;
      if (ja.cond != jb.cond) return ja.cond > jb.cond;
      return a < b;
    });
    // Batches: patches that do not overlap are solved together; seeds whose patch would
    // overlap a full one wait for the next batch. The broken seeds go first, in patches of any
    // size (untangling with L-BFGS costs time linear in the patch size, and a tangled region
    // can only be untangled as a whole); then the others, in patches of at most
    // max_patch_elements (small patches, so that one element that cannot improve does not
    // block the gains around others).
    std::vector<int> pending, later;
    for (int e : seeds) (judged[e].broken ? pending : later).push_back(e);
    PatchSettings settings;
    settings.untangle = options.untangle;
    settings.patient = options.patient_untangle;
    settings.shape = options.shape;
    settings.untangle_iterations = options.solver_iterations;
    settings.shape_iterations = options.solver_iterations;
    // A patch's average scaled Jacobian may fall by at most this for a better worst condition
    // number (docs/METHOD.md §9: the average is not traded for the worst elements).
    settings.sj_average_loss = 5e-4;
    auto still_seed = [&](int e) {
      return is_bad(judge_element(view, points, e)) && stalled_at[e] < rings;
    };
    auto outcome = [&](const Patch& patch, const PatchOutcome& o) {
      if (o.accepted && !o.small_gain) return;
      for (int s : patch.seeds) {
        stalled_at[s] = rings;
        // A broken element that the largest patches could not fix is from now on judged
        // like an unfixable one (its bad corners may not grow; it does not block the shape
        // work on the valid elements around it).
        if (rings >= options.max_rings && !skip[s] && judge_element(view, points, s).broken) {
          skip[s] = 1;
          gave_up[s] = 1;
          ++given_up;
        }
      }
    };
    solve_batches(view, points, vertex_elements, movable, std::move(pending), std::move(later),
                  rings, options, settings, threads, t0, skip, still_seed, outcome, report);
  }
  // Folds that no local patch could undo (given up at max_rings): local patches cannot make
  // room for them. The whole mesh is then untangled at once (docs/METHOD.md §8: the barrier
  // with its eps continuation on every frame of the mesh, every movable vertex free), with
  // those folds back in the energy; if that removes folds, the local rounds run again from
  // there (once). The folds still left after that are untangled by their scaled Jacobians
  // (the last resort, §8.7), the local rounds again after each step that removes some.
  if (given_up == 0 || !options.untangle ||
      report.stop_reason == OptimizeStop::max_rounds || report.stop_reason == OptimizeStop::max_seconds)
    break;
  // The given-up folds are solved again like any broken element.
  auto release_given_up = [&]() {
    for (long e = 0; e < ne; ++e)
      if (gave_up[e]) skip[e] = gave_up[e] = 0;
  };
  // The local rounds start again (after folds were removed by a global or last-resort step).
  auto restart_rounds = [&]() {
    release_given_up();
    broken_only = false;
    round_done = false;
    given_up = 0;
    shape_reopened = false;
    rings = options.rings;
    std::fill(stalled_at.begin(), stalled_at.end(), -1);
    report.stop_reason = OptimizeStop::converged;
  };
  // The last resort (docs/METHOD.md §8.7): the folds left, untangled by their scaled
  // Jacobians; the local rounds run again from there while that removes folds.
  auto last_resort = [&]() {
    const int fixed = untangle_by_scaled_jacobian(view, points, vertex_elements, movable, skip,
                                                  gave_up, options, threads, t0, report);
    report.sj_untangle_fixed += fixed;
    if (fixed == 0) return false;
    restart_rounds();
    return true;
  };
  if (global_pass >= 1) {
    if (last_resort()) continue;
    break;
  }
  release_given_up();
  const Patch whole = whole_mesh_patch(view, movable);
  PatchSettings gs;
  gs.shape = false;
  gs.whole_mesh = true;
  gs.patient = options.patient_untangle;
  gs.untangle_iterations = options.solver_iterations;
  gs.ceres_threads = threads;
  gs.seconds = options.max_seconds - seconds_since(t0);
  ++round;
  report.rounds = round;
  const PatchOutcome go = solve_patch(view, whole, points, skip, gs);
  ++report.patches_solved;
  report.patches_accepted += go.accepted;
  report.global_untangle.push_back({global_pass, go.broken_before, go.broken_after});
  if (!go.accepted || go.broken_after >= go.broken_before) {
    // Nothing gained: the given-up folds are judged as before.
    for (long e = 0; e < ne; ++e)
      if (!skip[e] && !frozen[e] && judge_element(view, points, static_cast<int>(e)).broken &&
          stalled_at[e] >= options.max_rings)
        skip[e] = gave_up[e] = 1;
    if (last_resort()) continue;
    break;
  }
  restart_rounds();
  }
  const bool ended_by_itself = report.stop_reason == OptimizeStop::converged ||
                               report.stop_reason == OptimizeStop::no_improvement ||
                               report.stop_reason == OptimizeStop::nothing_to_do;
  if (!options.shape || !options.max_min || !ended_by_itself) return;

  // Max-min stage (docs/METHOD.md §9): the thresholds were where to start; now the worst
  // scaled Jacobian of the valid elements is raised until no move raises it. Each round takes
  // patches around the elements within min(kBand, (1 - worst) / 2) of the current worst (worst
  // first) and solves them with the guard's floor raised kRaise above each patch's worst; a
  // patch is kept when its worst rises without a newly broken element and without its worst
  // condition number going above max(its old value, max_condition, the mesh's worst). The
  // objective is the condition numbers' smooth maximum with the raised guard; a round that
  // raises the mesh's worst by less than kMinGain switches to the guard alone (docs/METHOD.md
  // §9), and one more such round grows the rings by one (up to rings + 2) and switches back;
  // then the stage ends ("no_improvement"). Also ends at target_scaled_jacobian ("target"), at a
  // worst of 1 ("optimal"), max_rounds, max_seconds (OptimizeReport::max_min_stop).
  constexpr double kBand = 0.02, kRaise = 0.05, kMinGain = 1e-4;
  // A band of seeds above the worst, at most half the distance left to 1.
  auto narrowed_band = [](double band, double worst) {
    return std::min(band, 0.5 * (1 - worst));
  };
  // The average scaled Jacobian is not traded for the worst: a patch's average may fall by at
  // most kPatchAverageLoss, the mesh's by at most kAverageLoss over the whole stage (a round
  // that goes beyond it is undone and ends the stage: "average").
  constexpr double kPatchAverageLoss = 2e-3, kAverageLoss = 2.5e-3;
  const int mm_max_rings = std::min(options.max_rings, options.rings + 2);
  int mm_rings = options.rings;
  bool guard_only = false;  // the objective: the condition numbers with the raised guard, or
                            // the guard alone (tried when the first stops raising the worst)
  auto worst_valid = [&](double* cond) {
    double w = std::numeric_limits<double>::infinity();
    double k = 0;
    for (long e = 0; e < ne; ++e)
      if (!frozen[e] && !skip[e] && !judged[e].broken) {
        w = std::min(w, judged[e].sj);
        k = std::max(k, judged[e].cond);
      }
    if (cond) *cond = k;
    return w;
  };
  auto judge_all = [&]() { judge_elements(view, points, threads, judged); };
  auto average_sj = [&]() { return mean_judged_sj(judged); };
  judge_all();
  const double mm_average = average_sj();
  report.max_min_worst_before = worst_valid(nullptr);
  int mm_rounds = 0;
  MaxMinStop mm_stop = MaxMinStop::no_improvement;
  while (true) {
    if (round >= options.max_rounds) {
      report.stop_reason = OptimizeStop::max_rounds;
      mm_stop = MaxMinStop::max_rounds;
      break;
    }
    if (seconds_since(t0) >= options.max_seconds) {
      report.stop_reason = OptimizeStop::max_seconds;
      mm_stop = MaxMinStop::max_seconds;
      break;
    }
    double kworst = 0;
    const double worst = worst_valid(&kworst);
    if (!std::isfinite(worst)) break;
    if (worst >= options.target_scaled_jacobian) {
      mm_stop = MaxMinStop::target;
      break;
    }
    if (worst >= 1 - 1e-12) {  // every element is a parallelepiped of right angles
      mm_stop = MaxMinStop::optimal;
      break;
    }
    // Near the optimum the band narrows with the distance left to 1: on a mesh whose worst is
    // 0.9999 a fixed band of 0.02 would seed every element, and each round would solve
    // patches over the whole mesh for gains of 1e-4 (docs/METHOD.md §9).
    const double band = narrowed_band(kBand, worst);
    std::vector<int> seeds;
    for (long e = 0; e < ne; ++e)
      if (!frozen[e] && !skip[e] && !judged[e].broken && judged[e].sj <= worst + band)
        seeds.push_back(static_cast<int>(e));
    std::stable_sort(seeds.begin(), seeds.end(),
                     [&](int a, int b) { return judged[a].sj < judged[b].sj; });
    ++round;
    ++mm_rounds;
    report.rounds = round;
    if (options.progress) options.progress("optimize", round, options.max_rounds);
    if (options.on_round) {
      long broken = 0, bad = 0;
      for (long e = 0; e < ne; ++e)
        if (!frozen[e] && !skip[e]) {
          broken += judged[e].broken;
          bad += is_bad(judged[e]);
        }
      options.on_round(broken, bad, worst);
    }
    PatchSettings settings;
    settings.untangle = false;
    settings.shape = true;
    settings.shape_iterations = options.solver_iterations;
    settings.sj_raise = kRaise;
    settings.condition_cap = std::max(options.max_condition, kworst);
    settings.sj_average_loss = kPatchAverageLoss;
    settings.guard_only = guard_only;
    const std::vector<Vec3> round_start = points;
    auto still_seed = [&](int e) {
      const ElementJudgement j = judge_element(view, points, e);
      return !j.broken && j.sj <= worst + band;
    };
    solve_batches(view, points, vertex_elements, movable, {}, std::move(seeds), mm_rings, options,
                  settings, threads, t0, skip, still_seed,
                  [](const Patch&, const PatchOutcome&) {}, report);
    judge_all();
    if (average_sj() < mm_average - kAverageLoss) {  // the round spent more than the budget
      points = round_start;
      judge_all();
      mm_stop = MaxMinStop::average;
      break;
    }
    if (worst_valid(nullptr) < worst + kMinGain) {
      if (!guard_only) {
        guard_only = true;
        continue;
      }
      if (mm_rings >= mm_max_rings) break;
      guard_only = false;
      ++mm_rings;
    }
  }
  // Global rounds (docs/METHOD.md §9): when small patches stall, the worst elements are often a
  // band (a layer of thin hexes) in which raising one lowers its neighbour. Then every element
  // within kGlobalBand of the worst, grown by the rings, is solved at once (one patch per
  // connected region, no size cap, all threads), the guard's floor raised kRaise above the
  // region's worst: the continuation of a target scaled Jacobian over the whole band.
  // In the pass whose condition cap is plain (the second, or the only one with a time budget),
  // a round that no longer raises the worst halves the raise, down to kMinGlobalRaise, before
  // the rounds end: a target the region cannot reach spreads its shortfall over the band
  // instead of lifting the worst, and a nearer one may still be reached (docs/METHOD.md §9.3).
  // A round of a halved step that does not raise the worst is undone (it would spend the
  // average for nothing).
  constexpr double kGlobalBand = 0.1, kMinGlobalRaise = 0.005;
  double global_raise = kRaise;
  // Their cap is a multiple of the worst condition number as they start (one taken from each
  // round's own worst would compound, round after round: on mount2 it reached 299).
  double global_start_condition = 0;
  worst_valid(&global_start_condition);
  while (mm_stop == MaxMinStop::no_improvement) {
    if (round >= options.max_rounds || seconds_since(t0) >= options.max_seconds) break;
    const double worst = worst_valid(nullptr);
    if (!std::isfinite(worst) || worst >= options.target_scaled_jacobian || worst >= 1 - 1e-12)
      break;
    const double band = narrowed_band(kGlobalBand, worst);
    std::vector<int> seeds;
    for (long e = 0; e < ne; ++e)
      if (!frozen[e] && !skip[e] && !judged[e].broken && judged[e].sj <= worst + band)
        seeds.push_back(static_cast<int>(e));
    std::stable_sort(seeds.begin(), seeds.end(),
                     [&](int a, int b) { return judged[a].sj < judged[b].sj; });
    ++round;
    ++mm_rounds;
    report.rounds = round;
    PatchSelection sel = build_patches(view.elements, vertex_elements, movable, seeds,
                                       mm_rings, std::numeric_limits<std::size_t>::max());
    PatchSettings settings;
    settings.untangle = false;
    settings.shape = true;
    settings.shape_iterations = 4 * options.solver_iterations;
    settings.sj_raise = global_raise;
    settings.condition_cap =
        global_condition_factor * std::max(options.max_condition, global_start_condition);
    {
      // The round may spend what is left of the stage's average budget, shared out over the
      // patches' elements.
      std::size_t in_patches = 0;
      for (const Patch& patch : sel.patches) in_patches += patch.elements.size();
      const double left = (average_sj() - (mm_average - kAverageLoss)) * static_cast<double>(ne);
      settings.sj_average_loss =
          in_patches ? std::max(0.0, left) / static_cast<double>(in_patches) : 0.0;
    }
    settings.guard_only = true;
    settings.ceres_threads = threads;
    const std::vector<Vec3> round_start = points;
    for (Patch& patch : sel.patches) {
      // A region of more than kMaxSolveElements elements is solved in blocks, two sweeps.
      std::vector<std::vector<Patch>> sweeps;
      if (patch.elements.size() > kMaxSolveElements) {
        for (int shift = 0; shift < 2; ++shift)
          sweeps.push_back(split_patch(view.elements, points, patch,
                                       kMaxSolveElements, shift));
        patch = Patch();  // its blocks hold it now
      } else {
        sweeps.emplace_back();
        sweeps.back().push_back(std::move(patch));
      }
      for (const std::vector<Patch>& blocks : sweeps)
        for (const Patch& block : blocks) {
          settings.seconds = options.max_seconds - seconds_since(t0);
          if (!(settings.seconds > 0) || block.free_vertices.empty()) continue;
          const PatchOutcome o = solve_patch(view, block, points, skip, settings);
          ++report.patches_solved;
          if (o.accepted) ++report.patches_accepted;
        }
    }
    judge_all();
    if (average_sj() < mm_average - kAverageLoss) {
      points = round_start;
      judge_all();
      mm_stop = MaxMinStop::average;
      break;
    }
    if (worst_valid(nullptr) < worst + kMinGain) {
      if (global_raise < kRaise) {  // a smaller step kept only when it raised the worst
        points = round_start;
        judge_all();
      }
      if (global_condition_factor != 1.0 || global_raise <= kMinGlobalRaise) break;
      global_raise = std::max(kMinGlobalRaise, 0.5 * global_raise);
    }
  }
  report.max_min_rounds = mm_rounds;
  report.max_min_stop = mm_stop;
}

// Broken (inverted, degenerate) elements of the view.
long count_broken(const ElementMeshView& view, const std::vector<Vec3>& points) {
  const long ne = static_cast<long>(view.elements.size);
  long broken = 0;
  for (long e = 0; e < ne; ++e) broken += judge_element(view, points, static_cast<int>(e)).broken;
  return broken;
}

// Two passes (docs/METHOD.md §9): the global max-min rounds of the first may raise the worst
// condition number (up to 4 times; not with a time budget) for a higher worst scaled Jacobian;
// the second pass starts again from the bad elements, so its shape rounds bring the condition
// numbers down again without lowering any patch's worst scaled Jacobian, and its max-min stage
// goes on from there without raising the worst condition number any more. Rounds add up; max_rounds and max_seconds hold for each pass and for the
// whole run respectively. The second pass finds the same unfixable elements again (listed once).
// No second pass while broken elements are left.
void run_passes(const ElementMeshView& view, std::vector<Vec3>& points, const Csr& vertex_elements,
                const OptimizeOptions& options, OptimizeReport& report, Clock::time_point t0) {
  // With a time budget the second pass may not get to run: then the condition numbers may not
  // rise in the first.
  const double first_factor = std::isfinite(options.max_seconds) ? 1.0 : 4.0;
  run_rounds(view, points, vertex_elements, options, report, t0, first_factor);
  const int mm_rounds = report.max_min_rounds.value_or(0);
  if (!options.shape || !options.max_min || mm_rounds == 0 ||
      report.max_min_stop == MaxMinStop::target || report.max_min_stop == MaxMinStop::optimal)
    return;
  // Not while broken elements are left: the second pass would repeat every untangling attempt
  // that failed in the first (on the bunny, 45 inverted of which 17 stay, it doubled a run of
  // minutes).
  if (count_broken(view, points) > 0) return;
  const int rounds = report.rounds;
  std::vector<UnfixableElement> unfixable = report.unfixable;
  run_rounds(view, points, vertex_elements, options, report, t0, 1.0);
  for (std::size_t i = unfixable.size(); i < report.unfixable.size(); ++i) {
    const UnfixableElement& u = report.unfixable[i];
    bool seen = false;
    for (const UnfixableElement& w : unfixable) seen = seen || (w.element == u.element && w.corner == u.corner);
    if (!seen) unfixable.push_back(u);
  }
  report.unfixable = std::move(unfixable);
  report.rounds += rounds;
  report.max_min_rounds = mm_rounds + report.max_min_rounds.value_or(0);
  report.passes = 2;
}

void fill_summary(OptimizeReport& r, const QualitySummary& s, bool before) {
  const double worst_cond = s.condition.worst_valid;
  if (before) {
    r.before = s;
    r.inverted_before = s.inverted;
    r.worst_scaled_jacobian_before = s.scaled_jacobian.worst;
    r.worst_condition_before = worst_cond;
  } else {
    r.after = s;
    r.inverted_after = s.inverted;
    r.worst_scaled_jacobian_after = s.scaled_jacobian.worst;
    r.worst_condition_after = worst_cond;
  }
}

// Inverted hexes that holding the boundary makes hopeless (added to report.unfixable, unless
// already there): a corner with a Jacobian <= 0 whose frame has one movable vertex w, an edge
// neighbour of the corner vertex c, with c and the other two fixed. Its Jacobian is affine in
// w: D = g . (w - c), g the cross product of the two fixed edges. When g points outward (its
// angle with the outward boundary normal at c is below 60 degrees: the boundary face is not
// convex at c, or folds there), D > 0 needs w on the outer side of the plane through c normal
// to g, i.e. beyond the boundary nearby. Run after an optimisation that ended by itself, for
// the report. (Run before it,
// to keep such folds out of the untangling energy, it left 5 of the molecule's 89 inverted
// instead of 2: near a non-convex boundary the test is not a proof.)
void diagnose_left_inverted(const HexMesh& mesh, const FreedomTable& freedom,
                            bool boundary_moves, OptimizeReport& report) {
  const HexTopology& topo = mesh.topology();
  const std::vector<Vec3>& p = mesh.points();
  std::vector<char> listed(mesh.num_hexes(), 0);
  for (const UnfixableElement& u : report.unfixable) listed[u.element] = 1;
  const std::vector<Vec3> outward = quad_normal_sums(p, topo.boundary_faces);
  for (std::size_t h = 0; h < mesh.num_hexes(); ++h) {
    if (listed[h]) continue;
    const Hex& H = mesh.hex(static_cast<int>(h));
    for (int c = 0; c < 8; ++c) {
      Eigen::Matrix3d J;
      int movable = 0, k_free = -1;
      for (int k = 0; k < 3; ++k) {
        const int w = H[kHexCornerNeighbors[c][k]];
        J.col(k) = p[w] - p[H[c]];
        if (freedom.dofs(w) > 0) ++movable, k_free = k;
      }
      if (freedom.dofs(H[c]) > 0 || movable != 1 || J.determinant() > 0) continue;
      const Vec3 g = J.col((k_free + 1) % 3).cross(J.col((k_free + 2) % 3));
      const Vec3& n = outward[H[c]];
      if (!(n.squaredNorm() > 0) || !(g.dot(n) > 0.5 * g.norm() * n.norm())) continue;
      UnfixableElement u;
      u.element = static_cast<int>(h);
      u.corner = c;
      const int w = H[kHexCornerNeighbors[c][k_free]];
      u.reason = "hex " + std::to_string(h) + ": corner " + std::to_string(c) + " (vertex " +
                 std::to_string(H[c]) + ") has a Jacobian <= 0 and its boundary face is not " +
                 "convex there: the Jacobian is positive only if interior vertex " +
                 std::to_string(w) + " crosses the boundary's plane at that corner to the " +
                 "outside, which the fixed boundary" +
                 (boundary_moves ? " (a feature corner)" : "") + " around it does not allow" +
                 (boundary_moves ? "" : " (try without --fixed-boundary)");
      report.unfixable.push_back(u);
      break;
    }
  }
}

// The average stage (docs/METHOD.md §9.4), after the passes: the whole mesh (every element with
// a movable vertex) as one patch, the shape objective with p = 2 under the guard at the mesh's
// worst valid scaled Jacobian, so that the shape of every element improves, not only of the
// bad ones. Kept only when the worst valid scaled Jacobian is not lower, no element breaks, the
// worst condition number does not rise and the sum of the scaled Jacobians rises (else shorter
// steps towards the solution are tried). Broken elements left by the passes keep their
// non-positive frames out of the energy, and none may get worse. A mesh of more than
// kMaxSolveElements such elements is solved in blocks (split_patch), one after the other, in
// two sweeps; each block is judged by the same rule against its own worst values, so the
// mesh's worst values cannot fall either.
void raise_average(const ElementMeshView& view, std::vector<Vec3>& points,
                   const OptimizeOptions& options, OptimizeReport& report, Clock::time_point t0) {
  if (!options.shape || !options.average) return;
  if (report.stop_reason == OptimizeStop::max_rounds || report.stop_reason == OptimizeStop::max_seconds) return;
  const double left = options.max_seconds - seconds_since(t0);
  if (!(left > 0)) return;
  const std::vector<char> movable = view.freedom->movable();
  Patch whole = whole_mesh_patch(view, movable);
  if (whole.free_vertices.empty()) return;
  const std::vector<char> skip(view.elements.size, 0);
  PatchSettings settings;
  settings.untangle = false;
  settings.shape = true;
  settings.average = true;
  // Half the usual iterations per solve: on pave2.e and cub_fru, 100 gain as much as 200.
  settings.shape_iterations = std::max(1, options.solver_iterations / 2);
  settings.condition_cap = 0;  // the worst condition number may not rise
  settings.ceres_threads = options.threads > 0 ? options.threads : omp_get_max_threads();
  const bool blocked = whole.elements.size() > kMaxSolveElements;
  // Two objectives, each kept only by the average rule: the squared condition numbers (the
  // mean-ratio family of Mesquite's shape improver; on paving meshes the larger gain), then
  // the scaled Jacobians themselves (where the first trades scaled Jacobian for condition).
  // The pair is repeated while the last one raised the average scaled Jacobian by more than
  // kAverageRepeatGain, at most kMaxAveragePairs times (docs/METHOD.md §9.4): the solves are
  // cut at a fixed number of iterations and each acceptance puts back the elements that would
  // fall below the old worst, so a later pair goes on from there with the new mesh's guard and
  // condition cap. An objective refused in two pairs in a row is left out of the later ones.
  std::vector<AverageRun> runs;
  bool out_of_time = false;
  // The mesh's average scaled Jacobian as the judge sees it, after the last accepted solve.
  std::vector<ElementJudgement> judged;
  auto mesh_average = [&]() {
    judge_elements(view, points, settings.ceres_threads, judged);
    return mean_judged_sj(judged);
  };
  double average = mesh_average();
  int refused_in_a_row[2] = {0, 0};
  for (int pair = 1; pair <= kMaxAveragePairs && !out_of_time; ++pair) {
    const double pair_start = average;
    bool accepted_any = false;
    for (int objective = 0; objective < 2; ++objective) {
      if (refused_in_a_row[objective] >= 2) continue;  // refused in the last two pairs
      const bool condition = objective == 0;
      settings.average_p = condition ? 2.0 : optimize_detail::kSjAverageP;
      AverageRun r{condition ? AverageRun::Objective::condition
                             : AverageRun::Objective::scaled_jacobian,
                   false, 0, pair, 0};
      bool solved = false;
      std::vector<char> moved(blocked ? points.size() : 0, 0);
      for (int shift = 0; shift < (blocked ? 2 : 1) && !out_of_time; ++shift) {
        std::vector<Patch> blocks;
        if (blocked)
          blocks = split_patch(view.elements, points, whole, kMaxSolveElements, shift);
        else
          blocks.push_back(std::move(whole));
        for (const Patch& b : blocks) {
          settings.seconds = options.max_seconds - seconds_since(t0);
          if (!(settings.seconds > 0)) {
            out_of_time = true;
            break;
          }
          if (b.free_vertices.empty()) continue;
          std::vector<Vec3> was;  // blocks: a vertex moved in both sweeps counts once
          if (blocked)
            for (int v : b.free_vertices) was.push_back(points[v]);
          const PatchOutcome o = solve_patch(view, b, points, skip, settings);
          solved = true;
          ++report.patches_solved;
          report.patches_accepted += o.accepted;
          r.accepted = r.accepted || o.accepted;
          if (!blocked) r.vertices_moved = o.moved;
          for (std::size_t i = 0; i < was.size(); ++i)
            if (points[b.free_vertices[i]] != was[i]) moved[b.free_vertices[i]] = 1;
        }
        if (!blocked) whole = std::move(blocks.front());
      }
      if (blocked) r.vertices_moved = static_cast<int>(std::count(moved.begin(), moved.end(), 1));
      if (r.accepted) average = mesh_average();
      r.average_scaled_jacobian = average;
      if (solved) runs.push_back(r);
      accepted_any = accepted_any || r.accepted;
      refused_in_a_row[objective] = r.accepted ? 0 : refused_in_a_row[objective] + 1;
      if (out_of_time) break;
    }
    if (!accepted_any || !(average > pair_start + kAverageRepeatGain)) break;
  }
  report.average_stage = std::move(runs);
}

// The positions the run started from: options.start_points (checked against the mesh), or a
// copy in `own`.
const std::vector<Vec3>& start_points(const std::vector<Vec3>& points,
                                      const OptimizeOptions& options, std::vector<Vec3>& own) {
  if (!options.start_points) {
    own = points;
    return own;
  }
  if (*options.start_points != points)
    throw MeshError("optimize: start_points differ from the mesh's points");
  return *options.start_points;
}

}  // namespace

OptimizeReport optimize_hex(HexMesh& mesh, const OptimizeOptions& options) {
  options.validate();
  const auto t0 = Clock::now();
  OptimizeReport report;
  report.element = "hex";
  if (mesh.num_hexes() == 0) throw MeshError("optimize_hex: the mesh has no hexes");
  const HexTopology& topo = mesh.topology();
  fill_summary(report, summarize(hex_mesh_quality(mesh)), true);

  const std::size_t nv = mesh.num_vertices();
  FreedomTable freedom(nv);
  for (const Hex& h : mesh.hexes())
    for (int v : h)
      if (!topo.is_boundary_vertex[v]) freedom.set_dofs(v, 3);
  // The surface domain (docs/METHOD.md §10): the run's, or one of the mesh's own boundary.
  std::unique_ptr<SurfaceDomain> own_domain;
  const SurfaceDomain* domain = options.domain;
  if (!domain) {
    SurfaceDomainOptions so;
    so.feature_angle_deg = options.feature_angle_deg;
    own_domain = std::make_unique<SurfaceDomain>(mesh, so);
    domain = own_domain.get();
  }
  if (domain->pinned_flags().size() != nv || domain->surface_to_mesh() != topo.surface_to_mesh)
    throw MeshError("optimize_hex: the surface domain was built for another mesh");
  for (std::size_t v = 0; v < nv; ++v)
    if (domain->pinned(static_cast<int>(v))) freedom.set_dofs(v, 0);
  std::unique_ptr<SurfaceConstraint> surface;
  if (!options.fixed_boundary) {
    surface = std::make_unique<SurfaceConstraint>(*domain);
    for (std::size_t s = 0; s < topo.surface_to_mesh.size(); ++s)
      freedom.set(topo.surface_to_mesh[s], surface->freedom(static_cast<int>(s)));
    report.feature_curve_vertices = surface->num_feature_vertices();
    report.feature_corner_vertices = surface->num_corner_vertices();
  }
  report.surface_domain = surface_domain_counts(*domain);
  ElementMeshView view;
  view.elements = element_list(mesh.hexes());  // the hexes do not change in this function
  view.freedom = &freedom;
  view.surface = surface.get();
  view.surface_index = &topo.mesh_to_surface;
  view.soft_surface = !options.fixed_boundary && options.surface_tolerance > 0;
  // On the surface within this distance (mesh units).
  const double on_surface = std::max(options.surface_tolerance, 1e-9 * domain->diagonal());
  std::vector<Vec3> own_input;
  const std::vector<Vec3>& input = start_points(mesh.points(), options, own_input);
  // A target surface (--surface): the boundary is put onto it first, where that breaks nothing.
  if (surface && domain->has_target())
    settle_on_surface(view, mesh.points(), topo.vertex_hexes, 1e-12 * domain->diagonal());
  // The stages, on `view` (its soft_surface says how the boundary moves), into `r`.
  auto run = [&](const ElementMeshView& rv, OptimizeReport& r) {
    // The boundary unfolded first (docs/METHOD.md §8.6): where boundary quads are folded in the
    // surface (inverted against the orientation of the quads around them), the boundary is
    // untangled as a quad surface, its vertices sliding on the same surface domain, before any
    // hex is; undone if more hexes are broken after it than before.
    if (surface && !rv.soft_surface) {
      const std::vector<Vec3> normals = quad_reference_normals(mesh.boundary_surface());
      ElementMeshView qv = rv;
      qv.elements = element_list(topo.boundary_faces);
      qv.quad_normals = &normals;
      if (count_broken(qv, mesh.points()) > 0) {
        const Csr vertex_faces = build_csr(nv, [&](auto put) {
          for (std::size_t f = 0; f < topo.boundary_faces.size(); ++f)
            for (int v : topo.boundary_faces[f]) put(v, static_cast<int>(f));
        });
        OptimizeOptions uo = options;
        uo.max_min = false;
        uo.shape = false;  // only what untangles
        OptimizeReport ur;
        const long broken_hexes = count_broken(rv, mesh.points());
        const std::vector<Vec3> folded = mesh.points();
        run_rounds(qv, mesh.points(), vertex_faces, uo, ur, t0, 1.0);
        // Kept only when no more hexes are broken than before it.
        if (count_broken(rv, mesh.points()) > broken_hexes) mesh.points() = folded;
        r.boundary_unfold_rounds = ur.rounds;
        r.patches_solved += ur.patches_solved;
        r.patches_accepted += ur.patches_accepted;
      }
    }
    // Untangling with the boundary held first (docs/METHOD.md §8.5): when the boundary slides
    // and elements are inverted, the rounds run once with every boundary vertex fixed and no
    // max-min stage; the run proper then starts from there with the boundary sliding, for the
    // folds that need it and for the shape. On gmsh's all-hex meshes most folds are inside, and
    // solving them with the boundary sliding left far more (a stepped torus: 47 of 1,075 instead
    // of 8, in more time).
    const bool holds = surface && !rv.soft_surface;  // surface is null with --fixed-boundary
    auto held_stage = [&](bool patient, OptimizeReport& ar) {
      FreedomTable held = freedom;
      for (int v : topo.boundary_vertices) held.set_dofs(v, 0);
      ElementMeshView hv = rv;
      hv.freedom = &held;
      hv.surface = nullptr;
      OptimizeOptions ho = options;
      ho.max_min = false;
      ho.shape = false;  // only what untangles: a region it cannot untangle stays as it was
      ho.patient_untangle = patient;
      OptimizeReport hr;
      run_rounds(hv, mesh.points(), topo.vertex_hexes, ho, hr, t0, 1.0);
      ar.held_boundary_rounds = ar.held_boundary_rounds.value_or(0) + hr.rounds;
      ar.patches_solved += hr.patches_solved;
      ar.patches_accepted += hr.patches_accepted;
    };
    const bool tangled = holds && count_broken(rv, mesh.points()) > 0;
    // One attempt from the current points into `ar`: the held stage when tangled, then the passes.
    auto attempt = [&](bool patient, OptimizeReport& ar) {
      if (tangled) held_stage(patient, ar);
      run_passes(rv, mesh.points(), topo.vertex_hexes, options, ar, t0);
    };
    // Where the attempts start, kept for a second attempt (only a tangled mesh may need one).
    std::vector<Vec3> start;
    OptimizeReport start_report;
    if (tangled) {
      start = mesh.points();
      start_report = r;
    }
    attempt(false, r);
    // The patient attempt (docs/METHOD.md §8.5): when folds are left, the held stage and the
    // passes run again from the same start with the held stage's barrier solves patient
    // (§8.4), and that result is kept when it leaves fewer broken elements. Folds left at the
    // end are often nearly flat, which the barrier's usual stopping rule gives up on; once the
    // passes have made a cluster of near-flat hexes around them, no solve from there undoes
    // them, so the second attempt starts again before the held stage. It is not the first
    // attempt: its patient solves untangle regions whose shape the passes then improve less
    // well (gmsh's flange: worst 0.007 against 0.040).
    if (tangled && seconds_since(t0) < options.max_seconds) {
      const long broken = count_broken(rv, mesh.points());
      if (broken > 0) {
        std::vector<Vec3> first = std::exchange(mesh.points(), std::move(start));
        OptimizeReport other = start_report;
        attempt(true, other);
        const bool better = count_broken(rv, mesh.points()) < broken;
        if (better) std::swap(r, other);
        else mesh.points() = std::move(first);
        // `r` is the kept attempt's report, `other` the other's; both started from start_report.
        // Rounds, held rounds and patches are counted over both attempts.
        r.rounds += other.rounds;
        r.held_boundary_rounds = r.held_boundary_rounds.value_or(0) + other.held_boundary_rounds.value_or(0) -
                                 start_report.held_boundary_rounds.value_or(0);
        r.patches_solved += other.patches_solved - start_report.patches_solved;
        r.patches_accepted += other.patches_accepted - start_report.patches_accepted;
        r.patient_attempt = better ? "kept" : "undone";
      }
    }
    raise_average(rv, mesh.points(), options, r, t0);
  };
  // The report as the stages start, for a soft run that has to be redone (below).
  const std::optional<OptimizeReport> before_run =
      view.soft_surface ? std::optional<OptimizeReport>(report) : std::nullopt;
  run(view, report);
  // A soft surface (--surface-tolerance, docs/METHOD.md §10.2): the vertices that the
  // untangling lifted off the surface go back within the tolerance wherever that breaks
  // nothing. If some cannot, the result would break the user's bound (a vertex farther off the
  // surface than allowed) or, put at the bound, break elements: then the run is redone from the
  // start with the boundary exactly on the surface.
  if (surface && view.soft_surface) {
    settle_on_surface(view, mesh.points(), topo.vertex_hexes, options.surface_tolerance);
    const long broken = count_broken(view, mesh.points());
    // (Not when the budget is spent: the clamped result is then kept, within the tolerance.)
    if (clamp_to_surface(view, mesh.points(), options.surface_tolerance) > 0 &&
        count_broken(view, mesh.points()) > broken && seconds_since(t0) < options.max_seconds) {
      OptimizeReport soft = std::move(report);
      report = *before_run;
      mesh.points() = input;
      ElementMeshView exact = view;
      exact.soft_surface = false;
      if (domain->has_target())
        settle_on_surface(exact, mesh.points(), topo.vertex_hexes, 1e-12 * domain->diagonal());
      run(exact, report);
      report.rounds += soft.rounds;
      report.patches_solved += soft.patches_solved;
      report.patches_accepted += soft.patches_accepted;
      report.exact_surface_rerun = true;
    }
  }
  for (std::size_t v = 0; v < nv; ++v)
    if (mesh.points()[v] != input[v]) ++report.vertices_moved;
  // Only when the run ended by itself: a run cut short leaves folds it could still fix.
  if (report.stop_reason == OptimizeStop::no_improvement || report.stop_reason == OptimizeStop::converged)
    diagnose_left_inverted(mesh, freedom, !options.fixed_boundary, report);
  if (surface) {
    // Distance of the new boundary from the input surface: moved boundary vertices and the
    // centres of the boundary faces around them.
    double dmax = 0;
    const double h_in = mean_edge_length(input, topo);
    long moved_boundary = 0;
    for (std::size_t s = 0; s < topo.surface_to_mesh.size(); ++s) {
      const int v = topo.surface_to_mesh[s];
      if (mesh.points()[v] == input[v]) continue;
      const double d = surface->distance(static_cast<int>(s), mesh.points()[v]);
      ++moved_boundary;
      dmax = std::max(dmax, d);
    }
    report.boundary_vertices_moved = moved_boundary;
    for (const Quad& q : topo.surface_quads) {
      bool moved = false;
      Vec3 centre = Vec3::Zero();
      for (int k = 0; k < 4; ++k) {
        const int v = topo.surface_to_mesh[q[k]];
        moved = moved || mesh.points()[v] != input[v];
        centre += 0.25 * mesh.points()[v];
      }
      if (!moved) continue;
      double d = std::numeric_limits<double>::infinity();
      for (int k = 0; k < 4; ++k)
        if (surface->freedom(q[k]).dofs == 2) d = std::min(d, surface->distance(q[k], centre));
      if (std::isfinite(d)) dmax = std::max(dmax, d);
    }
    report.max_surface_distance = dmax;
    report.max_surface_distance_relative = h_in > 0 ? dmax / h_in : 0;
  }
  // Every boundary vertex (moved or not) against the surface, relative to its diagonal.
  double dall = 0;
  long off_all = 0;
  for (int v : topo.boundary_vertices) {
    const double d = domain->distance(mesh.points()[v]);
    dall = std::max(dall, d);
    off_all += d > on_surface;
  }
  report.boundary_vertices_off_surface = off_all;
  report.max_surface_distance_diagonal = domain->diagonal() > 0 ? dall / domain->diagonal() : 0.0;
  fill_summary(report, summarize(hex_mesh_quality(mesh)), false);
  report.seconds = seconds_since(t0);
  return report;
}

OptimizeReport optimize_quads(QuadMesh& mesh, const OptimizeOptions& options) {
  options.validate();
  const auto t0 = Clock::now();
  OptimizeReport report;
  report.element = "quad";
  if (mesh.num_quads() == 0) throw MeshError("optimize_quads: the mesh has no quads");
  const QuadTopology& topo = mesh.topology();
  fill_summary(report, summarize(quad_mesh_quality(mesh)), true);
  const std::vector<Vec3> normals = quad_reference_normals(mesh);

  const std::size_t nv = mesh.num_vertices();
  SurfaceConstraint surface(mesh, options.feature_angle_deg, !options.fixed_boundary, &normals);
  FreedomTable freedom(nv);
  std::vector<int> identity(nv);
  for (std::size_t v = 0; v < nv; ++v) {
    identity[v] = static_cast<int>(v);
    if (topo.vertex_quads.size(v) > 0) freedom.set(v, surface.freedom(static_cast<int>(v)));
  }
  report.feature_curve_vertices = surface.num_feature_vertices();
  report.feature_corner_vertices = surface.num_corner_vertices();
  ElementMeshView view;
  view.elements = element_list(mesh.quads());
  view.quad_normals = &normals;
  view.freedom = &freedom;
  view.surface = &surface;
  view.surface_index = &identity;

  std::vector<Vec3> own_input;
  const std::vector<Vec3>& input = start_points(mesh.points(), options, own_input);
  run_passes(view, mesh.points(), topo.vertex_quads, options, report, t0);
  raise_average(view, mesh.points(), options, report, t0);
  double dmax = 0;
  for (std::size_t v = 0; v < nv; ++v)
    if (mesh.points()[v] != input[v]) {
      ++report.vertices_moved;
      dmax = std::max(dmax, surface.distance(static_cast<int>(v), mesh.points()[v]));
    }
  report.max_surface_distance = dmax;
  const double h = mean_edge_length(input, topo);
  report.max_surface_distance_relative = h > 0 ? dmax / h : 0;
  fill_summary(report, summarize(quad_mesh_quality(mesh)), false);
  report.seconds = seconds_since(t0);
  return report;
}

}  // namespace hexflow

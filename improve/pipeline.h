// The combined improvement pipeline of `hexflow improve` and `hexflow compare`: geometric
// flow (flow/) over the whole mesh, then local optimisation (optimize/) only on patches around
// the elements that are still bad, then a final smart pass and the final check. Lives in improve/
// (HexFlow::improve) because it uses both flow and optimize (which never include each other).
//
// Mode `combined` (the default), in this order (docs/METHOD.md §12):
//   1. flow      flow_hex (hex meshes: surface and interior) or flow_surface (quad surfaces) on
//                the whole mesh with the user's flow options (input surface kept unless denoise);
//   2. optimize  one optimisation (optimize_hex / optimize_quads), started from the flow's
//                result, or from the input when the flow's result is worse than the input by
//                the criterion below (then the candidate is called "optimize");
//   3. fallback  the optimise-alone result of the same input, when the caller already has it
//                (precomputed_fallback, as `compare` does), or, only with fallback = true,
//                optimised here as well (a second full optimisation; off by default);
//   4. select    candidates: the optimised mesh, flow, (optimize alone,) input; the best by the
//                criterion below is kept (ties go to the earlier one);
//   5. smart     (final_pass_steps > 0) a short flow pass on the selected mesh (no denoising,
//                smart acceptance: no move lowers the worst quality around its vertex), kept only
//                when the criterion says it is not worse and, if the selected mesh has no
//                inverted element, its average scaled Jacobian is at most kSmartAverageLoss
//                below the selected mesh's;
//   6. check     never more inverted elements than the input (the input is a candidate, so
//                this holds by construction; it is checked again).
// Criterion (lexicographic): fewer inverted elements; then keeping the input's average scaled
// Jacobian (at least the input's minus kAverageLoss); then larger worst scaled Jacobian; then
// smaller worst condition number (over all elements when none is inverted, else over the valid
// ones). The input keeps its own average, so a result below the input's average minus
// kAverageLoss is written only when it has fewer inverted elements than the input.
// Modes `flow` and `optimize` run that one stage alone (for comparison runs); they do not select.
//
// The report gives for every stage: seconds, quality after it, the elements it fixed (inverted
// and bad elements before minus after), and the stage's own typed report.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "flow/hex_flow.h"
#include "flow/surface_flow.h"
#include "mesh/hex_mesh.h"
#include "mesh/quad_mesh.h"
#include "metrics/mesh_quality.h"
#include "optimize/optimize_mesh.h"

namespace hexflow {

// Verdict's qualities of every element (overloads, so that templates can take either mesh).
inline std::vector<HexQuality> qualities(const HexMesh& m) { return hex_mesh_quality(m); }
inline std::vector<QuadQuality> qualities(const QuadMesh& m) { return quad_mesh_quality(m); }

// How far the result's average scaled Jacobian may fall below the input's (criterion above).
inline constexpr double kAverageLoss = 0.005;
// How far the final smart pass may lower the selected mesh's average scaled Jacobian.
inline constexpr double kSmartAverageLoss = 1e-4;

enum class PipelineMode { combined, flow, optimize };
std::string to_string(PipelineMode mode);
// "combined", "flow" or "optimize"; throws OptionsError otherwise.
PipelineMode parse_pipeline_mode(const std::string& name);

// The optimise-alone result of the same input with the same options, already computed (as
// `compare` does in its optimize mode): combined then uses it as its fallback candidate instead
// of optimising the input again; its seconds are counted in the fallback stage and the total.
struct PrecomputedFallback {
  std::vector<Vec3> points;
  double seconds = 0;
  std::optional<OptimizeReport> report;  // none when that run failed
};

struct PipelineOptions {
  PipelineMode mode = PipelineMode::combined;
  HexFlowOptions flow;        // hex meshes; quad surfaces use flow.surface
  OptimizeOptions optimize;   // thresholds min_scaled_jacobian / max_condition define "bad"
  // The surface domain (docs/METHOD.md §10) of a hex mesh, built once from these options and
  // passed to the flow and the optimiser (their own domain pointers are then overwritten):
  // feature_angle_deg, corner_angle_deg, the target surface (--surface), the pinned vertices.
  // On a hex mesh flow.surface.feature_angle_deg, flow.surface.corner_angle_deg and
  // optimize.feature_angle_deg must equal the domain's angles (OptionsError otherwise; the CLI
  // and the Python module set all three from --feature-angle).
  SurfaceDomainOptions surface_domain;
  // Hex meshes, when surface_domain.pinned is empty: the point field whose nonzero values pin
  // vertices (Mesquite's convention; "" = none). Vertices of non-hex cells are always pinned.
  std::string fixed_field = "fixed";
  bool fallback = false;      // combined: also optimise the input alone (step 3)
  int final_pass_steps = 5;   // combined: steps of the final smart pass (0: none)
  const PrecomputedFallback* precomputed_fallback = nullptr;  // combined: see above
  ProgressFn progress;        // stages "flow", "optimize", "fallback", "smart" (+ the stages'
                              // own progress); used when flow/optimize have none of their own
  void validate() const;      // throws OptionsError
};

// What became of a stage: it ran ("ok"); a candidate stage (fallback, smart) was kept or
// discarded by the selection; or it threw (its error in PipelineStage::error, the mesh restored).
enum class StageStatus { ok, kept, discarded, failed };
const char* to_string(StageStatus status);  // "ok", "kept", "discarded", "failed"

// Where the optimisation of combined mode started from (docs/METHOD.md §12).
enum class OptimizeStart { none, input, flow };  // none: not a combined run's optimize stage

struct PipelineStage {
  std::string name;            // "flow", "optimize", "fallback", "smart"
  StageStatus status = StageStatus::ok;
  std::string error;           // status failed: the error's message
  double seconds = 0;
  QualitySummary after;        // quality after the stage
  long long inverted_fixed = 0;  // inverted elements before the stage minus after
  long long bad_fixed = 0;       // bad elements (inverted, degenerate, below thresholds)
  // The stage's own report (none when it failed): flow and smart on a hex mesh give hex_flow,
  // on a quad surface surface_flow; optimize and fallback give optimize.
  std::optional<HexFlowReport> hex_flow;
  std::optional<SurfaceFlowReport> surface_flow;
  std::optional<OptimizeReport> optimize;
  OptimizeStart start = OptimizeStart::none;  // combined's optimize stage
  bool reused = false;  // fallback: the optimize mode's result on the same input and options
  // "ok", "kept", "discarded" or "failed: <error>"
  std::string status_text() const;
};

// Where a hex mesh's boundary ended: the surface domain's counts, the boundary vertices
// farther than max(surface_tolerance, 1e-9 of the diagonal) from it and the largest distance
// relative to the surface's diagonal.
struct SurfaceDomainReport {
  SurfaceDomainCounts domain;
  long boundary_vertices_off_surface = 0;
  double max_surface_distance_diagonal = 0;
};

struct PipelineReport {
  std::string element = "hex";  // "hex" or "quad"
  PipelineMode mode = PipelineMode::combined;
  QualitySummary before, after;
  std::size_t bad_before = 0, bad_after = 0;
  // Hex meshes and closed surfaces: enclosed volume; open surfaces: area (measure = "area").
  std::string measure = "volume";
  double measure_before = 0, measure_after = 0;
  std::vector<PipelineStage> stages;
  std::string selected;  // combined: which candidate is the result ("input", "flow",
                         // "flow+optimize", "optimize"), plus "+smart" when the pass was kept
  std::string failed;    // single modes: the failed stage's error message (mesh unchanged)
  std::optional<SurfaceDomainReport> surface;  // hex meshes
  // Modes combined and optimize: every element of the result that is still inverted, with
  // the reason (the optimiser's own diagnosis when it has one).
  std::vector<UnfixableElement> left_inverted;
  double seconds = 0;
  // Relative change of the measure (0 when the measure before is 0).
  double measure_change() const;
  // A few lines: mode, selection, quality before and after, one line per stage.
  std::string brief_report() const;
};

PipelineReport run_pipeline(HexMesh& mesh, const PipelineOptions& options);
PipelineReport run_pipeline(QuadMesh& mesh, const PipelineOptions& options);

// Quality of a mesh as `hexflow quality` reports it, and the bad-element count for thresholds.
QualitySummary mesh_summary(const HexMesh& mesh);
QualitySummary mesh_summary(const QuadMesh& mesh);
// Sets per-cell fields scaled_jacobian, condition, oddy, inverted (0/1), degenerate (0/1).
void add_quality_fields(HexMesh& mesh);
void add_quality_fields(QuadMesh& mesh);

}  // namespace hexflow

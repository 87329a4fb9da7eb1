// The comparison run of `hexflow compare` and `hexflow.compare()` (the seed paper's table): the
// four modes original, optimize, flow and combined, each on a fresh copy of the same input with
// the same options (docs/METHOD.md §12). Combined reuses the optimize mode's result as its
// fallback candidate (PrecomputedFallback), so it does not optimise the input a second time.
//
// The rows are handed to the caller one mode at a time, with the mode's mesh and its per-element
// qualities, so that a caller that writes each mode's mesh never holds four meshes.
#pragma once
#include <cstddef>
#include <functional>
#include <string>
#include <optional>
#include <vector>

#include "improve/pipeline.h"
#include "metrics/worst_elements.h"

namespace hexflow {

// In the order they run: "original", "optimize", "flow", "combined".
extern const char* const kCompareModes[4];

struct CompareRow {
  std::string mode;              // one of kCompareModes
  QualitySummary quality;        // of the mode's result
  double seconds = 0;            // combined: includes the reused optimisation's seconds
  StageStatus status = StageStatus::ok;  // ok or failed (the mesh is then the input)
  std::string error;             // failed: the message
  std::string selected;          // combined: the selected candidate (PipelineReport::selected)
  std::string measure = "volume";  // "volume", or "area" for open quad surfaces
  double measure_change = 0;     // relative change of the measure (0 for original)
  std::vector<PipelineStage> stages;  // the pipeline's stages (empty for original)
  std::optional<SurfaceDomainReport> surface;  // PipelineReport::surface (hex meshes)
  std::vector<ElementQuality> worst;  // the worst_listed worst elements (worst_elements order)
  std::string status_text() const;  // "ok" or "failed: <error>"
};

struct CompareOptions {
  PipelineOptions pipeline;      // its mode and precomputed_fallback are set per mode
  std::size_t worst_listed = 10; // CompareRow::worst
  // Called before each mode but original runs, with the mode's name and its options (a caller
  // sets its progress callbacks here).
  std::function<void(const std::string& mode, PipelineOptions& options)> before_mode;
};

// Called once per mode, in kCompareModes order: the row, the mode's mesh (the caller may move
// its data out) and its per-element qualities.
template <class Mesh, class Quality>
using CompareSink = std::function<void(CompareRow& row, Mesh& mesh, std::vector<Quality>& q)>;

// Throws OptionsError for invalid options, and what run_pipeline throws besides a stage failure
// (a failed stage gives its row status "failed: ...").
void compare_modes(const HexMesh& input, const CompareOptions& options,
                   const CompareSink<HexMesh, HexQuality>& sink);
void compare_modes(const QuadMesh& input, const CompareOptions& options,
                   const CompareSink<QuadMesh, QuadQuality>& sink);

}  // namespace hexflow

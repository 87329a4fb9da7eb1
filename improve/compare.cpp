#include "improve/compare.h"

#include <cmath>
#include <utility>

namespace hexflow {

const char* const kCompareModes[4] = {"original", "optimize", "flow", "combined"};

std::string CompareRow::status_text() const {
  return status == StageStatus::failed ? "failed: " + error : to_string(status);
}

namespace {

template <class Mesh, class Quality>
void compare_impl(const Mesh& input, const CompareOptions& options,
                  const CompareSink<Mesh, Quality>& sink) {
  options.pipeline.validate();
  PrecomputedFallback optimized;  // the optimize mode's result, reused by combined
  bool have_optimized = false;
  for (int k = 0; k < 4; ++k) {
    CompareRow r;
    r.mode = kCompareModes[k];
    Mesh m = input;
    if (k != 0) {
      PipelineOptions o = options.pipeline;
      o.mode = parse_pipeline_mode(r.mode);
      o.precomputed_fallback = nullptr;
      if (options.before_mode) options.before_mode(r.mode, o);
      if (o.mode == PipelineMode::combined && have_optimized) o.precomputed_fallback = &optimized;
      PipelineReport rep = run_pipeline(m, o);
      r.seconds = rep.seconds;
      if (o.mode == PipelineMode::optimize && rep.failed.empty()) {
        optimized.points = m.points();
        optimized.seconds = rep.seconds;
        if (!rep.stages.empty()) optimized.report = rep.stages[0].optimize;
        have_optimized = true;
      }
      r.quality = rep.after;
      r.surface = std::move(rep.surface);
      if (!rep.failed.empty()) {
        r.status = StageStatus::failed;
        r.error = rep.failed;
      }
      r.selected = rep.selected;
      r.measure = rep.measure;
      r.measure_change = rep.measure_before != 0 ? (rep.measure_after - rep.measure_before) /
                                                       std::abs(rep.measure_before)
                                                 : 0.0;
      r.stages = std::move(rep.stages);
    }
    std::vector<Quality> q = qualities(m);  // one quality pass per mode
    if (k == 0) r.quality = summarize(q);
    WorstSelection sel;
    sel.worst = options.worst_listed;
    r.worst = worst_elements(m, q, sel);
    sink(r, m, q);
  }
}

}  // namespace

void compare_modes(const HexMesh& input, const CompareOptions& options,
                   const CompareSink<HexMesh, HexQuality>& sink) {
  compare_impl(input, options, sink);
}
void compare_modes(const QuadMesh& input, const CompareOptions& options,
                   const CompareSink<QuadMesh, QuadQuality>& sink) {
  compare_impl(input, options, sink);
}

}  // namespace hexflow

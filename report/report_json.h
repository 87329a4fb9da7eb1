// The JSON form of the library's typed results: what `hexflow improve --report`, `hexflow
// compare` (table.json), `hexflow quality --format json` and the Python module's to_dict()
// give. The one place where the reports become JSON; the library targets (metrics, flow,
// optimize, improve) know nothing of it. Not installed: the drivers and the Python module
// link it. Keys and value types are the documented report keys (docs/COMMANDS.md); objects
// are nlohmann::json (keys sorted when dumped).
#pragma once
#include <nlohmann/json.hpp>

#include "flow/hex_flow.h"
#include "flow/smart_move.h"
#include "flow/surface_diffusion.h"
#include "flow/surface_flow.h"
#include "flow/tangent_relaxation.h"
#include "improve/compare.h"
#include "improve/pipeline.h"
#include "metrics/mesh_quality.h"
#include "metrics/worst_elements.h"
#include "optimize/optimize_mesh.h"

namespace hexflow {

// element, elements, inverted, degenerate and per metric (scaled_jacobian, condition, oddy):
// best, average, worst, worst_valid, average_valid, stddev, stddev_valid, valid_over,
// average_over, acceptable_range, acceptable_share, histogram {lo, hi, counts, over}.
nlohmann::json to_json(const QualitySummary& summary);
// id, id_1based, centroid, scaled_jacobian, condition, oddy, inverted, degenerate.
nlohmann::json to_json(const ElementQuality& element);

// flow
nlohmann::json to_json(const MoveCounts& moves);            // kept, shortened, dropped, largest_move
nlohmann::json to_json(const SurfaceDiffusionStep& step);   // dt, volume, area, largest_move, solver_*
nlohmann::json to_json(const FoldRepair& repair);           // folding_quads, halved, held, unfolded, folded_after
nlohmann::json to_json(const FeatureCounts& features);      // feature_edges, curves, curve_vertices, corner_vertices
nlohmann::json to_json(const TangentRelaxationReport& report);  // sweeps, moves, stop_reason
nlohmann::json to_json(const SurfaceFlowReport& report);    // the keys of flow/surface_flow.h's report
nlohmann::json to_json(const HexFlowReport& report);        // the keys of flow/hex_flow.h's report

// optimize
nlohmann::json to_json(const SurfaceDomainCounts& counts);  // corners, ..., feature_angle, diagonal
nlohmann::json to_json(const UnfixableElement& element);    // element, corner, reason
nlohmann::json to_json(const OptimizeReport& report);

// improve
// A stage's own report (the "report" of a stage in the pipeline's JSON): the flow's or the
// optimiser's, null when the stage failed, plus "start" (combined's optimize stage) and
// "reused" (a reused fallback).
nlohmann::json stage_report_json(const PipelineStage& stage);
nlohmann::json to_json(const PipelineReport& report);
// A row of table.json without "mesh" (the file the CLI writes): the quality summary, seconds,
// status, worst_elements, selected (when not empty); the modes other than original also
// <measure>_change and stages (name, status, seconds, inverted_fixed, bad_fixed,
// scaled_jacobian_worst, inverted_after), and for hex meshes max_surface_distance_diagonal and
// boundary_vertices_off_surface.
nlohmann::json to_json(const CompareRow& row);

}  // namespace hexflow

// Quality of every element of a mesh and the paper's summary row (docs/METHOD.md §7, paper Fig. 10):
// (best, average, worst) of scaled Jacobian, condition number and Oddy, the inverted and
// degenerate counts, the share of elements inside Verdict's acceptable ranges and a histogram
// per metric.
//
// Conventions of the summary:
//   best / worst  scaled Jacobian: max / min; condition and Oddy: min / max.
//   average       over the non-degenerate elements only (the report's "average_over").
//   best          over the non-degenerate elements only.
//   worst         over all elements; a degenerate element enters with scaled Jacobian
//                 min(value, 0) (Verdict's 1e30 for a zero-length edge is not "good") and with
//                 its condition / Oddy as Verdict reports them (often 1e30).
//   stddev        standard deviation over the same elements as average (stddev_valid: as
//                 average_valid).
//   worst_valid, average_valid  over the elements that are neither inverted nor degenerate
//                 (an inverted hex has Verdict condition 1e30/3 and Oddy 1e30, which swamp the
//                 plain average exactly as in ParaView's).
//   acceptable    share of all elements inside Verdict's acceptable range (degenerate elements
//                 never are), the ranges of the Verdict manual: hex SJ [0.5,1], condition
//                 [1,8], Oddy [0,0.5]; quad SJ [0.3,1], condition [1,4], Oddy [0,0.5].
#pragma once
#include <string>
#include <vector>

#include "mesh/hex_mesh.h"
#include "mesh/quad_mesh.h"
#include "metrics/hex_quality.h"
#include "metrics/quad_quality.h"

namespace hexflow {

// One pass over the hexes, OpenMP-parallel, no allocation per element.
std::vector<HexQuality> hex_mesh_quality(const HexMesh& mesh);
// The same into `out` (resized to num_hexes()); reusing the buffer across calls (an optimiser's
// loop) saves the allocation and first-touch of a fresh 40-byte-per-hex vector.
void hex_mesh_quality(const HexMesh& mesh, std::vector<HexQuality>& out);
// The same on raw arrays, without a HexMesh: hexes[0..n) whose vertex ids (not checked) index
// `points` (e.g. buffers a caller shares instead of copying them into a mesh).
void hex_mesh_quality(const Vec3* points, const Hex* hexes, std::size_t n,
                      std::vector<HexQuality>& out);
// The same with 64-bit vertex ids, 8 per hex (hexes[8 i .. 8 i + 8) is hex i).
void hex_mesh_quality(const Vec3* points, const std::int64_t* hexes, std::size_t n,
                      std::vector<HexQuality>& out);
// The same for ids nobody has checked: each block of hexes has its vertex ids checked against
// [0, num_points) just before it is evaluated (one read of the ids, while they are in cache, in
// place of a separate scan). Returns false, `out` then unspecified, when some id is out of
// range (or num_points is 0); no point is read through a bad id.
bool hex_mesh_quality_checked(const Vec3* points, std::size_t num_points, const Hex* hexes,
                              std::size_t n, std::vector<HexQuality>& out);
bool hex_mesh_quality_checked(const Vec3* points, std::size_t num_points,
                              const std::int64_t* hexes, std::size_t n,
                              std::vector<HexQuality>& out);

// Quads of a surface: inversion judged against the surface's orientation, from
// quad_reference_normals(). Values are Verdict's except for quads folded against the surface.
std::vector<QuadQuality> quad_mesh_quality(const QuadMesh& mesh);

// Reference normal of each quad for quad_mesh_quality (unit vectors):
//   planar mesh (all points within 1e-9 of the bounding-box diagonal from the best-fit plane):
//     the plane's normal, its sign chosen so that the total signed area is positive;
//   curved or closed surface: the normalised sum, over the quad's four vertices, of the area
//     vectors (p2-p0)x(p3-p1)/2 of the quads around that vertex (the quad itself included, so it
//     has weight 4 against about 12 for its neighbours on a regular mesh): the orientation of its
//     neighbourhood. A quad folded over inside a smooth surface points against it; on a coarse
//     closed surface (a cube of 6 quads) no quad is reported folded.
std::vector<Vec3> quad_reference_normals(const QuadMesh& mesh);

struct MetricStats {
  double best = 0, average = 0, worst = 0;
  double worst_valid = 0;    // worst over elements neither inverted nor degenerate
  double average_valid = 0;  // average over elements neither inverted nor degenerate
  // Standard deviations (population: sqrt of the mean squared deviation) over the same elements
  // as average and average_valid.
  double stddev = 0, stddev_valid = 0;
  double acceptable = 0;   // share (0..1) of all elements inside the acceptable range
  // Histogram of the non-degenerate elements' values: bins of equal width over
  // [hist_lo, hist_hi]; values outside are clamped into the first / last bin.
  double hist_lo = 0, hist_hi = 1;
  std::vector<std::size_t> histogram;
};

struct QualitySummary {
  std::string element = "hex";  // "hex" or "quad"
  std::size_t elements = 0, inverted = 0, degenerate = 0;
  MetricStats scaled_jacobian, condition, oddy;
  // One line: "<elements> <element>es, <inverted> inverted, scaled Jacobian best/average/worst".
  std::string brief_report() const;
};

enum class Metric { scaled_jacobian, condition, oddy };
// The acceptable range [lo, hi] of a metric for element "hex" or "quad" (Verdict's manual, as
// above): MetricStats::acceptable is the share of elements inside it.
struct MetricRange {
  double lo = 0, hi = 0;
};
MetricRange acceptable_range(const std::string& element, Metric metric);

// The bin (0 .. bins-1) of v among `bins` equal bins over [lo, hi] (lo < hi): values below lo
// (and NaN) go to the first bin, values above hi, however large, to the last.
int histogram_bin(double v, double lo, double hi, int bins);

QualitySummary summarize(const std::vector<HexQuality>& q);
QualitySummary summarize(const std::vector<QuadQuality>& q);
// summarize(hex_mesh_quality(mesh)), bit for bit, without a record per hex: the hexes are
// measured run by run into a buffer per thread (for a caller that needs only the summary).
QualitySummary hex_mesh_summary(const HexMesh& mesh);

// Per-cell fields for viewers (ParaView colours them directly): "scaled_jacobian", "condition",
// "oddy" (Verdict's values), "inverted" and "degenerate" (1 or 0). Replaces fields of those names.
void set_quality_fields(Fields& cell_fields, const std::vector<HexQuality>& q);
void set_quality_fields(Fields& cell_fields, const std::vector<QuadQuality>& q);

}  // namespace hexflow

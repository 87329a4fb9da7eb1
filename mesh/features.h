// Sharp features of a quad surface: feature edges, the curves they form, and what each vertex is
// allowed to do when vertices are moved (free on the surface, sliding along a feature curve, or
// fixed). Used by the tangent movement of the geometric flow (docs/METHOD.md §5), by its
// feature-preserving denoising (§4) and by optimize's --free-boundary (one detection for all).
//
// Noise must not make features. So the dihedral angles are judged on filtered quad normals, not
// on the raw ones:
//   0. a quad folded over inside a smooth part of the surface (the quads sharing a vertex with it
//      agree on a direction s, |s| >= half their total area, and its normal is more than 120
//      degrees from s) counts with its normal turned back: a fold is not a feature;
//   1. every quad's unit normal n_q (from its diagonals, quad_normal()) is filtered
//      FeatureOptions::smoothing_passes times by a bilateral average over the quads that share a
//      vertex with it (itself included),
//        n_q <- normalise( sum_p A_p exp(-|n_p - n_q|^2 / (2 s^2)) n_p ),
//      A_p the quad's area, s = 2 sin(smoothing_angle_deg / 2) (the chord of that angle): quads
//      whose normals differ by much more than the smoothing angle (the two sides of a sharp edge)
//      hardly mix, the small random tilts that noise gives neighbouring quads average out;
//   2. an edge is a feature edge when it is a boundary edge of an open surface (one quad) or a
//      non-manifold edge (three or more), or when the angle between the raw normals of its two
//      quads exceeds feature_angle_deg (deviation from flat: 0 for a flat pair, 90 for a cube
//      edge) AND the angle between their filtered normals exceeds feature_angle_deg / 2 (a real
//      edge stays sharp in the filtered copy, a noise tilt does not; the filter alone would also
//      sharpen smooth creases, so the raw angle must be sharp too);
//   3. sharp edges that form a small connected set (fewer than min_feature_edges feature edges
//      joined at their vertices, boundary and non-manifold edges not counted) are noise and are
//      dropped; boundary and non-manifold edges always stay.
// With smoothing_passes = 0 and min_feature_edges = 1 this is the plain raw-normal rule.
// Vertex kinds:
//   kFree   (0): no feature edge; moves on the surface.
//   kCurve  (1): exactly two feature edges and not a sharp turn;
//   kCorner (2): three or more feature edges, exactly one (a curve ends), a sharp turn, or a
//                non-manifold vertex; stays fixed. A sharp turn turns by more than
//                corner_angle_deg both between the vertex's own two feature edges and between the
//                chords to the curve points corner_window edges back and ahead (fewer where a
//                curve ends sooner; so the zigzag of a noisy edge is not a corner), and turns
//                more sharply than a neighbour on the curve that is also a sharp turn.
// Curves: maximal chains of feature edges between corners (or closed loops without a corner),
// numbered 0..num_curves-1.
#pragma once
#include <cstddef>
#include <vector>

#include "mesh/quad_mesh.h"

namespace hexflow {

struct FeatureOptions {
  double feature_angle_deg = 30;  // dihedral angle (degrees) above which an edge is a feature
  double corner_angle_deg = 45;   // turn of a feature curve (degrees) above which a vertex is fixed
  int smoothing_passes = 6;      // bilateral passes over the quad normals (0 = raw normals)
  double smoothing_angle_deg = 25;  // normal difference (degrees) that the filter still averages
  int min_feature_edges = 4;     // smaller connected sets of sharp edges are noise (1 keeps all)
  int corner_window = 3;         // curve edges on each side over which a curve's turn is judged
  void validate() const;         // throws OptionsError naming the field
};

enum VertexKind : signed char { kFree = 0, kCurve = 1, kCorner = 2 };

struct Features {
  std::vector<char> edge_is_feature;     // per QuadTopology edge
  std::vector<signed char> vertex_kind;  // per vertex: kFree, kCurve or kCorner
  std::vector<int> edge_curve;           // curve of each feature edge, -1 for other edges
  std::vector<int> vertex_curve;         // curve of each kCurve vertex, -1 for other vertices
  int num_curves = 0;

  std::size_t num_feature_edges() const;
  std::size_t count(VertexKind kind) const;
};

Features detect_features(const QuadMesh& mesh, const FeatureOptions& options = {});

// The vertices of each curve in order along it (num_curves lists): an open curve from one end
// corner to the other (both included), a closed loop once around with its first vertex repeated
// at the end.
std::vector<std::vector<int>> feature_polylines(const QuadMesh& mesh, const Features& features);

// The filtered unit quad normals of steps 0 and 1 above (one per quad; zero for a degenerate quad).
std::vector<Vec3> filtered_quad_normals(const QuadMesh& mesh, const FeatureOptions& options = {});

}  // namespace hexflow

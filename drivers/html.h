// Self-contained SVG histograms and HTML pages for `hexflow compare` (no external libraries, no
// network: everything is inline).
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "mesh/types.h"

namespace hexflow::cli {

// A vertical line across a histogram at `value` (e.g. the optimiser's threshold), labelled.
struct HistogramMark {
  double value = 0;
  std::string label;
};

struct HistogramSeries {
  std::string name;
  std::string color;  // CSS colour, e.g. "#888888"
  std::vector<double> values;
};

// Histogram of each series over [lo, hi] with `bins` equal bins, drawn over one another as
// translucent bars (values outside [lo, hi] are counted in the end bins, which are labelled
// "<= lo" / ">= hi"; non-finite values are skipped). The y axis is logarithmic (count + 1), so
// that the few bad elements stay visible next to thousands of good ones. Returns an <svg>
// element (width x height pixels).
// marks: dashed vertical lines with their labels (those outside [lo, hi] are not drawn).
std::string svg_histogram(const std::string& title, const std::string& xlabel, double lo,
                          double hi, int bins, const std::vector<HistogramSeries>& series,
                          int width = 560, int height = 300,
                          const std::vector<HistogramMark>& marks = {});

// A picture of a mesh's boundary as an <svg> element, rendered here (no library, no script):
// orthographic view from a fixed oblique direction (from +x, -y, +z, z up), the faces drawn
// back to front (painter's algorithm), flat-shaded by their normal, coloured by the scaled
// Jacobian of the element each face belongs to (picture_colour), the faces of the `marked`
// elements outlined in magenta, and a numbered magenta ring at each marked element's centroid
// drawn over everything (so that marked elements inside the mesh are found as well).
//   faces:        boundary quads in vertex ids of `points` (outward for positive elements)
//   face_element: the element each face belongs to; element_sj: scaled Jacobian per element
//   marked, marked_centroids: the elements to mark (worst first) and their centroids
//   fit:          the points the view is fitted to (the same for every picture to compare;
//                 null: `points`)
// With more than `cull_above` faces only front-facing ones are drawn; at most `max_faces` (the
// nearest) are drawn, and the caption says so. Coordinates have one decimal: about 70 bytes a
// face.
struct MeshPicture {
  std::string title;
  const std::vector<Vec3>* points = nullptr;
  const std::vector<std::array<int, 4>>* faces = nullptr;
  const std::vector<int>* face_element = nullptr;
  const std::vector<double>* element_sj = nullptr;
  std::vector<std::size_t> marked;
  std::vector<Vec3> marked_centroids;
  const std::vector<Vec3>* fit = nullptr;
  int width = 600, height = 470;
  std::size_t cull_above = 1500;
  std::size_t max_faces = 20000;
};
std::string svg_mesh_picture(const MeshPicture& picture);

// The colour of a scaled Jacobian in the picture: dark red <= 0, orange below 0.2, yellow at
// 0.5, green at 1 ("#rrggbb", before shading).
std::string picture_colour(double scaled_jacobian);
// The colour bar of picture_colour from -1 to 1 with labels, as an <svg> element.
std::string svg_colour_bar(int width = 600, int height = 52);

// Escapes & < > " for HTML text and attributes.
std::string html_escape(const std::string& s);

}  // namespace hexflow::cli

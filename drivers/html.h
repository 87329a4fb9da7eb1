// Self-contained SVG histograms and HTML pages for `hexflow compare` (no external libraries, no
// network: everything is inline).
#pragma once
#include <string>
#include <vector>

namespace hexflow::cli {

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
std::string svg_histogram(const std::string& title, const std::string& xlabel, double lo,
                          double hi, int bins, const std::vector<HistogramSeries>& series,
                          int width = 560, int height = 300);

// Escapes & < > " for HTML text and attributes.
std::string html_escape(const std::string& s);

}  // namespace hexflow::cli

#include "drivers/html.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "metrics/mesh_quality.h"

namespace hexflow::cli {

std::string html_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string svg_histogram(const std::string& title, const std::string& xlabel, double lo,
                          double hi, int bins, const std::vector<HistogramSeries>& series,
                          int width, int height) {
  bins = std::max(1, bins);
  if (!(hi > lo)) hi = lo + 1;
  std::vector<std::vector<std::size_t>> counts(series.size(), std::vector<std::size_t>(bins, 0));
  std::size_t peak = 1;
  for (std::size_t s = 0; s < series.size(); ++s) {
    for (double v : series[s].values) {
      if (!std::isfinite(v)) continue;
      ++counts[s][histogram_bin(v, lo, hi, bins)];
    }
    for (std::size_t c : counts[s]) peak = std::max(peak, c);
  }
  const double ml = 52, mr = 12, mt = 28, mb = 42;
  const double pw = width - ml - mr, ph = height - mt - mb;
  // 8 % headroom above the highest bar, so that it does not run into the frame.
  const double ymax = 1.08 * std::log10(static_cast<double>(peak) + 1.0);
  auto ypix = [&](double count) { return mt + ph * (1.0 - std::log10(count + 1.0) / ymax); };
  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" "
      "font-family=\"sans-serif\" font-size=\"11\">\n"
      "<rect x=\"0\" y=\"0\" width=\"{0}\" height=\"{1}\" fill=\"white\"/>\n"
      "<text x=\"{2}\" y=\"16\" font-size=\"13\" font-weight=\"bold\">{3}</text>\n",
      width, height, ml, html_escape(title));
  // y grid: 1, 10, 100, ...
  for (double c = 1; c <= static_cast<double>(peak) * 1.0001; c *= 10) {
    const double y = ypix(c);
    svg += fmt::format("<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"#dddddd\"/>"
                       "<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\">{}</text>\n",
                       ml, y, ml + pw, y, ml - 4, y + 4, static_cast<long long>(c));
  }
  const double bw = pw / bins;
  for (std::size_t s = 0; s < series.size(); ++s) {
    const double opacity = s == 0 ? 0.45 : 0.55;
    for (int b = 0; b < bins; ++b) {
      if (counts[s][b] == 0) continue;
      const double y = ypix(static_cast<double>(counts[s][b]));
      svg += fmt::format(
          "<rect x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" fill=\"{}\" "
          "fill-opacity=\"{}\"><title>{}: {}</title></rect>\n",
          ml + b * bw, y, bw, mt + ph - y, html_escape(series[s].color), opacity,
          html_escape(series[s].name), counts[s][b]);
    }
  }
  // axes and x ticks
  svg += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{2:.1f}\" y2=\"{1:.1f}\" stroke=\"black\"/>"
                     "<line x1=\"{0:.1f}\" y1=\"{3:.1f}\" x2=\"{0:.1f}\" y2=\"{1:.1f}\" stroke=\"black\"/>\n",
                     ml, mt + ph, ml + pw, mt);
  const int ticks = 5;
  for (int t = 0; t < ticks; ++t) {
    const double v = lo + (hi - lo) * t / (ticks - 1);
    const double x = ml + pw * t / (ticks - 1);
    std::string label = fmt::format("{:g}", v);
    if (t == 0) label = "\u2264" + label;
    if (t == ticks - 1) label = "\u2265" + label;
    svg += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" stroke=\"black\"/>"
                       "<text x=\"{0:.1f}\" y=\"{3:.1f}\" text-anchor=\"middle\">{4}</text>\n",
                       x, mt + ph, mt + ph + 4, mt + ph + 16, html_escape(label));
  }
  svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{}</text>\n",
                     ml + pw / 2, static_cast<double>(height) - 6, html_escape(xlabel));
  svg += fmt::format("<text x=\"12\" y=\"{:.1f}\" text-anchor=\"middle\" transform=\"rotate(-90 12 {:.1f})\">"
                     "elements (log scale)</text>\n",
                     mt + ph / 2, mt + ph / 2);
  // legend
  double lx = ml + pw - 150, ly = mt + 6;
  for (const HistogramSeries& s : series) {
    svg += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"12\" height=\"10\" fill=\"{}\" fill-opacity=\"0.6\"/>"
                       "<text x=\"{:.1f}\" y=\"{:.1f}\">{}</text>\n",
                       lx, ly, html_escape(s.color), lx + 16, ly + 9, html_escape(s.name));
    ly += 15;
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace hexflow::cli

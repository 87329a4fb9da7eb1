#include "drivers/html.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Geometry>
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
                          int width, int height, const std::vector<HistogramMark>& marks) {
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
  // threshold lines, labelled below the legend's rows
  const double mark_y = mt + 20 + 15.0 * static_cast<double>(series.size());
  for (const HistogramMark& m : marks) {
    if (!(m.value >= lo && m.value <= hi)) continue;
    const double x = ml + pw * (m.value - lo) / (hi - lo);
    svg += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" "
                       "stroke=\"#9400d3\" stroke-width=\"1.5\" stroke-dasharray=\"5,3\"/>"
                       "<text x=\"{3:.1f}\" y=\"{4:.1f}\" fill=\"#9400d3\">{5}</text>\n",
                       x, mt, mt + ph, x + 3, mark_y, html_escape(m.label));
  }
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

namespace {

struct Rgb {
  double r, g, b;
};

// picture_colour's stops (scaled Jacobian, colour).
Rgb colour_of(double sj) {
  static const std::array<std::pair<double, Rgb>, 6> kStops = {{{-1.0, {103, 0, 31}},
                                                                 {0.0, {178, 24, 43}},
                                                                 {0.2, {244, 109, 67}},
                                                                 {0.5, {254, 224, 139}},
                                                                 {0.8, {166, 217, 106}},
                                                                 {1.0, {26, 152, 80}}}};
  if (!std::isfinite(sj)) sj = -1;  // degenerate
  sj = std::clamp(sj, -1.0, 1.0);
  if (sj <= 0) {
    // everything not positive is the inverted colour band
    const double t = (sj + 1.0);
    const Rgb& a = kStops[0].second;
    const Rgb& b = kStops[1].second;
    return {a.r + t * (b.r - a.r), a.g + t * (b.g - a.g), a.b + t * (b.b - a.b)};
  }
  for (std::size_t i = 1; i + 1 < kStops.size(); ++i) {
    const double x0 = kStops[i].first, x1 = kStops[i + 1].first;
    if (sj <= x1) {
      const double t = (sj - x0) / (x1 - x0);
      const Rgb& a = kStops[i].second;
      const Rgb& b = kStops[i + 1].second;
      return {a.r + t * (b.r - a.r), a.g + t * (b.g - a.g), a.b + t * (b.b - a.b)};
    }
  }
  return kStops.back().second;
}

std::string hex_colour(const Rgb& c) {
  auto byte = [](double v) { return static_cast<int>(std::lround(std::clamp(v, 0.0, 255.0))); };
  return fmt::format("#{:02x}{:02x}{:02x}", byte(c.r), byte(c.g), byte(c.b));
}

}  // namespace

std::string picture_colour(double scaled_jacobian) { return hex_colour(colour_of(scaled_jacobian)); }

std::string svg_colour_bar(int width, int height) {
  const double ml = 10, mr = 10, bar_h = 14;
  const double pw = width - ml - mr;
  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" "
      "font-family=\"sans-serif\" font-size=\"11\">\n",
      width, height);
  const int steps = 80;
  for (int i = 0; i < steps; ++i) {
    const double v = -1.0 + 2.0 * (i + 0.5) / steps;
    svg += fmt::format("<rect x=\"{:.1f}\" y=\"4\" width=\"{:.2f}\" height=\"{}\" fill=\"{}\"/>",
                       ml + pw * i / steps, pw / steps + 0.3, bar_h, picture_colour(v));
  }
  svg += "\n";
  for (double v : {-1.0, -0.5, 0.0, 0.2, 0.5, 0.8, 1.0}) {
    const double x = ml + pw * (v + 1) / 2;
    svg += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1}\" x2=\"{0:.1f}\" y2=\"{2}\" stroke=\"black\"/>"
                       "<text x=\"{0:.1f}\" y=\"{3}\" text-anchor=\"middle\">{4:g}</text>\n",
                       x, 4 + bar_h, 8 + bar_h, 20 + bar_h, v);
  }
  svg += fmt::format("<text x=\"{:.1f}\" y=\"{}\" text-anchor=\"middle\">scaled Jacobian of the "
                     "element a face belongs to (&#8804; 0: inverted)</text>\n",
                     ml + pw / 2, height - 1);
  svg += "</svg>\n";
  return svg;
}

std::string svg_mesh_picture(const MeshPicture& pic) {
  const std::vector<Vec3>& P = *pic.points;
  const std::vector<std::array<int, 4>>& F = *pic.faces;
  // The view: from +x, -y, +z toward the box's centre, z up; w points to the viewer.
  const Vec3 w = Vec3(1.0, -1.3, 0.9).normalized();
  const Vec3 r = Vec3(0, 0, 1).cross(w).normalized();
  const Vec3 u = w.cross(r);
  const Vec3 light = (w + 0.5 * u - 0.3 * r).normalized();
  // Fit: the projections of the fit points (their box's centre is the origin of the view).
  const std::vector<Vec3>& fit = pic.fit ? *pic.fit : P;
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  if (!fit.empty()) lo = hi = fit[0];
  for (const Vec3& p : fit) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Vec3 centre = 0.5 * (lo + hi);
  double xmin = 0, xmax = 0, ymin = 0, ymax = 0;
  for (const Vec3& p : fit) {
    const Vec3 d = p - centre;
    xmin = std::min(xmin, d.dot(r)), xmax = std::max(xmax, d.dot(r));
    ymin = std::min(ymin, d.dot(u)), ymax = std::max(ymax, d.dot(u));
  }
  const double top = 22, margin = 8;  // room for the title
  const double aw = pic.width - 2 * margin, ah = pic.height - top - margin - 14;
  const double span_x = std::max(xmax - xmin, 1e-300), span_y = std::max(ymax - ymin, 1e-300);
  const double scale = std::min(aw / span_x, ah / span_y);
  const double ox = margin + 0.5 * (aw - scale * span_x) - scale * xmin;
  const double oy = top + 0.5 * (ah - scale * span_y) + scale * ymax;
  auto sx = [&](const Vec3& p) { return ox + scale * (p - centre).dot(r); };
  auto sy = [&](const Vec3& p) { return oy - scale * (p - centre).dot(u); };

  // Faces to draw: all, or the front-facing ones of a big mesh; then the nearest max_faces.
  struct Item {
    std::size_t face;
    double depth;
    double shade;
  };
  std::vector<Item> items;
  items.reserve(F.size());
  const bool cull = F.size() > pic.cull_above;
  for (std::size_t f = 0; f < F.size(); ++f) {
    const auto& q = F[f];
    const Vec3 n = (P[q[2]] - P[q[0]]).cross(P[q[3]] - P[q[1]]);
    const double len = n.norm();
    const double facing = len > 0 ? n.dot(w) / len : 0.0;
    if (cull && facing <= 0) continue;
    const double lambert = len > 0 ? std::abs(n.dot(light)) / len : 0.0;
    double depth = 0;
    for (int k = 0; k < 4; ++k) depth += (P[q[k]] - centre).dot(w);
    items.push_back({f, depth / 4, 0.35 + 0.65 * lambert});
  }
  const std::size_t candidates = items.size();
  // Back to front: far (small depth) first; ties by face index, so the bytes are the same on
  // every run.
  std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) {
    return a.depth < b.depth || (a.depth == b.depth && a.face < b.face);
  });
  if (items.size() > pic.max_faces)
    items.erase(items.begin(), items.begin() + static_cast<std::ptrdiff_t>(items.size() - pic.max_faces));

  std::vector<char> is_marked;
  if (pic.face_element && !pic.marked.empty()) {
    std::size_t ne = pic.element_sj ? pic.element_sj->size() : 0;
    for (std::size_t m : pic.marked) ne = std::max(ne, m + 1);
    is_marked.assign(ne, 0);
    for (std::size_t m : pic.marked) is_marked[m] = 1;
  }

  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" "
      "font-family=\"sans-serif\" font-size=\"11\">\n"
      "<rect x=\"0\" y=\"0\" width=\"{0}\" height=\"{1}\" fill=\"white\"/>\n"
      "<text x=\"{2}\" y=\"15\" font-size=\"13\" font-weight=\"bold\">{3}</text>\n"
      "<g stroke=\"#000000\" stroke-opacity=\"0.35\" stroke-width=\"0.4\" stroke-linejoin=\"round\">\n",
      pic.width, pic.height, margin, html_escape(pic.title));
  for (const Item& it : items) {
    const auto& q = F[it.face];
    const int e = pic.face_element ? (*pic.face_element)[it.face] : static_cast<int>(it.face);
    const double sj = pic.element_sj && e >= 0 && static_cast<std::size_t>(e) < pic.element_sj->size()
                          ? (*pic.element_sj)[e]
                          : 1.0;
    Rgb c = colour_of(sj);
    c = {c.r * it.shade, c.g * it.shade, c.b * it.shade};
    const bool mark = e >= 0 && static_cast<std::size_t>(e) < is_marked.size() && is_marked[e];
    svg += fmt::format("<path d=\"M{:.1f} {:.1f}L{:.1f} {:.1f}L{:.1f} {:.1f}L{:.1f} {:.1f}Z\" fill=\"{}\"{}/>\n",
                       sx(P[q[0]]), sy(P[q[0]]), sx(P[q[1]]), sy(P[q[1]]), sx(P[q[2]]), sy(P[q[2]]),
                       sx(P[q[3]]), sy(P[q[3]]), hex_colour(c),
                       mark ? " stroke=\"#ff00ff\" stroke-opacity=\"1\" stroke-width=\"2\"" : "");
  }
  svg += "</g>\n";
  // The marked elements' centroids, numbered, over everything.
  for (std::size_t i = 0; i < pic.marked_centroids.size(); ++i) {
    const Vec3& p = pic.marked_centroids[i];
    svg += fmt::format("<circle cx=\"{0:.1f}\" cy=\"{1:.1f}\" r=\"5\" fill=\"none\" stroke=\"#ff00ff\" "
                       "stroke-width=\"2\"><title>#{2}: element {3}</title></circle>"
                       "<text x=\"{4:.1f}\" y=\"{5:.1f}\" fill=\"#c000c0\" font-size=\"10\" "
                       "font-weight=\"bold\">{2}</text>\n",
                       sx(p), sy(p), i + 1, i < pic.marked.size() ? pic.marked[i] : 0, sx(p) + 6,
                       sy(p) - 4);
  }
  std::string caption = fmt::format("{} of {} boundary faces drawn", items.size(), F.size());
  if (cull) caption += " (front-facing";
  if (items.size() < candidates) caption += cull ? ", nearest" : " (nearest";
  if (cull || items.size() < candidates) caption += ")";
  if (!pic.marked.empty())
    caption += fmt::format("; rings: the {} worst elements", pic.marked.size());
  svg += fmt::format("<text x=\"{}\" y=\"{}\" fill=\"#555555\" font-size=\"10\">{}</text>\n", margin,
                     pic.height - 4, html_escape(caption));
  svg += "</svg>\n";
  return svg;
}

}  // namespace hexflow::cli

// The SVG histograms of `hexflow compare` (drivers/html.h).
#include <catch2/catch.hpp>

#include <array>
#include <string>
#include <vector>

#include "drivers/html.h"

TEST_CASE("the SVG histogram counts condition 1e30/3 and 2e31 in the last of 40 bins, not the first",
          "[drivers][histogram]") {
  const std::string svg = hexflow::cli::svg_histogram(
      "t", "condition", 1, 6, 40, {{"original", "#888888", {1e30 / 3, 2e31, 1e300}}});
  // 560 x 300 pixels, plot from x = 52 to 548: the last bin starts at 52 + 39 * 12.4.
  CHECK(svg.find("<rect x=\"535.60\"") != std::string::npos);
  CHECK(svg.find("<title>original: 3</title>") != std::string::npos);
  CHECK(svg.find("<rect x=\"52.00\"") == std::string::npos);
}

TEST_CASE("histogram threshold marks: a dashed line at 0.2 of [-1, 1] (x = 349.6) with its label, and one outside the range is not drawn",
          "[drivers][histogram]") {
  const std::string svg = hexflow::cli::svg_histogram("t", "scaled Jacobian", -1, 1, 40,
                                                      {{"original", "#888888", {0.5}}}, 560, 300,
                                                      {{0.2, "threshold 0.2"}, {3.0, "outside"}});
  // plot from x = 52 to 548: 0.2 is at 52 + 496 * 1.2 / 2
  CHECK(svg.find("<line x1=\"349.6\" y1=\"28.0\" x2=\"349.6\"") != std::string::npos);
  CHECK(svg.find(">threshold 0.2</text>") != std::string::npos);
  CHECK(svg.find("outside") == std::string::npos);
}

namespace {
// A unit cube's 6 outward faces (the hex 0..7 in VTK order).
const std::vector<hexflow::Vec3> kCube = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                          {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
const std::vector<std::array<int, 4>> kCubeFaces = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                                    {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}
}  // namespace

TEST_CASE("the boundary picture of a cube: 6 faces back to front, coloured by their element's scaled Jacobian, the marked element outlined and ringed",
          "[drivers][picture]") {
  using namespace hexflow::cli;
  const std::vector<int> owner(6, 0);
  const std::vector<double> sj = {-0.5};  // inverted: dark red
  MeshPicture pic;
  pic.title = "cube";
  pic.points = &kCube;
  pic.faces = &kCubeFaces;
  pic.face_element = &owner;
  pic.element_sj = &sj;
  pic.marked = {0};
  pic.marked_centroids = {hexflow::Vec3(0.5, 0.5, 0.5)};
  const std::string svg = svg_mesh_picture(pic);
  CHECK(svg.rfind("<svg", 0) == 0);
  CHECK(count(svg, "<path d=\"M") == 6);         // a small mesh: every face, no culling
  CHECK(count(svg, "stroke=\"#ff00ff\"") == 7);  // 6 outlined faces + 1 ring
  CHECK(svg.find("6 of 6 boundary faces drawn; rings: the 1 worst elements") != std::string::npos);
  CHECK(svg.find("<title>#1: element 0</title>") != std::string::npos);
  std::vector<std::string> fills;
  for (std::size_t at = svg.find("<path d=\"M"); at != std::string::npos; at = svg.find("<path d=\"M", at + 1))
    fills.push_back(svg.substr(svg.find("fill=\"#", at) + 6, 7));
  REQUIRE(fills.size() == 6u);
  // every face has the inverted colour (178, 24, 43 at 0 .. 103, 0, 31 at -1), shaded: red
  // dominates green and blue
  for (const std::string& f : fills) {
    const int r = std::stoi(f.substr(1, 2), nullptr, 16), g = std::stoi(f.substr(3, 2), nullptr, 16),
              b = std::stoi(f.substr(5, 2), nullptr, 16);
    CHECK(r > 2 * g);
    CHECK(r > b);
  }
  CHECK(picture_colour(-0.5) == "#8d0c25");
  CHECK(picture_colour(1.0) == "#1a9850");
  CHECK(picture_colour(0.5) == "#fee08b");
  // a big mesh draws only its front faces: 3 of the cube's 6
  pic.cull_above = 5;
  const std::string culled = svg_mesh_picture(pic);
  CHECK(count(culled, "<path d=\"M") == 3);
  CHECK(culled.find("3 of 6 boundary faces drawn (front-facing)") != std::string::npos);
  // and at most max_faces, the nearest
  pic.max_faces = 2;
  CHECK(count(svg_mesh_picture(pic), "<path d=\"M") == 2);
}

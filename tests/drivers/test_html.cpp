// The SVG histograms of `hexflow compare` (drivers/html.h).
#include <catch2/catch.hpp>

#include <string>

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

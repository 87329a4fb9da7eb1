// Equality with Verdict (VTK 9.1 vtkMeshQuality) on data/verdict-reference/{hex,quad}.csv:
// 1,000 random hexes and 1,000 random 3D quads with their scaled Jacobian, condition and Oddy,
// computed by VTK on double points (the coordinates in the files are exact doubles).
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "metrics/hex_quality.h"
#include "metrics/mesh_quality.h"
#include "metrics/quad_quality.h"

using namespace hexflow;

namespace {

std::vector<std::vector<double>> read_csv(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in.good());
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

// Our value matches VTK's within 1e-13 relative; where VTK reports its "infinite" 1e30 (or
// 1e30/3, 5e29) ours is exactly the same value.
bool agrees(double ours, double vtk, double& worst_rel) {
  if (std::abs(vtk) >= 1e29) return ours == vtk;
  const double err = std::abs(ours - vtk);
  const double rel = vtk != 0 ? err / std::abs(vtk) : err;
  worst_rel = std::max(worst_rel, rel);
  return rel <= 1e-13;
}

}  // namespace

TEST_CASE("hex metrics equal VTK 9.1's on all 1000 reference hexes within 1e-13 relative, every 1e30 exactly",
          "[verdict][hex]") {
  const auto rows = read_csv(std::string(HEXFLOW_DATA_DIR) + "/verdict-reference/hex.csv");
  REQUIRE(rows.size() == 1000);
  int bad = 0;
  double worst_rel = 0;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const auto& row = rows[r];
    REQUIRE(row.size() == 27);
    std::array<Vec3, 8> p;
    for (int k = 0; k < 8; ++k) p[k] = Vec3(row[3 * k], row[3 * k + 1], row[3 * k + 2]);
    const HexQuality q = hex_quality(p);
    const double ours[3] = {q.scaled_jacobian, q.condition, q.oddy};
    const double cheap[3] = {hex_scaled_jacobian(p), hex_condition(p), hex_oddy(p)};
    for (int m = 0; m < 3; ++m) {
      const bool ok = agrees(ours[m], row[24 + m], worst_rel) &&
                      agrees(cheap[m], row[24 + m], worst_rel);
      if (!ok && ++bad <= 10)
        WARN("hex row " << r + 2 << " metric " << m << ": ours " << ours[m] << " / " << cheap[m]
                        << ", VTK " << row[24 + m] << (q.degenerate ? " (degenerate)" : ""));
    }
  }
  INFO("largest relative difference " << worst_rel);
  CHECK(bad == 0);
}

TEST_CASE("quad metrics equal VTK 9.1's on all 1000 reference quads within 1e-13 relative, every 1e30 exactly",
          "[verdict][quad]") {
  const auto rows = read_csv(std::string(HEXFLOW_DATA_DIR) + "/verdict-reference/quad.csv");
  REQUIRE(rows.size() == 1000);
  int bad = 0;
  double worst_rel = 0;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const auto& row = rows[r];
    REQUIRE(row.size() == 15);
    std::array<Vec3, 4> p;
    for (int k = 0; k < 4; ++k) p[k] = Vec3(row[3 * k], row[3 * k + 1], row[3 * k + 2]);
    const QuadQuality q = quad_quality(p);
    const double ours[3] = {q.scaled_jacobian, q.condition, q.oddy};
    for (int m = 0; m < 3; ++m) {
      if (!agrees(ours[m], row[12 + m], worst_rel) && ++bad <= 10)
        WARN("quad row " << r + 2 << " metric " << m << ": ours " << ours[m] << ", VTK "
                         << row[12 + m] << (q.degenerate ? " (degenerate)" : ""));
    }
  }
  INFO("largest relative difference " << worst_rel);
  CHECK(bad == 0);
}

TEST_CASE("the vectorised mesh pass gives bit-identical values to hex_quality on all 1000 reference hexes",
          "[verdict][hex][mesh]") {
  const auto rows = read_csv(std::string(HEXFLOW_DATA_DIR) + "/verdict-reference/hex.csv");
  std::vector<Vec3> pts;
  std::vector<Hex> hexes;
  for (const auto& row : rows) {
    Hex h;
    for (int k = 0; k < 8; ++k) {
      h[k] = static_cast<int>(pts.size());
      pts.emplace_back(row[3 * k], row[3 * k + 1], row[3 * k + 2]);
    }
    hexes.push_back(h);
  }
  const HexMesh mesh(pts, hexes);
  const std::vector<HexQuality> all = hex_mesh_quality(mesh);
  REQUIRE(all.size() == rows.size());
  int differ = 0;
  for (std::size_t h = 0; h < hexes.size(); ++h) {
    const HexQuality q = hex_quality(hex_points(mesh, static_cast<int>(h)));
    const HexQuality& b = all[h];
    differ += !(q.scaled_jacobian == b.scaled_jacobian && q.condition == b.condition &&
                q.oddy == b.oddy && q.min_corner_jacobian == b.min_corner_jacobian &&
                q.inverted == b.inverted && q.degenerate == b.degenerate);
  }
  CHECK(differ == 0);
}

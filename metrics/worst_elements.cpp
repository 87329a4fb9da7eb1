#include "metrics/worst_elements.h"

#include <algorithm>

#include "mesh/errors.h"

namespace hexflow {

namespace {

template <class Q>
double rank_value(const Q& q) {
  return q.degenerate ? std::min(q.scaled_jacobian, 0.0) : q.scaled_jacobian;
}

template <class Mesh, class Q, class Cells>
std::vector<ElementQuality> select_worst(const Mesh& mesh, const Cells& cells, const std::vector<Q>& q,
                                         const WorstSelection& s) {
  if (q.size() != cells.size())
    throw MeshError("worst_elements: " + std::to_string(q.size()) + " qualities for " +
                    std::to_string(cells.size()) + " elements");
  std::vector<std::size_t> ids;
  ids.reserve(q.size());
  for (std::size_t i = 0; i < q.size(); ++i)
    if (rank_value(q[i]) < s.below) ids.push_back(i);
  const auto less = [&](std::size_t a, std::size_t b) {
    const double va = rank_value(q[a]), vb = rank_value(q[b]);
    return va < vb || (va == vb && a < b);
  };
  const std::size_t n = std::min(s.worst, ids.size());
  std::partial_sort(ids.begin(), ids.begin() + static_cast<std::ptrdiff_t>(n), ids.end(), less);
  ids.resize(n);
  std::vector<ElementQuality> out(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = ids[k];
    ElementQuality& e = out[k];
    e.id = i;
    for (int v : cells[i]) e.centroid += mesh.point(v);
    e.centroid /= static_cast<double>(cells[i].size());
    e.scaled_jacobian = q[i].scaled_jacobian;
    e.condition = q[i].condition;
    e.oddy = q[i].oddy;
    e.inverted = q[i].inverted;
    e.degenerate = q[i].degenerate;
  }
  return out;
}

}  // namespace

std::vector<ElementQuality> worst_elements(const HexMesh& mesh, const std::vector<HexQuality>& q,
                                           const WorstSelection& select) {
  return select_worst(mesh, mesh.hexes(), q, select);
}

std::vector<ElementQuality> worst_elements(const QuadMesh& mesh, const std::vector<QuadQuality>& q,
                                           const WorstSelection& select) {
  return select_worst(mesh, mesh.quads(), q, select);
}

}  // namespace hexflow

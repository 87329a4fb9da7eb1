// Where the bad elements are: the elements of a mesh with the lowest scaled Jacobian, each with
// its id, centroid and Verdict qualities (the list `hexflow quality --worst / --below` prints).
//
// Order: by scaled Jacobian ascending, ties by element id ascending (a total order, so the list is
// the same on every run). A degenerate element ranks with min(scaled Jacobian, 0), as in the
// summary's worst (Verdict gives 1e30 to a zero-length edge).
#pragma once
#include <cstddef>
#include <limits>
#include <vector>

#include "mesh/hex_mesh.h"
#include "mesh/quad_mesh.h"
#include "metrics/hex_quality.h"
#include "metrics/quad_quality.h"

namespace hexflow {

struct WorstSelection {
  std::size_t worst = std::numeric_limits<std::size_t>::max();  // at most this many elements
  // only elements whose ranking scaled Jacobian is < below (infinity: all)
  double below = std::numeric_limits<double>::infinity();
};

struct ElementQuality {
  std::size_t id = 0;  // 0-based element index (VTK, ParaView); id + 1 is the 1-based number
  Vec3 centroid = Vec3::Zero();  // mean of the element's corners
  double scaled_jacobian = 0, condition = 0, oddy = 0;
  bool inverted = false, degenerate = false;
};

// q: the mesh's qualities (hex_mesh_quality / quad_mesh_quality), one per element.
std::vector<ElementQuality> worst_elements(const HexMesh& mesh, const std::vector<HexQuality>& q,
                                           const WorstSelection& select);
std::vector<ElementQuality> worst_elements(const QuadMesh& mesh, const std::vector<QuadQuality>& q,
                                           const WorstSelection& select);

}  // namespace hexflow

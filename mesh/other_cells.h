// The cells of a volume mesh that are not hexahedra (tetrahedra, pyramids, wedges, quads on the
// boundary, ...): read, kept unchanged and written back in the input's cell order, with their
// cell-field values. Cell types are VTK's ids and node orders (10 tetra, 13 wedge, 14 pyramid,
// 9 quad, 5 triangle, ...); every format reader maps its own cell kinds onto them.
#pragma once
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "mesh/types.h"

namespace hexflow {

// VTK cell type names ("tetra", "pyramid", ...); nullptr for an unknown id.
const char* vtk_cell_type_name(int type);
// Nodes of a linear VTK cell type of fixed size (tetra 4, pyramid 5, wedge 6, quad 4, ...); 0 for
// types of variable size (polygon, poly_line, ...) and unknown ids.
int vtk_cell_type_nodes(int type);

struct OtherCells {
  std::vector<int> types;             // VTK cell type of each cell
  std::vector<int> offsets{0};        // cell c is connectivity[offsets[c] .. offsets[c+1])
  std::vector<int> connectivity;      // vertex ids of the mesh
  // Cell-field values of these cells, by name (the hex values of a field are the mesh's
  // cell_fields()); a field missing here is written as 0 for these cells.
  Fields fields;
  // Output order of all cells: one entry per cell, 0 for the next hex, 1 for the next other
  // cell. Empty: the hexes first, then the other cells.
  std::vector<signed char> order;

  std::size_t size() const { return types.size(); }
  bool empty() const { return types.empty(); }
  int cell_size(std::size_t c) const { return offsets[c + 1] - offsets[c]; }
  const int* cell(std::size_t c) const { return connectivity.data() + offsets[c]; }
  void add(int type, const int* vertices, int n);
  // Number of cells of each type name ("tetra" -> 445).
  std::map<std::string, std::size_t> counts() const;
  // "445 tetra, 190 pyramid" (by name), or "" when empty.
  std::string describe() const;
};

}  // namespace hexflow

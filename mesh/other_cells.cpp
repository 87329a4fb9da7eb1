#include "mesh/other_cells.h"

namespace hexflow {

const char* vtk_cell_type_name(int t) {
  switch (t) {
    case 1: return "vertex";
    case 2: return "poly_vertex";
    case 3: return "line";
    case 4: return "poly_line";
    case 5: return "triangle";
    case 6: return "triangle_strip";
    case 7: return "polygon";
    case 8: return "pixel";
    case 9: return "quad";
    case 10: return "tetra";
    case 11: return "voxel";
    case 12: return "hexahedron";
    case 13: return "wedge";
    case 14: return "pyramid";
    case 15: return "pentagonal_prism";
    case 16: return "hexagonal_prism";
    case 21: return "quadratic_edge";
    case 22: return "quadratic_triangle";
    case 23: return "quadratic_quad";
    case 24: return "quadratic_tetra";
    case 25: return "quadratic_hexahedron";
    case 26: return "quadratic_wedge";
    case 27: return "quadratic_pyramid";
    case 28: return "biquadratic_quad";
    case 29: return "triquadratic_hexahedron";
    case 42: return "polyhedron";
    default: break;
  }
  if ((t >= 30 && t <= 41) || (t >= 51 && t <= 82)) return "higher_order_cell";
  return nullptr;
}

int vtk_cell_type_nodes(int t) {
  switch (t) {
    case 1: return 1;
    case 3: return 2;
    case 5: return 3;
    case 8: case 9: case 10: return 4;
    case 14: return 5;
    case 13: return 6;
    case 11: case 12: return 8;
    case 15: return 10;
    case 16: return 12;
    case 21: return 3;
    case 22: return 6;
    case 23: return 8;
    case 24: return 10;
    case 25: return 20;
    case 26: return 15;
    case 27: return 13;
    case 28: return 9;
    case 29: return 27;
    default: return 0;
  }
}

void OtherCells::add(int type, const int* v, int n) {
  types.push_back(type);
  connectivity.insert(connectivity.end(), v, v + n);
  offsets.push_back(static_cast<int>(connectivity.size()));
}

std::map<std::string, std::size_t> OtherCells::counts() const {
  std::map<std::string, std::size_t> c;
  for (int t : types) {
    const char* name = vtk_cell_type_name(t);
    ++c[name ? name : "type " + std::to_string(t)];
  }
  return c;
}

std::string OtherCells::describe() const {
  std::string s;
  for (const auto& [name, n] : counts()) s += (s.empty() ? "" : ", ") + std::to_string(n) + " " + name;
  return s;
}

}  // namespace hexflow

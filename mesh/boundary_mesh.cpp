#include "mesh/boundary_mesh.h"

namespace hexflow {

QuadMesh boundary_quad_mesh(const HexMesh& mesh) {
  const HexTopology& t = mesh.topology();
  QuadMesh s = mesh.boundary_surface();
  const std::size_t nv = t.surface_to_mesh.size(), nf = t.boundary_faces.size();
  for (const auto& [name, values] : mesh.point_fields()) {
    if (values.size() != mesh.num_vertices()) continue;
    std::vector<double>& v = s.point_fields()[name];
    v.resize(nv);
    for (std::size_t i = 0; i < nv; ++i) v[i] = values[static_cast<std::size_t>(t.surface_to_mesh[i])];
  }
  for (const auto& [name, values] : mesh.cell_fields()) {
    if (values.size() != mesh.num_hexes()) continue;
    std::vector<double>& v = s.cell_fields()[name];
    v.resize(nf);
    for (std::size_t f = 0; f < nf; ++f) v[f] = values[static_cast<std::size_t>(t.boundary_face_hex[f])];
  }
  std::vector<double>& id = s.point_fields()["hex_vertex_id"];
  id.assign(t.surface_to_mesh.begin(), t.surface_to_mesh.end());
  std::vector<double>& hex = s.cell_fields()["hex_id"];
  hex.assign(t.boundary_face_hex.begin(), t.boundary_face_hex.end());
  std::vector<double>& side = s.cell_fields()["hex_face"];
  side.assign(t.boundary_face_side.begin(), t.boundary_face_side.end());
  return s;
}

}  // namespace hexflow

// Links the installed library: builds one hex, checks its boundary (6 faces, 8 vertices) and
// writes it through the installed IO code. Exit code 0 only if every check holds.
#include <hexflow/mesh/hex_mesh.h>
#include <hexflow/mesh/io/mesh_io.h>

#include <cstdio>

int main(int argc, char** argv) {
  using namespace hexflow;
  std::vector<Vec3> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                         {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  HexMesh mesh(p, {Hex{0, 1, 2, 3, 4, 5, 6, 7}});
  const auto& t = mesh.topology();
  if (t.boundary_faces.size() != 6 || t.boundary_vertices.size() != 8) return 1;
  if (hex_volume(hex_points(mesh, 0)) < 0.999999) return 1;
  if (argc > 1) {
    write_mesh(argv[1], mesh);
    HexMesh back = read_hex_mesh(argv[1]);
    if (back.num_hexes() != 1) return 1;
  }
  std::puts("consumer: ok");
  return 0;
}

// hexflow boundary IN OUT: writes a hex mesh's boundary as a quad surface (mesh/boundary_mesh.h)
// with the hex-mesh vertex id of each surface vertex as the point field "hex_vertex_id" and the
// owning hex of each face as the cell field "hex_id". OUT may be any quad format (.vtk .vtu .msh
// .mesh .obj .off .ply; .obj and .off hold no fields). Written atomically; IN is never overwritten.
#include <filesystem>
#include <iostream>

#include "drivers/command.h"
#include "mesh/boundary_mesh.h"
#include "mesh/io/mesh_io.h"

namespace hexflow::cli {
namespace {

struct BoundaryArgs {
  std::string in, out;
  bool binary = false;
};

void setup(CLI::App& root) {
  auto args = std::make_shared<BoundaryArgs>();
  CLI::App* cmd = root.add_subcommand(
      "boundary", "Write a hex mesh's boundary as a quad surface, with the original vertex ids as "
                  "the point field hex_vertex_id and the owning hexes as the cell field hex_id");
  cmd->add_option("IN", args->in, "Hex mesh (.vtk .vtu .msh .mesh)")->required();
  cmd->add_option("OUT", args->out, "Quad surface (.vtk .vtu .msh .mesh .obj .off .ply .stl)")->required();
  cmd->add_flag("--binary", args->binary, "Binary output (.vtk big-endian, .vtu base64, .ply, .stl)");
  cmd->callback([args] {
    if (!is_supported_extension(args->out))
      throw UsageError(args->out + ": unknown output format (use .vtk .vtu .msh .mesh .obj .off .ply .stl)");
    if (!is_supported_extension(args->in))
      throw UsageError(args->in + ": unknown input format (use .vtk .vtu .msh .mesh)");
    {
      namespace fs = std::filesystem;
      std::error_code ec;
      if ((fs::exists(args->out, ec) && fs::equivalent(args->in, args->out, ec)) ||
          fs::weakly_canonical(fs::absolute(args->in), ec) == fs::weakly_canonical(fs::absolute(args->out), ec))
        throw UsageError("OUT is the same file as IN (" + args->out + "); refusing to overwrite the input");
    }
    ReadOptions ro;
    const HexMesh mesh = read_hex_mesh(args->in, ro);
    const QuadMesh surface = boundary_quad_mesh(mesh);
    WriteOptions wo;
    wo.binary = args->binary;
    try {
      write_mesh(args->out, surface, wo);
    } catch (const IoError& e) {
      throw WorkFailed(e.what());
    }
    std::cout << "wrote " << args->out << ": " << surface.num_quads() << " boundary quads, "
              << surface.num_vertices() << " vertices (of " << mesh.num_hexes() << " hexes, "
              << mesh.num_vertices() << " vertices)\n";
  });
}

}  // namespace
HEXFLOW_COMMAND(25, setup);
}  // namespace hexflow::cli

// hexflow convert IN OUT: reads any supported format and writes any other that can hold the mesh
// (a hex mesh cannot go into .obj/.off/.ply). The output is written atomically; IN is never
// overwritten.
#include <iostream>

#include "drivers/command.h"
#include "drivers/output_check.h"
#include "mesh/io/mesh_io.h"

namespace hexflow::cli {
namespace {

struct ConvertArgs {
  std::string in, out;
  bool binary = false;
  std::string vtk_version = "4.2";
  std::string gmsh_version = "4.1";
  bool fix_orientation = false;
  bool no_fields = false;
  bool drop_other_cells = false;
};

void setup(CLI::App& root) {
  auto args = std::make_shared<ConvertArgs>();
  CLI::App* cmd = root.add_subcommand(
      "convert", "Convert a mesh between .vtk .vtu .msh .mesh .inp .exo (hex or quad) and .obj .off .ply (quad surfaces)");
  cmd->add_option("IN", args->in, "Input mesh")->required();
  cmd->add_option("OUT", args->out, "Output mesh; the format follows the extension")->required();
  cmd->add_flag("--binary", args->binary, "Binary output (.vtk big-endian, .vtu base64, .ply, .msh 4.1)");
  cmd->add_option("--vtk-version", args->vtk_version, "Legacy .vtk layout: 4.2 (CELLS) or 5.1 (OFFSETS/CONNECTIVITY)")
      ->check(CLI::IsMember({"4.2", "5.1"}))
      ->capture_default_str();
  cmd->add_option("--gmsh-version", args->gmsh_version, "Gmsh .msh version")
      ->check(CLI::IsMember({"2.2", "4.1"}))
      ->capture_default_str();
  cmd->add_flag("--fix-orientation", args->fix_orientation,
                "Flip the elements when all are negatively oriented (or a closed surface faces inward), and reorder hexes numbered mirrored against their neighbours");
  cmd->add_flag("--no-fields", args->no_fields, "Do not write point and cell fields");
  cmd->add_flag("--drop-other-cells", args->drop_other_cells,
                "Drop the non-hex cells of a hex mesh (tetra, pyramid, wedge, ...) instead of writing them");
  cmd->callback([args] {
    if (!is_supported_extension(args->out))
      throw UsageError(args->out + ": unknown output format (use .vtk .vtu .msh .mesh .inp .exo .obj .off .ply .stl)");
    if (!is_supported_extension(args->in))
      throw UsageError(args->in + ": unknown input format (use .vtk .vtu .msh .mesh .inp .exo .obj .off .ply)");
    check_outputs({args->in}, {{"OUT", args->out}});
    ReadOptions ro;
    ro.validation.fix_orientation = args->fix_orientation;
    ro.keep_other_cells = !args->drop_other_cells;
    const ReadResult r = read_mesh(args->in, ro);
    if (r.kind == MeshKind::hex && !extension_holds_hexes(args->out))
      throw UsageError(args->out + ": " + args->out.substr(args->out.find_last_of('.')) +
                       " holds quad surfaces only; cannot write a hex mesh there (use .vtk .vtu .msh .mesh .inp .exo)");
    if (r.kind == MeshKind::hex && r.hex.num_other_cells() > 0 && !extension_holds_other_cells(args->out))
      throw UsageError(args->out + ": this format cannot hold the input's " +
                       std::to_string(r.hex.num_other_cells()) + " non-hex cells (" +
                       r.hex.other_cells().describe() + "; use .vtk .vtu .inp .mesh .exo, or --drop-other-cells)");
    for (const auto& w : r.warnings) std::cerr << "hexflow: warning: " << w << "\n";
    WriteOptions wo;
    wo.binary = args->binary;
    wo.vtk_legacy_51 = args->vtk_version == "5.1";
    wo.gmsh_version = args->gmsh_version;
    wo.write_fields = !args->no_fields;
    try {
      if (r.kind == MeshKind::hex) write_mesh(args->out, r.hex, wo);
      else write_mesh(args->out, r.quad, wo);
    } catch (const IoError& e) {
      throw WorkFailed(e.what());
    }
    if (r.kind == MeshKind::hex)
      std::cout << "wrote " << args->out << ": " << r.hex.num_hexes() << " hexes, "
                << (r.hex.other_cells().empty() ? "" : r.hex.other_cells().describe() + ", ")
                << r.hex.num_vertices() << " vertices\n";
    else
      std::cout << "wrote " << args->out << ": " << r.quad.num_quads() << " quads, " << r.quad.num_vertices()
                << " vertices\n";
  });
}

}  // namespace
HEXFLOW_COMMAND(20, setup);
}  // namespace hexflow::cli

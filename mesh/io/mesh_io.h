// Reading and writing meshes; the format is chosen by the file's extension:
//   .vtk  VTK legacy, ASCII or binary (big-endian), UNSTRUCTURED_GRID (hex 12, quad 9) or
//         POLYDATA quads, classic CELLS layout (2.0-4.2) and 5.1 OFFSETS/CONNECTIVITY layout
//   .vtu  VTK XML unstructured grid, ASCII or base64 binary (also read: appended raw/base64 data
//         and zlib-compressed arrays, as VTK/ParaView and meshio write by default)
//   .msh  Gmsh 2.2 and 4.1 ASCII, 4.1 binary (hex = 5, quad = 3; physical tags -> integer cell field
//         "gmsh:physical", elementary tags -> "gmsh:geometrical")
//   .mesh MEDIT (Vertices, Quadrilaterals, Hexahedra; vertex refs -> point field "medit:ref",
//         element refs -> cell field "medit:ref")
//   .inp  ABAQUS (*NODE, *ELEMENT, *ELSET, *NSET; sets -> 0/1 fields "elset:NAME", "nset:NAME")
//   .e .exo .ex2 Exodus II through its C library (element blocks -> cell field "exodus:block_id",
//         node sets and side sets -> fields "exodus:nodeset:ID[:NAME]", "exodus:sideset:ID[:NAME]",
//         variables of the last time step -> fields; see exodus.cpp)
//   .obj .off .ply quad surfaces (parsed here, not with OpenMesh's readers, which keep only
//         float precision; PLY ASCII or binary, any endianness)
// ASCII output writes the shortest decimal form that reads back to the same double, so every
// text format round-trips coordinates exactly. .vtk 5.1 writes integer fields as vtktypeint64.
// A file with hexes gives a hex mesh; its other cells (tetra, pyramid, wedge, quads...) are
// kept in HexMesh::other_cells() and written back unchanged in the file's cell order by the
// .vtk and .vtu writers (writing them to another format is a MeshError); cells that cannot be
// kept (VTK polyhedra, or all of them with ReadOptions::keep_other_cells = false) are dropped
// with one warning giving their count. A file with quads and no hexes gives a quad surface; a
// file with neither is an error.
// Malformed input throws ParseError naming the file and line (or byte offset).
// Writing is atomic: a temporary file beside the target is renamed over it when complete.
#pragma once
#include <string>
#include <vector>

#include "mesh/hex_mesh.h"
#include "mesh/quad_mesh.h"
#include "mesh/validate.h"

namespace hexflow {

enum class MeshKind { hex, quad };

struct ReadOptions {
  bool validate = true;                // run validate() on the result
  // A hex mesh keeps the file's other cells (tetra, pyramid, wedge, quad...) in
  // HexMesh::other_cells(), with their cell-field values and the file's cell order; false drops
  // them with one warning giving their count.
  bool keep_other_cells = true;
  ValidationOptions validation;        // source is filled in with the path
};

struct ReadResult {
  MeshKind kind = MeshKind::hex;
  HexMesh hex;    // when kind == hex
  QuadMesh quad;  // when kind == quad
  std::vector<std::string> warnings;  // reader warnings (dropped cells...) then validation ones
  ValidationReport validation;
  std::string format;  // "vtk-legacy", "vtu", "gmsh", "medit", "abaqus", "exodus", "obj", "off", "ply"
};

ReadResult read_mesh(const std::string& path, const ReadOptions& options = {});
// Convenience: throws MeshError when the file holds no hexes (resp. no quads).
HexMesh read_hex_mesh(const std::string& path, const ReadOptions& options = {});
QuadMesh read_quad_mesh(const std::string& path, const ReadOptions& options = {});

struct WriteOptions {
  bool binary = false;          // .vtk: binary; .vtu: base64 binary; .ply: binary; .msh: 4.1 binary
  bool vtk_legacy_51 = false;   // .vtk: write the 5.1 OFFSETS/CONNECTIVITY layout (else 4.2)
  std::string gmsh_version = "4.1";  // .msh: "2.2" or "4.1"
  bool write_fields = true;
};

void write_mesh(const std::string& path, const HexMesh& mesh, const WriteOptions& options = {});
void write_mesh(const std::string& path, const QuadMesh& mesh, const WriteOptions& options = {});

// True if the extension is one of the formats above; `quads_only` ones (.obj .off .ply) hold
// only quad surfaces.
bool is_supported_extension(const std::string& path);
bool extension_holds_hexes(const std::string& path);
// True if the format writes a hex mesh's other cells (.vtk .vtu .inp .mesh .e .exo .ex2).
bool extension_holds_other_cells(const std::string& path);

}  // namespace hexflow

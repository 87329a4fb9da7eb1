// Reading the inputs of the surface domain (docs/METHOD.md §10): a target triangle surface for
// --surface, and a list of vertex ids for --fixed-ids.
//
// read_triangle_surface(): by extension,
//   .obj   v / f lines (f with 3 or more vertices, v/vt/vn forms, negative indices)
//   .off   OFF header, counts, points, faces "n i0 .. i(n-1)"
//   .stl   binary (84-byte header + 50 bytes per triangle, recognised by its exact size) or
//          ASCII (solid / facet / outer loop / vertex); coincident corners (the same three
//          doubles) are merged into one point, in order of first appearance
//   .ply   ascii, binary_little_endian or binary_big_endian; the vertex element's x, y, z and
//          the face element's vertex_indices (or vertex_index) list; other properties and
//          elements are skipped
//   .vtk   legacy POLYDATA (POLYGONS) or UNSTRUCTURED_GRID (cells of type 5 triangle and 9
//          quad; other cell types are skipped), ASCII or binary, classic or 5.1 OFFSETS /
//          CONNECTIVITY layout
// Quads are split along their shorter diagonal, polygons of more vertices fanned from their first
// vertex. Every count is checked against the bytes left in the file before anything is
// allocated from it. Malformed input throws ParseError naming the file and the line (or byte);
// a file without triangles throws ParseError too; IoError when the file cannot be read.
#pragma once
#include <string>
#include <vector>

#include "mesh/surface_projection.h"

namespace hexflow {

TargetSurface read_triangle_surface(const std::string& path);
bool is_triangle_surface_extension(const std::string& path);

// One 0-based vertex id per line (blank lines and lines starting with '#' are skipped); each id
// must be < num_vertices. Returns one flag per vertex (1 = listed).
std::vector<char> read_vertex_ids(const std::string& path, std::size_t num_vertices);

}  // namespace hexflow

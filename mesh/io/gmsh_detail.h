// Shared by the ASCII (gmsh.cpp) and binary (gmsh_binary.cpp) .msh 4.1 writers (internal).
#pragma once
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "mesh/io/io_detail.h"

namespace hexflow::io {

// The entities of a .msh 4.1 file for the cells of `m`: the cell field "gmsh:geometrical" gives
// the entity tags when each has one physical tag ("gmsh:physical"), else there is one entity
// per physical tag.
struct GmshEntities {
  std::vector<std::int64_t> of_cell;                      // entity tag of each cell
  std::map<std::int64_t, std::int64_t> physical;          // entity tag -> physical tag (0: none)
  std::map<std::int64_t, std::pair<Vec3, Vec3>> box;      // entity tag -> bounding box
  std::vector<std::pair<std::size_t, std::size_t>> runs;  // element blocks: runs of consecutive
                                                          // cells of one entity (cell order kept)
};
GmshEntities gmsh_entities(const MeshView& m, const WriteFlags& f);

}  // namespace hexflow::io

// Patch selection for local optimisation (issue 6): the bad elements (seeds), grown by k vertex
// rings, merged into connected patches. Works on any mesh whose elements have a fixed number of
// vertices (hexes: 8, quads: 4).
//
// A patch is a set of elements closed under "shares a vertex" among the grown set; its free
// vertices are the movable vertices all of whose elements lie in the patch, so moving them
// changes no element outside the patch. Two different patches share no vertex, so they can be
// solved at the same time.
#pragma once
#include <cstddef>
#include <vector>

#include "mesh/types.h"

namespace hexflow {

struct Patch {
  std::vector<int> elements;       // element ids, sorted
  std::vector<int> vertices;       // all vertices of the elements, sorted
  std::vector<int> free_vertices;  // movable vertices whose every element is in the patch, sorted
  std::vector<int> seeds;          // the bad elements it was grown from, sorted
};

// element_vertices: element e's vertices are element_vertices[e*nodes .. e*nodes + nodes).
// vertex_elements: elements around each vertex. movable[v] != 0 when vertex v may move.
// seeds: bad element ids. rings >= 0: vertex rings grown around the seeds.
std::vector<Patch> build_patches(const std::vector<int>& element_vertices, int nodes,
                                 const Csr& vertex_elements, const std::vector<char>& movable,
                                 const std::vector<int>& seeds, int rings);

}  // namespace hexflow

// Patch selection for local optimisation: the bad elements (seeds), each grown by k
// vertex rings, merged into connected patches. Works on any mesh whose elements have a fixed
// number of vertices (hexes: 8, quads: 4).
//
// Seeds are taken in the given order (worst first). A seed already inside a patch is covered by
// it. Otherwise its grown region is merged with every patch it overlaps (shares an element
// with), unless the merged patch would exceed max_elements: then the seed is deferred (returned
// in `deferred`, to be tried once the patches it overlaps are solved). A single seed's region
// is never cut, so a patch exceeds max_elements only when one region alone does.
// The free vertices of a patch are the movable vertices all of whose elements lie in the patch,
// so moving them changes no element outside the patch. Patches share no element, hence no free
// vertex, and no element of one patch has a free vertex of another: they can be solved at the
// same time.
#pragma once
#include <cstddef>
#include <vector>

#include "mesh/types.h"

namespace hexflow {

// Elements with a fixed number of vertices, stored flat: element e's vertices are
// vertices[e * nodes .. e * nodes + nodes). A view: the storage (a mesh's hexes or quads)
// must outlive it and keep its size.
struct ElementList {
  const int* vertices = nullptr;
  std::size_t size = 0;  // number of elements
  int nodes = 8;
  int operator()(std::size_t e, int k) const {
    return vertices[e * static_cast<std::size_t>(nodes) + k];
  }
  const int* element(std::size_t e) const { return vertices + e * static_cast<std::size_t>(nodes); }
};
// The elements of a hex or quad mesh, without a copy.
ElementList element_list(const std::vector<Hex>& hexes);
ElementList element_list(const std::vector<Quad>& quads);

struct Patch {
  std::vector<int> elements;       // element ids, sorted
  std::vector<int> vertices;       // all vertices of the elements, sorted
  std::vector<int> free_vertices;  // movable vertices whose every element is in the patch, sorted
  std::vector<int> seeds;          // the bad elements it was grown from or covers, sorted
};

struct PatchSelection {
  std::vector<Patch> patches;
  std::vector<int> deferred;  // seeds left for a later batch, in their original order
};

// vertex_elements: elements around each vertex. movable[v] != 0 when vertex v may move.
// seeds: bad element ids, worst first. rings >= 0: vertex rings grown around each seed.
// max_elements > 0: size above which patches are not merged further.
PatchSelection build_patches(const ElementList& elements, const Csr& vertex_elements,
                             const std::vector<char>& movable, const std::vector<int>& seeds,
                             int rings, std::size_t max_elements);

// A patch too large to solve as one problem cut into blocks of at most max_elements elements
// (docs/METHOD.md §9.5): its elements in the order of their centroids (points) along a Morton
// (Z-order) curve, cut into runs of equal length, ceil(size / max_elements) of them. shift 1
// takes the curve of a grid moved by a third of the box, so that the vertices on the cuts of
// shift 0 lie mostly inside a block of shift 1. A block's free
// vertices are the patch's free vertices all of whose elements are in the block, so blocks
// share no free vertex and moving one block's free vertices changes no other block's
// elements. Blocks, their elements and vertices are sorted; ties of the curve's key keep the
// element order, so the cut does not depend on anything but the input.
std::vector<Patch> split_patch(const ElementList& elements, const std::vector<Vec3>& points,
                               const Patch& patch, std::size_t max_elements, int shift);

}  // namespace hexflow

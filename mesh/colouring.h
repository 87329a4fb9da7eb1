// Greedy vertex colouring for parallel Gauss-Seidel sweeps: two vertices that share an element get
// different colours, so the moves of one colour (and the quality evaluations of their element
// rings) are independent. Used by the hex flow, the surface flow and anything else that moves
// vertices colour by colour. Connectivity only: compute once per run.
#pragma once
#include <cstddef>
#include <vector>

#include "mesh/types.h"

namespace hexflow {

// Colours `vertices` (visited in the given order, each taking the smallest colour no element
// neighbour has yet). `vertex_elements` lists the elements around each of the `num_vertices`
// vertices; `elements[e]` is a range of vertex ids (Hex, Quad). Row c of the result lists the
// vertices of colour c in the given order.
template <class Element>
Csr colour_vertices_by_elements(std::size_t num_vertices, const Csr& vertex_elements,
                                const std::vector<Element>& elements,
                                const std::vector<int>& vertices) {
  std::vector<int> colour(num_vertices, -1);
  std::vector<int> stamp;  // stamp[c] == i: colour c is taken by a neighbour of vertices[i]
  int ncolours = 0;
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const int v = vertices[i];
    for (int e : vertex_elements.row(v))
      for (int u : elements[e])
        if (colour[u] >= 0) stamp[colour[u]] = static_cast<int>(i);
    int c = 0;
    while (c < ncolours && stamp[c] == static_cast<int>(i)) ++c;
    if (c == ncolours) {
      ++ncolours;
      stamp.push_back(-1);
    }
    colour[v] = c;
  }
  Csr out;
  out.offsets.assign(ncolours + 1, 0);
  for (int v : vertices) ++out.offsets[colour[v] + 1];
  for (int c = 0; c < ncolours; ++c) out.offsets[c + 1] += out.offsets[c];
  out.indices.resize(vertices.size());
  std::vector<int> fill(out.offsets.begin(), out.offsets.end() - 1);
  for (int v : vertices) out.indices[fill[colour[v]]++] = v;
  return out;
}

}  // namespace hexflow

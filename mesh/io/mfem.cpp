// MFEM mesh v1.0 reader (ASCII, straight meshes; reading only). Sections in MFEM's order:
//   MFEM mesh v1.0
//   dimension  <2|3>
//   elements   <count>, then per element: <attribute> <geometry> <vertex ids (from 0)...>
//   boundary   <count>, then per boundary element: <attribute> <geometry> <vertex ids...>
//   vertices   <count> <space dimension>, then <space dimension> coordinates per vertex
// Comments run from '#' to the end of the line. Geometry types: 0 point, 1 segment, 2 triangle,
// 3 square, 4 tetrahedron, 5 cube, 6 prism, 7 pyramid. A 3D mesh must be all cubes (hexes), a 2D
// mesh all squares (a quad surface); other element geometries are refused. Boundary elements are
// checked (geometry, vertex ids) and skipped. Element attributes become the cell field
// "mfem:attribute". A curved / high-order mesh (a "nodes" section: vertices given by a grid
// function) is refused as not supported.
//
// Vertex order: MFEM's reference cube (Geometry::CUBE, fem/geom.cpp) has the vertices (0,0,0),
// (1,0,0), (1,1,0), (0,1,0), (0,0,1), (1,0,1), (1,1,1), (0,1,1): the bottom face 0-1-2-3
// counter-clockwise seen from above, the top face 4-5-6-7 over it, as VTK_HEXAHEDRON (and
// Geometry::SQUARE as VTK_QUAD). MFEM's own VTK output (mesh/vtk.cpp) agrees: its
// VTKGeometry::VertexPermutation is NULL (no permutation) for SQUARE and CUBE, only prisms are
// permuted. The ids are therefore taken as they are; the test "[mfem]" with the unit cubes
// checks that they come out positively oriented (scaled Jacobian 1).
#include <algorithm>
#include <cstdint>
#include <string>

#include "mesh/io/io_detail.h"

namespace hexflow::io {

namespace {

const char* const kGeometryName[] = {"point",       "segment", "triangle", "square",
                                     "tetrahedron", "cube",    "prism",    "pyramid"};
const int kGeometryNodes[] = {1, 2, 3, 4, 4, 8, 6, 5};

// Skips comments ('#' to the end of the line) before the next token.
void skip_comments(Scanner& s) {
  while (!s.at_end() && s.peek().substr(0, 1) == "#") s.skip_line();
}

std::string_view next(Scanner& s, const char* what) {
  skip_comments(s);
  return s.token(what);
}

std::int64_t next_int(Scanner& s, std::int64_t lo, std::int64_t hi, const char* what) {
  skip_comments(s);
  return s.integer_in(lo, hi, what);
}

void expect_section(Scanner& s, const char* key) {
  const std::string_view t = next(s, (std::string("the '") + key + "' section").c_str());
  if (t == "nodes")
    s.fail("curved / high-order MFEM meshes (a 'nodes' section: vertices given by a grid function) "
           "are not supported");
  if (t != key)
    s.fail(std::string("expected the '") + key + "' section, got '" + std::string(t.substr(0, 40)) + "'");
}

// The largest vertex id of a list of elements and where it was, checked once the vertex count is
// known (the vertices come after the elements).
struct MaxId {
  std::int64_t id = -1;
  std::int64_t element = 0;  // from 1
  long line = 0;
  void see(std::int64_t v, std::int64_t e, long l) {
    if (v > id) {
      id = v;
      element = e;
      line = l;
    }
  }
};

}  // namespace

bool looks_like_mfem(std::string_view data) {
  std::size_t p = 0;
  while (p < data.size() && (data[p] == ' ' || data[p] == '\t' || data[p] == '\r' || data[p] == '\n')) ++p;
  return data.substr(p, 5) == "MFEM ";
}

RawMesh read_mfem(const std::string& path, std::string_view data) {
  Scanner s(data, path);
  RawMesh m;
  // First line: the magic.
  const std::string_view word = s.token("the first line");
  const std::string_view rest = s.rest_of_line();
  if (word != "MFEM" || rest != "mesh v1.0")
    s.fail("not an MFEM mesh v1.0 file (first line '" + std::string(word.substr(0, 40)) + " " +
           std::string(rest.substr(0, 40)) +
           "'; only 'MFEM mesh v1.0' is read: not other versions, NC or NURBS meshes)");

  expect_section(s, "dimension");
  const int dim = static_cast<int>(next_int(s, 1, 3, "the dimension"));
  if (dim == 1) s.fail("dimension 1 (segments): only hex (dimension 3) and quad (dimension 2) meshes are read");
  const int want_geom = dim == 3 ? 5 : 3;
  const int nodes = kGeometryNodes[want_geom];

  // Elements: all cubes (3D) or squares (2D).
  expect_section(s, "elements");
  const std::int64_t ne = next_int(s, 0, INT32_MAX, "element count");
  s.check_tokens(ne, static_cast<std::uint64_t>(nodes) + 2, "element count");
  std::vector<double> attr;
  attr.reserve(static_cast<std::size_t>(ne));
  MaxId emax;
  int ids[8];
  for (std::int64_t e = 0; e < ne; ++e) {
    const std::int64_t a = next_int(s, INT32_MIN, INT32_MAX, "an element attribute");
    const std::int64_t g = next_int(s, INT32_MIN, INT32_MAX, "an element geometry type");
    if (g != want_geom) {
      const std::string name = g >= 0 && g <= 7 ? std::string(" (") + kGeometryName[g] + ")" : std::string(" (unknown)");
      s.fail("element " + std::to_string(e + 1) + ": geometry type " + std::to_string(g) + name + " in a " +
             std::to_string(dim) + "D mesh; only " + std::to_string(want_geom) + " (" + kGeometryName[want_geom] +
             (dim == 3 ? ", hexahedron" : ", quadrilateral") + ") is read");
    }
    for (int k = 0; k < nodes; ++k) {
      skip_comments(s);
      const std::string_view t = s.token("a vertex id");
      std::int64_t v;
      if (!parse_int(t, v) || v < 0 || v > INT32_MAX)
        s.fail("element " + std::to_string(e + 1) + ": vertex id '" + std::string(t.substr(0, 40)) +
               "' is not an integer in 0.." + std::to_string(INT32_MAX));
      ids[k] = static_cast<int>(v);
      emax.see(v, e + 1, s.line());
    }
    if (dim == 3) m.add_hex({ids[0], ids[1], ids[2], ids[3], ids[4], ids[5], ids[6], ids[7]});
    else m.add_quad({ids[0], ids[1], ids[2], ids[3]});
    attr.push_back(static_cast<double>(a));
  }

  // Boundary: checked and skipped.
  expect_section(s, "boundary");
  const std::int64_t nb = next_int(s, 0, INT32_MAX, "boundary element count");
  s.check_tokens(nb, 3, "boundary element count");
  MaxId bmax;
  for (std::int64_t b = 0; b < nb; ++b) {
    next_int(s, INT32_MIN, INT32_MAX, "a boundary element attribute");
    const std::int64_t g = next_int(s, INT32_MIN, INT32_MAX, "a boundary element geometry type");
    if (g < 0 || g > 3)
      s.fail("boundary element " + std::to_string(b + 1) + ": geometry type " + std::to_string(g) +
             (g >= 0 && g <= 7 ? std::string(" (") + kGeometryName[g] + ")" : std::string(" (unknown)")) +
             " is not a boundary geometry (0 point, 1 segment, 2 triangle, 3 square)");
    for (int k = 0; k < kGeometryNodes[g]; ++k) {
      skip_comments(s);
      const std::string_view t = s.token("a vertex id");
      std::int64_t v;
      if (!parse_int(t, v) || v < 0 || v > INT32_MAX)
        s.fail("boundary element " + std::to_string(b + 1) + ": vertex id '" + std::string(t.substr(0, 40)) +
               "' is not an integer in 0.." + std::to_string(INT32_MAX));
      bmax.see(v, b + 1, s.line());
    }
  }

  // Vertices.
  expect_section(s, "vertices");
  const std::int64_t nv = next_int(s, 0, INT32_MAX, "vertex count");
  skip_comments(s);
  if (!s.at_end() && s.peek() == "nodes") {
    s.token();
    s.fail("curved / high-order MFEM meshes (a 'nodes' section: vertices given by a grid function) "
           "are not supported");
  }
  const int sdim = static_cast<int>(next_int(s, 1, 3, "the space dimension"));
  if (sdim < dim)
    s.fail("space dimension " + std::to_string(sdim) + " is smaller than the mesh dimension " + std::to_string(dim));
  s.check_tokens(nv, static_cast<std::uint64_t>(sdim), "vertex count");
  m.points.resize(static_cast<std::size_t>(nv));
  for (std::int64_t i = 0; i < nv; ++i) {
    Vec3 p(0, 0, 0);
    for (int k = 0; k < sdim; ++k) {
      skip_comments(s);
      p[k] = s.real("a coordinate");
    }
    if (!p.allFinite()) s.fail("vertex " + std::to_string(i) + " has a non-finite coordinate");
    m.points[static_cast<std::size_t>(i)] = p;
  }
  skip_comments(s);
  if (!s.at_end()) {
    const std::string_view t = s.token();
    if (t == "nodes")
      s.fail("curved / high-order MFEM meshes (a 'nodes' section: vertices given by a grid function) "
             "are not supported");
    if (t != "mfem_mesh_end")
      s.fail("unexpected '" + std::string(t.substr(0, 40)) + "' after the " + std::to_string(nv) +
             " vertices (more values than the vertex count and space dimension say?)");
  }

  // Vertex ids against the vertex count.
  if (emax.id >= nv)
    throw ParseError(path, emax.line, "element " + std::to_string(emax.element) + ": vertex id " +
                                          std::to_string(emax.id) + " out of range (" +
                                          (nv ? "0.." + std::to_string(nv - 1) : std::string("no vertices")) + ")");
  if (bmax.id >= nv)
    throw ParseError(path, bmax.line, "boundary element " + std::to_string(bmax.element) + ": vertex id " +
                                          std::to_string(bmax.id) + " out of range (" +
                                          (nv ? "0.." + std::to_string(nv - 1) : std::string("no vertices")) + ")");
  m.cell_fields["mfem:attribute"] = std::move(attr);
  return m;
}

}  // namespace hexflow::io

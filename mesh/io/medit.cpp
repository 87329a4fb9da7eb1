// MEDIT .mesh reader and writer (ASCII): Vertices, Quadrilaterals, Hexahedra; the other linear
// element sections (Edges, Triangles, Tetrahedra, Prisms, Pyramids) are kept as other cells of a
// hex mesh and written back one section per type; the remaining sections are read and reported. Vertex and element references become the fields "medit:ref".
#include <algorithm>
#include <cctype>
#include <cmath>

#include "mesh/io/atomic_file.h"
#include "mesh/io/io_detail.h"

namespace hexflow::io {

namespace {

// Element sections: (keyword, vertices per element, cell name); all have a reference after.
struct Section {
  const char* key;
  int nodes;
  const char* name;
};
const Section kSections[] = {{"Edges", 2, "edge"},           {"Triangles", 3, "triangle"},
                             {"Quadrilaterals", 4, "quad"},  {"Tetrahedra", 4, "tetra"},
                             {"Prisms", 6, "prism"},         {"Pyramids", 5, "pyramid"},
                             {"Hexahedra", 8, "hexahedron"}, {"EdgesP2", 3, "edge3"},
                             {"TrianglesP2", 6, "triangle6"}, {"QuadrilateralsQ2", 9, "quad9"},
                             {"TetrahedraP2", 10, "tetra10"}, {"HexahedraQ2", 27, "hexahedron27"}};
// Sections of plain numbers without a reference: (keyword, values per entry).
const std::pair<const char*, int> kLists[] = {
    {"Corners", 1},          {"RequiredVertices", 1}, {"Ridges", 1},          {"RequiredEdges", 1},
    {"RequiredTriangles", 1}, {"RequiredQuadrilaterals", 1}, {"Normals", 3},  {"Tangents", 3},
    {"NormalAtVertices", 2}, {"TangentAtVertices", 2}, {"NormalAtTriangleVertices", 3},
    {"NormalAtQuadrilateralVertices", 3}, {"Identifier", 0}, {"Geometry", 0}};

// The linear MEDIT sections kept as other cells of a hex mesh, with their VTK types (0: not kept).
struct MeditKept {
  const char* key;
  int vtk;
};
const MeditKept kKept[] = {{"Edges", 3},    {"Triangles", 5}, {"Quadrilaterals", 9}, {"Tetrahedra", 10},
                           {"Prisms", 13},  {"Pyramids", 14}, {"Hexahedra", 12}};

int medit_vtk_type(std::string_view key) {
  for (const MeditKept& k : kKept)
    if (key == k.key) return k.vtk;
  return 0;
}

bool is_number(std::string_view tok) {
  double v;
  return parse_double(tok, v);
}

// Number of tokens of a row when each is a number; -1 otherwise.
long row_width(std::string_view row) {
  long w = 0;
  std::size_t p = 0;
  while (p < row.size()) {
    while (p < row.size() && (row[p] == ' ' || row[p] == '\t' || row[p] == '\r')) ++p;
    if (p >= row.size()) break;
    std::size_t e = p;
    while (e < row.size() && row[e] != ' ' && row[e] != '\t' && row[e] != '\r') ++e;
    if (!is_number(row.substr(p, e - p))) return -1;
    ++w;
    p = e;
  }
  return w;
}

// A keyword this reader does not know. Skipped with a warning when it has the layout of every
// MEDIT entity section: the keyword, an entry count alone on its line, then that many rows, one per
// line, all with the same number of numbers. Anything else is a ParseError saying why it cannot be
// skipped (the width of its entries is unknown, so the rest of the file cannot be found).
void skip_unknown_section(Scanner& s, std::string_view key, std::vector<std::string>& warnings) {
  const std::string name(key.substr(0, 40));
  const auto first = static_cast<unsigned char>(key.empty() ? '0' : key[0]);
  if (!std::isalpha(first)) s.fail("unexpected '" + name + "' where a MEDIT keyword should be (wrong counts?)");
  const std::string cannot = "unknown MEDIT keyword '" + name + "' cannot be skipped: ";
  std::int64_t n = 0;
  if (!parse_int(s.peek(), n) || n < 0)
    s.fail(cannot + "it is not followed by an entry count, so the size of its data is unknown");
  s.token();
  if (!s.rest_of_line().empty()) s.fail(cannot + "its entry count is not alone on its line");
  long width = -1;
  for (std::int64_t i = 0; i < n; ++i) {
    std::string_view row;
    do {
      if (s.pos() >= s.data().size())
        s.fail(cannot + "the file ends after " + std::to_string(i) + " of its " + std::to_string(n) + " entries");
      row = s.rest_of_line();
    } while (row.empty() || row[0] == '#');
    const long w = row_width(row);
    if (w < 0) s.fail(cannot + "entry " + std::to_string(i + 1) + " is not a row of numbers");
    if (i == 0) {
      width = w;
      s.check_tokens(n - 1, static_cast<std::uint64_t>(w), (name + " entry count").c_str());
    } else if (w != width) {
      s.fail(cannot + "entry " + std::to_string(i + 1) + " has " + std::to_string(w) + " values, the first has " +
             std::to_string(width) + " (one entry per line is needed to skip it)");
    }
  }
  warnings.push_back(s.file() + ": unknown MEDIT section '" + name + "' (" + std::to_string(n) + " entries of " +
                     std::to_string(std::max(width, 0L)) + " values) skipped");
}

}  // namespace

RawMesh read_medit(const std::string& path, std::string_view data) {
  Scanner s(data, path);
  RawMesh m;
  auto skip_comments = [&]() {
    while (!s.at_end() && s.peek().substr(0, 1) == "#") s.skip_line();
  };
  skip_comments();
  std::string_view t = s.token();
  if (t != "MeshVersionFormatted")
    s.fail("not a MEDIT file (wrong magic: expected MeshVersionFormatted, got '" + std::string(t.substr(0, 40)) + "')");
  const std::int64_t ver = s.integer_in(1, 4, "the format version");
  (void)ver;
  int dim = 3;
  std::vector<double> vref, cref;
  bool have_vertices = false, ended = false;
  std::vector<int> ids;
  while (true) {
    skip_comments();
    if (s.at_end()) break;
    t = s.token();
    if (t == "End") {
      ended = true;
      break;
    }
    if (t == "Dimension") {
      dim = static_cast<int>(s.integer_in(2, 3, "the dimension"));
      continue;
    }
    if (t == "Vertices") {
      if (have_vertices) s.fail("a second Vertices section");
      have_vertices = true;
      const std::int64_t n = s.integer_in(0, INT32_MAX, "vertex count");
      s.check_tokens(n, static_cast<std::uint64_t>(dim) + 1, "vertex count");
      m.points.resize(static_cast<std::size_t>(n));
      vref.resize(static_cast<std::size_t>(n));
      for (std::int64_t i = 0; i < n; ++i) {
        Vec3 p(0, 0, 0);
        for (int k = 0; k < dim; ++k) p[k] = s.real("a coordinate");
        if (!p.allFinite()) s.fail("vertex " + std::to_string(i + 1) + " has a non-finite coordinate");
        m.points[static_cast<std::size_t>(i)] = p;
        vref[static_cast<std::size_t>(i)] = static_cast<double>(s.integer("a vertex reference"));
      }
      continue;
    }
    const Section* sec = nullptr;
    for (const Section& x : kSections)
      if (t == x.key) sec = &x;
    if (sec) {
      if (!have_vertices) s.fail(std::string(sec->key) + " before Vertices");
      const std::int64_t n = s.integer_in(0, INT32_MAX, "element count");
      s.check_tokens(n, static_cast<std::uint64_t>(sec->nodes) + 1, (std::string(sec->key) + " count").c_str());
      cref.reserve(cref.size() + static_cast<std::size_t>(n));
      const std::int64_t nv = static_cast<std::int64_t>(m.points.size());
      ids.resize(static_cast<std::size_t>(sec->nodes));
      const bool hex = std::string_view(sec->key) == "Hexahedra";
      const bool quad = std::string_view(sec->key) == "Quadrilaterals";
      for (std::int64_t i = 0; i < n; ++i) {
        for (int k = 0; k < sec->nodes; ++k) {
          const std::int64_t v = s.integer("a vertex index");
          if (v < 1 || v > nv)
            s.fail(std::string(sec->key) + " " + std::to_string(i + 1) + ": vertex index " + std::to_string(v) +
                   " out of range (1.." + std::to_string(nv) + ")");
          ids[static_cast<std::size_t>(k)] = static_cast<int>(v - 1);
        }
        const double ref = static_cast<double>(s.integer("an element reference"));
        if (hex) m.add_hex({ids[0], ids[1], ids[2], ids[3], ids[4], ids[5], ids[6], ids[7]});
        else if (quad) m.add_quad({ids[0], ids[1], ids[2], ids[3]});
        else if (const int vt = medit_vtk_type(sec->key)) m.add_other(sec->name, vt, ids.data(), ids.size());
        else m.add_other(sec->name);
        cref.push_back(ref);
      }
      continue;
    }
    int per = -1;
    for (const auto& [k, c] : kLists)
      if (t == k) per = c;
    if (per > 0) {
      const std::int64_t n = s.integer_in(0, INT32_MAX, "entry count");
      s.check_tokens(n, static_cast<std::uint64_t>(per), "entry count");
      for (std::int64_t i = 0; i < n * per; ++i) s.real("a value");
      continue;
    }
    if (per == 0) {
      s.skip_line();
      continue;
    }
    skip_unknown_section(s, t, m.warnings);
  }
  if (!have_vertices) s.fail("truncated file: no Vertices section");
  if (!ended) m.warnings.push_back(path + ": no End keyword (file may be truncated)");
  m.point_fields["medit:ref"] = std::move(vref);
  m.cell_fields["medit:ref"] = std::move(cref);
  return m;
}

void write_medit(const std::string& path, const MeshView& m, const WriteFlags& f) {
  const std::size_t np = m.points->size(), nc = m.ncells;
  const int k = m.nodes_per_cell;
  auto field = [&](const Fields& fs, std::size_t n) -> const std::vector<double>* {
    auto it = fs.find("medit:ref");
    return f.write_fields && it != fs.end() && it->second.size() == n && all_integers(it->second) ? &it->second
                                                                                                 : nullptr;
  };
  const std::vector<double>* vref = field(*m.point_fields, np);
  const std::vector<double>* cref = field(*m.cell_fields, nc);
  std::string out;
  out.reserve(np * 64 + nc * k * 8 + 256);
  out += "MeshVersionFormatted 2\nDimension 3\nVertices\n" + std::to_string(np) + "\n";
  for (std::size_t i = 0; i < np; ++i) {
    const Vec3& p = (*m.points)[i];
    for (int j = 0; j < 3; ++j) {
      append_double(out, p[j]);
      out.push_back(' ');
    }
    append_int(out, vref ? static_cast<std::int64_t>((*vref)[i]) : 0);
    out.push_back('\n');
  }
  // One section per cell type (kKept order), each keeping the cells' order; a mesh of one kind
  // writes its section even when empty.
  const MixedCells* mx = m.mixed;
  const auto type = [&](std::size_t c) { return mx ? mx->types[c] : (m.hex() ? 12 : 9); };
  const auto size = [&](std::size_t c) { return mx ? mx->offsets[c + 1] - mx->offsets[c] : k; };
  const auto vertex = [&](std::size_t c, int j) {
    return mx ? mx->conn[static_cast<std::size_t>(mx->offsets[c] + j)] : m.cell(c, j);
  };
  for (const MeditKept& sec : kKept) {
    std::size_t n = 0;
    for (std::size_t c = 0; c < nc; ++c) n += type(c) == sec.vtk;
    if (n == 0 && (mx || sec.vtk != type(0))) continue;
    out += std::string(sec.key) + "\n" + std::to_string(n) + "\n";
    for (std::size_t c = 0; c < nc; ++c) {
      if (type(c) != sec.vtk) continue;
      for (int j = 0, e = size(c); j < e; ++j) {
        append_int(out, vertex(c, j) + 1);
        out.push_back(' ');
      }
      append_int(out, cref ? static_cast<std::int64_t>((*cref)[c]) : 0);
      out.push_back('\n');
    }
  }
  out += "End\n";
  write_atomically(path, [&](std::ostream& os) { os.write(out.data(), static_cast<std::streamsize>(out.size())); },
                   true);
}

}  // namespace hexflow::io

// Gmsh 4.1 binary .msh (gmsh's and meshio's default output): "$MeshFormat\n4.1 1 8\n", the
// integer 1 in the writer's byte order, then $Entities, $Nodes and $Elements as binary blocks
// (int = 4 bytes, size_t = 8 bytes, double = 8 bytes, the writer's byte order detected from that
// 1). The same fields as the ASCII reader: physical tags -> "gmsh:physical", entity tags ->
// "gmsh:geometrical". Other sections are skipped. Every count is checked against the bytes left
// before anything is sized from it.
#include <cmath>
#include <cstring>
#include <map>
#include <unordered_map>

#include "mesh/io/atomic_file.h"
#include "mesh/io/gmsh_detail.h"

namespace hexflow::io {

namespace {

struct Bin {
  const std::string& path;
  std::string_view d;
  std::size_t p = 0;
  bool swap = false;

  [[noreturn]] void fail(const std::string& msg) const { throw ParseError::at_byte(path, static_cast<std::int64_t>(p), msg); }
  void need(std::size_t n, const char* what) const {
    if (n > d.size() - p) fail(std::string("truncated file: ") + what + " runs past the end");
  }
  template <class T>
  T get(const char* what) {
    need(sizeof(T), what);
    unsigned char b[sizeof(T)];
    std::memcpy(b, d.data() + p, sizeof(T));
    if (swap)
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    T v;
    std::memcpy(&v, b, sizeof(T));
    p += sizeof(T);
    return v;
  }
  std::int64_t i32(const char* what) { return get<std::int32_t>(what); }
  std::uint64_t u64(const char* what) { return get<std::uint64_t>(what); }
  double f64(const char* what) { return get<double>(what); }
  // A count of items of `item_bytes` each that must fit into the rest of the file.
  std::size_t count(const char* what, std::size_t item_bytes) {
    const std::uint64_t n = u64(what);
    if (item_bytes && n > (d.size() - p) / item_bytes)
      fail(std::string(what) + " " + std::to_string(n) + " is more than the file can hold");
    return static_cast<std::size_t>(n);
  }
  // Skips blanks and newlines, then expects the text `word`.
  void expect(const char* word) {
    while (p < d.size() && (d[p] == '\n' || d[p] == '\r' || d[p] == ' ')) ++p;
    const std::size_t n = std::strlen(word);
    if (d.substr(p, n) != word) fail(std::string("expected ") + word + " (wrong counts?)");
    p += n;
  }
  // The next "$Section" name (text up to the end of its line), or "" at the end.
  std::string_view section() {
    while (p < d.size() && (d[p] == '\n' || d[p] == '\r' || d[p] == ' ')) ++p;
    if (p >= d.size()) return {};
    const std::size_t e = d.find('\n', p);
    std::string_view s = d.substr(p, (e == std::string_view::npos ? d.size() : e) - p);
    while (!s.empty() && s.back() == '\r') s.remove_suffix(1);
    p = e == std::string_view::npos ? d.size() : e + 1;
    return s;
  }
};

int nodes_of(std::int64_t t) {
  switch (t) {
    case 1: return 2;
    case 2: return 3;
    case 3: return 4;
    case 4: return 4;
    case 5: return 8;
    case 6: return 6;
    case 7: return 5;
    case 15: return 1;
    default: return 0;
  }
}

// Gmsh element type -> VTK type of the linear cells kept (same node orders); 0 for hex/quad.
int vtk_of(std::int64_t t) {
  switch (t) {
    case 1: return 3;
    case 2: return 5;
    case 4: return 10;
    case 6: return 13;
    case 7: return 14;
    case 15: return 1;
    default: return 0;
  }
}

}  // namespace

RawMesh read_gmsh_binary(const std::string& path, std::string_view data) {
  Bin b{path, data, 0, false};
  RawMesh m;
  // Header: "$MeshFormat\n4.1 1 8\n" then the int 1.
  if (b.section() != "$MeshFormat") b.fail("not a Gmsh file (no $MeshFormat)");
  const std::string_view head = b.section();
  if (head.substr(0, 3) != "4.1") b.fail("binary .msh: only version 4.1 is read, got '" + std::string(head.substr(0, 20)) + "'");
  if (head.substr(head.size() >= 1 ? head.size() - 1 : 0) != "8") b.fail("binary .msh: size_t must be 8 bytes");
  {
    b.need(4, "the byte-order mark");
    std::int32_t one;
    std::memcpy(&one, data.data() + b.p, 4);
    if (one != 1) {
      b.swap = true;
      if (b.i32("the byte-order mark") != 1) b.fail("binary .msh: byte-order mark is not 1");
    } else {
      b.p += 4;
    }
  }
  b.expect("$EndMeshFormat");
  std::map<std::pair<int, std::int64_t>, std::int64_t> entity_physical;
  std::unordered_map<std::uint64_t, int> nodes;
  std::vector<double> phys, geom;
  bool have_nodes = false, have_elements = false;
  std::vector<std::uint64_t> tags;
  while (true) {
    const std::string_view sec = b.section();
    if (sec.empty()) break;
    if (sec == "$Entities") {
      std::size_t counts[4];
      for (auto& c : counts) c = b.count("entity count", 4 + 24 + 8);
      for (int dim = 0; dim < 4; ++dim)
        for (std::size_t i = 0; i < counts[dim]; ++i) {
          const std::int64_t tag = b.i32("an entity tag");
          for (int k = 0; k < (dim == 0 ? 3 : 6); ++k) b.f64("a bounding box value");
          const std::size_t np = b.count("physical tag count", 4);
          for (std::size_t k = 0; k < np; ++k) {
            const std::int64_t ph = b.i32("a physical tag");
            if (k == 0) entity_physical[{dim, tag}] = ph;
          }
          if (dim > 0) {
            const std::size_t nb = b.count("bounding entity count", 4);
            b.need(nb * 4, "bounding entity tags");
            b.p += nb * 4;
          }
        }
      b.expect("$EndEntities");
    } else if (sec == "$Nodes") {
      have_nodes = true;
      const std::size_t blocks = b.count("node block count", 4 * 3 + 8);
      const std::size_t n = b.count("node count", 8 + 24);
      b.u64("min node tag");
      b.u64("max node tag");
      m.points.reserve(n);
      for (std::size_t k = 0; k < blocks; ++k) {
        const std::int64_t dim = b.i32("entity dimension");
        b.i32("entity tag");
        const std::int64_t param = b.i32("parametric flag");
        if (dim < 0 || dim > 3 || param < 0 || param > 1) b.fail("bad node block header");
        const std::size_t per = 3 + static_cast<std::size_t>(param ? dim : 0);
        const std::size_t nb = b.count("nodes in block", 8 + 8 * per);
        if (m.points.size() + nb > n) b.fail("node blocks hold more than the declared " + std::to_string(n) + " nodes");
        tags.resize(nb);
        for (auto& t : tags) t = b.u64("a node tag");
        for (std::size_t i = 0; i < nb; ++i) {
          Vec3 x;
          for (int c = 0; c < 3; ++c) x[c] = b.f64("a coordinate");
          for (std::size_t c = 3; c < per; ++c) b.f64("a parametric coordinate");
          if (!x.allFinite()) b.fail("node " + std::to_string(tags[i]) + " has a non-finite coordinate");
          if (!nodes.emplace(tags[i], static_cast<int>(m.points.size())).second)
            b.fail("node " + std::to_string(tags[i]) + " defined twice");
          m.points.push_back(x);
        }
      }
      if (m.points.size() != n) b.fail("$Nodes declares " + std::to_string(n) + " nodes, its blocks hold " + std::to_string(m.points.size()));
      b.expect("$EndNodes");
    } else if (sec == "$Elements") {
      if (!have_nodes) b.fail("$Elements before $Nodes");
      have_elements = true;
      const std::size_t blocks = b.count("element block count", 4 * 3 + 8);
      const std::size_t n = b.count("element count", 16);
      b.u64("min element tag");
      b.u64("max element tag");
      for (std::size_t k = 0; k < blocks; ++k) {
        const std::int64_t dim = b.i32("entity dimension");
        const std::int64_t etag = b.i32("entity tag");
        const std::int64_t type = b.i32("element type");
        const int nn = nodes_of(type);
        if (!nn) b.fail("unsupported element type " + std::to_string(type) + " (linear elements only)");
        const std::size_t nb = b.count("elements in block", 8 * static_cast<std::size_t>(nn + 1));
        if (m.num_cells() + nb > n) b.fail("element blocks hold more than the declared " + std::to_string(n) + " elements");
        const auto it = entity_physical.find({static_cast<int>(dim), etag});
        const double ph = it == entity_physical.end() ? 0.0 : static_cast<double>(it->second);
        int v[8];
        for (std::size_t i = 0; i < nb; ++i) {
          const std::uint64_t tag = b.u64("an element tag");
          for (int c = 0; c < nn; ++c) {
            const std::uint64_t t = b.u64("a node tag");
            const auto f = nodes.find(t);
            if (f == nodes.end())
              b.fail("element " + std::to_string(tag) + ": node " + std::to_string(t) + " is not defined");
            v[c] = f->second;
          }
          if (type == 5) m.add_hex({v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]});
          else if (type == 3) m.add_quad({v[0], v[1], v[2], v[3]});
          else m.add_other(vtk_cell_type_name(vtk_of(type)), vtk_of(type), v, static_cast<std::size_t>(nn));
          phys.push_back(ph);
          geom.push_back(static_cast<double>(etag));
        }
      }
      if (m.num_cells() != n) b.fail("$Elements declares " + std::to_string(n) + " elements, its blocks hold " + std::to_string(m.num_cells()));
      b.expect("$EndElements");
    } else if (!sec.empty() && sec[0] == '$') {
      const std::string end = "$End" + std::string(sec.substr(1));
      const std::size_t e = data.find("\n" + end, b.p - 1);
      if (e == std::string::npos) b.fail("truncated file: no " + end);
      b.p = e + 1 + end.size();
    } else {
      b.fail("unexpected data outside a section");
    }
  }
  if (!have_nodes) b.fail("truncated file: no $Nodes section");
  if (!have_elements) b.fail("truncated file: no $Elements section");
  m.cell_fields["gmsh:physical"] = std::move(phys);
  m.cell_fields["gmsh:geometrical"] = std::move(geom);
  return m;
}

namespace {
template <class T>
void put(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}
}  // namespace

// Entities and element blocks as the ASCII writer makes them (gmsh_entities). Written in the
// host's byte order (gmsh and meshio read either).
void write_gmsh_binary(const std::string& path, const MeshView& m, const WriteFlags& f) {
  const std::size_t np = m.points->size(), nc = m.ncells;
  const int k = m.nodes_per_cell;
  const int type = m.hex() ? 5 : 3, dim = m.hex() ? 3 : 2;
  const GmshEntities g = gmsh_entities(m, f);
  std::string out;
  out.reserve(np * 32 + nc * (k + 1) * 8 + 1024);
  out += "$MeshFormat\n4.1 1 8\n";
  put<std::int32_t>(out, 1);
  out += "\n$EndMeshFormat\n$Entities\n";
  for (int d = 0; d < 4; ++d) put<std::uint64_t>(out, d == dim ? g.physical.size() : 0);
  for (const auto& [tag, p] : g.physical) {
    put<std::int32_t>(out, static_cast<std::int32_t>(tag));
    const auto it = g.box.find(tag);
    for (int j = 0; j < 6; ++j)
      put<double>(out, it == g.box.end() ? 0.0 : (j < 3 ? it->second.first[j] : it->second.second[j - 3]));
    put<std::uint64_t>(out, p != 0 ? 1 : 0);
    if (p != 0) put<std::int32_t>(out, static_cast<std::int32_t>(p));
    put<std::uint64_t>(out, 0);  // no bounding entities
  }
  out += "\n$EndEntities\n$Nodes\n";
  put<std::uint64_t>(out, np ? 1 : 0);
  put<std::uint64_t>(out, np);
  put<std::uint64_t>(out, 1);
  put<std::uint64_t>(out, np);
  if (np) {
    put<std::int32_t>(out, dim);
    put<std::int32_t>(out, static_cast<std::int32_t>(nc ? g.of_cell[0] : 1));
    put<std::int32_t>(out, 0);
    put<std::uint64_t>(out, np);
    for (std::size_t i = 0; i < np; ++i) put<std::uint64_t>(out, i + 1);
    for (const Vec3& p : *m.points)
      for (int c = 0; c < 3; ++c) put<double>(out, p[c]);
  }
  out += "\n$EndNodes\n$Elements\n";
  put<std::uint64_t>(out, g.runs.size());
  put<std::uint64_t>(out, nc);
  put<std::uint64_t>(out, 1);
  put<std::uint64_t>(out, nc);
  for (const auto& [b, e] : g.runs) {
    put<std::int32_t>(out, dim);
    put<std::int32_t>(out, static_cast<std::int32_t>(g.of_cell[b]));
    put<std::int32_t>(out, type);
    put<std::uint64_t>(out, e - b);
    for (std::size_t c = b; c < e; ++c) {
      put<std::uint64_t>(out, c + 1);
      for (int j = 0; j < k; ++j) put<std::uint64_t>(out, static_cast<std::uint64_t>(m.cell(c, j)) + 1);
    }
  }
  out += "\n$EndElements\n";
  write_atomically(path, [&](std::ostream& os) { os.write(out.data(), static_cast<std::streamsize>(out.size())); },
                   true);
}

GmshEntities gmsh_entities(const MeshView& m, const WriteFlags& f) {
  const std::size_t nc = m.ncells;
  const int k = m.nodes_per_cell;
  const Fields& cf = *m.cell_fields;
  auto field = [&](const char* name) -> const std::vector<double>* {
    auto it = cf.find(name);
    return it != cf.end() && f.write_fields && all_integers(it->second) ? &it->second : nullptr;
  };
  const std::vector<double>* phys = field("gmsh:physical");
  const std::vector<double>* geom = field("gmsh:geometrical");
  GmshEntities g;
  g.of_cell.assign(nc, 1);
  std::map<std::int64_t, std::int64_t> geom_phys;
  bool keep_geom = geom != nullptr;
  for (std::size_t c = 0; c < nc && keep_geom; ++c) {
    const auto t = static_cast<std::int64_t>((*geom)[c]);
    const std::int64_t p = phys ? static_cast<std::int64_t>((*phys)[c]) : 0;
    if (t <= 0) keep_geom = false;
    auto [it, fresh] = geom_phys.emplace(t, p);
    if (!fresh && it->second != p) keep_geom = false;
  }
  if (keep_geom) {
    for (std::size_t c = 0; c < nc; ++c) g.of_cell[c] = static_cast<std::int64_t>((*geom)[c]);
    g.physical = geom_phys;
  } else {
    std::map<std::int64_t, std::int64_t> by_phys;
    for (std::size_t c = 0; c < nc; ++c) {
      const std::int64_t p = phys ? static_cast<std::int64_t>((*phys)[c]) : 0;
      auto [it, fresh] = by_phys.emplace(p, static_cast<std::int64_t>(by_phys.size() + 1));
      g.of_cell[c] = it->second;
      g.physical[it->second] = p;
    }
  }
  if (nc == 0) g.physical[1] = 0;
  for (std::size_t c = 0; c < nc; ++c) {
    auto [it, fresh] = g.box.emplace(g.of_cell[c], std::make_pair(Vec3::Constant(INFINITY), Vec3::Constant(-INFINITY)));
    for (int j = 0; j < k; ++j) {
      const Vec3& p = (*m.points)[static_cast<std::size_t>(m.cell(c, j))];
      it->second.first = it->second.first.cwiseMin(p);
      it->second.second = it->second.second.cwiseMax(p);
    }
  }
  for (std::size_t c = 0; c < nc;) {
    std::size_t e = c;
    while (e < nc && g.of_cell[e] == g.of_cell[c]) ++e;
    g.runs.emplace_back(c, e);
    c = e;
  }
  return g;
}

}  // namespace hexflow::io

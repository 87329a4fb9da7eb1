// Gmsh .msh reader and writer, format 2.2 and 4.1 ASCII (hex = type 5, quad = type 3); binary
// 4.1 files go to gmsh_binary.cpp.
// Physical tags become the integer cell field "gmsh:physical", elementary (entity) tags
// "gmsh:geometrical".
#include <cmath>
#include <unordered_map>

#include "mesh/io/atomic_file.h"
#include "mesh/io/gmsh_detail.h"

namespace hexflow::io {

namespace {

// Nodes per element type (Gmsh numbering); 0 = unknown.
int gmsh_nodes(std::int64_t t) {
  static const int n[] = {0, 2, 3, 4, 4, 8, 6, 5, 3, 6, 9, 10, 27, 18, 14, 1, 8, 20, 15, 13, 9,
                          10, 12, 15, 15, 21, 4, 5, 6, 20, 35, 56};
  if (t >= 1 && t <= 31) return n[t];
  if (t == 92) return 64;
  if (t == 93) return 125;
  return 0;
}

const char* gmsh_name(std::int64_t t) {
  switch (t) {
    case 1: return "line";
    case 2: return "triangle";
    case 3: return "quad";
    case 4: return "tetra";
    case 5: return "hexahedron";
    case 6: return "prism";
    case 7: return "pyramid";
    case 15: return "vertex";
    default: return "higher_order_cell";
  }
}

// Node tag -> point index. Dense (a vector indexed by tag) while the tags stay below
// 4 * (nodes) + 1024, where `nodes` is a node count already bounded by the file's size; a tag
// beyond that moves every entry into a hash map, so the map never outgrows the file.
struct NodeMap {
  std::vector<int> dense;  // tag -> index, -1 if none
  std::unordered_map<std::int64_t, int> sparse;
  bool use_dense = true;
  std::int64_t dense_limit = 1024;
  void reserve(std::int64_t max_tag, std::int64_t n) {
    dense_limit = 4 * n + 1024;
    use_dense = max_tag >= 0 && max_tag <= dense_limit;
    if (use_dense) dense.assign(static_cast<std::size_t>(max_tag) + 1, -1);
  }
  void to_sparse() {
    for (std::size_t t = 0; t < dense.size(); ++t)
      if (dense[t] >= 0) sparse.emplace(static_cast<std::int64_t>(t), dense[t]);
    dense = {};
    use_dense = false;
  }
  bool add(std::int64_t tag, int idx) {
    if (use_dense && (tag < 0 || tag > dense_limit)) to_sparse();
    if (use_dense) {
      if (static_cast<std::size_t>(tag) >= dense.size()) dense.resize(static_cast<std::size_t>(tag) + 1, -1);
      if (dense[static_cast<std::size_t>(tag)] >= 0) return false;
      dense[static_cast<std::size_t>(tag)] = idx;
      return true;
    }
    return sparse.emplace(tag, idx).second;
  }
  int find(std::int64_t tag) const {
    if (use_dense) return tag >= 0 && static_cast<std::size_t>(tag) < dense.size() ? dense[static_cast<std::size_t>(tag)] : -1;
    auto it = sparse.find(tag);
    return it == sparse.end() ? -1 : it->second;
  }
};

void skip_section(Scanner& s, std::string_view name) {
  const std::string end = "$End" + std::string(name.substr(1));
  while (true) {
    if (s.at_end()) s.fail("truncated file: no " + end);
    if (s.token() == end) return;
  }
}

void expect_end(Scanner& s, const char* end) {
  std::string_view t = s.token(end);
  if (t != end) s.fail(std::string("expected ") + end + ", got '" + std::string(t.substr(0, 40)) + "' (wrong counts?)");
}

void add_element(Scanner& s, RawMesh& m, std::int64_t type, const std::vector<std::int64_t>& tags,
                 const NodeMap& nodes, std::int64_t elem_tag) {
  int v[8];
  const int n = type == 5 ? 8 : type == 3 ? 4 : 0;
  for (int k = 0; k < n; ++k) {
    v[k] = nodes.find(tags[static_cast<std::size_t>(k)]);
    if (v[k] < 0)
      s.fail("element " + std::to_string(elem_tag) + ": node " + std::to_string(tags[static_cast<std::size_t>(k)]) +
             " is not defined (index out of range)");
  }
  if (type == 5) m.add_hex({v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]});
  else if (type == 3) m.add_quad({v[0], v[1], v[2], v[3]});
  else m.add_other(gmsh_name(type));
}

}  // namespace

RawMesh read_gmsh(const std::string& path, std::string_view data) {
  Scanner s(data, path);
  RawMesh m;
  std::string_view t = s.token();
  if (t != "$MeshFormat") s.fail("not a Gmsh file (wrong magic: expected $MeshFormat, got '" + std::string(t.substr(0, 40)) + "')");
  const std::string version(s.token("a version"));
  const std::int64_t file_type = s.integer("the file type");
  s.integer("the data size");
  if (version != "2.2" && version != "4.1" && version != "2" && version != "2.1" && version != "4")
    s.fail("unsupported Gmsh format version " + version + " (2.2 and 4.1 are read)");
  if (file_type != 0) return read_gmsh_binary(path, data);
  expect_end(s, "$EndMeshFormat");
  const bool v4 = version[0] == '4';

  NodeMap nodes;
  std::map<std::pair<int, std::int64_t>, std::int64_t> entity_physical;  // (dim, tag) -> first phys
  std::vector<double> phys, geom;
  bool have_nodes = false, have_elements = false;
  while (!s.at_end()) {
    t = s.token();
    if (t == "$Nodes") {
      have_nodes = true;
      if (!v4) {
        const std::int64_t n = s.integer_in(0, INT32_MAX, "node count");
        s.check_tokens(n, 4, "node count");  // tag x y z
        nodes.reserve(n, n);
        m.points.reserve(static_cast<std::size_t>(n));
        for (std::int64_t i = 0; i < n; ++i) {
          const std::int64_t tag = s.integer("a node tag");
          Vec3 p;
          for (int k = 0; k < 3; ++k) p[k] = s.real("a coordinate");
          if (!p.allFinite()) s.fail("node " + std::to_string(tag) + " has a non-finite coordinate");
          if (!nodes.add(tag, static_cast<int>(m.points.size()))) s.fail("node " + std::to_string(tag) + " defined twice");
          m.points.push_back(p);
        }
      } else {
        const std::int64_t blocks = s.integer_in(0, INT32_MAX, "entity block count");
        const std::int64_t n = s.integer_in(0, INT32_MAX, "node count");
        s.integer("min node tag");
        const std::int64_t max_tag = s.integer("max node tag");
        s.check_tokens(n, 4, "node count");  // tag, then x y z
        s.check_tokens(blocks, 4, "entity block count");  // dim tag param count
        nodes.reserve(max_tag, n);
        m.points.reserve(static_cast<std::size_t>(n));
        std::vector<std::int64_t> tags;
        for (std::int64_t b = 0; b < blocks; ++b) {
          const std::int64_t dim = s.integer_in(0, 3, "entity dimension");
          s.integer("entity tag");
          const std::int64_t param = s.integer_in(0, 1, "parametric flag");
          const std::int64_t nb = s.integer_in(0, n, "nodes in block");
          s.check_tokens(nb, 4, "nodes in block");
          tags.resize(static_cast<std::size_t>(nb));
          for (auto& x : tags) x = s.integer("a node tag");
          for (std::int64_t i = 0; i < nb; ++i) {
            Vec3 p;
            for (int k = 0; k < 3; ++k) p[k] = s.real("a coordinate");
            if (!p.allFinite()) s.fail("node " + std::to_string(tags[static_cast<std::size_t>(i)]) + " has a non-finite coordinate");
            if (param)
              for (std::int64_t k = 0; k < dim; ++k) s.real("a parametric coordinate");
            if (!nodes.add(tags[static_cast<std::size_t>(i)], static_cast<int>(m.points.size())))
              s.fail("node " + std::to_string(tags[static_cast<std::size_t>(i)]) + " defined twice");
            m.points.push_back(p);
          }
        }
        if (static_cast<std::int64_t>(m.points.size()) != n)
          s.fail("$Nodes declares " + std::to_string(n) + " nodes, its blocks hold " + std::to_string(m.points.size()));
      }
      expect_end(s, "$EndNodes");
    } else if (t == "$Elements") {
      if (!have_nodes) s.fail("$Elements before $Nodes");
      have_elements = true;
      std::vector<std::int64_t> ids;
      if (!v4) {
        const std::int64_t n = s.integer_in(0, INT32_MAX, "element count");
        s.check_tokens(n, 4, "element count");  // tag type ntags node...
        phys.reserve(static_cast<std::size_t>(n));
        geom.reserve(static_cast<std::size_t>(n));
        for (std::int64_t i = 0; i < n; ++i) {
          const std::int64_t tag = s.integer("an element tag");
          const std::int64_t type = s.integer("an element type");
          const int nn = gmsh_nodes(type);
          if (!nn) s.fail("element " + std::to_string(tag) + ": unknown element type " + std::to_string(type));
          const std::int64_t ntags = s.integer_in(0, 64, "tag count");
          std::int64_t tg[2] = {0, 0};
          for (std::int64_t k = 0; k < ntags; ++k) {
            const std::int64_t x = s.integer("a tag");
            if (k < 2) tg[k] = x;
          }
          ids.resize(static_cast<std::size_t>(nn));
          for (auto& x : ids) x = s.integer("a node tag");
          add_element(s, m, type, ids, nodes, tag);
          phys.push_back(static_cast<double>(tg[0]));
          geom.push_back(static_cast<double>(tg[1]));
        }
      } else {
        const std::int64_t blocks = s.integer_in(0, INT32_MAX, "entity block count");
        const std::int64_t n = s.integer_in(0, INT32_MAX, "element count");
        s.integer("min element tag");
        s.integer("max element tag");
        s.check_tokens(n, 2, "element count");  // tag node...
        s.check_tokens(blocks, 4, "entity block count");
        for (std::int64_t b = 0; b < blocks; ++b) {
          const std::int64_t dim = s.integer_in(0, 3, "entity dimension");
          const std::int64_t etag = s.integer("entity tag");
          const std::int64_t type = s.integer("an element type");
          const int nn = gmsh_nodes(type);
          if (!nn) s.fail("unknown element type " + std::to_string(type));
          const std::int64_t nb = s.integer_in(0, n, "elements in block");
          auto it = entity_physical.find({static_cast<int>(dim), etag});
          const double ph = it == entity_physical.end() ? 0.0 : static_cast<double>(it->second);
          ids.resize(static_cast<std::size_t>(nn));
          for (std::int64_t i = 0; i < nb; ++i) {
            const std::int64_t tag = s.integer("an element tag");
            for (auto& x : ids) x = s.integer("a node tag");
            add_element(s, m, type, ids, nodes, tag);
            phys.push_back(ph);
            geom.push_back(static_cast<double>(etag));
          }
        }
        if (static_cast<std::int64_t>(m.num_cells()) != n)
          s.fail("$Elements declares " + std::to_string(n) + " elements, its blocks hold " + std::to_string(m.num_cells()));
      }
      expect_end(s, "$EndElements");
    } else if (t == "$Entities" && v4) {
      std::int64_t counts[4];
      for (auto& c : counts) c = s.integer_in(0, INT32_MAX, "entity count");
      for (int dim = 0; dim < 4; ++dim)
        for (std::int64_t i = 0; i < counts[dim]; ++i) {
          const std::int64_t tag = s.integer("an entity tag");
          for (int k = 0; k < (dim == 0 ? 3 : 6); ++k) s.real("a bounding box value");
          const std::int64_t np = s.integer_in(0, 1 << 20, "physical tag count");
          for (std::int64_t k = 0; k < np; ++k) {
            const std::int64_t ph = s.integer("a physical tag");
            if (k == 0) entity_physical[{dim, tag}] = ph;
          }
          if (dim > 0) {
            const std::int64_t nbd = s.integer_in(0, 1 << 24, "bounding entity count");
            for (std::int64_t k = 0; k < nbd; ++k) s.integer("a bounding entity tag");
          }
        }
      expect_end(s, "$EndEntities");
    } else if (!t.empty() && t[0] == '$') {
      skip_section(s, t);
    } else {
      s.fail("unexpected '" + std::string(t.substr(0, 40)) + "' outside a section");
    }
  }
  if (!have_nodes) s.fail("truncated file: no $Nodes section");
  if (!have_elements) s.fail("truncated file: no $Elements section");
  m.cell_fields["gmsh:physical"] = std::move(phys);
  m.cell_fields["gmsh:geometrical"] = std::move(geom);
  return m;
}

void write_gmsh(const std::string& path, const MeshView& m, const WriteFlags& f) {
  if (f.binary) return write_gmsh_binary(path, m, f);
  const std::size_t np = m.points->size(), nc = m.ncells;
  const int k = m.nodes_per_cell;
  const int type = m.hex() ? 5 : 3;
  const int dim = m.hex() ? 3 : 2;
  const Fields& cf = *m.cell_fields;
  auto field = [&](const char* name) -> const std::vector<double>* {
    auto it = cf.find(name);
    return it != cf.end() && f.write_fields && all_integers(it->second) ? &it->second : nullptr;
  };
  const std::vector<double>* phys = field("gmsh:physical");
  const std::vector<double>* geom = field("gmsh:geometrical");
  std::string out;
  out.reserve(np * 60 + nc * k * 8 + 1024);
  auto pt = [&](std::size_t i) {
    const Vec3& p = (*m.points)[i];
    append_double(out, p.x());
    out.push_back(' ');
    append_double(out, p.y());
    out.push_back(' ');
    append_double(out, p.z());
    out.push_back('\n');
  };
  if (f.gmsh_version == "2.2") {
    out += "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n" + std::to_string(np) + "\n";
    for (std::size_t i = 0; i < np; ++i) {
      append_int(out, static_cast<std::int64_t>(i + 1));
      out.push_back(' ');
      pt(i);
    }
    out += "$EndNodes\n$Elements\n" + std::to_string(nc) + "\n";
    for (std::size_t c = 0; c < nc; ++c) {
      append_int(out, static_cast<std::int64_t>(c + 1));
      out += " " + std::to_string(type) + " 2 ";
      append_int(out, phys ? static_cast<std::int64_t>((*phys)[c]) : 0);
      out.push_back(' ');
      append_int(out, geom ? static_cast<std::int64_t>((*geom)[c]) : 1);
      for (int j = 0; j < k; ++j) {
        out.push_back(' ');
        append_int(out, m.cell(c, j) + 1);
      }
      out.push_back('\n');
    }
    out += "$EndElements\n";
  } else {
    const GmshEntities g = gmsh_entities(m, f);
    const std::vector<std::int64_t>& ent = g.of_cell;
    const std::map<std::int64_t, std::int64_t>& ent_phys = g.physical;
    const auto& box = g.box;
    out += "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n";
    out += m.hex() ? "0 0 0 " + std::to_string(ent_phys.size()) + "\n" : "0 0 " + std::to_string(ent_phys.size()) + " 0\n";
    for (const auto& [tag, p] : ent_phys) {
      append_int(out, tag);
      auto it = box.find(tag);
      for (int j = 0; j < 6; ++j) {
        out.push_back(' ');
        const double v = it == box.end() ? 0.0 : (j < 3 ? it->second.first[j] : it->second.second[j - 3]);
        append_double(out, v);
      }
      out += p != 0 ? " 1 " + std::to_string(p) + " 0\n" : " 0 0\n";
    }
    out += "$EndEntities\n$Nodes\n";
    const std::int64_t node_ent = nc ? ent[0] : 1;
    out += (np ? "1 " : "0 ") + std::to_string(np) + " 1 " + std::to_string(np) + "\n";
    if (np) {
      out += std::to_string(dim) + " " + std::to_string(node_ent) + " 0 " + std::to_string(np) + "\n";
      for (std::size_t i = 0; i < np; ++i) {
        append_int(out, static_cast<std::int64_t>(i + 1));
        out.push_back('\n');
      }
      for (std::size_t i = 0; i < np; ++i) pt(i);
    }
    out += "$EndNodes\n$Elements\n";
    const auto& runs = g.runs;
    out += std::to_string(runs.size()) + " " + std::to_string(nc) + " 1 " + std::to_string(nc) + "\n";
    for (const auto& [b, e] : runs) {
      out += std::to_string(dim) + " " + std::to_string(ent[b]) + " " + std::to_string(type) + " " +
             std::to_string(e - b) + "\n";
      for (std::size_t c = b; c < e; ++c) {
        append_int(out, static_cast<std::int64_t>(c + 1));
        for (int j = 0; j < k; ++j) {
          out.push_back(' ');
          append_int(out, m.cell(c, j) + 1);
        }
        out.push_back('\n');
      }
    }
    out += "$EndElements\n";
  }
  write_atomically(path, [&](std::ostream& os) { os.write(out.data(), static_cast<std::streamsize>(out.size())); },
                   true);
}

}  // namespace hexflow::io

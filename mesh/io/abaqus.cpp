// ABAQUS .inp reader and writer (ASCII keyword format, the flat layout without parts that meshio,
// CUBIT and gmsh write):
//   *NODE            "id, x, y[, z]" (any positive ids; written 1..n)
//   *ELEMENT, TYPE=  C3D8 C3D8R C3D8I C3D8H C3D8RH C3D8IH -> hex (VTK node order, as ABAQUS);
//                    C3D4 tetra, C3D6 wedge, C3D5 pyramid, C3D10, C3D20(R), S4/S4R/CPS4/CPE4/M3D4/
//                    CAX4/CAX4P (meshio's choice for quads) quad, S3/S3R/CPS3/CPE3/M3D3 triangle, T3D2/B31 line; written as C3D8, C3D4,
//                    C3D6, C3D5, C3D10, C3D20, S4R, S3R, T3D2
//   *ELSET, ELSET=   element sets (ids, names of earlier sets, or GENERATE ranges) and the ELSET=
//                    of *ELEMENT: the cell field "elset:NAME" (1 for members, else 0);
//   *NSET, NSET=     node sets: the point field "nset:NAME".
// Writing emits "elset:" and "nset:" fields as sets; other fields have no place in the format and
// are not written. *HEADING, *PART, *END PART, *ASSEMBLY, *INSTANCE (without a transformation),
// *END INSTANCE, *END ASSEMBLY are accepted; other keywords and their data lines are skipped with
// one warning naming them. Reading never sizes an array from a count in the file: every value is
// appended as it is parsed, and a GENERATE range may not name more ids than have been defined.
#include <algorithm>
#include <cmath>
#include <set>
#include <unordered_map>

#include "mesh/io/atomic_file.h"
#include "mesh/io/io_detail.h"

namespace hexflow::io {

namespace {

struct ElementType {
  const char* name;
  int vtk;
  int nodes;
};

// Reading: ABAQUS element type names (upper case) -> VTK type.
const ElementType kRead[] = {
    {"C3D8", 12, 8},  {"C3D8R", 12, 8},  {"C3D8I", 12, 8},  {"C3D8H", 12, 8},   {"C3D8RH", 12, 8},
    {"C3D8IH", 12, 8}, {"C3D4", 10, 4},  {"C3D4H", 10, 4},  {"C3D6", 13, 6},    {"C3D6H", 13, 6},
    {"C3D5", 14, 5},  {"C3D5H", 14, 5},  {"C3D10", 24, 10}, {"C3D10H", 24, 10}, {"C3D10M", 24, 10},
    {"C3D20", 25, 20}, {"C3D20R", 25, 20}, {"C3D20H", 25, 20}, {"C3D20RH", 25, 20}, {"S4", 9, 4},
    {"S4R", 9, 4},    {"CPS4", 9, 4},    {"CPS4R", 9, 4},   {"CPE4", 9, 4},     {"CPE4R", 9, 4},
    {"M3D4", 9, 4},   {"M3D4R", 9, 4},   {"R3D4", 9, 4},    {"SFM3D4", 9, 4},   {"CAX4", 9, 4},
    {"CAX4R", 9, 4},  {"CAX4P", 9, 4},   {"CPE4P", 9, 4},   {"CAX3", 5, 3},     {"S3", 5, 3},
    {"S3R", 5, 3},    {"CPS3", 5, 3},    {"CPE3", 5, 3},    {"M3D3", 5, 3},     {"R3D3", 5, 3},
    {"T3D2", 3, 2},   {"B31", 3, 2},     {"T2D2", 3, 2},    {"B21", 3, 2}};

// Writing: VTK type -> ABAQUS name.
const char* write_name(int vtk) {
  switch (vtk) {
    case 12: return "C3D8";
    case 10: return "C3D4";
    case 13: return "C3D6";
    case 14: return "C3D5";
    case 24: return "C3D10";
    case 25: return "C3D20";
    case 9: return "S4R";
    case 5: return "S3R";
    case 3: return "T3D2";
    default: return nullptr;
  }
}

std::string upper(std::string_view s) {
  std::string o(s);
  for (char& c : o) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return o;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// Comma-separated fields of a line (empty trailing field after a final comma dropped).
void split(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  while (true) {
    const std::size_t c = line.find(',');
    out.push_back(trim(line.substr(0, c)));
    if (c == std::string_view::npos) break;
    line.remove_prefix(c + 1);
  }
  if (!out.empty() && out.back().empty()) out.pop_back();
}

struct Keyword {
  std::string name;                           // upper case, without '*'
  std::vector<std::pair<std::string, std::string>> params;  // KEY (upper) -> value (as written)
  const std::string* get(const char* key) const {
    for (const auto& p : params)
      if (p.first == key) return &p.second;
    return nullptr;
  }
  bool has(const char* key) const {
    for (const auto& p : params)
      if (p.first == key) return true;
    return false;
  }
};

Keyword parse_keyword(std::string_view line) {
  std::vector<std::string_view> f;
  split(line.substr(1), f);
  Keyword k;
  if (!f.empty()) k.name = upper(f[0]);
  for (std::size_t i = 1; i < f.size(); ++i) {
    const std::size_t eq = f[i].find('=');
    if (eq == std::string_view::npos) k.params.emplace_back(upper(trim(f[i])), "");
    else k.params.emplace_back(upper(trim(f[i].substr(0, eq))), std::string(trim(f[i].substr(eq + 1))));
  }
  return k;
}

struct Parser {
  std::string path;
  std::string_view data;
  std::size_t pos = 0;
  long line_no = 0;
  std::string_view line;  // current line, trimmed
  std::size_t prev_pos = 0;
  long prev_line_no = 0;

  // Next line that is not empty or a comment; false at the end.
  bool next() {
    prev_pos = pos;
    prev_line_no = line_no;
    while (pos < data.size()) {
      const std::size_t e = data.find('\n', pos);
      const std::size_t end = e == std::string_view::npos ? data.size() : e;
      line = trim(data.substr(pos, end - pos));
      pos = end + (e == std::string_view::npos ? 0 : 1);
      ++line_no;
      if (line.empty() || line.substr(0, 2) == "**") continue;
      return true;
    }
    return false;
  }
  // Puts the current line back (it is read again by next()).
  void unread() {
    pos = prev_pos;
    line_no = prev_line_no;
  }
  [[noreturn]] void fail(const std::string& msg) const { throw ParseError(path, line_no, msg); }
  std::int64_t integer(std::string_view s, const char* what) const {
    std::int64_t v;
    if (!parse_int(s, v)) fail(std::string("expected ") + what + ", got '" + std::string(s.substr(0, 40)) + "'");
    return v;
  }
  double real(std::string_view s, const char* what) const {
    double v;
    if (!parse_double(s, v) || !std::isfinite(v))
      fail(std::string("expected ") + what + ", got '" + std::string(s.substr(0, 40)) + "'");
    return v;
  }
};

// Ids named by the data lines of a set (ids, names of earlier sets, or GENERATE triples).
template <class Lookup, class Named>
std::vector<int> read_set(Parser& p, bool generate, std::size_t defined, const char* what, Lookup lookup,
                          Named named) {
  std::vector<int> out;
  std::vector<std::string_view> f;
  while (p.next()) {
    if (p.line[0] == '*') {
      p.unread();
      break;
    }
    split(p.line, f);
    if (generate) {
      if (f.size() < 2 || f.size() > 3) p.fail(std::string("GENERATE wants 'first, last[, step]' ") + what + " ids");
      const std::int64_t a = p.integer(f[0], "a first id"), b = p.integer(f[1], "a last id");
      const std::int64_t step = f.size() == 3 ? p.integer(f[2], "a step") : 1;
      if (step <= 0 || b < a) p.fail("GENERATE range " + std::to_string(a) + ".." + std::to_string(b) +
                                     " step " + std::to_string(step) + " is empty or backwards");
      if ((b - a) / step + 1 > static_cast<std::int64_t>(defined))
        p.fail("GENERATE range names " + std::to_string((b - a) / step + 1) + " " + what + "s, more than the " +
               std::to_string(defined) + " defined");
      for (std::int64_t id = a; id <= b; id += step) out.push_back(lookup(id));
    } else {
      for (std::string_view t : f) {
        std::int64_t id;
        if (parse_int(t, id)) out.push_back(lookup(id));
        else named(t, out);
      }
    }
  }
  return out;
}

}  // namespace

RawMesh read_abaqus(const std::string& path, std::string_view data) {
  Parser p;
  p.path = path;
  p.data = data;
  RawMesh m;
  std::unordered_map<std::int64_t, int> node_index, element_index;
  std::vector<std::pair<std::string, std::vector<int>>> elsets, nsets;  // in file order
  std::set<std::string> skipped;
  std::vector<std::string_view> f;
  bool any_keyword = false;
  auto find_set = [](std::vector<std::pair<std::string, std::vector<int>>>& sets, const std::string& name) {
    for (auto& s : sets)
      if (upper(s.first) == upper(name)) return &s.second;
    return static_cast<std::vector<int>*>(nullptr);
  };
  while (p.next()) {
    if (p.line[0] != '*') {
      if (!any_keyword) p.fail("not an ABAQUS input file (data before the first *keyword line)");
      p.fail("data line outside a *NODE, *ELEMENT, *NSET or *ELSET block");
    }
    any_keyword = true;
    const Keyword k = parse_keyword(p.line);
    if (k.name == "NODE") {
      while (p.next()) {
        if (p.line[0] == '*') {
          p.unread();
          break;
        }
        split(p.line, f);
        if (f.size() < 3 || f.size() > 4) p.fail("a *NODE line is 'id, x, y[, z]'");
        const std::int64_t id = p.integer(f[0], "a node id");
        Vec3 x(p.real(f[1], "a coordinate"), p.real(f[2], "a coordinate"), f.size() == 4 ? p.real(f[3], "a coordinate") : 0.0);
        if (!node_index.emplace(id, static_cast<int>(m.points.size())).second)
          p.fail("node " + std::to_string(id) + " defined twice");
        m.points.push_back(x);
      }
    } else if (k.name == "ELEMENT") {
      const std::string* type = k.get("TYPE");
      if (!type) p.fail("*ELEMENT without TYPE=");
      const std::string t = upper(*type);
      const ElementType* et = nullptr;
      for (const ElementType& e : kRead)
        if (t == e.name) et = &e;
      if (!et) p.fail("unsupported element type '" + *type + "'");
      std::vector<int>* set = nullptr;
      if (const std::string* es = k.get("ELSET")) {
        set = find_set(elsets, *es);
        if (!set) {
          elsets.emplace_back(*es, std::vector<int>());
          set = &elsets.back().second;
        }
      }
      std::vector<std::int64_t> vals;
      while (p.next()) {
        if (p.line[0] == '*') {
          p.unread();
          break;
        }
        vals.clear();
        // An element may continue on following lines (a line ending with a comma).
        while (true) {
          const bool more = p.line.back() == ',';
          split(p.line, f);
          for (std::string_view v : f) vals.push_back(p.integer(v, "an element or node id"));
          if (!more || static_cast<int>(vals.size()) >= et->nodes + 1) break;
          if (!p.next()) p.fail("truncated element");
        }
        if (static_cast<int>(vals.size()) != et->nodes + 1)
          p.fail("element of type " + t + " needs an id and " + std::to_string(et->nodes) + " nodes, got " +
                 std::to_string(vals.size()) + " values");
        int v[20];
        for (int i = 0; i < et->nodes; ++i) {
          const auto it = node_index.find(vals[static_cast<std::size_t>(i + 1)]);
          if (it == node_index.end())
            p.fail("element " + std::to_string(vals[0]) + ": node " + std::to_string(vals[static_cast<std::size_t>(i + 1)]) +
                   " is not defined (nodes come before the elements)");
          v[i] = it->second;
        }
        const int cell = static_cast<int>(m.num_cells());
        if (!element_index.emplace(vals[0], cell).second)
          p.fail("element " + std::to_string(vals[0]) + " defined twice");
        if (et->vtk == 12) m.add_hex({v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]});
        else if (et->vtk == 9) m.add_quad({v[0], v[1], v[2], v[3]});
        else m.add_other(vtk_cell_type_name(et->vtk), et->vtk, v, static_cast<std::size_t>(et->nodes));
        if (set) set->push_back(cell);
      }
    } else if (k.name == "ELSET" || k.name == "NSET") {
      const bool elem = k.name == "ELSET";
      const std::string* name = k.get(elem ? "ELSET" : "NSET");
      if (!name || name->empty()) p.fail("*" + k.name + " without " + k.name + "=");
      auto& sets = elem ? elsets : nsets;
      auto& index = elem ? element_index : node_index;
      const char* what = elem ? "element" : "node";
      std::vector<int> ids = read_set(
          p, k.has("GENERATE"), index.size(), what,
          [&](std::int64_t id) {
            const auto it = index.find(id);
            if (it == index.end()) p.fail(std::string(what) + " " + std::to_string(id) + " of set '" + *name + "' is not defined");
            return it->second;
          },
          [&](std::string_view other, std::vector<int>& out) {
            const std::vector<int>* s = find_set(sets, std::string(other));
            if (!s) p.fail("'" + std::string(other.substr(0, 40)) + "' is neither an id nor an earlier set");
            out.insert(out.end(), s->begin(), s->end());
          });
      std::vector<int>* s = find_set(sets, *name);
      if (!s) {
        sets.emplace_back(*name, std::vector<int>());
        s = &sets.back().second;
      }
      s->insert(s->end(), ids.begin(), ids.end());
    } else if (k.name == "INSTANCE" || k.name == "PART" || k.name == "END PART" || k.name == "ASSEMBLY" ||
               k.name == "END ASSEMBLY" || k.name == "END INSTANCE" || k.name == "HEADING") {
      // Structure only; an *INSTANCE with a transformation has data lines.
      if (k.name == "HEADING") {
        while (p.next())
          if (p.line[0] == '*') {
            p.unread();
            break;
          }
      } else if (p.next()) {
        if (p.line[0] != '*') p.fail("*INSTANCE with a translation or rotation is not supported");
        p.unread();
      }
    } else {
      skipped.insert(k.name);
      while (p.next())
        if (p.line[0] == '*') {
          p.unread();
          break;
        }
    }
  }
  if (!any_keyword) throw ParseError(path, 1, "not an ABAQUS input file (no *keyword line)");
  if (!skipped.empty()) {
    std::string names;
    for (const std::string& s : skipped) names += (names.empty() ? "*" : ", *") + s;
    m.warnings.push_back(path + ": skipped the keywords " + names + " (not mesh data)");
  }
  for (const auto& [name, members] : elsets) {
    std::vector<double>& v = m.cell_fields["elset:" + name];
    v.assign(m.num_cells(), 0.0);
    for (int c : members) v[static_cast<std::size_t>(c)] = 1.0;
  }
  for (const auto& [name, members] : nsets) {
    std::vector<double>& v = m.point_fields["nset:" + name];
    v.assign(m.points.size(), 0.0);
    for (int i : members) v[static_cast<std::size_t>(i)] = 1.0;
  }
  return m;
}

void write_abaqus(const std::string& path, const MeshView& m, const WriteFlags& f) {
  const std::size_t np = m.points->size(), nc = m.ncells;
  const MixedCells* mx = m.mixed;
  const auto ctype = [&](std::size_t c) { return mx ? mx->types[c] : (m.hex() ? 12 : 9); };
  for (std::size_t c = 0; c < nc; ++c)
    if (!write_name(ctype(c)))
      throw MeshError(path + ": cannot write cell " + std::to_string(c) + " of VTK type " +
                      std::to_string(ctype(c)) + " to ABAQUS");
  std::string out;
  out.reserve(np * 64 + nc * 80 + 256);
  out += "*HEADING\nHexFlow mesh\n*NODE\n";
  for (std::size_t i = 0; i < np; ++i) {
    append_int(out, static_cast<std::int64_t>(i + 1));
    for (int k = 0; k < 3; ++k) {
      out += ", ";
      append_double(out, (*m.points)[i][k]);
    }
    out.push_back('\n');
  }
  // Consecutive cells of one type form one *ELEMENT block (the cell order is kept); ids 1..n.
  for (std::size_t c = 0; c < nc;) {
    const int t = ctype(c);
    out += "*ELEMENT, TYPE=";
    out += write_name(t);
    out.push_back('\n');
    for (; c < nc && ctype(c) == t; ++c) {
      append_int(out, static_cast<std::int64_t>(c + 1));
      const int n = mx ? mx->offsets[c + 1] - mx->offsets[c] : m.nodes_per_cell;
      for (int j = 0; j < n; ++j) {
        // ABAQUS allows at most 16 values on a line: continue on the next one.
        out += (j + 1) % 16 == 0 ? ",\n" : ", ";
        append_int(out, 1 + (mx ? mx->conn[static_cast<std::size_t>(mx->offsets[c] + j)] : m.cell(c, j)));
      }
      out.push_back('\n');
    }
  }
  const auto put_set = [&](const char* kw, const std::string& name, const std::vector<double>& v) {
    out += std::string("*") + kw + ", " + kw + "=" + token_name(name) + "\n";
    std::size_t written = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (v[i] == 0) continue;
      if (written) out += written % 16 == 0 ? ",\n" : ", ";
      append_int(out, static_cast<std::int64_t>(i + 1));
      ++written;
    }
    out.push_back('\n');
  };
  if (f.write_fields) {
    for (const auto& [name, values] : *m.point_fields)
      if (name.rfind("nset:", 0) == 0 && name.size() > 5) put_set("NSET", name.substr(5), values);
    for (const auto& [name, values] : *m.cell_fields)
      if (name.rfind("elset:", 0) == 0 && name.size() > 6) put_set("ELSET", name.substr(6), values);
  }
  write_atomically(path, [&](std::ostream& os) { os.write(out.data(), static_cast<std::streamsize>(out.size())); },
                   true);
}

}  // namespace hexflow::io

// .obj .off .ply quad surfaces (and .stl, written only: two triangles per quad). Parsed and written here rather than through OpenMesh's readers,
// which store coordinates as float (a round trip would lose digits) and cannot name the line of
// an error. OpenMesh is still the halfedge structure behind QuadMesh checks (openmesh_adapter).
#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "mesh/io/atomic_file.h"
#include "mesh/io/io_detail.h"

namespace hexflow::io {

namespace {

void add_face(RawMesh& m, const std::vector<std::int64_t>& f) {
  if (f.size() == 4) m.add_quad({int(f[0]), int(f[1]), int(f[2]), int(f[3])});
  else m.add_other(f.size() == 3 ? "triangle" : "polygon");
}

RawMesh read_obj(const std::string& path, std::string_view data) {
  Scanner s(data, path);
  RawMesh m;
  std::vector<std::int64_t> f;
  bool any = false;
  while (!s.at_end()) {
    std::string_view key = s.token();
    if (key == "v") {
      any = true;
      Vec3 p;
      for (int k = 0; k < 3; ++k) p[k] = s.real("a coordinate");
      if (!p.allFinite()) s.fail("vertex " + std::to_string(m.points.size() + 1) + " has a non-finite coordinate");
      m.points.push_back(p);
      s.rest_of_line();  // optional w or colour
    } else if (key == "f") {
      any = true;
      const long line = s.line();
      std::string_view rest = s.rest_of_line();
      f.clear();
      std::size_t p = 0;
      while (p < rest.size()) {
        while (p < rest.size() && (rest[p] == ' ' || rest[p] == '\t')) ++p;
        if (p >= rest.size()) break;
        std::size_t e = p;
        while (e < rest.size() && rest[e] != ' ' && rest[e] != '\t') ++e;
        std::string_view tok = rest.substr(p, e - p);
        const std::size_t slash = tok.find('/');
        std::int64_t v;
        if (!parse_int(tok.substr(0, slash), v) || v == 0)
          throw ParseError(path, line, "bad face vertex '" + std::string(tok) + "'");
        const std::int64_t n = static_cast<std::int64_t>(m.points.size());
        const std::int64_t idx = v > 0 ? v - 1 : n + v;
        if (idx < 0 || idx >= n)
          throw ParseError(path, line, "face vertex index " + std::to_string(v) + " out of range (" +
                                           std::to_string(n) + " vertices so far)");
        f.push_back(idx);
        p = e;
      }
      if (f.size() < 3) throw ParseError(path, line, "face with fewer than 3 vertices");
      add_face(m, f);
    } else if (key.size() && key[0] == '#') {
      s.rest_of_line();
    } else if (key == "vt" || key == "vn" || key == "vp" || key == "g" || key == "o" || key == "s" ||
               key == "usemtl" || key == "mtllib" || key == "l" || key == "p") {
      if (key == "l" || key == "p") m.add_other(key == "l" ? "line" : "point");
      s.rest_of_line();
    } else {
      s.fail("not an OBJ file (unknown keyword '" + std::string(key.substr(0, 40)) + "')");
    }
  }
  if (!any) s.fail("not an OBJ file (wrong magic: no 'v' or 'f' lines)");
  return m;
}

RawMesh read_off(const std::string& path, std::string_view data) {
  Scanner s(data, path);
  RawMesh m;
  auto skip_comments = [&] {
    while (!s.at_end() && s.peek().substr(0, 1) == "#") s.rest_of_line();
  };
  skip_comments();
  std::string_view magic = s.token("OFF");
  if (magic == "COFF" || magic == "NOFF" || magic == "CNOFF" || magic == "STOFF")
    s.fail("'" + std::string(magic) + "' variant of OFF is not supported (plain OFF only)");
  if (magic != "OFF")
    s.fail("not an OFF file (wrong magic: expected OFF, got '" + std::string(magic.substr(0, 40)) + "')");
  skip_comments();
  const std::int64_t nv = s.integer_in(0, INT32_MAX, "vertex count");
  const std::int64_t nf = s.integer_in(0, INT32_MAX, "face count");
  s.integer("edge count");
  s.rest_of_line();
  s.check_tokens(nv, 3, "vertex count");  // x y z
  s.check_tokens(nf, 2, "face count");    // n, then n indices
  m.points.reserve(static_cast<std::size_t>(nv));
  for (std::int64_t i = 0; i < nv; ++i) {
    skip_comments();
    Vec3 p;
    for (int k = 0; k < 3; ++k) p[k] = s.real("a coordinate");
    if (!p.allFinite()) s.fail("vertex " + std::to_string(i) + " has a non-finite coordinate");
    m.points.push_back(p);
    s.rest_of_line();
  }
  std::vector<std::int64_t> f;
  for (std::int64_t i = 0; i < nf; ++i) {
    skip_comments();
    const std::int64_t n = s.integer_in(1, 1 << 20, "face vertex count");
    s.check_tokens(n, 1, "face vertex count");
    f.resize(static_cast<std::size_t>(n));
    for (auto& v : f) {
      v = s.integer("a vertex index");
      if (v < 0 || v >= nv)
        s.fail("face " + std::to_string(i) + ": vertex index " + std::to_string(v) + " out of range (" +
               std::to_string(nv) + " vertices)");
    }
    s.rest_of_line();  // optional colour
    add_face(m, f);
  }
  if (!s.at_end()) {
    s.token();
    s.fail("more data than the declared " + std::to_string(nv) + " vertices and " + std::to_string(nf) + " faces");
  }
  return m;
}

struct PlyProp {
  std::string name;
  DataType type = DataType::f32;
  bool list = false;
  DataType count_type = DataType::u8;
};
struct PlyElement {
  std::string name;
  std::int64_t count = 0;
  std::vector<PlyProp> props;
};

bool ply_type(std::string_view n, DataType& t) {
  static const std::pair<const char*, DataType> table[] = {
      {"char", DataType::i8},    {"int8", DataType::i8},     {"uchar", DataType::u8},   {"uint8", DataType::u8},
      {"short", DataType::i16},  {"int16", DataType::i16},   {"ushort", DataType::u16}, {"uint16", DataType::u16},
      {"int", DataType::i32},    {"int32", DataType::i32},   {"uint", DataType::u32},   {"uint32", DataType::u32},
      {"float", DataType::f32},  {"float32", DataType::f32}, {"double", DataType::f64}, {"float64", DataType::f64}};
  for (const auto& [k, v] : table)
    if (n == k) {
      t = v;
      return true;
    }
  return false;
}

RawMesh read_ply(const std::string& path, std::string_view data) {
  Scanner s(data, path);
  RawMesh m;
  std::string_view magic = s.rest_of_line();
  if (magic != "ply") s.fail("not a PLY file (wrong magic: the first line must be 'ply')");
  int format = -1;  // 0 ascii, 1 binary little, 2 binary big
  std::vector<PlyElement> elems;
  while (true) {
    if (s.at_end()) s.fail("truncated file: no end_header");
    std::string_view k = s.token();
    if (k == "end_header") {
      s.skip_line();
      break;
    }
    if (k == "format") {
      std::string_view f = s.token("a format");
      format = f == "ascii" ? 0 : f == "binary_little_endian" ? 1 : f == "binary_big_endian" ? 2 : -1;
      if (format < 0) s.fail("unknown PLY format '" + std::string(f) + "'");
      s.rest_of_line();
    } else if (k == "element") {
      PlyElement e;
      e.name = std::string(s.token("an element name"));
      e.count = s.integer_in(0, INT32_MAX, "element count");
      elems.push_back(e);
    } else if (k == "property") {
      if (elems.empty()) s.fail("property before any element");
      PlyProp p;
      std::string_view t = s.token("a property type");
      if (t == "list") {
        p.list = true;
        if (!ply_type(s.token("a count type"), p.count_type)) s.fail("unknown list count type");
        t = s.token("a property type");
      }
      if (!ply_type(t, p.type)) s.fail("unknown property type '" + std::string(t) + "'");
      p.name = std::string(s.token("a property name"));
      elems.back().props.push_back(p);
    } else if (k == "comment" || k == "obj_info") {
      s.rest_of_line();
    } else {
      s.fail("unknown PLY header keyword '" + std::string(k.substr(0, 40)) + "'");
    }
  }
  if (format < 0) s.fail("no format line in the PLY header");
  const bool big = format == 2;
  auto read_one = [&](DataType t, const char* what) -> double {
    if (format == 0) return s.real(what);
    double v;
    decode(s.bytes(static_cast<std::size_t>(type_size(t)), what), 1, t, big, &v);
    return v;
  };
  std::vector<std::int64_t> f;
  for (const PlyElement& e : elems) {
    const bool vert = e.name == "vertex", face = e.name == "face";
    int ix = -1, iy = -1, iz = -1, ilist = -1;
    for (std::size_t i = 0; i < e.props.size(); ++i) {
      const std::string& n = e.props[i].name;
      if (n == "x") ix = int(i);
      if (n == "y") iy = int(i);
      if (n == "z") iz = int(i);
      if (e.props[i].list && (n == "vertex_indices" || n == "vertex_index")) ilist = int(i);
    }
    if (vert && (ix < 0 || iy < 0 || iz < 0)) s.fail("vertex element without x, y, z");
    if (face && ilist < 0) s.fail("face element without vertex_indices");
    if (e.props.empty()) continue;  // rows without data
    {
      std::uint64_t row_bytes = 0;
      for (const PlyProp& pr : e.props)
        row_bytes += static_cast<std::uint64_t>(type_size(pr.list ? pr.count_type : pr.type));
      const std::string what = "element '" + e.name + "' count";
      if (format == 0) s.check_tokens(e.count, e.props.size(), what.c_str());
      else s.check_bytes(e.count, row_bytes, what.c_str());
    }
    for (std::int64_t r = 0; r < e.count; ++r) {
      Vec3 p(0, 0, 0);
      for (std::size_t i = 0; i < e.props.size(); ++i) {
        const PlyProp& pr = e.props[i];
        if (pr.list) {
          const double nd = read_one(pr.count_type, "a list count");
          std::int64_t n = 0;
          if (!double_to_index(nd, 0, 1 << 20, n))
            s.fail(e.name + " " + std::to_string(r) + ": bad list count " + number_text(nd));
          if (format == 0) s.check_tokens(n, 1, "list count");
          else s.check_bytes(n, static_cast<std::uint64_t>(type_size(pr.type)), "list count");
          if (face && int(i) == ilist) f.resize(static_cast<std::size_t>(n));
          for (std::int64_t k = 0; k < n; ++k) {
            const double v = read_one(pr.type, "a list value");
            if (face && int(i) == ilist) {
              const auto nv = static_cast<std::int64_t>(m.points.size());
              std::int64_t idx = 0;
              if (!std::isfinite(v) || v != std::floor(v))
                s.fail("face " + std::to_string(r) + ": vertex index " + number_text(v) + " is not an integer");
              if (!double_to_index(v, 0, nv - 1, idx))
                s.fail("face " + std::to_string(r) + ": vertex index " + number_text(v) + " out of range (" +
                       std::to_string(nv) + " vertices)");
              f[static_cast<std::size_t>(k)] = idx;
            }
          }
        } else {
          const double v = read_one(pr.type, "a value");
          if (vert && int(i) == ix) p.x() = v;
          if (vert && int(i) == iy) p.y() = v;
          if (vert && int(i) == iz) p.z() = v;
        }
      }
      if (vert) {
        if (!p.allFinite()) s.fail("vertex " + std::to_string(r) + " has a non-finite coordinate");
        m.points.push_back(p);
      }
      if (face) add_face(m, f);
    }
  }
  return m;
}

}  // namespace

RawMesh read_surface(const std::string& path, std::string_view data) {
  const std::string ext = extension_of(path);
  if (ext == ".obj") return read_obj(path, data);
  if (ext == ".off") return read_off(path, data);
  return read_ply(path, data);
}

void write_surface(const std::string& path, const MeshView& m, const WriteFlags& f) {
  const std::string ext = extension_of(path);
  const std::size_t np = m.points->size(), nc = m.ncells;
  std::string out;
  out.reserve(np * 64 + nc * 32 + 256);
  // One text line per vertex ("<lead>x y z") and per quad ("<lead> a b c d", ids from `base`).
  auto vertex_lines = [&](const char* lead) {
    for (const Vec3& p : *m.points) {
      out += lead;
      append_double(out, p.x());
      out.push_back(' ');
      append_double(out, p.y());
      out.push_back(' ');
      append_double(out, p.z());
      out.push_back('\n');
    }
  };
  auto face_lines = [&](const char* lead, int base) {
    for (std::size_t c = 0; c < nc; ++c) {
      out += lead;
      for (int k = 0; k < 4; ++k) {
        out.push_back(' ');
        append_int(out, m.cell(c, k) + base);
      }
      out.push_back('\n');
    }
  };
  if (ext == ".stl") {
    // Two triangles per quad, split along its shorter diagonal (0-2 on a tie), with the facet
    // normal of each triangle; ASCII, or binary (80-byte header, uint32 count, then per
    // triangle 12 float32 and a uint16 0; little-endian).
    const std::vector<Vec3>& P = *m.points;
    std::vector<std::array<int, 3>> tris;
    tris.reserve(2 * nc);
    for (std::size_t c = 0; c < nc; ++c) {
      const int a = m.cell(c, 0), b = m.cell(c, 1), cc = m.cell(c, 2), d = m.cell(c, 3);
      if ((P[a] - P[cc]).squaredNorm() <= (P[b] - P[d]).squaredNorm()) {
        tris.push_back({a, b, cc});
        tris.push_back({a, cc, d});
      } else {
        tris.push_back({a, b, d});
        tris.push_back({b, cc, d});
      }
    }
    auto normal = [&](const std::array<int, 3>& t) {
      const Vec3 n = (P[t[1]] - P[t[0]]).cross(P[t[2]] - P[t[0]]);
      const double len = n.norm();
      return len > 0 ? Vec3(n / len) : Vec3(Vec3::Zero());
    };
    if (f.binary) {
      std::string header = "HexFlow quad surface, two triangles per quad";
      header.resize(80, ' ');
      out += header;
      auto put_u32 = [&](std::uint32_t v) {
        for (int k = 0; k < 4; ++k) out.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
      };
      auto put_f32 = [&](double v) {
        const float x = static_cast<float>(v);
        std::uint32_t u;
        std::memcpy(&u, &x, 4);
        put_u32(u);
      };
      if (tris.size() > 0xffffffffu) throw MeshError(path + ": too many triangles for binary STL");
      put_u32(static_cast<std::uint32_t>(tris.size()));
      for (const auto& t : tris) {
        const Vec3 n = normal(t);
        for (int k = 0; k < 3; ++k) put_f32(n[k]);
        for (int v : t)
          for (int k = 0; k < 3; ++k) put_f32(P[v][k]);
        out.push_back(0);
        out.push_back(0);
      }
    } else {
      out += "solid hexflow\n";
      for (const auto& t : tris) {
        const Vec3 n = normal(t);
        out += "  facet normal ";
        for (int k = 0; k < 3; ++k) {
          if (k) out.push_back(' ');
          append_double(out, n[k]);
        }
        out += "\n    outer loop\n";
        for (int v : t) {
          out += "      vertex ";
          for (int k = 0; k < 3; ++k) {
            if (k) out.push_back(' ');
            append_double(out, P[v][k]);
          }
          out.push_back('\n');
        }
        out += "    endloop\n  endfacet\n";
      }
      out += "endsolid hexflow\n";
    }
  } else if (ext == ".obj") {
    out += "# HexFlow quad surface: " + std::to_string(np) + " vertices, " + std::to_string(nc) + " quads\n";
    vertex_lines("v ");
    face_lines("f", 1);
  } else if (ext == ".off") {
    out += "OFF\n" + std::to_string(np) + " " + std::to_string(nc) + " 0\n";
    vertex_lines("");
    face_lines("4", 0);
  } else {
    const bool bin = f.binary;
    out += "ply\n";
    out += bin ? (host_is_little_endian() ? "format binary_little_endian 1.0\n" : "format binary_big_endian 1.0\n")
               : "format ascii 1.0\n";
    out += "comment HexFlow quad surface\n";
    out += "element vertex " + std::to_string(np) + "\nproperty double x\nproperty double y\nproperty double z\n";
    out += "element face " + std::to_string(nc) + "\nproperty list uchar int vertex_indices\nend_header\n";
    if (bin) {
      for (const Vec3& p : *m.points) {
        const double v[3] = {p.x(), p.y(), p.z()};
        out.append(reinterpret_cast<const char*>(v), sizeof v);
      }
      for (std::size_t c = 0; c < nc; ++c) {
        out.push_back(4);
        for (int k = 0; k < 4; ++k) {
          const std::int32_t v = m.cell(c, k);
          out.append(reinterpret_cast<const char*>(&v), 4);
        }
      }
    } else {
      vertex_lines("");
      face_lines("4", 0);
    }
  }
  write_atomically(path, [&](std::ostream& os) { os.write(out.data(), static_cast<std::streamsize>(out.size())); },
                   true);
}

}  // namespace hexflow::io

// Target triangle surfaces and vertex-id lists (mesh/io/triangle_surface.h).
#include "mesh/io/triangle_surface.h"

#include <Eigen/Geometry>
#include <cstring>
#include <map>
#include <tuple>

#include "mesh/io/io_detail.h"

namespace hexflow {

namespace {

using io::Scanner;

// Collects faces; quads split along the shorter diagonal, polygons fanned.
struct Builder {
  TargetSurface s;
  std::string path;

  void face(const std::vector<std::int64_t>& f, const Scanner& sc) {
    const std::int64_t n = static_cast<std::int64_t>(s.points.size());
    for (std::int64_t v : f)
      if (v < 0 || v >= n)
        sc.fail("face vertex " + std::to_string(v) + " out of range (" + std::to_string(n) +
                " vertices)");
    if (f.size() < 3) sc.fail("face with fewer than 3 vertices");
    auto id = [&](std::size_t k) { return static_cast<int>(f[k]); };
    if (f.size() == 4) {
      const auto& P = s.points;
      if ((P[id(2)] - P[id(0)]).squaredNorm() <= (P[id(3)] - P[id(1)]).squaredNorm()) {
        s.triangles.push_back({id(0), id(1), id(2)});
        s.triangles.push_back({id(0), id(2), id(3)});
      } else {
        s.triangles.push_back({id(0), id(1), id(3)});
        s.triangles.push_back({id(1), id(2), id(3)});
      }
      return;
    }
    for (std::size_t k = 1; k + 1 < f.size(); ++k) s.triangles.push_back({id(0), id(k), id(k + 1)});
  }

  TargetSurface finish(const Scanner& sc) {
    if (s.triangles.empty()) sc.fail("no triangles or quads in the surface");
    return std::move(s);
  }
};

// A count read from the file, checked against the bytes left (each item needs at least
// min_bytes of them) before anything is allocated from it.
std::int64_t bounded_count(Scanner& sc, std::size_t min_bytes, const char* what) {
  const std::int64_t n = sc.integer(what);
  const std::size_t left = sc.data().size() - std::min(sc.pos(), sc.data().size());
  if (n < 0 || static_cast<std::uint64_t>(n) > left / std::max<std::size_t>(min_bytes, 1))
    sc.fail(std::string(what) + " " + std::to_string(n) + " is more than the " +
            std::to_string(left) + " bytes left can hold");
  return n;
}

Vec3 read_point(Scanner& sc, std::size_t index) {
  Vec3 p;
  for (int k = 0; k < 3; ++k) p[k] = sc.real("a coordinate");
  if (!p.allFinite()) sc.fail("vertex " + std::to_string(index) + " has a non-finite coordinate");
  return p;
}

TargetSurface read_obj(const std::string& path, std::string_view data) {
  Scanner sc(data, path);
  Builder b;
  std::vector<std::int64_t> f;
  while (!sc.at_end()) {
    const std::string_view key = sc.token();
    if (key == "v") {
      b.s.points.push_back(read_point(sc, b.s.points.size() + 1));
      sc.rest_of_line();
    } else if (key == "f") {
      const std::string_view rest = sc.rest_of_line();
      f.clear();
      std::size_t p = 0;
      while (p < rest.size()) {
        while (p < rest.size() && (rest[p] == ' ' || rest[p] == '\t')) ++p;
        if (p >= rest.size()) break;
        std::size_t e = p;
        while (e < rest.size() && rest[e] != ' ' && rest[e] != '\t') ++e;
        const std::string_view tok = rest.substr(p, e - p);
        std::int64_t v;
        if (!io::parse_int(tok.substr(0, tok.find('/')), v) || v == 0)
          sc.fail("bad face vertex '" + std::string(tok.substr(0, 40)) + "'");
        f.push_back(v > 0 ? v - 1 : static_cast<std::int64_t>(b.s.points.size()) + v);
        p = e;
      }
      b.face(f, sc);
    } else {
      sc.rest_of_line();  // comments, normals, groups, materials, lines
    }
  }
  return b.finish(sc);
}

TargetSurface read_off(const std::string& path, std::string_view data) {
  Scanner sc(data, path);
  Builder b;
  auto skip_comments = [&] {
    while (!sc.at_end() && sc.peek().substr(0, 1) == "#") sc.rest_of_line();
  };
  skip_comments();
  if (sc.token("OFF") != "OFF") sc.fail("not an OFF file (no OFF header)");
  skip_comments();
  const std::int64_t nv = bounded_count(sc, 6, "vertex count");
  const std::int64_t nf = bounded_count(sc, 8, "face count");
  sc.integer("edge count");
  b.s.points.reserve(static_cast<std::size_t>(nv));
  for (std::int64_t i = 0; i < nv; ++i) {
    skip_comments();
    b.s.points.push_back(read_point(sc, static_cast<std::size_t>(i)));
    sc.rest_of_line();
  }
  std::vector<std::int64_t> f;
  for (std::int64_t i = 0; i < nf; ++i) {
    skip_comments();
    const std::int64_t k = bounded_count(sc, 2, "face size");
    f.clear();
    for (std::int64_t j = 0; j < k; ++j) f.push_back(sc.integer("a face vertex"));
    b.face(f, sc);
    sc.rest_of_line();  // optional colour
  }
  return b.finish(sc);
}

// Points of STL facets, merged where the same three doubles repeat.
struct PointMerger {
  std::map<std::tuple<double, double, double>, int> ids;
  int add(TargetSurface& s, const Vec3& p) {
    const auto [it, added] = ids.emplace(std::make_tuple(p[0], p[1], p[2]), static_cast<int>(s.points.size()));
    if (added) s.points.push_back(p);
    return it->second;
  }
};

TargetSurface read_stl(const std::string& path, std::string_view data) {
  Scanner sc(data, path);
  Builder b;
  PointMerger merge;
  if (data.size() >= 84) {
    std::uint32_t n = 0;
    std::memcpy(&n, data.data() + 80, 4);
    if (!io::host_is_little_endian())
      n = (n >> 24) | ((n >> 8) & 0xff00u) | ((n << 8) & 0xff0000u) | (n << 24);
    if (data.size() == 84 + 50 * static_cast<std::uint64_t>(n)) {
      sc.set_pos(84);
      b.s.triangles.reserve(n);
      for (std::uint32_t t = 0; t < n; ++t) {
        const unsigned char* p = sc.bytes(50, "a facet");
        double v[12];
        io::decode(p, 12, io::DataType::f32, false, v);
        std::array<int, 3> tri{};
        for (int k = 0; k < 3; ++k) {
          const Vec3 x(v[3 + 3 * k], v[4 + 3 * k], v[5 + 3 * k]);
          if (!x.allFinite())
            sc.fail_byte(84 + 50 * static_cast<std::size_t>(t), "facet " + std::to_string(t) + " has a non-finite coordinate");
          tri[k] = merge.add(b.s, x);
        }
        b.s.triangles.push_back(tri);
      }
      if (b.s.triangles.empty()) sc.fail_byte(80, "no triangles in the surface");
      return std::move(b.s);
    }
  }
  if (sc.token("solid") != "solid") sc.fail("not an STL file (no 'solid' and not binary STL of the file's size)");
  sc.rest_of_line();
  std::vector<std::int64_t> f;
  while (!sc.at_end()) {
    const std::string_view key = sc.token();
    if (key == "endsolid") {
      sc.rest_of_line();
      continue;  // some files hold several solids
    }
    if (key == "solid") {
      sc.rest_of_line();
      continue;
    }
    if (key != "facet") sc.fail("expected 'facet', got '" + std::string(key.substr(0, 40)) + "'");
    sc.rest_of_line();  // normal nx ny nz
    if (sc.token("outer") != "outer" || sc.token("loop") != "loop") sc.fail("expected 'outer loop'");
    f.clear();
    while (sc.peek() == "vertex") {
      sc.token();
      f.push_back(merge.add(b.s, read_point(sc, b.s.points.size())));
    }
    if (sc.token("endloop") != "endloop") sc.fail("expected 'endloop'");
    if (sc.token("endfacet") != "endfacet") sc.fail("expected 'endfacet'");
    b.face(f, sc);
  }
  return b.finish(sc);
}

struct PlyProperty {
  std::string name;
  io::DataType type = io::DataType::f64;
  bool list = false;
  io::DataType count_type = io::DataType::u8;
};
struct PlyElement {
  std::string name;
  std::int64_t count = 0;
  std::vector<PlyProperty> props;
};

bool ply_type(std::string_view t, io::DataType& out) {
  static const std::pair<const char*, io::DataType> names[] = {
      {"char", io::DataType::i8},    {"int8", io::DataType::i8},     {"uchar", io::DataType::u8},
      {"uint8", io::DataType::u8},   {"short", io::DataType::i16},   {"int16", io::DataType::i16},
      {"ushort", io::DataType::u16}, {"uint16", io::DataType::u16},  {"int", io::DataType::i32},
      {"int32", io::DataType::i32},  {"uint", io::DataType::u32},    {"uint32", io::DataType::u32},
      {"float", io::DataType::f32},  {"float32", io::DataType::f32}, {"double", io::DataType::f64},
      {"float64", io::DataType::f64}};
  for (const auto& [n, d] : names)
    if (t == n) {
      out = d;
      return true;
    }
  return false;
}

TargetSurface read_ply(const std::string& path, std::string_view data) {
  Scanner sc(data, path);
  Builder b;
  if (sc.token("ply") != "ply") sc.fail("not a PLY file (no 'ply' magic)");
  sc.rest_of_line();
  std::string format;
  std::vector<PlyElement> elements;
  while (true) {
    const std::string_view key = sc.token("end_header");
    if (key == "end_header") {
      sc.skip_line();
      break;
    }
    if (key == "format") {
      format = std::string(sc.token("a format"));
      sc.rest_of_line();
    } else if (key == "element") {
      PlyElement e;
      e.name = std::string(sc.token("an element name"));
      e.count = bounded_count(sc, 1, "element count");
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) sc.fail("property before any element");
      PlyProperty p;
      std::string_view t = sc.token("a property type");
      if (t == "list") {
        p.list = true;
        if (!ply_type(sc.token("a list count type"), p.count_type)) sc.fail("unknown PLY list count type");
        t = sc.token("a property type");
      }
      if (!ply_type(t, p.type)) sc.fail("unknown PLY property type '" + std::string(t.substr(0, 40)) + "'");
      p.name = std::string(sc.token("a property name"));
      elements.back().props.push_back(p);
    } else {
      sc.rest_of_line();  // comment, obj_info
    }
  }
  const bool ascii = format == "ascii";
  const bool big = format == "binary_big_endian";
  if (!ascii && !big && format != "binary_little_endian")
    sc.fail("unknown PLY format '" + format + "'");
  auto value = [&](io::DataType t) -> double {
    if (ascii) return sc.real("a property value");
    double v;
    io::decode(sc.bytes(static_cast<std::size_t>(io::type_size(t)), "a property value"), 1, t, big, &v);
    return v;
  };
  std::vector<std::int64_t> f;
  for (const PlyElement& e : elements) {
    const bool vertex = e.name == "vertex", face = e.name == "face";
    if (vertex) b.s.points.reserve(static_cast<std::size_t>(e.count));
    for (std::int64_t i = 0; i < e.count; ++i) {
      Vec3 p = Vec3::Zero();
      for (const PlyProperty& pr : e.props) {
        if (pr.list) {
          const double n = value(pr.count_type);
          const std::size_t left = data.size() - std::min(sc.pos(), data.size());
          if (!(n >= 0) || n > static_cast<double>(left))
            sc.fail("list of " + std::to_string(n) + " items is more than the bytes left");
          const bool indices = face && (pr.name == "vertex_indices" || pr.name == "vertex_index");
          if (indices) f.clear();
          for (std::int64_t k = 0; k < static_cast<std::int64_t>(n); ++k) {
            const double v = value(pr.type);
            if (indices) f.push_back(static_cast<std::int64_t>(v));
          }
          if (indices) b.face(f, sc);
        } else {
          const double v = value(pr.type);
          if (vertex && pr.name == "x") p[0] = v;
          if (vertex && pr.name == "y") p[1] = v;
          if (vertex && pr.name == "z") p[2] = v;
        }
      }
      if (vertex) {
        if (!p.allFinite()) sc.fail("vertex " + std::to_string(i) + " has a non-finite coordinate");
        b.s.points.push_back(p);
      }
    }
  }
  return b.finish(sc);
}

// Legacy VTK: POINTS and POLYGONS (POLYDATA) or CELLS + CELL_TYPES (UNSTRUCTURED_GRID).
TargetSurface read_vtk(const std::string& path, std::string_view data) {
  Scanner sc(data, path);
  Builder b;
  if (sc.token("# vtk DataFile") != "#" ) sc.fail("not a legacy VTK file (no '# vtk DataFile' line)");
  sc.rest_of_line();
  sc.rest_of_line();  // title
  const std::string enc = io::lower(sc.token("ASCII or BINARY"));
  const bool binary = enc == "binary";
  if (!binary && enc != "ascii") sc.fail("expected ASCII or BINARY, got '" + enc + "'");
  // n values of type t (text or big-endian binary).
  auto values = [&](std::int64_t n, io::DataType t, std::vector<std::int64_t>* ints, std::vector<double>* reals) {
    if (binary) {
      // Binary values start on the line after their header.
      if (!(sc.pos() > 0 && sc.data()[sc.pos() - 1] == '\n')) sc.skip_line();
      const unsigned char* p = sc.bytes(static_cast<std::size_t>(n) * io::type_size(t), "binary values");
      if (ints) {
        ints->resize(static_cast<std::size_t>(n));
        io::decode(p, static_cast<std::size_t>(n), t, true, ints->data());
      } else {
        reals->resize(static_cast<std::size_t>(n));
        io::decode(p, static_cast<std::size_t>(n), t, true, reals->data());
      }
      return;
    }
    for (std::int64_t i = 0; i < n; ++i)
      if (ints) ints->push_back(sc.integer("an integer"));
      else reals->push_back(sc.real("a number"));
  };
  // Cells as (offsets, connectivity) whichever layout the file uses.
  auto cells = [&](std::int64_t n, std::int64_t size, bool layout51, std::vector<std::int64_t>& off,
                   std::vector<std::int64_t>& conn) {
    off.clear();
    conn.clear();
    if (layout51) {
      sc.token();
      io::DataType t;
      if (!io::vtk_legacy_type(sc.token("a data type"), t)) sc.fail("unknown OFFSETS data type");
      values(n + 1, t, &off, nullptr);
      for (std::int64_t c = 0; c < n; ++c)
        if (off[c] < 0 || off[c] > off[c + 1] || off[c + 1] > size)
          sc.fail("cell " + std::to_string(c) + " has bad offsets");
      if (sc.token("CONNECTIVITY") != "CONNECTIVITY") sc.fail("expected CONNECTIVITY");
      if (!io::vtk_legacy_type(sc.token("a data type"), t)) sc.fail("unknown CONNECTIVITY data type");
      values(size, t, &conn, nullptr);
      return;
    }
    std::vector<std::int64_t> flat;
    values(size, io::DataType::i32, &flat, nullptr);
    off.push_back(0);
    std::size_t p = 0;
    for (std::int64_t c = 0; c < n; ++c) {
      if (p >= flat.size() || flat[p] < 0 || static_cast<std::size_t>(flat[p]) > flat.size() - p - 1)
        sc.fail("cell " + std::to_string(c) + " runs past the cell list");
      conn.insert(conn.end(), flat.begin() + p + 1, flat.begin() + p + 1 + flat[p]);
      p += 1 + static_cast<std::size_t>(flat[p]);
      off.push_back(static_cast<std::int64_t>(conn.size()));
    }
  };
  std::vector<std::int64_t> off, conn, types;
  bool grid = false;
  std::vector<double> xyz;
  std::vector<std::int64_t> f;
  while (!sc.at_end()) {
    const std::string key = io::lower(sc.token());
    if (key == "dataset") {
      grid = io::lower(sc.token("a dataset type")) == "unstructured_grid";
    } else if (key == "points") {
      const std::int64_t n = bounded_count(sc, binary ? 12 : 6, "point count");
      io::DataType t;
      if (!io::vtk_legacy_type(sc.token("a data type"), t)) sc.fail("unknown POINTS data type");
      values(3 * n, t, nullptr, &xyz);
      b.s.points.resize(static_cast<std::size_t>(n));
      for (std::int64_t i = 0; i < n; ++i) {
        b.s.points[i] = Vec3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
        if (!b.s.points[i].allFinite()) sc.fail("point " + std::to_string(i) + " has a non-finite coordinate");
      }
    } else if (key == "polygons" || key == "cells") {
      std::int64_t n = bounded_count(sc, 2, "cell count");
      const std::int64_t size = bounded_count(sc, 2, "cell list size");
      if (binary) sc.skip_line();
      const bool layout51 = binary ? sc.data().substr(sc.pos(), 7) == "OFFSETS" : sc.peek() == "OFFSETS";
      if (layout51) --n;  // 5.1: the count is of offsets, the size of the connectivity
      if (n < 0) sc.fail("negative cell count");
      cells(n, size, layout51, off, conn);
      if (key == "polygons") {
        for (std::int64_t c = 0; c < n; ++c) {
          f.assign(conn.begin() + off[c], conn.begin() + off[c + 1]);
          b.face(f, sc);
        }
      }
    } else if (key == "cell_types") {
      const std::int64_t n = bounded_count(sc, binary ? 4 : 2, "cell type count");
      types.clear();
      values(n, io::DataType::i32, &types, nullptr);
      if (!grid || off.size() != static_cast<std::size_t>(n) + 1) sc.fail("CELL_TYPES does not match CELLS");
      for (std::int64_t c = 0; c < n; ++c)
        if (types[c] == 5 || types[c] == 9) {
          if (off[c] < 0 || off[c] > off[c + 1] || off[c + 1] > static_cast<std::int64_t>(conn.size()))
            sc.fail("cell " + std::to_string(c) + " has bad offsets");
          f.assign(conn.begin() + off[c], conn.begin() + off[c + 1]);
          b.face(f, sc);
        }
    } else if (key == "point_data" || key == "cell_data" || key == "field_data") {
      break;  // attributes are not needed
    }
  }
  return b.finish(sc);
}

}  // namespace

bool is_triangle_surface_extension(const std::string& path) {
  const std::string e = io::extension_of(path);
  return e == ".obj" || e == ".off" || e == ".stl" || e == ".ply" || e == ".vtk";
}

TargetSurface read_triangle_surface(const std::string& path) {
  const std::string e = io::extension_of(path);
  if (!is_triangle_surface_extension(path))
    throw IoError(path + ": unsupported surface extension (use .obj, .stl, .ply, .off or .vtk)");
  const io::FileBytes file(path);
  const std::string_view data = file.view();
  if (e == ".obj") return read_obj(path, data);
  if (e == ".off") return read_off(path, data);
  if (e == ".stl") return read_stl(path, data);
  if (e == ".ply") return read_ply(path, data);
  return read_vtk(path, data);
}

std::vector<char> read_vertex_ids(const std::string& path, std::size_t num_vertices) {
  const io::FileBytes file(path);
  const std::string_view data = file.view();
  Scanner sc(data, path);
  std::vector<char> flags(num_vertices, 0);
  while (!sc.at_end()) {
    if (sc.peek().substr(0, 1) == "#") {
      sc.rest_of_line();
      continue;
    }
    const std::int64_t v = sc.integer("a vertex id");
    if (v < 0 || static_cast<std::uint64_t>(v) >= num_vertices)
      sc.fail("vertex id " + std::to_string(v) + " out of range (the mesh has " +
              std::to_string(num_vertices) + " vertices)");
    flags[static_cast<std::size_t>(v)] = 1;
    sc.rest_of_line();
  }
  return flags;
}

}  // namespace hexflow

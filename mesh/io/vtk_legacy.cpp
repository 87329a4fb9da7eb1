// VTK legacy .vtk reader and writer: ASCII and binary (big-endian), UNSTRUCTURED_GRID and
// POLYDATA, classic CELLS layout (2.0-4.2) and the 5.1 OFFSETS/CONNECTIVITY layout.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "mesh/huge_pages_detail.h"
#include "mesh/io/atomic_file.h"
#include "mesh/io/io_detail.h"

namespace hexflow::io {

namespace {

// Where a block of values starts, to name the line (ASCII) or byte (binary) of a bad value.
struct Block {
  std::size_t pos = 0;
  long line = 0;
  bool binary = false;
  int size = 0;
};

struct Reader {
  Scanner s;
  bool binary = false;
  double version = 0;

  Reader(std::string_view data, const std::string& path) : s(data, path) {}

  [[noreturn]] void fail_value(const Block& b, std::size_t k, const std::string& msg) {
    if (b.binary) s.fail_byte(b.pos + k * static_cast<std::size_t>(b.size), msg);
    s.seek(b.pos, b.line);
    for (std::size_t i = 0; i <= k && !s.at_end(); ++i) s.token();
    s.fail(msg);
  }

  DataType type_token(const char* what) {
    std::string_view t = s.token(what);
    DataType dt;
    if (!vtk_legacy_type(t, dt)) s.fail("unknown data type '" + std::string(t) + "' for " + what);
    return dt;
  }

  // Before binary values: the header line ends with one newline, then the data starts.
  Block begin_block(DataType t) {
    Block b;
    b.binary = binary;
    b.size = type_size(t);
    if (binary) s.skip_line();
    b.pos = s.pos();
    if (!binary) b.line = s.current_line();  // binary values are named by their byte
    return b;
  }

  // Binary: the n values of type t as the file's bytes (big-endian), not decoded.
  const unsigned char* raw_values(DataType t, std::size_t n, const char* what, Block& b) {
    b = begin_block(t);
    check_fits(t, n, what);
    return s.bytes(n * static_cast<std::size_t>(b.size), what);
  }

  // n values of type t into out[0..n), as double, int64 or int32 (an integer out of int32's
  // range is an error: point indices, counts and cell types are all below 2^31).
  // Before anything is sized by n: n values must fit into the bytes left.
  void check_fits(DataType t, std::size_t n, const char* what) const {
    if (binary) s.check_bytes(static_cast<std::int64_t>(n), static_cast<std::uint64_t>(type_size(t)), what);
    else s.check_tokens(static_cast<std::int64_t>(n), 1, what);
  }

  // `storage()` gives room for the n values; it is called once they are known to fit.
  template <class T, class Storage>
  Block values_into(DataType t, std::size_t n, const char* what, Storage&& storage) {
    Block b = begin_block(t);
    check_fits(t, n, what);
    T* out = storage();
    if (binary) {
      const unsigned char* p = s.bytes(n * static_cast<std::size_t>(b.size), what);
      if constexpr (std::is_same_v<T, double>) {
        decode(p, n, t, true, out);
      } else if constexpr (std::is_same_v<T, std::int64_t>) {
        const std::size_t bad = decode(p, n, t, true, out);
        if (bad < n) fail_value(b, bad, std::string(what) + ": value is not an integer");
      } else {
        constexpr std::size_t kChunk = 4096;
        std::int64_t buf[kChunk];
        for (std::size_t i0 = 0; i0 < n; i0 += kChunk) {
          const std::size_t m = std::min(kChunk, n - i0);
          const std::size_t bad = decode(p + i0 * static_cast<std::size_t>(b.size), m, t, true, buf);
          if (bad < m) fail_value(b, i0 + bad, std::string(what) + ": value is not an integer");
          for (std::size_t i = 0; i < m; ++i) out[i0 + i] = narrow(b, i0 + i, buf[i], what);
        }
      }
    } else {
      const bool is_real = t == DataType::f32 || t == DataType::f64;
      for (std::size_t i = 0; i < n; ++i) {
        if constexpr (std::is_same_v<T, double>) {
          out[i] = s.real(what);
        } else {
          std::int64_t v = 0;
          if (is_real) {
            const double d = s.real(what);
            if (!double_to_index(d, INT64_MIN, INT64_MAX, v))
              s.fail(std::string(what) + ": value " + number_text(d) + " is not an integer");
          } else {
            v = s.integer(what);
          }
          if constexpr (std::is_same_v<T, std::int64_t>) out[i] = v;
          else out[i] = narrow(b, i, v, what);
        }
      }
    }
    return b;
  }

  template <class T>
  Block values(DataType t, std::size_t n, const char* what, std::vector<T>& out) {
    return values_into<T>(t, n, what, [&] {
      resize_huge(out, n);
      return out.data();
    });
  }

  std::int32_t narrow(const Block& b, std::size_t k, std::int64_t v, const char* what) {
    if (v < INT32_MIN || v > INT32_MAX)
      fail_value(b, k, std::string(what) + ": value " + std::to_string(v) + " is out of range (beyond 2^31)");
    return static_cast<std::int32_t>(v);
  }
};

inline std::int32_t load_be32(const unsigned char* p) {
  return static_cast<std::int32_t>((std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) |
                                   (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]});
}

// A list of cells (CELLS or a POLYDATA section) as offsets into one connectivity array, or, for
// a binary classic list whose cells all have the same number of points, the file's own bytes
// (nothing copied: a 1M-hex file's 36 MB list is decoded once, straight into the hexes).
struct CellList {
  std::vector<std::int64_t> offsets{0};
  std::vector<std::int32_t> conn;  // point indices, checked against the point count
  Block conn_block;
  bool classic = true;  // conn_block holds counts too (classic layout)
  int implicit_type = 0;  // POLYDATA: 1 vertex, 3 line, 7 polygon, 6 strip
  // The uniform binary form: `cells` cells of `uniform` points each, as big-endian int32
  // [n, v1..vn, n, ...] at `be`; offsets and conn stay empty.
  const unsigned char* be = nullptr;
  std::size_t cells = 0;
  std::int64_t uniform = 0;

  std::size_t size() const { return be ? cells : offsets.size() - 1; }
  std::int64_t count(std::size_t c) const { return be ? uniform : offsets[c + 1] - offsets[c]; }
  // The point indices of cell c (for the uniform form decoded into `scratch`).
  const std::int32_t* points(std::size_t c, std::vector<std::int32_t>& scratch) const {
    if (!be) return conn.data() + offsets[c];
    const unsigned char* p = be + 4 * (c * static_cast<std::size_t>(uniform + 1) + 1);
    scratch.resize(static_cast<std::size_t>(uniform));
    for (std::int64_t k = 0; k < uniform; ++k) scratch[static_cast<std::size_t>(k)] = load_be32(p + 4 * k);
    return scratch.data();
  }
};

// The uniform binary form of a classic list of `a` cells in `size` values at `be`: true when every
// count is the first one and the counts tile the list exactly. Point indices are checked here;
// anything else wrong is left to the general path, which names it.
bool read_uniform_cells(Reader& r, CellList& cl, const unsigned char* be, std::size_t size, std::int64_t a,
                        std::int64_t npoints, const char* what) {
  if (a <= 0 || size == 0) return false;
  const std::int64_t n = load_be32(be);
  if (n < 0 || static_cast<std::uint64_t>(n + 1) * static_cast<std::uint64_t>(a) != size) return false;
  const std::size_t stride = static_cast<std::size_t>(n + 1);
  for (std::size_t c = 0; c < static_cast<std::size_t>(a); ++c)
    if (load_be32(be + 4 * c * stride) != n) return false;
  // Point indices in parallel; the message names the first bad one, whatever the thread count.
  const auto values = static_cast<std::ptrdiff_t>(size);
  std::ptrdiff_t first_bad = values;
#pragma omp parallel for schedule(static) reduction(min : first_bad) if (values > (1 << 20))
  for (std::ptrdiff_t i = 0; i < values; ++i) {
    if (static_cast<std::size_t>(i) % stride == 0) continue;  // a count
    const std::int32_t v = load_be32(be + 4 * static_cast<std::size_t>(i));
    if ((v < 0 || v >= npoints) && i < first_bad) first_bad = i;
  }
  if (first_bad < values) {
    const auto i = static_cast<std::size_t>(first_bad);
    r.fail_value(cl.conn_block, i,
                 std::string(what) + ": cell " + std::to_string(i / stride) + ": point index " +
                     std::to_string(load_be32(be + 4 * i)) + " out of range (" + std::to_string(npoints) +
                     " points)");
  }
  cl.be = be;
  cl.cells = static_cast<std::size_t>(a);
  cl.uniform = n;
  cl.offsets.clear();
  return true;
}

const char* cell_type_name(std::int64_t t) {
  return t < 0 || t > 255 ? nullptr : vtk_cell_type_name(static_cast<int>(t));
}

void read_cells(Reader& r, CellList& cl, std::int64_t npoints, const char* what) {
  Scanner& s = r.s;
  const std::int64_t a = s.integer_in(0, INT32_MAX, "cell count");
  const std::int64_t b = s.integer_in(0, (std::int64_t{1} << 40), "cell list size");
  bool layout51 = r.version >= 5.0;
  if (!r.binary) layout51 = s.peek() == "OFFSETS";
  if (layout51) {
    cl.classic = false;
    std::string_view k = s.token("OFFSETS");
    if (k != "OFFSETS") s.fail(std::string("expected OFFSETS after ") + what + ", got '" + std::string(k) + "'");
    DataType t = r.type_token("OFFSETS");
    Block ob = r.values(t, static_cast<std::size_t>(a), "OFFSETS", cl.offsets);
    k = s.token("CONNECTIVITY");
    if (k != "CONNECTIVITY")
      s.fail(std::string("expected CONNECTIVITY after OFFSETS, got '") + std::string(k) + "'");
    t = r.type_token("CONNECTIVITY");
    cl.conn_block = r.values(t, static_cast<std::size_t>(b), "CONNECTIVITY", cl.conn);
    if (a == 0) cl.offsets.assign(1, 0);
    if (cl.offsets.front() != 0) r.fail_value(ob, 0, "OFFSETS must start at 0");
    for (std::size_t i = 1; i < cl.offsets.size(); ++i)
      if (cl.offsets[i] < cl.offsets[i - 1] || cl.offsets[i] > b)
        r.fail_value(ob, i, "OFFSETS value " + std::to_string(cl.offsets[i]) +
                                " decreases or runs past the connectivity size " + std::to_string(b));
    if (cl.offsets.back() != b)
      r.fail_value(ob, cl.offsets.size() - 1,
                   "last OFFSETS value " + std::to_string(cl.offsets.back()) +
                       " differs from the connectivity size " + std::to_string(b));
    for (std::size_t i = 0; i < cl.conn.size(); ++i)
      if (cl.conn[i] < 0 || cl.conn[i] >= npoints)
        r.fail_value(cl.conn_block, i, std::string(what) + ": point index " + std::to_string(cl.conn[i]) +
                                           " out of range (" + std::to_string(npoints) + " points)");
  } else {
    // The list [n, v1..vn, n, ...] is read into conn and compacted in place: the counts move
    // to offsets, and the write position never passes the read position.
    std::vector<std::int32_t>& raw = cl.conn;
    if (r.binary) {
      const unsigned char* be = r.raw_values(DataType::i32, static_cast<std::size_t>(b), what, cl.conn_block);
      if (read_uniform_cells(r, cl, be, static_cast<std::size_t>(b), a, npoints, what)) return;
      resize_huge(raw, static_cast<std::size_t>(b));
      for (std::size_t i = 0; i < raw.size(); ++i) raw[i] = load_be32(be + 4 * i);
    } else {
      cl.conn_block = r.values(DataType::i32, static_cast<std::size_t>(b), what, raw);
    }
    cl.offsets.assign(1, 0);
    // Every cell takes at least one value (its count): `a` is bounded by the list read.
    reserve_huge(cl.offsets, std::min(static_cast<std::size_t>(a), raw.size()) + 1);
    const std::size_t size = raw.size();
    std::size_t p = 0, w = 0;
    for (std::int64_t c = 0; c < a; ++c) {
      if (p >= size)
        r.fail_value(cl.conn_block, size == 0 ? 0 : size - 1,
                     std::string(what) + ": the list ends after " + std::to_string(c) + " of " +
                         std::to_string(a) + " cells (wrong size " + std::to_string(b) + "?)");
      const std::int64_t n = raw[p];
      if (n < 0 || p + 1 + static_cast<std::size_t>(n) > size)
        r.fail_value(cl.conn_block, p, std::string(what) + ": cell " + std::to_string(c) + " with " +
                                           std::to_string(n) + " points runs past the declared size " +
                                           std::to_string(b));
      for (std::int64_t k = 0; k < n; ++k) {
        const std::int32_t v = raw[p + 1 + static_cast<std::size_t>(k)];
        if (v < 0 || v >= npoints)
          r.fail_value(cl.conn_block, p + 1 + static_cast<std::size_t>(k),
                       std::string(what) + ": cell " + std::to_string(c) + ": point index " +
                           std::to_string(v) + " out of range (" + std::to_string(npoints) + " points)");
        raw[w++] = v;
      }
      p += 1 + static_cast<std::size_t>(n);
      cl.offsets.push_back(static_cast<std::int64_t>(w));
    }
    if (p != size)
      r.fail_value(cl.conn_block, p, std::string(what) + ": " + std::to_string(a) + " cells use " +
                                         std::to_string(p) + " values, not the declared " +
                                         std::to_string(b));
    raw.resize(w);
  }
}

// Reads one attribute block (SCALARS, FIELD, VECTORS...) for `n` items into `fields`.
bool read_attribute(Reader& r, std::string_view key, std::size_t n, Fields* fields,
                    std::vector<std::string>& warnings, const char* where) {
  Scanner& s = r.s;
  std::vector<double> skip;
  if (key == "SCALARS") {
    std::string name(s.token("a SCALARS name"));
    DataType t = r.type_token("SCALARS");
    // Optional component count on the same line.
    long ncomp = 1;
    {
      // Peek without crossing the line end (binary data may follow the newline).
      std::size_t p = s.pos();
      auto d = s.data();
      while (p < d.size() && (d[p] == ' ' || d[p] == '\t' || d[p] == '\r')) ++p;
      if (p < d.size() && d[p] != '\n') {
        std::int64_t c = s.integer_in(1, 4, "SCALARS component count");
        ncomp = static_cast<long>(c);
      }
    }
    // LOOKUP_TABLE line (required by the format; accepted missing in ASCII).
    if (r.binary) {
      s.skip_line();
      auto d = s.data().substr(s.pos());
      if (d.substr(0, 12) == "LOOKUP_TABLE") {
        s.token();
        s.token("a lookup table name");
      } else {
        // Data starts right here: step back so that begin_block's skip_line is a no-op.
        s.seek(s.pos() - 1, s.current_line() - 1);
      }
    } else if (s.peek() == "LOOKUP_TABLE") {
      s.token();
      s.token("a lookup table name");
    }
    std::vector<double> v;
    r.values(t, n * static_cast<std::size_t>(ncomp), "SCALARS values", v);
    if (fields) {
      if (ncomp == 1) (*fields)[name] = std::move(v);
      else warnings.push_back(s.file() + ": " + where + " SCALARS '" + name + "' has " +
                              std::to_string(ncomp) + " components; skipped (scalar fields only)");
    }
    return true;
  }
  if (key == "FIELD") {
    s.token("a FIELD name");
    const std::int64_t narrays = s.integer_in(0, 1 << 20, "FIELD array count");
    for (std::int64_t i = 0; i < narrays; ++i) {
      std::string name(s.token("a FIELD array name"));
      if (name == "NULL_ARRAY") continue;
      const std::int64_t ncomp = s.integer_in(1, 1 << 20, "FIELD array components");
      const std::int64_t ntup = s.integer_in(0, std::int64_t{1} << 40, "FIELD array tuples");
      DataType t = r.type_token("FIELD array");
      std::vector<double> v;
      r.values(t, static_cast<std::size_t>(ncomp * ntup), "FIELD array values", v);
      if (!fields) continue;
      if (static_cast<std::size_t>(ntup) != n)
        s.fail(std::string(where) + " FIELD array '" + name + "' has " + std::to_string(ntup) +
               " tuples for " + std::to_string(n) + " items");
      if (ncomp == 1) (*fields)[name] = std::move(v);
      else warnings.push_back(s.file() + ": " + where + " array '" + name + "' has " +
                              std::to_string(ncomp) + " components; skipped (scalar fields only)");
      // VTK 9 may follow an array with a METADATA block.
      if (s.peek() == "METADATA") {
        s.token();
        s.skip_line();
        while (s.pos() < s.data().size()) {
          std::string_view line = s.rest_of_line();
          if (line.empty()) break;
        }
      }
    }
    return true;
  }
  int comps = 0;
  if (key == "VECTORS" || key == "NORMALS") comps = 3;
  else if (key == "TENSORS") comps = 9;
  if (comps) {
    std::string name(s.token("a name"));
    DataType t = r.type_token(std::string(key).c_str());
    r.values(t, n * static_cast<std::size_t>(comps), "values", skip);
    if (fields)
      warnings.push_back(s.file() + ": " + where + " " + std::string(key) + " '" + name +
                         "' skipped (scalar fields only)");
    return true;
  }
  if (key == "TEXTURE_COORDINATES") {
    s.token("a name");
    const std::int64_t dim = s.integer_in(1, 3, "texture dimension");
    DataType t = r.type_token("TEXTURE_COORDINATES");
    r.values(t, n * static_cast<std::size_t>(dim), "values", skip);
    return true;
  }
  if (key == "COLOR_SCALARS") {
    s.token("a name");
    const std::int64_t nv = s.integer_in(1, 4, "color components");
    r.values(r.binary ? DataType::u8 : DataType::f32, n * static_cast<std::size_t>(nv), "values", skip);
    return true;
  }
  if (key == "LOOKUP_TABLE") {
    s.token("a name");
    const std::int64_t size = s.integer_in(0, 1 << 24, "lookup table size");
    r.values(r.binary ? DataType::u8 : DataType::f32, static_cast<std::size_t>(size) * 4, "values", skip);
    return true;
  }
  if (key == "METADATA") {
    s.skip_line();
    while (s.pos() < s.data().size()) {
      std::string_view line = s.rest_of_line();
      if (line.empty()) break;
    }
    return true;
  }
  return false;
}

}  // namespace

RawMesh read_vtk_legacy(const std::string& path, std::string_view data) {
  Reader r(data, path);
  Scanner& s = r.s;
  RawMesh m;
  {
    std::string_view magic = s.rest_of_line();
    const std::string lm = lower(magic);
    const std::size_t at = lm.find("vtk datafile version");
    if (magic.empty() || magic[0] != '#' || at == std::string::npos)
      s.fail("not a VTK legacy file (wrong magic: the first line must be '# vtk DataFile Version x.y', got '" +
             std::string(magic.substr(0, 60)) + "')");
    double v = 0;
    std::string vs(lm.substr(at + 20));
    while (!vs.empty() && vs.front() == ' ') vs.erase(vs.begin());
    while (!vs.empty() && (vs.back() == ' ' || vs.back() == '\r')) vs.pop_back();
    if (!parse_double(vs, v)) s.fail("unreadable VTK version '" + vs + "'");
    r.version = v;
  }
  if (s.at_end()) s.fail("truncated file: no title line");
  s.rest_of_line();  // title
  if (s.at_end()) s.fail("truncated file: no ASCII/BINARY line");
  {
    const std::string f = lower(s.token("ASCII or BINARY"));
    if (f == "binary") r.binary = true;
    else if (f != "ascii") s.fail("expected ASCII or BINARY, got '" + f + "'");
  }
  std::string_view key = s.token("DATASET");
  if (key != "DATASET") s.fail("expected DATASET, got '" + std::string(key) + "'");
  const std::string dataset(s.token("a dataset type"));
  const bool polydata = dataset == "POLYDATA";
  if (!polydata && dataset != "UNSTRUCTURED_GRID")
    s.fail("unsupported dataset '" + dataset + "' (only UNSTRUCTURED_GRID and POLYDATA hold hexes or quads)");

  std::int64_t npoints = -1;
  CellList cells;
  std::vector<CellList> poly;  // POLYDATA sections in file order
  std::vector<std::int32_t> types;
  Block types_block;
  bool have_cells = false, have_types = false;
  Fields* target = nullptr;
  const char* where = "";
  std::size_t nitems = 0;
  Fields point_fields, cell_fields;
  std::size_t declared_cell_data = 0;
  bool cell_data_seen = false;

  while (!s.at_end()) {
    key = s.token();
    if (key == "POINTS") {
      // One POINTS section: the cells and the point data are checked against its count.
      if (npoints >= 0) s.fail("a second POINTS section (the file has one point set)");
      npoints = s.integer_in(0, INT32_MAX, "point count");
      DataType t = r.type_token("POINTS");
      static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 is three packed doubles");
      const std::size_t nv = static_cast<std::size_t>(npoints);
      double* xyz = nullptr;
      Block b = r.values_into<double>(t, 3 * nv, "point coordinates", [&] {
        resize_huge(m.points, nv);
        xyz = m.points.empty() ? nullptr : m.points.front().data();
        return xyz;
      });
      const auto nx = static_cast<std::ptrdiff_t>(3 * nv);
      std::ptrdiff_t first_bad = nx;
#pragma omp parallel for schedule(static) reduction(min : first_bad) if (nx > (1 << 20))
      for (std::ptrdiff_t i = 0; i < nx; ++i)
        if (!std::isfinite(xyz[i]) && i < first_bad) first_bad = i;
      if (first_bad < nx) {
        const auto i = static_cast<std::size_t>(first_bad);
        r.fail_value(b, i, "point " + std::to_string(i / 3) + " has a non-finite coordinate");
      }
    } else if (key == "CELLS" && !polydata) {
      if (npoints < 0) s.fail("CELLS before POINTS");
      read_cells(r, cells, npoints, "CELLS");
      have_cells = true;
    } else if (polydata && (key == "POLYGONS" || key == "VERTICES" || key == "LINES" ||
                            key == "TRIANGLE_STRIPS")) {
      if (npoints < 0) s.fail(std::string(key) + " before POINTS");
      CellList cl;
      cl.implicit_type = key == "POLYGONS" ? 7 : key == "VERTICES" ? 1 : key == "LINES" ? 3 : 6;
      read_cells(r, cl, npoints, std::string(key).c_str());
      poly.push_back(std::move(cl));
      have_cells = true;
    } else if (key == "CELL_TYPES" && !polydata) {
      const std::int64_t n = s.integer_in(0, INT32_MAX, "cell type count");
      types_block = r.values(DataType::i32, static_cast<std::size_t>(n), "CELL_TYPES", types);
      have_types = true;
    } else if (key == "POINT_DATA") {
      if (npoints < 0) s.fail("POINT_DATA before POINTS");
      const std::int64_t n = s.integer("point data count");
      if (n != npoints)
        s.fail("POINT_DATA " + std::to_string(n) + " differs from the " + std::to_string(npoints) + " points");
      target = &point_fields;
      where = "POINT_DATA";
      nitems = static_cast<std::size_t>(n);
    } else if (key == "CELL_DATA") {
      const std::int64_t n = s.integer_in(0, INT32_MAX, "cell data count");
      if (cell_data_seen && static_cast<std::size_t>(n) != declared_cell_data)
        s.fail("CELL_DATA " + std::to_string(n) + " differs from the earlier CELL_DATA " +
               std::to_string(declared_cell_data));
      target = &cell_fields;
      where = "CELL_DATA";
      nitems = static_cast<std::size_t>(n);
      declared_cell_data = nitems;
      cell_data_seen = true;
    } else if (key == "FIELD" && target == nullptr) {
      // Dataset-level field data (TIME, CYCLE...): read and ignore.
      read_attribute(r, key, 0, nullptr, m.warnings, "dataset");
    } else if (key == "METADATA") {
      read_attribute(r, key, 0, nullptr, m.warnings, where);
    } else if (target && read_attribute(r, key, nitems, target, m.warnings, where)) {
    } else {
      s.fail("unknown keyword '" + std::string(key.substr(0, 40)) + "'");
    }
  }
  if (npoints < 0) s.fail("truncated file: no POINTS section");
  if (!have_cells) s.fail("truncated file: no " + std::string(polydata ? "POLYGONS" : "CELLS") + " section");

  if (!polydata) {
    const std::size_t nc = cells.size();
    std::vector<std::int32_t> scratch;
    if (!have_types) s.fail("truncated file: no CELL_TYPES section");
    if (types.size() != nc)
      s.fail("CELL_TYPES has " + std::to_string(types.size()) + " entries for " + std::to_string(nc) + " cells");
    const auto is_hex = [](std::int32_t t) { return t == 12 || t == 11; };
    const auto hexes = static_cast<std::size_t>(std::count_if(types.begin(), types.end(), is_hex));
    const bool all_hexes = cells.be && cells.uniform == 8 && nc > 0 &&
                           static_cast<std::size_t>(std::count(types.begin(), types.end(), 12)) == nc;
    if (all_hexes) {
      // All VTK_HEXAHEDRON in the uniform binary form: decoded straight into the hexes, in parallel.
      resize_huge(m.hexes, nc);
      m.cell_kind.assign(nc, 0);
      const auto n = static_cast<std::ptrdiff_t>(nc);
#pragma omp parallel for schedule(static) if (n > (1 << 16))
      for (std::ptrdiff_t c = 0; c < n; ++c) {
        const unsigned char* p = cells.be + 4 * (9 * static_cast<std::size_t>(c) + 1);
        Hex& h = m.hexes[static_cast<std::size_t>(c)];
        for (int k = 0; k < 8; ++k) h[static_cast<std::size_t>(k)] = load_be32(p + 4 * k);
      }
    }
    else {
      reserve_huge(m.hexes, hexes);
      m.cell_kind.reserve(nc);
    }
    for (std::size_t c = all_hexes ? nc : 0; c < nc; ++c) {
      const std::int64_t t = types[c];
      const std::int64_t n = cells.count(c);
      const std::int32_t* v = cells.points(c, scratch);
      auto need = [&](int k) {
        if (n != k)
          r.fail_value(types_block, c, "cell " + std::to_string(c) + " of type " + std::to_string(t) +
                                           " has " + std::to_string(n) + " points, not " + std::to_string(k));
      };
      if (t == 12) {
        need(8);
        m.add_hex({int(v[0]), int(v[1]), int(v[2]), int(v[3]), int(v[4]), int(v[5]), int(v[6]), int(v[7])});
      } else if (t == 11) {  // voxel: x fastest, then y, then z
        need(8);
        m.add_hex({int(v[0]), int(v[1]), int(v[3]), int(v[2]), int(v[4]), int(v[5]), int(v[7]), int(v[6])});
      } else if (t == 9 || (t == 7 && n == 4)) {
        need(4);
        m.add_quad({int(v[0]), int(v[1]), int(v[2]), int(v[3])});
      } else if (t == 8) {  // pixel
        need(4);
        m.add_quad({int(v[0]), int(v[1]), int(v[3]), int(v[2])});
      } else if (const char* name = cell_type_name(t)) {
        if (t == 42) m.add_other(name);  // polyhedron: a face stream, not kept
        else m.add_other(name, static_cast<int>(t), v, static_cast<std::size_t>(n));
      } else {
        r.fail_value(types_block, c, "cell " + std::to_string(c) + ": unknown cell type " + std::to_string(t));
      }
    }
  } else {
    // Cell order of POLYDATA: vertices, lines, polygons, strips.
    static const int order[] = {1, 3, 7, 6};
    for (int t : order)
      for (const CellList& cl : poly) {
        if (cl.implicit_type != t) continue;
        std::vector<std::int32_t> scratch;
        for (std::size_t c = 0; c < cl.size(); ++c) {
          const std::int64_t n = cl.count(c);
          const std::int32_t* v = cl.points(c, scratch);
          if (t == 7 && n == 4) m.add_quad({int(v[0]), int(v[1]), int(v[2]), int(v[3])});
          else if (t == 7) m.add_other(n == 3 ? "triangle" : "polygon");
          else m.add_other(cell_type_name(t));
        }
      }
  }
  if (cell_data_seen && declared_cell_data != m.num_cells())
    throw ParseError(path, -1, "CELL_DATA " + std::to_string(declared_cell_data) + " differs from the " +
                                   std::to_string(m.num_cells()) + " cells");
  m.point_fields = std::move(point_fields);
  m.cell_fields = std::move(cell_fields);
  return m;
}

namespace {

void put_be(std::string& out, const void* p, std::size_t size) {
  const unsigned char* b = static_cast<const unsigned char*>(p);
  if (host_is_little_endian())
    for (std::size_t k = size; k-- > 0;) out.push_back(static_cast<char>(b[k]));
  else
    out.append(reinterpret_cast<const char*>(b), size);
}

void put_i32(std::string& out, bool binary, std::int64_t v, char sep) {
  if (binary) {
    const std::int32_t x = static_cast<std::int32_t>(v);
    put_be(out, &x, 4);
  } else {
    append_int(out, v);
    out.push_back(sep);
  }
}

void put_i64(std::string& out, bool binary, std::int64_t v, char sep) {
  if (binary) put_be(out, &v, 8);
  else {
    append_int(out, v);
    out.push_back(sep);
  }
}

void put_f64(std::string& out, bool binary, double v, char sep) {
  if (binary) put_be(out, &v, 8);
  else {
    append_double(out, v);
    out.push_back(sep);
  }
}

// Integer fields: "int" (32 bits) in 4.2; "vtktypeint64" in 5.1, the one explicit-width integer
// type that both VTK's reader (no vtktypeint32 for attributes in VTK 9.1) and meshio (which takes
// a plain "int" in a 5.1 file as 64 bits) read alike.
// One field is written as SCALARS (the active scalar: `scaled_jacobian` when there is one, else
// the first by name) and the others as the arrays of one FIELD block: VTK's reader with its
// default settings reads only the first SCALARS block of a section, but every FIELD array.
void put_values(std::string& out, const std::vector<double>& values, bool ints, bool binary, bool v51) {
  for (double v : values) {
    if (ints && v51) put_i64(out, binary, static_cast<std::int64_t>(v), '\n');
    else if (ints) put_i32(out, binary, static_cast<std::int64_t>(v), '\n');
    else put_f64(out, binary, v, '\n');
  }
  if (binary) out.push_back('\n');
}

void put_fields(std::string& out, const Fields& fields, bool binary, bool v51) {
  if (fields.empty()) return;
  const auto active = fields.count("scaled_jacobian") ? fields.find("scaled_jacobian") : fields.begin();
  auto type_of = [&](bool ints) { return ints ? (v51 ? "vtktypeint64" : "int") : "double"; };
  {
    const bool ints = all_integers(active->second);
    out += "SCALARS " + token_name(active->first) + " " + type_of(ints) + " 1\n";
    out += "LOOKUP_TABLE default\n";
    put_values(out, active->second, ints, binary, v51);
  }
  if (fields.size() == 1) return;
  out += "FIELD FieldData " + std::to_string(fields.size() - 1) + "\n";
  for (auto it = fields.begin(); it != fields.end(); ++it) {
    if (it == active) continue;
    const bool ints = all_integers(it->second);
    out += token_name(it->first) + " 1 " + std::to_string(it->second.size()) + " " + type_of(ints) + "\n";
    put_values(out, it->second, ints, binary, v51);
  }
}

}  // namespace

void write_vtk_legacy(const std::string& path, const MeshView& m, const WriteFlags& f) {
  const bool bin = f.binary;
  const std::size_t np = m.points->size(), nc = m.ncells;
  const int k = m.nodes_per_cell;
  // Cell c: its size, vertex j and VTK type (one kind of cell, or the mixed list).
  const MixedCells* mx = m.mixed;
  const auto csize = [&](std::size_t c) { return mx ? mx->offsets[c + 1] - mx->offsets[c] : k; };
  const auto cvert = [&](std::size_t c, int j) {
    return mx ? mx->conn[static_cast<std::size_t>(mx->offsets[c] + j)] : m.cell(c, j);
  };
  const auto ctype = [&](std::size_t c) { return mx ? mx->types[c] : (m.hex() ? 12 : 9); };
  const std::size_t nconn = mx ? mx->conn.size() : nc * k;
  std::string out;
  out.reserve(bin ? np * 24 + (nc + nconn) * 8 + 1024 : np * 60 + nconn * 8 + 1024);
  out += f.vtk_legacy_51 ? "# vtk DataFile Version 5.1\n" : "# vtk DataFile Version 4.2\n";
  out += "HexFlow mesh\n";
  out += bin ? "BINARY\n" : "ASCII\n";
  out += "DATASET UNSTRUCTURED_GRID\n";
  out += "POINTS " + std::to_string(np) + " double\n";
  for (const Vec3& p : *m.points) {
    put_f64(out, bin, p.x(), ' ');
    put_f64(out, bin, p.y(), ' ');
    put_f64(out, bin, p.z(), '\n');
  }
  if (bin) out.push_back('\n');
  if (f.vtk_legacy_51) {
    out += "CELLS " + std::to_string(nc + 1) + " " + std::to_string(nconn) + "\n";
    out += "OFFSETS vtktypeint64\n";
    std::int64_t off = 0;
    put_i64(out, bin, 0, '\n');
    for (std::size_t c = 0; c < nc; ++c) put_i64(out, bin, off += csize(c), '\n');
    if (bin) out.push_back('\n');
    out += "CONNECTIVITY vtktypeint64\n";
    for (std::size_t c = 0; c < nc; ++c)
      for (int j = 0, n = csize(c); j < n; ++j) put_i64(out, bin, cvert(c, j), j + 1 == n ? '\n' : ' ');
    if (bin) out.push_back('\n');
  } else {
    out += "CELLS " + std::to_string(nc) + " " + std::to_string(nc + nconn) + "\n";
    for (std::size_t c = 0; c < nc; ++c) {
      const int n = csize(c);
      put_i32(out, bin, n, ' ');
      for (int j = 0; j < n; ++j) put_i32(out, bin, cvert(c, j), j + 1 == n ? '\n' : ' ');
    }
    if (bin) out.push_back('\n');
  }
  out += "CELL_TYPES " + std::to_string(nc) + "\n";
  for (std::size_t c = 0; c < nc; ++c) put_i32(out, bin, ctype(c), '\n');
  if (bin) out.push_back('\n');
  if (f.write_fields && !m.point_fields->empty()) {
    out += "POINT_DATA " + std::to_string(np) + "\n";
    put_fields(out, *m.point_fields, bin, f.vtk_legacy_51);
  }
  if (f.write_fields && !m.cell_fields->empty()) {
    out += "CELL_DATA " + std::to_string(nc) + "\n";
    put_fields(out, *m.cell_fields, bin, f.vtk_legacy_51);
  }
  write_atomically(path, [&](std::ostream& os) { os.write(out.data(), static_cast<std::streamsize>(out.size())); },
                   true);
}

}  // namespace hexflow::io

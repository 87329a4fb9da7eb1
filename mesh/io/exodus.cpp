// Exodus II reader and writer (.e .exo .ex2), through the Exodus II C library (libexoIIv2c, on
// netCDF). What is read and how it is kept:
//   coordinates       points (a 2D file has z = 0)
//   element blocks    cells, block by block in the file's order (element i of the file is cell
//                     i - 1). HEX/HEX8 (8 nodes) are hexes; QUAD4/SHELL4 (4 nodes) quads (a file
//                     without hexes is a quad surface); TETRA4, TETRA10, PYRAMID5, WEDGE6, TRI3/
//                     TRISHELL3, BAR2/BEAM2/TRUSS2 other cells (Exodus and VTK number these
//                     nodes alike); anything else (HEX20, NSIDED...) is dropped with a warning.
//                     The block id of each cell -> cell field "exodus:block_id"; a named block
//                     -> cell field "exodus:block_name:NAME" (1 on its cells, else 0).
//   node sets         point field "exodus:nodeset:ID" or "exodus:nodeset:ID:NAME" (1 on members)
//   side sets         cell field "exodus:sideset:ID" or "exodus:sideset:ID:NAME": on each cell
//                     the sum of 2^(side - 1) over its sides in the set (0: not in the set)
//   variables         the last time step's nodal and element variables -> point and cell fields
//                     of the same names (a block without an element variable has 0 there)
// Distribution factors, attributes, id maps, QA and info records are not kept.
// Writing emits these back: blocks by "exodus:block_id" (one block per cell type without it or
// where it is not a positive integer; a block id found on cells of two types is split, the second
// type getting a new id), cells
// grouped by block in order of first appearance (side sets refer to the written order), node
// sets also from ABAQUS "nset:NAME" fields, every other point or cell field as a nodal or
// element variable at one time step (time 0). Ids are 1-based in the file, 0-based inside.
// Reading bounds every count by the file's size before anything is sized by it (a classic netCDF
// header is checked before netCDF reads it; netCDF opens the file before the Exodus library);
// errors of the libraries become a ParseError naming the file and what was being read. The
// library prints nothing (ex_opts(0)); writing goes to the temporary file of
// write_atomically_to_path and is netCDF classic (64-bit offset, as the library writes by
// default). netCDF-4 files (HDF5 inside; meshio writes them) are read too, but their bytes are
// parsed by HDF5, which is not robust against damaged files (libFuzzer crashed Debian's 1.10.8
// in seconds, see tests/fuzz/fuzz_reader.cpp): only the classic path is fuzzed.
#include <dlfcn.h>
#include <exodusII.h>
#include <netcdf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>
#include <set>

#include "mesh/io/atomic_file.h"
#include "mesh/io/io_detail.h"

namespace hexflow::io {

namespace {

// A function of a loaded library, by name, typed as its declaration F (null when absent).
template <class F>
F symbol(void* handle, const char* name) {
  return reinterpret_cast<F>(dlsym(handle, name));
}

// The Exodus II library, loaded at the first Exodus file rather than at start-up: it brings
// netCDF, HDF5 and MPI with it (some 60 shared libraries, about 20 ms of loading for every run of
// every command). Its functions are looked up once, by their names in exodusII.h, and checked
// against the header's types (decltype).
struct ExodusLibrary {
  decltype(&ex_opts) opts = nullptr;
  decltype(&ex_inquire_int) inquire_int = nullptr;
  decltype(&ex_get_block) get_block = nullptr;
  decltype(&ex_set_max_name_length) set_max_name_length = nullptr;
  decltype(&ex_put_var) put_var = nullptr;
  decltype(&ex_put_set_param) put_set_param = nullptr;
  decltype(&ex_put_set) put_set = nullptr;
  decltype(&ex_get_var) get_var = nullptr;
  decltype(&ex_get_set_param) get_set_param = nullptr;
  decltype(&ex_get_set) get_set = nullptr;
  decltype(&ex_get_init) get_init = nullptr;
  decltype(&ex_close) close = nullptr;
  decltype(&ex_set_int64_status) set_int64_status = nullptr;
  decltype(&ex_put_variable_param) put_variable_param = nullptr;
  decltype(&ex_put_variable_names) put_variable_names = nullptr;
  decltype(&ex_put_truth_table) put_truth_table = nullptr;
  decltype(&ex_put_time) put_time = nullptr;
  decltype(&ex_put_names) put_names = nullptr;
  decltype(&ex_put_init) put_init = nullptr;
  decltype(&ex_put_coord_names) put_coord_names = nullptr;
  decltype(&ex_put_coord) put_coord = nullptr;
  decltype(&ex_put_conn) put_conn = nullptr;
  decltype(&ex_put_block) put_block = nullptr;
  decltype(&ex_get_variable_param) get_variable_param = nullptr;
  decltype(&ex_get_variable_names) get_variable_names = nullptr;
  decltype(&ex_get_truth_table) get_truth_table = nullptr;
  decltype(&ex_get_names) get_names = nullptr;
  decltype(&ex_get_ids) get_ids = nullptr;
  decltype(&ex_get_err) get_err = nullptr;
  decltype(&ex_get_coord) get_coord = nullptr;
  decltype(&ex_get_conn) get_conn = nullptr;
  decltype(&ex_open_int) open_int = nullptr;
  decltype(&ex_create_int) create_int = nullptr;
  std::string error;  // why it could not be loaded ("" when loaded)
};

const ExodusLibrary& exodus_library() {
  static const ExodusLibrary lib = [] {
    ExodusLibrary e;
    // RTLD_GLOBAL: netCDF's symbols, which Netcdf::get() looks up, come with it.
    void* h = dlopen(HEXFLOW_EXODUS_SONAME, RTLD_NOW | RTLD_GLOBAL);
    if (!h) {
      const char* why = dlerror();
      e.error = std::string("cannot load the Exodus II library ") + HEXFLOW_EXODUS_SONAME +
                " (Debian package libexodusii5): " + (why ? why : "unknown error");
      return e;
    }
    e.opts = symbol<decltype(&ex_opts)>(h, "ex_opts");
    e.inquire_int = symbol<decltype(&ex_inquire_int)>(h, "ex_inquire_int");
    e.get_block = symbol<decltype(&ex_get_block)>(h, "ex_get_block");
    e.set_max_name_length = symbol<decltype(&ex_set_max_name_length)>(h, "ex_set_max_name_length");
    e.put_var = symbol<decltype(&ex_put_var)>(h, "ex_put_var");
    e.put_set_param = symbol<decltype(&ex_put_set_param)>(h, "ex_put_set_param");
    e.put_set = symbol<decltype(&ex_put_set)>(h, "ex_put_set");
    e.get_var = symbol<decltype(&ex_get_var)>(h, "ex_get_var");
    e.get_set_param = symbol<decltype(&ex_get_set_param)>(h, "ex_get_set_param");
    e.get_set = symbol<decltype(&ex_get_set)>(h, "ex_get_set");
    e.get_init = symbol<decltype(&ex_get_init)>(h, "ex_get_init");
    e.close = symbol<decltype(&ex_close)>(h, "ex_close");
    e.set_int64_status = symbol<decltype(&ex_set_int64_status)>(h, "ex_set_int64_status");
    e.put_variable_param = symbol<decltype(&ex_put_variable_param)>(h, "ex_put_variable_param");
    e.put_variable_names = symbol<decltype(&ex_put_variable_names)>(h, "ex_put_variable_names");
    e.put_truth_table = symbol<decltype(&ex_put_truth_table)>(h, "ex_put_truth_table");
    e.put_time = symbol<decltype(&ex_put_time)>(h, "ex_put_time");
    e.put_names = symbol<decltype(&ex_put_names)>(h, "ex_put_names");
    e.put_init = symbol<decltype(&ex_put_init)>(h, "ex_put_init");
    e.put_coord_names = symbol<decltype(&ex_put_coord_names)>(h, "ex_put_coord_names");
    e.put_coord = symbol<decltype(&ex_put_coord)>(h, "ex_put_coord");
    e.put_conn = symbol<decltype(&ex_put_conn)>(h, "ex_put_conn");
    e.put_block = symbol<decltype(&ex_put_block)>(h, "ex_put_block");
    e.get_variable_param = symbol<decltype(&ex_get_variable_param)>(h, "ex_get_variable_param");
    e.get_variable_names = symbol<decltype(&ex_get_variable_names)>(h, "ex_get_variable_names");
    e.get_truth_table = symbol<decltype(&ex_get_truth_table)>(h, "ex_get_truth_table");
    e.get_names = symbol<decltype(&ex_get_names)>(h, "ex_get_names");
    e.get_ids = symbol<decltype(&ex_get_ids)>(h, "ex_get_ids");
    e.get_err = symbol<decltype(&ex_get_err)>(h, "ex_get_err");
    e.get_coord = symbol<decltype(&ex_get_coord)>(h, "ex_get_coord");
    e.get_conn = symbol<decltype(&ex_get_conn)>(h, "ex_get_conn");
    e.open_int = symbol<decltype(&ex_open_int)>(h, "ex_open_int");
    e.create_int = symbol<decltype(&ex_create_int)>(h, "ex_create_int");
    if (!(e.opts && e.inquire_int && e.get_block && e.set_max_name_length && e.put_var && e.put_set_param && e.put_set && e.get_var && e.get_set_param && e.get_set && e.get_init && e.close && e.set_int64_status && e.put_variable_param && e.put_variable_names && e.put_truth_table && e.put_time && e.put_names && e.put_init && e.put_coord_names && e.put_coord && e.put_conn && e.put_block && e.get_variable_param && e.get_variable_names && e.get_truth_table && e.get_names && e.get_ids && e.get_err && e.get_coord && e.get_conn && e.open_int && e.create_int))
      e.error = std::string("the Exodus II library ") + HEXFLOW_EXODUS_SONAME + " lacks a function this build needs";
    return e;
  }();
  return lib;
}

const ExodusLibrary& exo() { return exodus_library(); }

// The library keeps its options and last error in globals: one call at a time.
std::mutex& exodus_mutex() {
  static std::mutex m;
  return m;
}

std::string library_error() {
  const char* msg = nullptr;
  const char* func = nullptr;
  int code = 0;
  exo().get_err(&msg, &func, &code);
  std::string s;
  if (msg && *msg) s = msg;
  if (s.size() > 200) s.resize(200);
  for (char& c : s)
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

// An open file, closed on every way out.
struct ExoFile {
  int id = -1;
  ~ExoFile() {
    if (id >= 0) exo().close(id);
  }
};

std::string upper(const char* s) {
  std::string o(s);
  for (char& c : o) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  while (!o.empty() && o.back() == ' ') o.pop_back();
  return o;
}

bool starts(const std::string& s, const char* p) { return s.rfind(p, 0) == 0; }

// VTK type of an Exodus element type with `nodes` nodes: 12 hex, 9 quad, others; 0 unknown.
int vtk_type_of(const std::string& t, std::int64_t nodes) {
  if (starts(t, "HEX")) return nodes == 8 ? 12 : 0;
  if (starts(t, "TET")) return nodes == 4 ? 10 : nodes == 10 ? 24 : 0;
  if (starts(t, "PYR")) return nodes == 5 ? 14 : 0;
  if (starts(t, "WED")) return nodes == 6 ? 13 : 0;
  if (starts(t, "QUA") || starts(t, "SHE")) return nodes == 4 ? 9 : 0;
  if (starts(t, "TRI")) return nodes == 3 ? 5 : 0;  // TRI, TRIANGLE, TRISHELL
  if (starts(t, "BAR") || starts(t, "BEA") || starts(t, "TRU")) return nodes == 2 ? 3 : 0;
  return 0;
}

// Exodus element type written for a VTK type (names that meshio's reader also knows); nullptr
// when Exodus has none here.
const char* exodus_type_of(int vtk) {
  switch (vtk) {
    case 12: return "HEX8";
    case 9: return "SHELL4";
    case 10: return "TETRA";
    case 24: return "TETRA10";
    case 14: return "PYRAMID";
    case 13: return "WEDGE";
    case 5: return "TRIANGLE";
    case 3: return "BAR2";
    default: return nullptr;
  }
}

// What check_netcdf (below) found before the Exodus library opens the file.
struct NetcdfCheck {
  std::size_t title = 0;                  // length of the "title" attribute
  std::set<std::string> skipped_values;  // "vals_..." variables of the wrong shape
  std::size_t name_length = 0;            // the longest name dimension of a names variable
};

class Reader {
 public:
  Reader(const std::string& path, std::uint64_t file_size, const NetcdfCheck& checked)
      : path_(path), size_(file_size), title_(checked.title), skipped_(checked.skipped_values),
        names_(checked.name_length) {}

  [[noreturn]] void fail(const std::string& what) const { throw ParseError::in_file(path_, what); }
  // A library call's status: < 0 is an error (> 0 a warning, accepted).
  void check(int status, const std::string& what) const {
    if (status < 0) {
      const std::string e = library_error();
      fail("Exodus II: cannot read " + what + (e.empty() ? "" : " (" + e + ")"));
    }
  }
  void bound(std::int64_t count, std::uint64_t min_bytes, const char* what) const {
    if (count < 0) fail(std::string("negative ") + what + " " + std::to_string(count));
    if (!count_fits(static_cast<std::uint64_t>(count), min_bytes, size_))
      fail(count_too_large(what, static_cast<std::uint64_t>(count), min_bytes, size_));
    check_count(path_, -1, count, min_bytes, size_, what);
  }

  RawMesh read() {
    float version = 0;
    int cpu_ws = 8, io_ws = 0;
    ExoFile f;
    f.id = exo().open_int(path_.c_str(), EX_READ, &cpu_ws, &io_ws, &version, EX_API_VERS_NODOT);
    if (f.id < 0) {
      const std::string e = library_error();
      fail("not an Exodus II file the library can open" + (e.empty() ? "" : " (" + e + ")"));
    }
    id_ = f.id;
    check(exo().set_int64_status(id_, EX_ALL_INT64_API), "the integer size");
    // Names: the file's own length, bounded.
    const std::int64_t db_name = exo().inquire_int(id_, EX_INQ_DB_MAX_ALLOWED_NAME_LENGTH);
    if (db_name < 0 || db_name > 4096) fail("name length " + std::to_string(db_name) + " out of range");
    name_len_ = static_cast<int>(std::max<std::int64_t>({db_name, 32, static_cast<std::int64_t>(names_)}));
    exo().set_max_name_length(id_, name_len_);

    // The title is copied whole: a buffer of its length (bounded by the file, being in it).
    if (title_ > size_) fail("title longer than the file");
    std::vector<char> title(std::max<std::size_t>(title_, MAX_LINE_LENGTH) + 2, '\0');
    std::int64_t dim = 0, nn = 0, ne = 0, nblk = 0, nns = 0, nss = 0;
    check(exo().get_init(id_, title.data(), &dim, &nn, &ne, &nblk, &nns, &nss), "the header (ex_get_init)");
    if (dim < 1 || dim > 3) fail("dimension " + std::to_string(dim) + " (1, 2 or 3 expected)");
    bound(nn, 4 * static_cast<std::uint64_t>(dim), "node count");
    bound(ne, 4, "element count");
    bound(nblk, 4, "element block count");
    bound(nns, 4, "node set count");
    bound(nss, 4, "side set count");
    if (nn > 2147483647 || ne > 2147483647)
      fail(std::to_string(nn) + " nodes and " + std::to_string(ne) + " elements: more than 2^31 - 1 (32-bit vertex ids)");
    nn_ = nn;

    RawMesh m;
    read_coordinates(m, dim);
    read_blocks(m, nblk, ne);
    read_node_sets(m, nns);
    read_side_sets(m, nss);
    read_variables(m);
    return m;
  }

 private:
  // Names of `n` objects of `type` (empty strings where none).
  std::vector<std::string> names(ex_entity_type type, std::int64_t n) {
    std::vector<std::string> out(static_cast<std::size_t>(n));
    if (n == 0) return out;
    bound(n, 4, "name count");
    std::vector<std::vector<char>> buf(static_cast<std::size_t>(n),
                                       std::vector<char>(static_cast<std::size_t>(name_len_) + 2, '\0'));
    std::vector<char*> ptr(static_cast<std::size_t>(n));
    for (std::size_t i = 0; i < ptr.size(); ++i) ptr[i] = buf[i].data();
    if (exo().get_names(id_, type, ptr.data()) < 0) return out;  // names are optional
    for (std::size_t i = 0; i < out.size(); ++i) {
      buf[i].back() = '\0';
      out[i] = buf[i].data();
      while (!out[i].empty() && out[i].back() == ' ') out[i].pop_back();
    }
    return out;
  }

  std::vector<std::int64_t> ids(ex_entity_type type, std::int64_t n, const char* what) {
    std::vector<std::int64_t> v(static_cast<std::size_t>(n));
    if (n > 0) check(exo().get_ids(id_, type, v.data()), what);
    return v;
  }

  void read_coordinates(RawMesh& m, std::int64_t dim) {
    const auto n = static_cast<std::size_t>(nn_);
    std::vector<double> x(n, 0.0), y(n, 0.0), z(n, 0.0);
    if (n > 0)
      check(exo().get_coord(id_, x.data(), dim >= 2 ? y.data() : nullptr, dim >= 3 ? z.data() : nullptr),
            "the coordinates");
    m.points.resize(n);
    for (std::size_t i = 0; i < n; ++i) m.points[i] = Vec3(x[i], y[i], z[i]);
  }

  void read_blocks(RawMesh& m, std::int64_t nblk, std::int64_t ne) {
    const std::vector<std::int64_t> bid = ids(EX_ELEM_BLOCK, nblk, "the element block ids");
    const std::vector<std::string> bname = names(EX_ELEM_BLOCK, nblk);
    std::vector<double> block_of;
    std::map<std::string, std::vector<std::pair<std::size_t, std::size_t>>> named;  // name -> ranges
    std::map<std::string, std::size_t> dropped;
    std::uint64_t total_conn = 0;
    std::vector<std::int64_t> conn;
    for (std::size_t b = 0; b < bid.size(); ++b) {
      char type[MAX_STR_LENGTH + 1] = {};
      std::int64_t count = 0, npe = 0, edges = 0, faces = 0, attrs = 0;
      const std::string what = "element block " + std::to_string(bid[b]);
      check(exo().get_block(id_, EX_ELEM_BLOCK, bid[b], type, &count, &npe, &edges, &faces, &attrs), what);
      type[MAX_STR_LENGTH] = '\0';
      bound(count, 4, "element count of a block");
      if (static_cast<std::uint64_t>(count) > static_cast<std::uint64_t>(ne) - std::min<std::uint64_t>(m.num_cells(), static_cast<std::uint64_t>(ne)))
        fail(what + ": " + std::to_string(count) + " elements, more than the file's " + std::to_string(ne) +
             " in all blocks");
      const std::string t = upper(type);
      const int vtk = vtk_type_of(t, npe);
      const std::size_t first = m.num_cells();
      if (vtk == 0 || npe <= 0) {
        if (count > 0) dropped[t.empty() ? std::string("untyped") : t] += static_cast<std::size_t>(count);
        for (std::int64_t e = 0; e < count; ++e) m.add_other(t.empty() ? std::string("untyped") : t);
      } else if (count > 0) {
        bound(count, 4 * static_cast<std::uint64_t>(npe), "connectivity size of a block");
        total_conn += static_cast<std::uint64_t>(count) * static_cast<std::uint64_t>(npe);
        if (!count_fits(total_conn, 4, size_)) fail(count_too_large("connectivity size", total_conn, 4, size_));
        conn.assign(static_cast<std::size_t>(count * npe), 0);
        check(exo().get_conn(id_, EX_ELEM_BLOCK, bid[b], conn.data(), nullptr, nullptr), what + " connectivity");
        for (std::int64_t e = 0; e < count; ++e) {
          std::int64_t* v = conn.data() + e * npe;
          for (std::int64_t k = 0; k < npe; ++k) {
            if (v[k] < 1 || v[k] > nn_)
              fail(what + ", element " + std::to_string(first + static_cast<std::size_t>(e) + 1) + ": node " +
                   std::to_string(v[k]) + " out of range 1.." + std::to_string(nn_));
            --v[k];
          }
          if (vtk == 12) {
            Hex h;
            for (int k = 0; k < 8; ++k) h[static_cast<std::size_t>(k)] = static_cast<int>(v[k]);
            m.add_hex(h);
          } else if (vtk == 9) {
            Quad q;
            for (int k = 0; k < 4; ++k) q[static_cast<std::size_t>(k)] = static_cast<int>(v[k]);
            m.add_quad(q);
          } else {
            m.add_other(vtk_cell_type_name(vtk), vtk, v, static_cast<std::size_t>(npe));
          }
        }
      }
      block_of.resize(m.num_cells(), static_cast<double>(bid[b]));
      if (!bname[b].empty()) named[bname[b]].emplace_back(first, m.num_cells());
    }
    if (!dropped.empty()) {
      std::string parts;
      for (const auto& [name, n] : dropped) parts += (parts.empty() ? "" : ", ") + std::to_string(n) + " " + name;
      m.warnings.push_back(path_ + ": element blocks of types not kept: " + parts);
    }
    m.cell_fields["exodus:block_id"] = std::move(block_of);
    for (const auto& [name, ranges] : named) {
      std::vector<double>& v = m.cell_fields["exodus:block_name:" + name];
      v.assign(m.num_cells(), 0.0);
      for (const auto& [a, e] : ranges) std::fill(v.begin() + static_cast<std::ptrdiff_t>(a), v.begin() + static_cast<std::ptrdiff_t>(e), 1.0);
    }
  }

  static std::string set_field(const char* kind, std::int64_t id, const std::string& name) {
    return std::string("exodus:") + kind + ":" + std::to_string(id) + (name.empty() ? "" : ":" + name);
  }

  void read_node_sets(RawMesh& m, std::int64_t n) {
    const std::vector<std::int64_t> sid = ids(EX_NODE_SET, n, "the node set ids");
    const std::vector<std::string> sname = names(EX_NODE_SET, n);
    std::vector<std::int64_t> nodes;
    for (std::size_t s = 0; s < sid.size(); ++s) {
      const std::string what = "node set " + std::to_string(sid[s]);
      std::int64_t count = 0, df = 0;
      check(exo().get_set_param(id_, EX_NODE_SET, sid[s], &count, &df), what);
      bound(count, 4, "node set size");
      nodes.assign(static_cast<std::size_t>(count), 0);
      if (count > 0) check(exo().get_set(id_, EX_NODE_SET, sid[s], nodes.data(), nullptr), what);
      std::vector<double>& v = m.point_fields[set_field("nodeset", sid[s], sname[s])];
      v.assign(m.points.size(), 0.0);
      for (std::int64_t i : nodes) {
        if (i < 1 || i > nn_)
          fail(what + ": node " + std::to_string(i) + " out of range 1.." + std::to_string(nn_));
        v[static_cast<std::size_t>(i - 1)] = 1.0;
      }
    }
  }

  void read_side_sets(RawMesh& m, std::int64_t n) {
    const std::vector<std::int64_t> sid = ids(EX_SIDE_SET, n, "the side set ids");
    const std::vector<std::string> sname = names(EX_SIDE_SET, n);
    const auto nc = static_cast<std::int64_t>(m.num_cells());
    std::vector<std::int64_t> elems, sides;
    for (std::size_t s = 0; s < sid.size(); ++s) {
      const std::string what = "side set " + std::to_string(sid[s]);
      std::int64_t count = 0, df = 0;
      check(exo().get_set_param(id_, EX_SIDE_SET, sid[s], &count, &df), what);
      bound(count, 8, "side set size");
      elems.assign(static_cast<std::size_t>(count), 0);
      sides.assign(static_cast<std::size_t>(count), 0);
      if (count > 0) check(exo().get_set(id_, EX_SIDE_SET, sid[s], elems.data(), sides.data()), what);
      std::vector<double>& v = m.cell_fields[set_field("sideset", sid[s], sname[s])];
      v.assign(m.num_cells(), 0.0);
      for (std::size_t i = 0; i < elems.size(); ++i) {
        if (elems[i] < 1 || elems[i] > nc)
          fail(what + ": element " + std::to_string(elems[i]) + " out of range 1.." + std::to_string(nc));
        if (sides[i] < 1 || sides[i] > 30)
          fail(what + ", element " + std::to_string(elems[i]) + ": side " + std::to_string(sides[i]) +
               " out of range 1..30");
        double& bits = v[static_cast<std::size_t>(elems[i] - 1)];
        const double bit = std::ldexp(1.0, static_cast<int>(sides[i] - 1));
        if (std::fmod(std::floor(bits / bit), 2.0) == 0.0) bits += bit;
      }
    }
  }

  void read_variables(RawMesh& m) {
    const std::int64_t steps = exo().inquire_int(id_, EX_INQ_TIME);
    if (steps <= 0) return;
    if (steps > static_cast<std::int64_t>(size_)) fail("time step count " + std::to_string(steps) + " too large");
    const int step = static_cast<int>(std::min<std::int64_t>(steps, 2147483647));
    const auto var_names = [&](ex_entity_type type, int& n) {
      n = 0;
      check(exo().get_variable_param(id_, type, &n), "the variable count");
      bound(n, 4, "variable count");
      std::vector<std::vector<char>> buf(static_cast<std::size_t>(n),
                                         std::vector<char>(static_cast<std::size_t>(name_len_) + 2, '\0'));
      std::vector<char*> ptr(static_cast<std::size_t>(n));
      for (std::size_t i = 0; i < ptr.size(); ++i) ptr[i] = buf[i].data();
      std::vector<std::string> out;
      if (n > 0) check(exo().get_variable_names(id_, type, n, ptr.data()), "the variable names");
      for (int i = 0; i < n; ++i) {
        buf[static_cast<std::size_t>(i)].back() = '\0';
        std::string s = buf[static_cast<std::size_t>(i)].data();
        while (!s.empty() && s.back() == ' ') s.pop_back();
        out.push_back(s.empty() ? "var" + std::to_string(i + 1) : s);
      }
      return out;
    };
    int nvar = 0;
    const std::vector<std::string> nodal = var_names(EX_NODAL, nvar);
    if (nvar > 0) bound(static_cast<std::int64_t>(nvar) * nn_, 4, "nodal variable values");
    for (int i = 0; i < nvar; ++i) {
      if (skipped_.count("vals_nod_var") || skipped_.count("vals_nod_var" + std::to_string(i + 1))) {
        m.warnings.push_back(path_ + ": skipped nodal variable '" + nodal[static_cast<std::size_t>(i)] +
                             "' (its values do not have the shape (time_step, num_nodes))");
        continue;
      }
      std::vector<double> v(static_cast<std::size_t>(nn_), 0.0);
      if (nn_ > 0) check(exo().get_var(id_, step, EX_NODAL, i + 1, 1, nn_, v.data()), "nodal variable '" + nodal[static_cast<std::size_t>(i)] + "'");
      m.point_fields[nodal[static_cast<std::size_t>(i)]] = std::move(v);
    }
    int evar = 0;
    const std::vector<std::string> elem = var_names(EX_ELEM_BLOCK, evar);
    if (evar == 0) return;
    const auto nc = static_cast<std::int64_t>(m.num_cells());
    bound(static_cast<std::int64_t>(evar) * std::max<std::int64_t>(nc, 1), 4, "element variable values");
    const std::int64_t nblk = exo().inquire_int(id_, EX_INQ_ELEM_BLK);
    bound(nblk, 4, "element block count");
    const std::vector<std::int64_t> bid = ids(EX_ELEM_BLOCK, nblk, "the element block ids");
    bound(static_cast<std::int64_t>(evar) * std::max<std::int64_t>(nblk, 1), 4, "truth table size");
    std::vector<int> truth(static_cast<std::size_t>(evar) * bid.size(), 1);
    if (!bid.empty() && exo().get_truth_table(id_, EX_ELEM_BLOCK, static_cast<int>(bid.size()), evar, truth.data()) < 0)
      std::fill(truth.begin(), truth.end(), 1);
    std::vector<std::vector<double>*> fields;
    for (const std::string& name : elem) {
      std::vector<double>& v = m.cell_fields[name];
      v.assign(m.num_cells(), 0.0);
      fields.push_back(&v);
    }
    std::size_t first = 0;
    for (std::size_t b = 0; b < bid.size(); ++b) {
      char type[MAX_STR_LENGTH + 1] = {};
      std::int64_t count = 0, npe = 0, edges = 0, faces = 0, attrs = 0;
      check(exo().get_block(id_, EX_ELEM_BLOCK, bid[b], type, &count, &npe, &edges, &faces, &attrs), "an element block");
      if (count < 0 || static_cast<std::uint64_t>(count) > m.num_cells() - first) fail("element block sizes changed while reading");
      for (int i = 0; i < evar && count > 0; ++i)
        if (skipped_.count("vals_elem_var" + std::to_string(i + 1) + "eb" + std::to_string(b + 1)))
          m.warnings.push_back(path_ + ": skipped element variable '" + elem[static_cast<std::size_t>(i)] +
                               "' on block " + std::to_string(bid[b]) + " (values of the wrong shape)");
        else if (truth[b * static_cast<std::size_t>(evar) + static_cast<std::size_t>(i)])
          check(exo().get_var(id_, step, EX_ELEM_BLOCK, i + 1, bid[b], count, fields[static_cast<std::size_t>(i)]->data() + first),
                "element variable '" + elem[static_cast<std::size_t>(i)] + "'");
      first += static_cast<std::size_t>(count);
    }
  }

  std::string path_;
  std::uint64_t size_;
  std::size_t title_;
  std::set<std::string> skipped_;  // variables of values with the wrong shape
  std::size_t names_;              // the longest name dimension in the file
  int id_ = -1;
  int name_len_ = 32;
  std::int64_t nn_ = 0;
};

// ---- writing ------------------------------------------------------------------------------------

// "exodus:KIND:ID[:NAME]" -> id and name; false when the field is not of this kind.
bool parse_set_field(const std::string& field, const char* kind, std::int64_t& id, std::string& name) {
  const std::string prefix = std::string("exodus:") + kind + ":";
  if (field.rfind(prefix, 0) != 0) return false;
  const std::string rest = field.substr(prefix.size());
  const std::size_t colon = rest.find(':');
  const std::string num = rest.substr(0, colon);
  if (!parse_int(num, id) || id < 1 || id > 2147483647) return false;
  name = colon == std::string::npos ? "" : rest.substr(colon + 1);
  return true;
}

class Writer {
 public:
  Writer(const std::string& path, const MeshView& m, const WriteFlags& f) : path_(path), m_(m), f_(f) {}

  void check(int status, const std::string& what) const {
    if (status < 0) {
      const std::string e = library_error();
      throw IoError(path_ + ": Exodus II: cannot write " + what + (e.empty() ? "" : " (" + e + ")"));
    }
  }

  void write() {
    plan_blocks();
    write_atomically_to_path(path_, [&](const std::string& tmp) { write_file(tmp); });
  }

 private:
  int type_of(std::size_t c) const { return m_.mixed ? m_.mixed->types[c] : (m_.hex() ? 12 : 9); }
  int size_of(std::size_t c) const {
    return m_.mixed ? m_.mixed->offsets[c + 1] - m_.mixed->offsets[c] : m_.nodes_per_cell;
  }
  int node(std::size_t c, int k) const {
    return m_.mixed ? m_.mixed->conn[static_cast<std::size_t>(m_.mixed->offsets[c] + k)] : m_.cell(c, k);
  }
  const std::vector<double>* cell_field(const std::string& name) const {
    if (!f_.write_fields) return nullptr;
    const auto it = m_.cell_fields->find(name);
    return it == m_.cell_fields->end() ? nullptr : &it->second;
  }

  struct Block {
    std::int64_t id;
    int vtk;
    std::string name;
    std::vector<std::size_t> cells;  // cell indices of the view, in order
  };

  // Blocks of the cells, in order of first appearance; the output order of the cells.
  void plan_blocks() {
    const std::size_t nc = m_.ncells;
    for (std::size_t c = 0; c < nc; ++c)
      if (!exodus_type_of(type_of(c)))
        throw MeshError(path_ + ": cannot write cell " + std::to_string(c) + " of VTK type " +
                        std::to_string(type_of(c)) + " to Exodus II");
    // A value that is not a positive integer (meshio writes block id 0) counts as no id.
    const std::vector<double>* ids = cell_field("exodus:block_id");
    std::vector<std::int64_t> given(nc, 0);
    std::int64_t max_id = 0;
    if (ids)
      for (std::size_t c = 0; c < nc; ++c) {
        std::int64_t id = 0;
        if (double_to_index((*ids)[c], 1, 2147483647, id)) given[c] = id;
        max_id = std::max(max_id, given[c]);
      }
    std::map<std::pair<std::int64_t, int>, std::size_t> index;  // (id in field, type) -> block
    std::set<std::int64_t> used;
    for (std::size_t c = 0; c < nc; ++c) {
      const std::int64_t fid = given[c];
      const auto key = std::make_pair(fid, type_of(c));
      auto it = index.find(key);
      if (it == index.end()) {
        std::int64_t id = fid;
        if (id == 0 || used.count(id)) id = ++max_id;  // no field, or the id's type is taken
        used.insert(id);
        it = index.emplace(key, blocks_.size()).first;
        blocks_.push_back(Block{id, type_of(c), "", {}});
      }
      blocks_[it->second].cells.push_back(c);
    }
    // Names: "exodus:block_name:NAME" set on a block's first cell.
    if (f_.write_fields)
      for (const auto& [field, values] : *m_.cell_fields)
        if (field.rfind("exodus:block_name:", 0) == 0 && field.size() > 18)
          for (Block& b : blocks_)
            if (b.name.empty() && values[b.cells.front()] != 0) b.name = field.substr(18);
    new_index_.assign(nc, 0);
    std::size_t k = 0;
    for (const Block& b : blocks_)
      for (std::size_t c : b.cells) new_index_[c] = k++;
  }

  void put_names(ex_entity_type type, const std::vector<std::string>& names, const char* what) {
    bool any = false;
    for (const std::string& s : names) any |= !s.empty();
    if (!any) return;
    std::vector<std::string> copy = names;
    std::vector<char*> ptr;
    for (std::string& s : copy) {
      if (s.size() > 80) s.resize(80);
      ptr.push_back(&s[0]);
    }
    check(exo().put_names(id_, type, ptr.data()), what);
  }

  void write_file(const std::string& tmp) {
    const std::size_t np = m_.points->size();
    // Node sets and side sets from the fields.
    struct NodeSet {
      std::int64_t id;
      std::string name;
      std::vector<int> nodes;
    };
    struct SideSet {
      std::int64_t id;
      std::string name;
      std::vector<int> elems, sides;
    };
    std::vector<NodeSet> nsets;
    std::vector<SideSet> ssets;
    std::vector<std::pair<std::string, const std::vector<double>*>> nodal, elemental;
    std::set<std::int64_t> nset_ids;
    std::vector<std::pair<std::string, const std::vector<double>*>> abaqus_nsets;
    if (f_.write_fields) {
      for (const auto& [field, values] : *m_.point_fields) {
        std::int64_t id = 0;
        std::string name;
        if (parse_set_field(field, "nodeset", id, name)) {
          if (nset_ids.count(id)) continue;
          nset_ids.insert(id);
          NodeSet s{id, name, {}};
          for (std::size_t i = 0; i < np; ++i)
            if (values[i] != 0) s.nodes.push_back(static_cast<int>(i + 1));
          nsets.push_back(std::move(s));
        } else if (field.rfind("nset:", 0) == 0 && field.size() > 5) {
          abaqus_nsets.emplace_back(field.substr(5), &values);
        } else if (field.rfind("exodus:", 0) != 0) {
          nodal.emplace_back(field, &values);
        }
      }
      std::int64_t next = nset_ids.empty() ? 1 : *nset_ids.rbegin() + 1;
      for (const auto& [name, values] : abaqus_nsets) {
        NodeSet s{next++, name, {}};
        for (std::size_t i = 0; i < np; ++i)
          if ((*values)[i] != 0) s.nodes.push_back(static_cast<int>(i + 1));
        nsets.push_back(std::move(s));
      }
      std::set<std::int64_t> sset_ids;
      for (const auto& [field, values] : *m_.cell_fields) {
        std::int64_t id = 0;
        std::string name;
        if (parse_set_field(field, "sideset", id, name)) {
          if (sset_ids.count(id)) continue;
          sset_ids.insert(id);
          SideSet s{id, name, {}, {}};
          std::vector<std::pair<std::size_t, std::size_t>> entries;  // (new element, old cell)
          for (std::size_t c = 0; c < m_.ncells; ++c)
            if (values[c] != 0) entries.emplace_back(new_index_[c], c);
          std::sort(entries.begin(), entries.end());
          for (const auto& [e, c] : entries) {
            std::int64_t bits = 0;
            if (!double_to_index(values[c], 1, (std::int64_t{1} << 30) - 1, bits))
              throw MeshError(path_ + ": cannot write: cell " + std::to_string(c) + " has " + number_text(values[c]) +
                              " in '" + field + "' (a sum of 2^(side-1) expected)");
            for (int side = 1; side <= 30; ++side)
              if (bits & (std::int64_t{1} << (side - 1))) {
                s.elems.push_back(static_cast<int>(e + 1));
                s.sides.push_back(side);
              }
          }
          ssets.push_back(std::move(s));
        } else if (field.rfind("exodus:", 0) != 0) {
          elemental.emplace_back(field, &values);
        }
      }
    }

    if (np > 2147483647 || m_.ncells > 2147483647) throw MeshError(path_ + ": too large for Exodus II (32-bit ids)");
    int cpu_ws = 8, io_ws = 8;
    ExoFile f;
    f.id = exo().create_int(tmp.c_str(), EX_CLOBBER, &cpu_ws, &io_ws, EX_API_VERS_NODOT);
    if (f.id < 0) {
      const std::string e = library_error();
      throw IoError(path_ + ": Exodus II: cannot create the file" + (e.empty() ? "" : " (" + e + ")"));
    }
    id_ = f.id;
    exo().set_max_name_length(id_, 80);
    check(exo().put_init(id_, "HexFlow mesh", 3, static_cast<std::int64_t>(np), static_cast<std::int64_t>(m_.ncells),
                      static_cast<std::int64_t>(blocks_.size()), static_cast<std::int64_t>(nsets.size()),
                      static_cast<std::int64_t>(ssets.size())),
          "the header");
    {
      std::vector<double> x(np), y(np), z(np);
      for (std::size_t i = 0; i < np; ++i) {
        x[i] = (*m_.points)[i].x();
        y[i] = (*m_.points)[i].y();
        z[i] = (*m_.points)[i].z();
      }
      check(exo().put_coord(id_, x.data(), y.data(), z.data()), "the coordinates");
      char xn[] = "x", yn[] = "y", zn[] = "z";
      char* cn[] = {xn, yn, zn};
      check(exo().put_coord_names(id_, cn), "the coordinate names");
    }
    std::vector<int> conn;
    std::vector<std::string> names;
    for (const Block& b : blocks_) {
      const int npe = vtk_cell_type_nodes(b.vtk);
      check(exo().put_block(id_, EX_ELEM_BLOCK, b.id, exodus_type_of(b.vtk), static_cast<std::int64_t>(b.cells.size()),
                         npe, 0, 0, 0),
            "element block " + std::to_string(b.id));
      conn.clear();
      for (std::size_t c : b.cells) {
        if (size_of(c) != npe)
          throw MeshError(path_ + ": cannot write cell " + std::to_string(c) + ": " + std::to_string(size_of(c)) +
                          " vertices for a " + exodus_type_of(b.vtk));
        for (int k = 0; k < npe; ++k) conn.push_back(node(c, k) + 1);
      }
      check(exo().put_conn(id_, EX_ELEM_BLOCK, b.id, conn.data(), nullptr, nullptr),
            "the connectivity of element block " + std::to_string(b.id));
      names.push_back(b.name);
    }
    put_names(EX_ELEM_BLOCK, names, "the element block names");
    names.clear();
    for (const NodeSet& s : nsets) {
      check(exo().put_set_param(id_, EX_NODE_SET, s.id, static_cast<std::int64_t>(s.nodes.size()), 0),
            "node set " + std::to_string(s.id));
      if (!s.nodes.empty())
        check(exo().put_set(id_, EX_NODE_SET, s.id, s.nodes.data(), nullptr), "node set " + std::to_string(s.id));
      names.push_back(s.name);
    }
    put_names(EX_NODE_SET, names, "the node set names");
    names.clear();
    for (const SideSet& s : ssets) {
      check(exo().put_set_param(id_, EX_SIDE_SET, s.id, static_cast<std::int64_t>(s.elems.size()), 0),
            "side set " + std::to_string(s.id));
      if (!s.elems.empty())
        check(exo().put_set(id_, EX_SIDE_SET, s.id, s.elems.data(), s.sides.data()), "side set " + std::to_string(s.id));
      names.push_back(s.name);
    }
    put_names(EX_SIDE_SET, names, "the side set names");
    if (!nodal.empty() || !elemental.empty()) write_variables(nodal, elemental);
    check(exo().close(id_), "the file (closing)");
    f.id = -1;
  }

  void write_variables(const std::vector<std::pair<std::string, const std::vector<double>*>>& nodal,
                       const std::vector<std::pair<std::string, const std::vector<double>*>>& elemental) {
    const auto put_names = [&](ex_entity_type type, const auto& vars) {
      std::vector<std::string> copy;
      for (const auto& v : vars) copy.push_back(v.first.substr(0, 80));
      std::vector<char*> ptr;
      for (std::string& s : copy) ptr.push_back(&s[0]);
      check(exo().put_variable_param(id_, type, static_cast<int>(vars.size())), "the variable count");
      check(exo().put_variable_names(id_, type, static_cast<int>(vars.size()), ptr.data()), "the variable names");
    };
    if (!nodal.empty()) put_names(EX_NODAL, nodal);
    if (!elemental.empty()) {
      put_names(EX_ELEM_BLOCK, elemental);
      std::vector<int> truth(blocks_.size() * elemental.size(), 1);
      check(exo().put_truth_table(id_, EX_ELEM_BLOCK, static_cast<int>(blocks_.size()), static_cast<int>(elemental.size()),
                               truth.data()),
            "the element variable table");
    }
    const double time = 0.0;
    check(exo().put_time(id_, 1, &time), "the time step");
    for (std::size_t i = 0; i < nodal.size(); ++i)
      check(exo().put_var(id_, 1, EX_NODAL, static_cast<int>(i + 1), 1, static_cast<std::int64_t>(nodal[i].second->size()),
                       nodal[i].second->data()),
            "nodal variable '" + nodal[i].first + "'");
    std::vector<double> vals;
    for (std::size_t i = 0; i < elemental.size(); ++i)
      for (const Block& b : blocks_) {
        vals.clear();
        for (std::size_t c : b.cells) vals.push_back((*elemental[i].second)[c]);
        check(exo().put_var(id_, 1, EX_ELEM_BLOCK, static_cast<int>(i + 1), b.id, static_cast<std::int64_t>(vals.size()),
                         vals.data()),
              "element variable '" + elemental[i].first + "'");
      }
  }

  std::string path_;
  const MeshView& m_;
  const WriteFlags& f_;
  std::vector<Block> blocks_;
  std::vector<std::size_t> new_index_;  // view cell -> element index in the file (0-based)
  int id_ = -1;
};

// ---- the netCDF classic header, checked before the library reads it -----------------------------
// netCDF-C sizes its header structures from the lengths in the header (a name of 973 MB in a 3 kB
// file is allocated as such), so every length and count of a classic header (CDF-1, CDF-2 and
// CDF-5; the layout of the netCDF "classic format specification") is bounded here by the bytes
// left in the file; a header that does not parse is refused with its byte offset.
class NetcdfHeader {
 public:
  NetcdfHeader(const std::string& path, std::string_view d) : path_(path), d_(d) {}

  void check() {
    version_ = static_cast<unsigned char>(d_[3]);
    p_ = 4;
    wide_ = version_ == 5;
    wide_ ? u64("the record count") : u32("the record count");
    list(0x0A, "dimension", [&] {
      name("a dimension name");
      count("a dimension length");
    });
    attributes("global attribute");
    list(0x0B, "variable", [&] {
      name("a variable name");
      const std::uint64_t ndims = count("a variable's dimension count");
      need(ndims, wide_ ? 8 : 4, "a variable's dimension ids");
      p_ += static_cast<std::size_t>(ndims) * (wide_ ? 8 : 4);
      attributes("variable attribute");
      type_size(u32("a variable type"));
      wide_ ? u64("a variable size") : u32("a variable size");
      version_ == 1 ? u32("a variable offset") : u64("a variable offset");
    });
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw ParseError::at_byte(path_, static_cast<std::int64_t>(p_), "netCDF header: " + what);
  }
  std::uint64_t left() const { return p_ < d_.size() ? d_.size() - p_ : 0; }
  void need(std::uint64_t count, std::uint64_t bytes, const char* what) const {
    if (!count_fits(count, bytes, left())) fail(count_too_large(what, count, bytes, left()));
  }
  std::uint64_t be(int n, const char* what) {
    if (left() < static_cast<std::uint64_t>(n)) fail(std::string("the file ends inside ") + what);
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) v = (v << 8) | static_cast<unsigned char>(d_[p_ + static_cast<std::size_t>(i)]);
    p_ += static_cast<std::size_t>(n);
    return v;
  }
  std::uint64_t u32(const char* what) { return be(4, what); }
  std::uint64_t u64(const char* what) { return be(8, what); }
  std::uint64_t count(const char* what) { return wide_ ? u64(what) : u32(what); }
  // Bytes of one value of a netCDF type.
  std::uint64_t type_size(std::uint64_t t) const {
    switch (t) {
      case 1: case 2: case 7: return 1;   // byte, char, ubyte
      case 3: case 8: return 2;           // short, ushort
      case 4: case 5: case 9: return 4;   // int, float, uint
      case 6: case 10: case 11: return 8; // double, int64, uint64
      default: fail("unknown type " + std::to_string(t));
    }
  }
  static std::uint64_t padded(std::uint64_t n) { return (n + 3) / 4 * 4; }
  void skip(std::uint64_t count, std::uint64_t bytes, const char* what) {
    need(count, bytes, what);
    const std::uint64_t n = padded(count * bytes);
    if (n > left()) fail(std::string(what) + " runs past the end of the file");
    p_ += static_cast<std::size_t>(n);
  }
  void name(const char* what) {
    const std::uint64_t n = count(what);
    if (n == 0 || n > 4096) fail(std::string(what) + " of " + std::to_string(n) + " bytes");
    skip(n, 1, what);
  }
  template <class Item>
  void list(std::uint64_t tag, const char* what, Item item) {
    const std::uint64_t t = u32("a list tag");
    const std::uint64_t n = count("a list length");
    if (t == 0 && n == 0) return;  // ABSENT
    if (t != tag) fail("expected the " + std::string(what) + " list (tag " + std::to_string(tag) + "), found tag " + std::to_string(t));
    need(n, 8, what);  // every item takes at least 8 bytes
    for (std::uint64_t i = 0; i < n; ++i) item();
  }
  void attributes(const char* what) {
    list(0x0C, what, [&] {
      name("an attribute name");
      const std::uint64_t size = type_size(u32("an attribute type"));
      skip(count("an attribute length"), size, "an attribute's values");
    });
  }

  const std::string& path_;
  std::string_view d_;
  std::size_t p_ = 0;
  int version_ = 1;
  bool wide_ = false;
};

// The netCDF functions, looked up at run time in the netCDF that the Exodus library loaded
// (linking a second netCDF would load two); null when not found.
struct Netcdf {
  decltype(&nc_open) open = nullptr;
  decltype(&nc_close) close = nullptr;
  decltype(&nc_strerror) strerror = nullptr;
  decltype(&nc_inq_nvars) nvars = nullptr;
  decltype(&nc_inq_varname) varname = nullptr;
  decltype(&nc_inq_varndims) varndims = nullptr;
  decltype(&nc_inq_vardimid) vardimid = nullptr;
  decltype(&nc_inq_dim) dim = nullptr;
  decltype(&nc_inq_attlen) attlen = nullptr;
  bool ok() const { return open && close && strerror && nvars && varname && varndims && vardimid && dim && attlen; }
  static const Netcdf& get() {
    static const Netcdf n = [] {
      Netcdf f;
      f.open = symbol<decltype(&nc_open)>(RTLD_DEFAULT, "nc_open");
      f.close = symbol<decltype(&nc_close)>(RTLD_DEFAULT, "nc_close");
      f.strerror = symbol<decltype(&nc_strerror)>(RTLD_DEFAULT, "nc_strerror");
      f.nvars = symbol<decltype(&nc_inq_nvars)>(RTLD_DEFAULT, "nc_inq_nvars");
      f.varname = symbol<decltype(&nc_inq_varname)>(RTLD_DEFAULT, "nc_inq_varname");
      f.varndims = symbol<decltype(&nc_inq_varndims)>(RTLD_DEFAULT, "nc_inq_varndims");
      f.vardimid = symbol<decltype(&nc_inq_vardimid)>(RTLD_DEFAULT, "nc_inq_vardimid");
      f.dim = symbol<decltype(&nc_inq_dim)>(RTLD_DEFAULT, "nc_inq_dim");
      f.attlen = symbol<decltype(&nc_inq_attlen)>(RTLD_DEFAULT, "nc_inq_attlen");
      return f;
    }();
    return n;
  }
};

// Digits after `prefix` at the start of `name` ("connect12" -> "12"); "" when none.
std::string suffix_number(const std::string& name, const char* prefix, std::size_t end = std::string::npos) {
  const std::size_t n = std::strlen(prefix);
  if (name.compare(0, n, prefix) != 0) return "";
  const std::string rest = name.substr(n, end == std::string::npos ? std::string::npos : end - n);
  if (rest.empty() || rest.size() > 10 || rest.find_first_not_of("0123456789") != std::string::npos) return "";
  return rest;
}

// The dimensions that Exodus gives a variable it reads into our buffers, by the variable's name;
// empty for the variables we do not read.
std::vector<std::string> exodus_dims(const std::string& v) {
  using V = std::vector<std::string>;
  if (v == "coordx" || v == "coordy" || v == "coordz") return V{"num_nodes"};
  if (v == "coord") return V{"num_dim", "num_nodes"};
  if (v == "coor_names") return V{"num_dim", "len_name"};
  if (v == "eb_names") return V{"num_el_blk", "len_name"};
  if (v == "ns_names") return V{"num_node_sets", "len_name"};
  if (v == "ss_names") return V{"num_side_sets", "len_name"};
  if (v == "eb_status") return V{"num_el_blk"};
  if (v == "ns_status") return V{"num_node_sets"};
  if (v == "ss_status") return V{"num_side_sets"};
  if (v == "name_nod_var") return V{"num_nod_var", "len_name"};
  if (v == "name_elem_var") return V{"num_elem_var", "len_name"};
  if (v == "elem_var_tab") return V{"num_el_blk", "num_elem_var"};
  if (v == "time_whole") return V{"time_step"};
  if (v == "vals_nod_var") return V{"time_step", "num_nod_var", "num_nodes"};
  if (!suffix_number(v, "eb_prop").empty()) return V{"num_el_blk"};
  if (!suffix_number(v, "ns_prop").empty()) return V{"num_node_sets"};
  if (!suffix_number(v, "ss_prop").empty()) return V{"num_side_sets"};
  std::string k;
  if (!(k = suffix_number(v, "connect")).empty()) return V{"num_el_in_blk" + k, "num_nod_per_el" + k};
  if (!(k = suffix_number(v, "node_ns")).empty()) return V{"num_nod_ns" + k};
  if (!(k = suffix_number(v, "elem_ss")).empty()) return V{"num_side_ss" + k};
  if (!(k = suffix_number(v, "side_ss")).empty()) return V{"num_side_ss" + k};
  if (!suffix_number(v, "vals_nod_var").empty()) return V{"time_step", "num_nodes"};
  const std::size_t eb = v.find("eb", 13);
  if (eb != std::string::npos && !suffix_number(v, "vals_elem_var", eb).empty()) {
    k = suffix_number(v.substr(eb), "eb");
    if (!k.empty()) return V{"time_step", "num_el_in_blk" + k};
  }
  return V{};
}

// netCDF opens the file before the Exodus library does, and every variable and attribute that
// the library reads into a buffer sized from another count must have the shape that Exodus gives
// it: the library reads a whole variable (ids, truth table) or attribute (version, word size)
// without checking, so an "eb_prop1" longer than "num_el_blk" or a "version" of 100 floats would
// write past our buffers (libFuzzer found the first). Also the Exodus library prints
// "Attempting to open the netcdf-4 file ... with a netcdf library that does not support
// netcdf-4" to stderr whatever ex_opts says when netCDF cannot open a file with the HDF5
// signature; netCDF's reason is given here instead. A variable's values of a time step with the
// wrong shape (meshio writes point fields as (time_step, num_nodes, 1)) are skipped with a warning
// instead; any other variable of the wrong shape is a ParseError.
NetcdfCheck check_netcdf(const std::string& path) {
  const Netcdf& nc = Netcdf::get();
  if (!nc.ok()) throw IoError(path + ": the netCDF library the Exodus library uses was not found");
  int id = -1;
  const auto fail = [&](const std::string& what) {
    if (id >= 0) nc.close(id);
    throw ParseError::in_file(path, what);
  };
  const int status = nc.open(path.c_str(), NC_NOWRITE, &id);
  if (status != NC_NOERR) {
    std::string why = nc.strerror(status);
    if (why.size() > 200) why.resize(200);
    id = -1;
    fail("not an Exodus II file the library can open (netCDF: " + why + ")");
  }
  for (const char* att : {"version", "api_version", "api version", "floating_point_word_size",
                          "floating point word size", "file_size", "maximum_name_length", "int64_status"}) {
    std::size_t len = 0;
    if (nc.attlen(id, NC_GLOBAL, att, &len) == NC_NOERR && len != 1)
      fail(std::string("Exodus attribute '") + att + "' has " + std::to_string(len) + " values (1 expected)");
  }
  NetcdfCheck result;
  if (nc.attlen(id, NC_GLOBAL, "title", &result.title) != NC_NOERR) result.title = 0;
  int nvars = 0;
  if (nc.nvars(id, &nvars) != NC_NOERR) fail("cannot list the netCDF variables");
  char name[NC_MAX_NAME + 1];
  for (int v = 0; v < nvars; ++v) {
    int ndims = 0;
    if (nc.varname(id, v, name) != NC_NOERR || nc.varndims(id, v, &ndims) != NC_NOERR || ndims < 0 ||
        ndims > NC_MAX_VAR_DIMS)
      fail("cannot read netCDF variable " + std::to_string(v));
    name[NC_MAX_NAME] = '\0';
    // ex_get_block copies a block's element type into a buffer of MAX_STR_LENGTH + 1.
    std::size_t type_len = 0;
    if (!suffix_number(name, "connect").empty() && nc.attlen(id, v, "elem_type", &type_len) == NC_NOERR &&
        type_len > MAX_STR_LENGTH)
      fail(std::string("the element type of '") + name + "' is " + std::to_string(type_len) + " characters long (at most " +
           std::to_string(MAX_STR_LENGTH) + ")");
    const std::vector<std::string> want = exodus_dims(name);
    if (want.empty()) continue;
    std::vector<int> dims(static_cast<std::size_t>(ndims) + 1);
    if (nc.vardimid(id, v, dims.data()) != NC_NOERR) fail(std::string("cannot read the dimensions of '") + name + "'");
    std::vector<std::string> have;
    for (int d = 0; d < ndims; ++d) {
      char dname[NC_MAX_NAME + 1] = {};
      std::size_t len = 0;
      if (nc.dim(id, dims[static_cast<std::size_t>(d)], dname, &len) != NC_NOERR)
        fail(std::string("cannot read a dimension of '") + name + "'");
      dname[NC_MAX_NAME] = '\0';
      have.emplace_back(dname);
      // Names are "len_name" long (older files: "len_string"); the buffers are made that long.
      if (d == 1 && want.size() == 2 && want[1] == "len_name" && (have[1] == "len_name" || have[1] == "len_string")) {
        if (len > 4096) fail(std::string("names of '") + name + "' are " + std::to_string(len) + " long");
        result.name_length = std::max(result.name_length, len);
        have[1] = "len_name";
      }
    }
    if (have != want && std::string(name).rfind("vals_", 0) == 0) {
      result.skipped_values.insert(name);
    } else if (have != want) {
      const auto list = [](const std::vector<std::string>& l) {
        std::string r;
        for (const std::string& x : l) r += (r.empty() ? "" : ", ") + x.substr(0, 40);
        return "(" + r + ")";
      };
      fail(std::string("variable '") + std::string(name).substr(0, 40) + "' has the dimensions " + list(have) +
           ", Exodus II gives it " + list(want));
    }
  }
  nc.close(id);
  return result;
}

}  // namespace

RawMesh read_exodus(const std::string& path, std::string_view data) {
  // netCDF classic (CDF 1, 2, 5) or netCDF-4 (HDF5): anything else is refused before the library
  // sees it.
  const bool classic = data.size() >= 4 && data.substr(0, 3) == "CDF" &&
                       (data[3] == '\x01' || data[3] == '\x02' || data[3] == '\x05');
  const bool hdf5 = data.size() >= 8 && data.substr(0, 8) == std::string_view("\x89HDF\r\n\x1a\n", 8);
  if (!classic && !hdf5) throw ParseError::in_file(path, "not an Exodus II file (no netCDF or HDF5 signature)");
  if (classic) NetcdfHeader(path, data).check();
  std::lock_guard<std::mutex> lock(exodus_mutex());
  if (!exodus_library().error.empty()) throw IoError(path + ": " + exodus_library().error);
  exo().opts(0);  // no messages on stderr, never exit
  const NetcdfCheck checked = check_netcdf(path);
  return Reader(path, data.size(), checked).read();
}

void write_exodus(const std::string& path, const MeshView& m, const WriteFlags& f) {
  std::lock_guard<std::mutex> lock(exodus_mutex());
  if (!exodus_library().error.empty()) throw IoError(path + ": " + exodus_library().error);
  exo().opts(0);
  Writer(path, m, f).write();
}

}  // namespace hexflow::io

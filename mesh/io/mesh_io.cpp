#include "mesh/io/mesh_io.h"

#include <cmath>
#include <new>

#include "mesh/errors.h"
#include "mesh/io/io_detail.h"

namespace hexflow {

namespace {

using io::RawMesh;

std::string format_of(const std::string& ext) {
  if (ext == ".vtk") return "vtk-legacy";
  if (ext == ".vtu") return "vtu";
  if (ext == ".msh") return "gmsh";
  if (ext == ".mesh") return "medit";
  if (ext == ".inp") return "abaqus";
  if (ext == ".e" || ext == ".exo" || ext == ".ex2") return "exodus";
  if (ext == ".obj") return "obj";
  if (ext == ".off") return "off";
  if (ext == ".ply") return "ply";
  if (ext == ".stl") return "stl";
  return "";
}

std::string with_commas(std::size_t n) {
  std::string s = std::to_string(n);
  for (int i = static_cast<int>(s.size()) - 3; i > 0; i -= 3) s.insert(static_cast<std::size_t>(i), ",");
  return s;
}

Fields filter_cells(const Fields& all, const std::vector<signed char>& kind, signed char keep) {
  Fields out;
  for (const auto& [name, values] : all) {
    std::vector<double>& o = out[name];
    for (std::size_t c = 0; c < kind.size() && c < values.size(); ++c)
      if (kind[c] == keep) o.push_back(values[c]);
  }
  return out;
}

// The quads and kept other cells of a file with hexes, in file order, with their field values.
OtherCells kept_other_cells(const RawMesh& raw) {
  OtherCells o;
  std::size_t quad = 0, other = 0;
  bool interleaved = false, seen_other = false;
  for (signed char k : raw.cell_kind) {
    if (k == 1) {
      o.add(9, raw.quads[quad++].data(), 4);
    } else if (k == 2) {
      o.add(raw.kept_other.types[other], raw.kept_other.cell(other), raw.kept_other.cell_size(other));
      ++other;
    }
    if (k == 1 || k == 2) seen_other = true;
    else if (k == 0 && seen_other) interleaved = true;
  }
  if (o.empty()) return o;
  for (const auto& [name, values] : raw.cell_fields) {
    std::vector<double>& v = o.fields[name];
    for (std::size_t c = 0; c < raw.cell_kind.size(); ++c)
      if (raw.cell_kind[c] == 1 || raw.cell_kind[c] == 2) v.push_back(values[c]);
  }
  if (interleaved)
    for (signed char k : raw.cell_kind)
      if (k == 0 || k == 1 || k == 2) o.order.push_back(k == 0 ? 0 : 1);
  return o;
}

// Every cell of a hex mesh with other cells, in output order, with merged cell fields (a field
// missing on one side is 0 there).
io::MixedCells mixed_cells(const HexMesh& mesh, const Fields& hex_fields, bool with_fields) {
  const OtherCells& o = mesh.other_cells();
  io::MixedCells m;
  const std::size_t nh = mesh.num_hexes(), no = o.size();
  std::vector<signed char> order = o.order;
  std::size_t order_hexes = 0;
  for (signed char k : order) order_hexes += k == 0;
  if (order.size() != nh + no || order_hexes != nh) {
    order.assign(nh, 0);
    order.resize(nh + no, 1);
  }
  m.types.reserve(nh + no);
  m.conn.reserve(nh * 8 + o.connectivity.size());
  std::vector<std::pair<signed char, std::size_t>> source;  // (kind, index) of each output cell
  source.reserve(nh + no);
  std::size_t h = 0, c = 0;
  for (signed char k : order) {
    if (k == 0) {
      m.types.push_back(12);
      m.conn.insert(m.conn.end(), mesh.hex(static_cast<int>(h)).begin(), mesh.hex(static_cast<int>(h)).end());
      source.emplace_back(0, h++);
    } else {
      m.types.push_back(o.types[c]);
      m.conn.insert(m.conn.end(), o.cell(c), o.cell(c) + o.cell_size(c));
      source.emplace_back(1, c++);
    }
    m.offsets.push_back(static_cast<int>(m.conn.size()));
  }
  if (!with_fields) return m;
  std::vector<std::string> names;
  for (const auto& f : hex_fields) names.push_back(f.first);
  for (const auto& f : o.fields)
    if (!hex_fields.count(f.first)) names.push_back(f.first);
  for (const std::string& name : names) {
    const auto hi = hex_fields.find(name);
    const auto oi = o.fields.find(name);
    const std::vector<double>* hv = hi == hex_fields.end() ? nullptr : &hi->second;
    const std::vector<double>* ov = oi == o.fields.end() ? nullptr : &oi->second;
    std::vector<double>& v = m.cell_fields[name];
    v.reserve(nh + no);
    for (const auto& [kind, i] : source) {
      const std::vector<double>* src = kind == 0 ? hv : ov;
      v.push_back(src && i < src->size() ? (*src)[i] : 0.0);
    }
  }
  return m;
}

}  // namespace

namespace io {

RawMesh read_raw(const std::string& format, const std::string& path, std::string_view data) {
  if (data.empty()) throw ParseError(path, 1, "empty file");
  clear_checked_count();
  try {
    if (format == "vtk-legacy") return read_vtk_legacy(path, data);
    if (format == "vtu") return read_vtu(path, data);
    if (format == "gmsh") return read_gmsh(path, data);
    if (format == "medit") return looks_like_mfem(data) ? read_mfem(path, data) : read_medit(path, data);
    if (format == "mfem") return read_mfem(path, data);
    if (format == "abaqus") return read_abaqus(path, data);
    if (format == "exodus") return read_exodus(path, data);
    if (format == "obj" || format == "off" || format == "ply") return read_surface(path, data);
    if (format == "stl")
      throw IoError(path + ": .stl holds triangles, not quads or hexes; it is read only as a "
                           "target surface (--surface) and written as a quad surface's triangles");
  } catch (const std::bad_alloc&) {
    const std::string count = last_checked_count();
    throw ParseError(path, -1, "out of memory reading " + (count.empty() ? std::string("the file") : count) +
                                   " (" + std::to_string(data.size()) + " bytes of file)");
  }
  throw IoError(path + ": unknown mesh format '" + format + "'");
}

}  // namespace io

bool is_supported_extension(const std::string& path) {
  return !format_of(io::extension_of(path)).empty();
}

bool extension_holds_hexes(const std::string& path) {
  const std::string e = io::extension_of(path);
  return e == ".vtk" || e == ".vtu" || e == ".msh" || e == ".mesh" || e == ".inp" || e == ".e" ||
         e == ".exo" || e == ".ex2";
}

bool extension_holds_other_cells(const std::string& path) {
  const std::string e = io::extension_of(path);
  return e == ".vtk" || e == ".vtu" || e == ".inp" || e == ".mesh" || e == ".e" || e == ".exo" ||
         e == ".ex2";
}

ReadResult read_mesh(const std::string& path, const ReadOptions& options) {
  const std::string ext = io::extension_of(path);
  const std::string format = format_of(ext);
  if (format.empty())
    throw IoError(path + ": unknown mesh format '" + ext +
                  "' (known: .vtk .vtu .msh .mesh .inp .e .exo .ex2 .obj .off .ply .stl)");
  const io::FileBytes file(path);
  const std::string_view data = file.view();
  RawMesh raw = io::read_raw(format, path, data);

  ReadResult r;
  // .mesh is MEDIT's extension and MFEM's: the first line tells them apart.
  r.format = format == "medit" && io::looks_like_mfem(data) ? "mfem" : format;
  r.warnings = raw.warnings;
  for (const auto& [name, values] : raw.cell_fields)
    if (values.size() != raw.num_cells())
      throw ParseError(path, -1, "cell field '" + name + "' has " + std::to_string(values.size()) +
                                     " values for " + std::to_string(raw.num_cells()) + " cells");
  for (const auto& [name, values] : raw.point_fields)
    if (values.size() != raw.points.size())
      throw ParseError(path, -1, "point field '" + name + "' has " + std::to_string(values.size()) +
                                     " values for " + std::to_string(raw.points.size()) + " points");

  const bool hex = !raw.hexes.empty();
  if (!hex && raw.quads.empty()) {
    std::string what = raw.num_cells() == 0 ? std::string("no cells")
                                            : with_commas(raw.num_cells()) + " cells, none of them";
    throw MeshError(path + ": no hexahedra or quadrilaterals (" + what +
                    (raw.num_cells() == 0 ? ")" : " a hex or quad)"));
  }
  // Everything not kept, in one warning.
  const bool keep_others = hex && options.keep_other_cells;
  std::map<std::string, std::size_t> dropped = keep_others ? raw.unkept_other : raw.other_cells;
  if (hex && !keep_others && !raw.quads.empty()) dropped["quad"] += raw.quads.size();
  if (!dropped.empty()) {
    std::size_t total = 0;
    std::string parts;
    for (const auto& [name, count] : dropped) {
      total += count;
      parts += (parts.empty() ? "" : ", ") + with_commas(count) + " " + name;
    }
    r.warnings.push_back(path + ": kept " + with_commas(hex ? raw.hexes.size() : raw.quads.size()) +
                         (hex ? " hexes" : " quads") + ", dropped " + with_commas(total) +
                         " other cells (" + parts + ")");
  }

  ValidationOptions vopt = options.validation;
  if (vopt.source.empty()) vopt.source = path;
  if (hex) {
    r.kind = MeshKind::hex;
    r.hex = HexMesh(std::move(raw.points), std::move(raw.hexes));
    r.hex.point_fields() = std::move(raw.point_fields);
    r.hex.cell_fields() = filter_cells(raw.cell_fields, raw.cell_kind, 0);
    if (keep_others) r.hex.other_cells() = kept_other_cells(raw);
    if (options.validate) r.validation = validate(r.hex, vopt);
  } else {
    r.kind = MeshKind::quad;
    r.quad = QuadMesh(std::move(raw.points), std::move(raw.quads));
    r.quad.point_fields() = std::move(raw.point_fields);
    r.quad.cell_fields() = filter_cells(raw.cell_fields, raw.cell_kind, 1);
    if (options.validate) r.validation = validate(r.quad, vopt);
  }
  r.warnings.insert(r.warnings.end(), r.validation.warnings.begin(), r.validation.warnings.end());
  return r;
}

HexMesh read_hex_mesh(const std::string& path, const ReadOptions& options) {
  ReadResult r = read_mesh(path, options);
  if (r.kind != MeshKind::hex)
    throw MeshError(path + ": holds a quad surface (" + std::to_string(r.quad.num_quads()) +
                    " quads), not a hex mesh");
  return std::move(r.hex);
}

QuadMesh read_quad_mesh(const std::string& path, const ReadOptions& options) {
  ReadResult r = read_mesh(path, options);
  if (r.kind != MeshKind::quad)
    throw MeshError(path + ": holds a hex mesh (" + std::to_string(r.hex.num_hexes()) +
                    " hexes), not a quad surface");
  return std::move(r.quad);
}

namespace {
void write_view(const std::string& path, const io::MeshView& view, const WriteOptions& o) {
  const std::string ext = io::extension_of(path);
  const std::string format = format_of(ext);
  if (format.empty())
    throw IoError(path + ": unknown mesh format '" + ext +
                  "' (known: .vtk .vtu .msh .mesh .inp .e .exo .ex2 .obj .off .ply .stl)");
  if (o.gmsh_version != "2.2" && o.gmsh_version != "4.1")
    throw OptionsError("gmsh_version must be \"2.2\" or \"4.1\", not \"" + o.gmsh_version + "\"");
  if (format == "gmsh" && o.binary && o.gmsh_version != "4.1")
    throw OptionsError(path + ": binary .msh is written in version 4.1 only (--gmsh-version 4.1)");
  io::check_view(path, view);
  for (const Vec3& p : *view.points)
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z()))
      throw MeshError(path + ": cannot write: a vertex has a non-finite coordinate");
  io::WriteFlags f;
  f.binary = o.binary;
  f.vtk_legacy_51 = o.vtk_legacy_51;
  f.gmsh_version = o.gmsh_version;
  f.write_fields = o.write_fields;
  if (format == "vtk-legacy") io::write_vtk_legacy(path, view, f);
  else if (format == "vtu") io::write_vtu(path, view, f);
  else if (format == "gmsh") io::write_gmsh(path, view, f);
  else if (format == "medit") io::write_medit(path, view, f);
  else if (format == "abaqus") io::write_abaqus(path, view, f);
  else if (format == "exodus") io::write_exodus(path, view, f);
  else {
    if (view.hex())
      throw MeshError(path + ": " + format + " holds only surfaces; cannot write a hex mesh there");
    io::write_surface(path, view, f);
  }
}
}  // namespace

void write_mesh(const std::string& path, const HexMesh& mesh, const WriteOptions& options) {
  static const Fields none;
  io::MeshView v{&mesh.points(), mesh.hexes().empty() ? nullptr : mesh.hexes().data()->data(),
                 mesh.num_hexes(), 8, options.write_fields ? &mesh.point_fields() : &none,
                 options.write_fields ? &mesh.cell_fields() : &none};
  if (mesh.other_cells().empty()) return write_view(path, v, options);
  const std::string format = format_of(io::extension_of(path));
  if (!extension_holds_other_cells(path) && !format.empty())
    throw MeshError(path + ": cannot write the " + std::to_string(mesh.num_other_cells()) +
                    " non-hex cells (" + mesh.other_cells().describe() + ") to " + format +
                    "; write .vtk, .vtu, .inp, .mesh or .exo, or drop them (--drop-other-cells)");
  for (const auto& [name, values] : *v.cell_fields)
    if (values.size() != mesh.num_hexes())
      throw MeshError(path + ": cannot write: cell field '" + name + "' has " + std::to_string(values.size()) +
                      " values for " + std::to_string(mesh.num_hexes()) + " hexes");
  for (const auto& [name, values] : mesh.other_cells().fields)
    if (values.size() != mesh.num_other_cells())
      throw MeshError(path + ": cannot write: cell field '" + name + "' has " + std::to_string(values.size()) +
                      " values for " + std::to_string(mesh.num_other_cells()) + " non-hex cells");
  const io::MixedCells mixed = mixed_cells(mesh, *v.cell_fields, options.write_fields);
  v.mixed = &mixed;
  v.ncells = mixed.types.size();
  v.cells = nullptr;
  v.cell_fields = &mixed.cell_fields;
  write_view(path, v, options);
}

void write_mesh(const std::string& path, const QuadMesh& mesh, const WriteOptions& options) {
  static const Fields none;
  io::MeshView v{&mesh.points(), mesh.quads().empty() ? nullptr : mesh.quads().data()->data(),
                 mesh.num_quads(), 4, options.write_fields ? &mesh.point_fields() : &none,
                 options.write_fields ? &mesh.cell_fields() : &none};
  write_view(path, v, options);
}

}  // namespace hexflow

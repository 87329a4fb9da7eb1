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
  if (ext == ".obj") return "obj";
  if (ext == ".off") return "off";
  if (ext == ".ply") return "ply";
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

}  // namespace

namespace io {

RawMesh read_raw(const std::string& format, const std::string& path, std::string_view data) {
  if (data.empty()) throw ParseError(path, 1, "empty file");
  clear_checked_count();
  try {
    if (format == "vtk-legacy") return read_vtk_legacy(path, data);
    if (format == "vtu") return read_vtu(path, data);
    if (format == "gmsh") return read_gmsh(path, data);
    if (format == "medit") return read_medit(path, data);
    if (format == "obj" || format == "off" || format == "ply") return read_surface(path, data);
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
  return e == ".vtk" || e == ".vtu" || e == ".msh" || e == ".mesh";
}

ReadResult read_mesh(const std::string& path, const ReadOptions& options) {
  const std::string ext = io::extension_of(path);
  const std::string format = format_of(ext);
  if (format.empty())
    throw IoError(path + ": unknown mesh format '" + ext +
                  "' (known: .vtk .vtu .msh .mesh .obj .off .ply)");
  RawMesh raw = io::read_raw(format, path, io::read_whole_file(path));

  ReadResult r;
  r.format = format;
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
  std::map<std::string, std::size_t> dropped = raw.other_cells;
  if (hex && !raw.quads.empty()) dropped["quad"] += raw.quads.size();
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
                  "' (known: .vtk .vtu .msh .mesh .obj .off .ply)");
  if (o.gmsh_version != "2.2" && o.gmsh_version != "4.1")
    throw OptionsError("gmsh_version must be \"2.2\" or \"4.1\", not \"" + o.gmsh_version + "\"");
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

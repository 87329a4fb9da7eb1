// .obj .off .ply quad surfaces through OpenMesh.
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <filesystem>

#include "mesh/io/atomic_file.h"
#include "mesh/io/io_detail.h"
#include "mesh/io/openmesh_detail.h"

namespace hexflow::io {

RawMesh read_openmesh(const std::string& path) {
  silence_openmesh();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw IoError(path + ": cannot open for reading");
  if (std::filesystem::file_size(path, ec) == 0) throw ParseError(path, 1, "empty file");
  OmMesh om;
  OpenMesh::IO::Options opt;
  if (!OpenMesh::IO::read_mesh(om, path, opt))
    throw ParseError(path, -1, "OpenMesh could not read it as " + extension_of(path).substr(1) +
                                   " (malformed or truncated)");
  RawMesh m;
  m.points.reserve(om.n_vertices());
  for (auto v : om.vertices()) {
    const auto& p = om.point(v);
    const Vec3 x(p[0], p[1], p[2]);
    if (!x.allFinite())
      throw ParseError(path, -1, "vertex " + std::to_string(v.idx()) + " has a non-finite coordinate");
    m.points.push_back(x);
  }
  for (auto f : om.faces()) {
    Quad q{};
    int k = 0;
    for (auto v : om.fv_range(f)) {
      if (k < 4) q[k] = v.idx();
      ++k;
    }
    if (k == 4) m.add_quad(q);
    else m.add_other(k == 3 ? "triangle" : "polygon");
  }
  if (m.points.empty() && om.n_faces() == 0)
    throw ParseError(path, -1, "no vertices and no faces (malformed or truncated)");
  return m;
}

void write_openmesh(const std::string& path, const MeshView& m, const WriteFlags& f) {
  silence_openmesh();
  std::vector<Quad> quads(m.ncells);
  for (std::size_t c = 0; c < m.ncells; ++c)
    for (int k = 0; k < 4; ++k) quads[c][k] = m.cell(c, k);
  const OmMesh om = to_openmesh(QuadMesh(*m.points, quads), path);
  OpenMesh::IO::Options opt;
  if (f.binary && extension_of(path) == ".ply") opt += OpenMesh::IO::Options::Binary;
  write_atomically_to_path(path, [&](const std::string& tmp) {
    if (!OpenMesh::IO::write_mesh(om, tmp, opt, 17)) throw IoError(path + ": OpenMesh could not write it");
  });
}

}  // namespace hexflow::io

#include "flow/interior_relaxation.h"

#include <cmath>
#include <string>

#include "mesh/errors.h"

namespace hexflow {

Vec3 hex_ring_mass_centre(const HexMesh& mesh, int v) {
  const HexTopology& t = mesh.topology();
  Vec3 weighted = Vec3::Zero(), plain = Vec3::Zero();
  double total = 0;
  int n = 0;
  for (int h : t.vertex_hexes.row(v)) {
    const std::array<Vec3, 8> p = hex_points(mesh, h);
    Vec3 c = Vec3::Zero();
    for (const Vec3& q : p) c += q;
    c *= 0.125;
    const double w = std::abs(hex_volume(p));
    weighted += w * c;
    plain += c;
    total += w;
    ++n;
  }
  if (n == 0) return mesh.point(v);
  if (total > 0 && std::isfinite(total)) return weighted / total;
  return plain / n;
}

void InteriorRelaxationOptions::validate() const {
  if (!(step > 0 && step <= 1))
    throw OptionsError("interior relaxation: step must be in (0, 1], got " + std::to_string(step));
  smart.validate();
}

MoveCounts interior_relaxation_step(HexMesh& mesh, const Csr& colouring,
                                    const InteriorRelaxationOptions& options) {
  const double step = options.step;
  const std::vector<Vec3>* offsets = options.offsets;
  return smart_sweep(
      mesh, colouring,
      [&](int v, Vec3& target) {
        const Vec3& x = mesh.point(v);
        Vec3 m = hex_ring_mass_centre(mesh, v);
        if (offsets) m -= (*offsets)[v];
        target = x + step * (m - x);
        return true;
      },
      options.smart);
}

std::vector<Vec3> grading_offsets(const HexMesh& mesh, const std::vector<int>& interior,
                                  int passes) {
  const HexTopology& t = mesh.topology();
  std::vector<Vec3> r(mesh.num_vertices(), Vec3::Zero());
  std::vector<char> in(mesh.num_vertices(), 0);
  for (int v : interior) in[v] = 1;
  const int n = static_cast<int>(interior.size());
#pragma omp parallel for schedule(static) if (n > 2048)
  for (int i = 0; i < n; ++i) {
    const int v = interior[i];
    r[v] = hex_ring_mass_centre(mesh, v) - mesh.point(v);
  }
  std::vector<Vec3> next = r;
  for (int pass = 0; pass < passes; ++pass) {
#pragma omp parallel for schedule(static) if (n > 2048)
    for (int i = 0; i < n; ++i) {
      const int v = interior[i];
      Vec3 sum = r[v];
      int count = 1;
      for (int u : t.vertex_vertices.row(v))
        if (in[u]) {
          sum += r[u];
          ++count;
        }
      next[v] = sum / count;
    }
    r.swap(next);
  }
  return r;
}

std::vector<int> interior_vertices(const HexMesh& mesh) {
  const HexTopology& t = mesh.topology();
  std::vector<int> out;
  for (std::size_t v = 0; v < mesh.num_vertices(); ++v)
    if (!t.is_boundary_vertex[v] && t.vertex_hexes.size(v) > 0) out.push_back(static_cast<int>(v));
  return out;
}

}  // namespace hexflow

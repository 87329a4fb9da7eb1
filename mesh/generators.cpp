// Deterministic sample meshes (mesh/generators.h).
#include "mesh/generators.h"

#include <algorithm>
#include <cctype>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include "mesh/errors.h"

namespace hexflow {

namespace {

constexpr double kPi = 3.14159265358979323846;

void require(bool ok, const std::string& what) {
  if (!ok) throw OptionsError(what);
}

// The boundary points of the (n+1)^3 cube lattice and its 6 n^2 outward quads.
struct CubeLattice {
  int n = 0;
  std::vector<std::array<int, 3>> coords;  // surface vertex -> lattice (i, j, k)
  std::vector<int> id;                     // lattice index -> surface vertex or -1
  std::vector<Quad> quads;                 // counter-clockwise seen from outside
  int lattice_index(int i, int j, int k) const { return i + (n + 1) * (j + (n + 1) * k); }
};

CubeLattice cube_lattice(int n) {
  CubeLattice L;
  L.n = n;
  L.id.assign(static_cast<std::size_t>(n + 1) * (n + 1) * (n + 1), -1);
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        const bool on = i == 0 || i == n || j == 0 || j == n || k == 0 || k == n;
        if (!on) continue;
        L.id[L.lattice_index(i, j, k)] = static_cast<int>(L.coords.size());
        L.coords.push_back({i, j, k});
      }
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;  // e_b x e_c = e_a
    for (int s : {0, n})
      for (int v = 0; v < n; ++v)
        for (int u = 0; u < n; ++u) {
          const int uv[4][2] = {{u, v}, {u + 1, v}, {u + 1, v + 1}, {u, v + 1}};
          Quad q;
          for (int m = 0; m < 4; ++m) {
            std::array<int, 3> ijk;
            ijk[a] = s;
            ijk[b] = uv[m][0];
            ijk[c] = uv[m][1];
            q[m] = L.id[L.lattice_index(ijk[0], ijk[1], ijk[2])];
          }
          if (s == 0) q = {q[0], q[3], q[2], q[1]};
          L.quads.push_back(q);
        }
  }
  return L;
}

// Hex mesh of the grid with the given vertex coordinates along each axis.
HexMesh grid_from_coords(const std::vector<double>& xs, const std::vector<double>& ys,
                         const std::vector<double>& zs) {
  const int nx = static_cast<int>(xs.size()) - 1, ny = static_cast<int>(ys.size()) - 1,
            nz = static_cast<int>(zs.size()) - 1;
  std::vector<Vec3> pts;
  pts.reserve(xs.size() * ys.size() * zs.size());
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) pts.emplace_back(xs[i], ys[j], zs[k]);
  auto vid = [&](int i, int j, int k) { return i + (nx + 1) * (j + (ny + 1) * k); };
  std::vector<Hex> hexes;
  hexes.reserve(static_cast<std::size_t>(nx) * ny * nz);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        hexes.push_back({vid(i, j, k), vid(i + 1, j, k), vid(i + 1, j + 1, k), vid(i, j + 1, k),
                         vid(i, j, k + 1), vid(i + 1, j, k + 1), vid(i + 1, j + 1, k + 1),
                         vid(i, j + 1, k + 1)});
  return HexMesh(std::move(pts), std::move(hexes));
}

std::vector<double> linspace(double a, double b, int n) {
  std::vector<double> v(n + 1);
  for (int i = 0; i <= n; ++i) v[i] = a + (b - a) * i / n;
  v[n] = b;
  return v;
}

// ---- voxel solids: cells of a regular grid, cleaned so that the boundary is a manifold ----

struct VoxelGrid {
  int nx, ny, nz;
  Vec3 lo;
  double h;
  std::vector<char> occ;  // cell (i,j,k) at i + nx (j + ny k)
  int cell(int i, int j, int k) const { return i + nx * (j + ny * k); }
  bool in(int i, int j, int k) const {
    if (i < 0 || j < 0 || k < 0 || i >= nx || j >= ny || k >= nz) return false;
    return occ[cell(i, j, k)] != 0;
  }
};

// Out-cells not connected to the grid's border (enclosed voids) become in-cells.
void fill_voids(VoxelGrid& g) {
  std::vector<char> reached(g.occ.size(), 0);
  std::vector<int> stack;
  auto push = [&](int i, int j, int k) {
    if (i < 0 || j < 0 || k < 0 || i >= g.nx || j >= g.ny || k >= g.nz) return;
    const int c = g.cell(i, j, k);
    if (g.occ[c] || reached[c]) return;
    reached[c] = 1;
    stack.push_back(c);
  };
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i)
        if (i == 0 || j == 0 || k == 0 || i == g.nx - 1 || j == g.ny - 1 || k == g.nz - 1)
          push(i, j, k);
  while (!stack.empty()) {
    const int c = stack.back();
    stack.pop_back();
    const int i = c % g.nx, j = (c / g.nx) % g.ny, k = c / (g.nx * g.ny);
    push(i - 1, j, k); push(i + 1, j, k); push(i, j - 1, k);
    push(i, j + 1, k); push(i, j, k - 1); push(i, j, k + 1);
  }
  for (std::size_t c = 0; c < g.occ.size(); ++c)
    if (!reached[c]) g.occ[c] = 1;
}

// Within a 2x2x2 block (bit b = dx + 2 dy + 4 dz), are the cells with occupancy `value`
// face-connected?
bool block_connected(unsigned mask, bool value) {
  unsigned set = value ? mask : (~mask & 0xFFu);
  if (set == 0) return true;
  unsigned seen = set & (~set + 1);  // lowest bit
  for (bool grew = true; grew;) {
    grew = false;
    for (int b = 0; b < 8; ++b) {
      if (!(seen >> b & 1u)) continue;
      for (int axis : {1, 2, 4}) {
        const int nb = b ^ axis;
        if ((set >> nb & 1u) && !(seen >> nb & 1u)) {
          seen |= 1u << nb;
          grew = true;
        }
      }
    }
  }
  return seen == set;
}

// Adds cells (add = true) or removes them until no grid edge has a diagonal (in, out, in, out)
// pattern around it and no grid vertex has a disconnected in- or out-set: then the boundary faces
// form a 2-manifold. A bad 2x2x2 block is made all-in (add) or all-out (remove).
void make_manifold(VoxelGrid& g, bool add = true) {
  for (bool changed = true; changed;) {
    changed = false;
    for (int k = 0; k + 1 < g.nz; ++k)
      for (int j = 0; j + 1 < g.ny; ++j)
        for (int i = 0; i + 1 < g.nx; ++i) {
          unsigned mask = 0;
          for (int b = 0; b < 8; ++b)
            if (g.in(i + (b & 1), j + (b >> 1 & 1), k + (b >> 2 & 1))) mask |= 1u << b;
          if (mask == 0 || mask == 0xFFu) continue;
          bool bad = !block_connected(mask, true) || !block_connected(mask, false);
          // Edges of the block's centre lines: for each axis, the four cells around the
          // central edge are the block itself seen along that axis (two such rings per axis
          // within the block: the block holds exactly one central edge per axis).
          for (int axis = 0; axis < 3 && !bad; ++axis)
            for (int side = 0; side < 2 && !bad; ++side) {
              // cells of the block with bit `axis` == side, in cyclic order around the edge
              const int a1 = 1 << ((axis + 1) % 3), a2 = 1 << ((axis + 2) % 3);
              const int base = side << axis;
              const int ring[4] = {base, base | a1, base | a1 | a2, base | a2};
              const bool c0 = mask >> ring[0] & 1u, c1 = mask >> ring[1] & 1u,
                         c2 = mask >> ring[2] & 1u, c3 = mask >> ring[3] & 1u;
              if (c0 == c2 && c1 == c3 && c0 != c1) bad = true;
            }
          if (!bad) continue;
          for (int b = 0; b < 8; ++b)
            g.occ[g.cell(i + (b & 1), j + (b >> 1 & 1), k + (b >> 2 & 1))] = add ? 1 : 0;
          changed = true;
        }
  }
}

// Keeps the largest face-connected component of in-cells.
void keep_largest_component(VoxelGrid& g) {
  std::vector<int> comp(g.occ.size(), -1);
  std::vector<int> sizes, stack;
  for (std::size_t c0 = 0; c0 < g.occ.size(); ++c0) {
    if (!g.occ[c0] || comp[c0] >= 0) continue;
    const int id = static_cast<int>(sizes.size());
    sizes.push_back(0);
    comp[c0] = id;
    stack.push_back(static_cast<int>(c0));
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      ++sizes[id];
      const int i = c % g.nx, j = (c / g.nx) % g.ny, k = c / (g.nx * g.ny);
      const int nb[6][3] = {{i - 1, j, k}, {i + 1, j, k}, {i, j - 1, k},
                            {i, j + 1, k}, {i, j, k - 1}, {i, j, k + 1}};
      for (const auto& q : nb)
        if (g.in(q[0], q[1], q[2])) {
          const int d = g.cell(q[0], q[1], q[2]);
          if (comp[d] < 0) {
            comp[d] = id;
            stack.push_back(d);
          }
        }
    }
  }
  if (sizes.empty()) return;
  const int best = static_cast<int>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
  for (std::size_t c = 0; c < g.occ.size(); ++c)
    if (g.occ[c] && comp[c] != best) g.occ[c] = 0;
}

HexMesh voxel_mesh(const VoxelGrid& g) {
  const int vx = g.nx + 1, vy = g.ny + 1, vz = g.nz + 1;
  std::vector<int> vid(static_cast<std::size_t>(vx) * vy * vz, -1);
  auto lat = [&](int i, int j, int k) { return i + vx * (j + vy * k); };
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i)
        if (g.in(i, j, k))
          for (int b = 0; b < 8; ++b) vid[lat(i + (b & 1), j + (b >> 1 & 1), k + (b >> 2 & 1))] = 0;
  std::vector<Vec3> pts;
  for (int k = 0; k < vz; ++k)
    for (int j = 0; j < vy; ++j)
      for (int i = 0; i < vx; ++i)
        if (vid[lat(i, j, k)] == 0) {
          vid[lat(i, j, k)] = static_cast<int>(pts.size());
          pts.push_back(g.lo + g.h * Vec3(i, j, k));
        }
  std::vector<Hex> hexes;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i)
        if (g.in(i, j, k))
          hexes.push_back({vid[lat(i, j, k)], vid[lat(i + 1, j, k)], vid[lat(i + 1, j + 1, k)],
                           vid[lat(i, j + 1, k)], vid[lat(i, j, k + 1)],
                           vid[lat(i + 1, j, k + 1)], vid[lat(i + 1, j + 1, k + 1)],
                           vid[lat(i, j + 1, k + 1)]});
  return HexMesh(std::move(pts), std::move(hexes));
}

// Corner test for pillowed solids: all eight corners of the cell centred at c satisfy inside().
template <class Inside>
bool all_corners(const Vec3& c, double h, Inside inside) {
  for (int b = 0; b < 8; ++b) {
    const Vec3 x = c + 0.5 * h * Vec3((b & 1) ? 1 : -1, (b & 2) ? 1 : -1, (b & 4) ? 1 : -1);
    if (!inside(x)) return false;
  }
  return true;
}

// The grid cells whose centres are inside (plus cells added where the boundary would be
// non-manifold). With pillow: the cells whose eight corners are all inside (cells removed, not
// added, where the boundary would be non-manifold), with a zero-thickness buffer layer
// (add_boundary_layer) on their boundary.
template <class Inside>
HexMesh voxel_solid(const Vec3& box_lo, const Vec3& box_hi, double h, Inside inside,
                    bool pillow = false) {
  VoxelGrid g;
  // Two cells of margin on each side so that cells added by make_manifold stay in the grid.
  g.lo = box_lo - Vec3::Constant(2 * h);
  const Vec3 ext = box_hi - box_lo;
  g.nx = static_cast<int>(std::ceil(ext.x() / h)) + 4;
  g.ny = static_cast<int>(std::ceil(ext.y() / h)) + 4;
  g.nz = static_cast<int>(std::ceil(ext.z() / h)) + 4;
  g.h = h;
  g.occ.assign(static_cast<std::size_t>(g.nx) * g.ny * g.nz, 0);
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const Vec3 c = g.lo + h * Vec3(i + 0.5, j + 0.5, k + 0.5);
        g.occ[g.cell(i, j, k)] = (pillow ? all_corners(c, h, inside) : inside(c)) ? 1 : 0;
      }
  fill_voids(g);
  make_manifold(g, !pillow);
  keep_largest_component(g);
  HexMesh mesh = voxel_mesh(g);
  if (mesh.num_hexes() == 0) throw OptionsError("the solid contains no grid cell (spacing too large?)");
  return pillow ? add_boundary_layer(mesh) : mesh;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

Rng::Rng(std::uint64_t seed) : state_(seed) {}

std::uint64_t Rng::next() {
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double Rng::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

double Rng::normal() {
  const double u1 = 1.0 - uniform();  // (0, 1]
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

QuadMesh make_cube_sphere(int n, double radius) {
  require(n >= 1, "make_cube_sphere: n must be >= 1 (got " + std::to_string(n) + ")");
  require(radius > 0, "make_cube_sphere: radius must be > 0");
  CubeLattice L = cube_lattice(n);
  std::vector<Vec3> pts(L.coords.size());
  for (std::size_t v = 0; v < pts.size(); ++v) {
    Vec3 p;
    for (int a = 0; a < 3; ++a) p[a] = std::tan(0.25 * kPi * (2.0 * L.coords[v][a] / n - 1.0));
    pts[v] = radius * p.normalized();
  }
  return QuadMesh(std::move(pts), std::move(L.quads));
}

QuadMesh make_cube_surface(int n, double side) {
  require(n >= 1, "make_cube_surface: n must be >= 1 (got " + std::to_string(n) + ")");
  require(side > 0, "make_cube_surface: side must be > 0");
  CubeLattice L = cube_lattice(n);
  std::vector<Vec3> pts(L.coords.size());
  for (std::size_t v = 0; v < pts.size(); ++v)
    for (int a = 0; a < 3; ++a) pts[v][a] = side * (static_cast<double>(L.coords[v][a]) / n - 0.5);
  return QuadMesh(std::move(pts), std::move(L.quads));
}

void add_normal_noise(QuadMesh& mesh, double sigma, double scale, std::uint64_t seed) {
  const std::vector<Vec3> normals = vertex_normals(mesh);
  Rng rng(seed);
  for (std::size_t v = 0; v < mesh.num_vertices(); ++v)
    mesh.points()[v] += sigma * scale * rng.normal() * normals[v];
}

void add_normal_noise(QuadMesh& mesh, double sigma, std::uint64_t seed) {
  if (mesh.num_vertices() == 0) return;
  Vec3 c = Vec3::Zero();
  for (const Vec3& p : mesh.points()) c += p;
  c /= static_cast<double>(mesh.num_vertices());
  double r = 0;
  for (const Vec3& p : mesh.points()) r += (p - c).norm();
  r /= static_cast<double>(mesh.num_vertices());
  add_normal_noise(mesh, sigma, r, seed);
}

HexMesh make_grid(int nx, int ny, int nz, const Vec3& lo, const Vec3& hi) {
  require(nx >= 1 && ny >= 1 && nz >= 1, "make_grid: cell counts must be >= 1");
  require((hi - lo).minCoeff() > 0, "make_grid: hi must exceed lo on every axis");
  return grid_from_coords(linspace(lo.x(), hi.x(), nx), linspace(lo.y(), hi.y(), ny),
                          linspace(lo.z(), hi.z(), nz));
}

void perturb_interior(HexMesh& mesh, double fraction, std::uint64_t seed) {
  const HexTopology& t = mesh.topology();
  std::vector<Vec3>& p = mesh.points();
  std::vector<Vec3> moved = p;
  Rng rng(seed);
  for (std::size_t v = 0; v < p.size(); ++v) {
    if (t.is_boundary_vertex[v] || t.vertex_vertices.size(v) == 0) continue;
    double h = std::numeric_limits<double>::max();
    for (int w : t.vertex_vertices.row(v)) h = std::min(h, (p[w] - p[v]).norm());
    Vec3 d;
    for (int a = 0; a < 3; ++a) d[a] = (2 * rng.uniform() - 1) * fraction * h;
    moved[v] = p[v] + d;
  }
  p.swap(moved);
}

void perturb_interior_by_mean_edge(HexMesh& mesh, double fraction, std::uint64_t seed) {
  require(fraction >= 0, "perturb_interior_by_mean_edge: fraction must be >= 0");
  const HexTopology& t = mesh.topology();
  std::vector<Vec3>& p = mesh.points();
  std::vector<Vec3> moved = p;
  Rng rng(seed);
  for (std::size_t v = 0; v < p.size(); ++v) {
    if (t.is_boundary_vertex[v] || t.vertex_vertices.size(v) == 0) continue;
    double sum = 0;
    for (int w : t.vertex_vertices.row(v)) sum += (p[w] - p[v]).norm();
    const double h = sum / static_cast<double>(t.vertex_vertices.size(v));
    Vec3 d;
    do {
      d = Vec3(rng.normal(), rng.normal(), rng.normal());
    } while (d.norm() < 1e-8);
    moved[v] = p[v] + (fraction * h / d.norm()) * d;
  }
  p.swap(moved);
}

void add_boundary_normal_noise(HexMesh& mesh, double sigma, double scale, std::uint64_t seed) {
  const QuadMesh surface = mesh.boundary_surface();
  const std::vector<Vec3> normals = vertex_normals(surface);
  const std::vector<int>& to_mesh = mesh.topology().surface_to_mesh;
  Rng rng(seed);
  for (std::size_t i = 0; i < normals.size(); ++i)
    mesh.points()[to_mesh[i]] += sigma * scale * rng.normal() * normals[i];
}

HexMesh make_ogrid_ball(int n, int shells, double radius) {
  require(n >= 1, "make_ogrid_ball: n must be >= 1");
  require(shells >= 1, "make_ogrid_ball: shells must be >= 1");
  require(radius > 0, "make_ogrid_ball: radius must be > 0");
  // Core half-side: cells near the face centres roughly cubic, corners well inside the sphere.
  const double a = std::min(0.5, 1.0 / (1.0 + 2.0 * shells / n)) * radius;
  std::vector<Vec3> pts;
  const int lat = n + 1;
  auto lidx = [&](int i, int j, int k) { return i + lat * (j + lat * k); };
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) pts.emplace_back(a * (2.0 * i / n - 1), a * (2.0 * j / n - 1),
                                                    a * (2.0 * k / n - 1));
  std::vector<Hex> hexes;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        hexes.push_back({lidx(i, j, k), lidx(i + 1, j, k), lidx(i + 1, j + 1, k),
                         lidx(i, j + 1, k), lidx(i, j, k + 1), lidx(i + 1, j, k + 1),
                         lidx(i + 1, j + 1, k + 1), lidx(i, j + 1, k + 1)});
  const CubeLattice L = cube_lattice(n);
  const int ns = static_cast<int>(L.coords.size());
  // layer_vertex(l, s): layer 0 is the core surface (lattice ids), layer l >= 1 new vertices.
  std::vector<int> layer0(ns);
  for (int s = 0; s < ns; ++s) layer0[s] = lidx(L.coords[s][0], L.coords[s][1], L.coords[s][2]);
  const int first_shell = static_cast<int>(pts.size());
  auto layer_vertex = [&](int l, int s) { return l == 0 ? layer0[s] : first_shell + (l - 1) * ns + s; };
  for (int l = 1; l <= shells; ++l) {
    const double t = static_cast<double>(l) / shells;
    for (int s = 0; s < ns; ++s) {
      const Vec3 core = pts[layer0[s]];
      const Vec3 sphere = radius * core.normalized();
      pts.push_back((1 - t) * core + t * sphere);
    }
  }
  for (int l = 0; l < shells; ++l)
    for (const Quad& q : L.quads)
      hexes.push_back({layer_vertex(l, q[0]), layer_vertex(l, q[1]), layer_vertex(l, q[2]),
                       layer_vertex(l, q[3]), layer_vertex(l + 1, q[0]), layer_vertex(l + 1, q[1]),
                       layer_vertex(l + 1, q[2]), layer_vertex(l + 1, q[3])});
  return HexMesh(std::move(pts), std::move(hexes));
}

HexMesh make_graded_grid(int n, double ratio) {
  require(n >= 1, "make_graded_grid: n must be >= 1");
  require(ratio > 0, "make_graded_grid: ratio must be > 0");
  std::vector<double> xs(n + 1, 0.0);
  const double q = n > 1 ? std::pow(ratio, 1.0 / (n - 1)) : 1.0;
  double w = 1;
  for (int i = 0; i < n; ++i, w *= q) xs[i + 1] = xs[i] + w;
  for (double& x : xs) x /= xs[n];
  xs[n] = 1.0;
  return grid_from_coords(xs, linspace(0, 1, n), linspace(0, 1, n));
}

void twist_about_z(HexMesh& mesh, double degrees) {
  if (mesh.num_vertices() == 0) return;
  Vec3 lo, hi;
  bounding_box(mesh.points(), lo, hi);
  const double cx = 0.5 * (lo.x() + hi.x()), cy = 0.5 * (lo.y() + hi.y());
  const double dz = hi.z() - lo.z();
  if (dz <= 0) return;
  for (Vec3& p : mesh.points()) {
    const double ang = degrees * kPi / 180.0 * (p.z() - lo.z()) / dz;
    const double c = std::cos(ang), s = std::sin(ang);
    const double x = p.x() - cx, y = p.y() - cy;
    p.x() = cx + c * x - s * y;
    p.y() = cy + s * x + c * y;
  }
}

HexMesh add_boundary_layer(const HexMesh& mesh) {
  const HexTopology& t = mesh.topology();
  std::vector<Vec3> pts = mesh.points();
  std::vector<int> twin(mesh.num_vertices(), -1);
  for (int v : t.boundary_vertices) {
    twin[v] = static_cast<int>(pts.size());
    pts.push_back(mesh.point(v));
  }
  std::vector<Hex> hexes = mesh.hexes();
  hexes.reserve(hexes.size() + t.boundary_faces.size());
  for (const Quad& q : t.boundary_faces)
    hexes.push_back({q[0], q[1], q[2], q[3], twin[q[0]], twin[q[1]], twin[q[2]], twin[q[3]]});
  return HexMesh(std::move(pts), std::move(hexes));
}

namespace {
// Newton steps from p onto phi = 0 along the gradient (step length capped at max_step).
Vec3 project_to_level_set(const std::vector<Atom>& atoms, double k, Vec3 p, int steps,
                          double max_step, double tol) {
  for (int it = 0; it < steps; ++it) {
    Vec3 g;
    const double f = molecule_level_set(atoms, k, p, &g);
    const double g2 = g.squaredNorm();
    if (g2 <= 1e-300) break;
    Vec3 step = -f / g2 * g;
    const double len = step.norm();
    if (len > max_step) step *= max_step / len;
    p += step;
    if (len < tol) break;
  }
  return p;
}
}  // namespace

HexMesh make_voxel_ball(int n, double radius, bool pillow) {
  require(n >= 2, "make_voxel_ball: n must be >= 2");
  require(radius > 0, "make_voxel_ball: radius must be > 0");
  const double h = 2 * radius / n;
  auto in_ball = [&](const Vec3& x) { return x.norm() < radius; };
  HexMesh mesh = voxel_solid(Vec3::Constant(-radius), Vec3::Constant(radius), h, in_ball, pillow);
  const HexTopology& t = mesh.topology();
  for (int v : t.boundary_vertices) {
    Vec3& p = mesh.points()[v];
    if (p.norm() > 0) p = radius * p.normalized();
  }
  return mesh;
}

HexMesh make_voxel_ball(int n, double radius) { return make_voxel_ball(n, radius, false); }

HexMesh make_box_hole(int n, int m, int nz, double hole_radius, double height) {
  require(n >= 1 && m >= 1 && nz >= 1, "make_box_hole: cell counts must be >= 1");
  require(hole_radius > 0 && hole_radius < 1, "make_box_hole: hole radius must be in (0, 1)");
  require(height > 0, "make_box_hole: height must be > 0");
  const int ring = 4 * n;
  const Vec3 corners[5] = {{1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, {-1, -1, 0}, {1, -1, 0}};
  std::vector<Vec3> plane;  // id s + ring * j
  for (int j = 0; j <= m; ++j) {
    const double t = static_cast<double>(j) / m;
    for (int s = 0; s < ring; ++s) {
      const int side = s / n;
      const double f = static_cast<double>(s % n) / n;
      const Vec3 sq = corners[side] + f * (corners[side + 1] - corners[side]);
      const double ang = -0.25 * kPi + 0.5 * kPi * s / n;
      const Vec3 hole(hole_radius * std::cos(ang), hole_radius * std::sin(ang), 0);
      plane.push_back((1 - t) * hole + t * sq);
    }
  }
  const int np = static_cast<int>(plane.size());
  std::vector<Vec3> pts;
  for (int k = 0; k <= nz; ++k)
    for (const Vec3& p : plane) pts.emplace_back(p.x(), p.y(), height * k / nz);
  auto vid = [&](int s, int j, int k) { return (s % ring) + ring * j + np * k; };
  std::vector<Hex> hexes;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < m; ++j)
      for (int s = 0; s < ring; ++s)
        hexes.push_back({vid(s, j, k), vid(s, j + 1, k), vid(s + 1, j + 1, k), vid(s + 1, j, k),
                         vid(s, j, k + 1), vid(s, j + 1, k + 1), vid(s + 1, j + 1, k + 1),
                         vid(s + 1, j, k + 1)});
  return HexMesh(std::move(pts), std::move(hexes));
}

// ---- molecules ----

void MoleculeOptions::validate() const {
  auto need = [](bool ok, const char* field, const std::string& problem, double got) {
    if (!ok) throw OptionsError("MoleculeOptions", field, problem + ", got " + option_value_text(got));
  };
  need(spacing > 0, "spacing", "must be > 0", spacing);
  need(blobbiness >= 0, "blobbiness", "must be >= 0", blobbiness);
  need(newton_steps >= 0, "newton_steps", "must be >= 0", newton_steps);
}

double molecule_level_set(const std::vector<Atom>& atoms, double k, const Vec3& x, Vec3* grad) {
  if (atoms.empty()) {
    if (grad) grad->setZero();
    return -std::numeric_limits<double>::max();
  }
  if (k <= 0) {
    double best = -std::numeric_limits<double>::max();
    Vec3 g = Vec3::Zero();
    for (const Atom& a : atoms) {
      const Vec3 d = x - a.centre;
      const double dist = d.norm();
      const double val = a.radius - dist;
      if (val > best) {
        best = val;
        g = dist > 0 ? Vec3(-d / dist) : Vec3::Zero();
      }
    }
    if (grad) *grad = g;
    return best;
  }
  // phi = ln(sum exp(e_a)) / k, e_a = -k (|x-c|^2 - r^2) / r^2, shifted by the largest e_a.
  double emax = -std::numeric_limits<double>::max();
  for (const Atom& a : atoms) {
    const double r2 = a.radius * a.radius;
    emax = std::max(emax, -k * ((x - a.centre).squaredNorm() - r2) / r2);
  }
  double sum = 0;
  Vec3 g = Vec3::Zero();
  for (const Atom& a : atoms) {
    const double r2 = a.radius * a.radius;
    const Vec3 d = x - a.centre;
    const double w = std::exp(-k * (d.squaredNorm() - r2) / r2 - emax);
    sum += w;
    g += w * (-2.0 / r2) * d;
  }
  if (grad) *grad = g / sum;
  return (emax + std::log(sum)) / k;
}

namespace {
// Projection can fold boundary quads where the closest points of neighbouring grid vertices
// cross (concave creases). A few rounds: every vertex of a folded quad (its normal against the
// grid face it came from) moves to the mean of its surface neighbours, projected onto phi = 0.
void unfold_boundary(HexMesh& mesh, const std::vector<Atom>& atoms, double k, double h, int steps) {
  const HexTopology& t = mesh.topology();
  // Built once: only the points change between rounds (refreshed from the mesh at each start).
  QuadMesh surf = mesh.boundary_surface();
  std::vector<Vec3> face_normal(t.surface_quads.size());
  for (std::size_t q = 0; q < face_normal.size(); ++q) face_normal[q] = quad_normal(surf, static_cast<int>(q));
  const QuadTopology& st = surf.topology();
  for (int round = 0; round < 20; ++round) {
    for (std::size_t i = 0; i < surf.num_vertices(); ++i) surf.points()[i] = mesh.point(t.surface_to_mesh[i]);
    std::vector<char> mark(surf.num_vertices(), 0);
    int folded = 0;
    for (std::size_t q = 0; q < surf.num_quads(); ++q) {
      const Quad& Q = surf.quad(static_cast<int>(q));
      bool bad = false;
      for (int c = 0; c < 4 && !bad; ++c) {
        const Vec3& p0 = surf.point(Q[c]);
        const Vec3 e1 = surf.point(Q[(c + 1) % 4]) - p0, e2 = surf.point(Q[(c + 3) % 4]) - p0;
        if (e1.cross(e2).dot(face_normal[q]) <= 0) bad = true;
      }
      if (!bad) continue;
      ++folded;
      for (int v : Q) mark[v] = 1;
    }
    if (folded == 0) return;
    for (std::size_t i = 0; i < mark.size(); ++i) {
      if (!mark[i]) continue;
      Vec3 avg = Vec3::Zero();
      for (int w : st.vertex_vertices.row(i)) avg += surf.point(w);
      avg /= static_cast<double>(st.vertex_vertices.size(i));
      mesh.points()[t.surface_to_mesh[i]] = project_to_level_set(atoms, k, avg, steps, 2 * h, 1e-12 * h);
    }
  }
}
}  // namespace

HexMesh make_molecule(const std::vector<Atom>& atoms, const MoleculeOptions& options) {
  options.validate();
  if (atoms.empty()) throw OptionsError("molecule: no atoms");
  for (const Atom& a : atoms)
    require(a.radius > 0 && a.centre.allFinite(), "molecule: atom with bad centre or radius");
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::max()), hi = -lo;
  for (const Atom& a : atoms) {
    lo = lo.cwiseMin(a.centre - Vec3::Constant(1.5 * a.radius));
    hi = hi.cwiseMax(a.centre + Vec3::Constant(1.5 * a.radius));
  }
  const double k = options.blobbiness;
  const double h = options.spacing;
  auto inside = [&](const Vec3& x) { return molecule_level_set(atoms, k, x) > 0; };
  HexMesh mesh = voxel_solid(lo, hi, h, inside, options.pillow);
  const HexTopology& t = mesh.topology();
  // Outward normals of the grid's boundary (pillow: the twins must move outward).
  std::vector<Vec3> normals;
  if (options.pillow) normals = vertex_normals(mesh.boundary_surface());
  for (int v : t.boundary_vertices) {
    const Vec3 start = mesh.points()[v];
    Vec3 p = project_to_level_set(atoms, k, start, options.newton_steps, 2 * h, 1e-12 * h);
    if (options.pillow) {
      // Closest point not outward enough: march along the normal to phi = 0 instead (bisection).
      const Vec3 n = normals[t.mesh_to_surface[v]];
      if ((p - start).dot(n) < 0.05 * h && molecule_level_set(atoms, k, start) > 0) {
        double a = 0, b = 3 * h;
        if (molecule_level_set(atoms, k, start + b * n) < 0) {
          for (int it = 0; it < 50; ++it) {
            const double m = 0.5 * (a + b);
            (molecule_level_set(atoms, k, start + m * n) > 0 ? a : b) = m;
          }
          p = start + 0.5 * (a + b) * n;
        }
      }
    }
    if ((p - start).norm() <= 3 * h) mesh.points()[v] = p;
  }
  if (options.pillow) unfold_boundary(mesh, atoms, k, h, options.newton_steps);
  return mesh;
}

std::vector<Atom> random_atoms(int count, std::uint64_t seed) {
  require(count >= 1, "random_atoms: count must be >= 1");
  Rng rng(seed);
  std::vector<Atom> atoms;
  atoms.push_back({Vec3::Zero(), 1.2 + 0.7 * rng.uniform()});
  while (static_cast<int>(atoms.size()) < count) {
    const int n = static_cast<int>(atoms.size());
    // Mostly extend the chain from one of the last three atoms; sometimes branch anywhere.
    int parent = rng.uniform() < 0.75 ? std::max(0, n - 1 - static_cast<int>(3 * rng.uniform()))
                                      : static_cast<int>(n * rng.uniform());
    parent = std::min(parent, n - 1);
    const double r = 1.2 + 0.7 * rng.uniform();
    Atom best{};
    bool found = false;
    for (int attempt = 0; attempt < 30 && !found; ++attempt) {
      Vec3 dir(rng.normal(), rng.normal(), rng.normal());
      if (dir.norm() < 1e-9) continue;
      dir.normalize();
      const double dist = (0.55 + 0.2 * rng.uniform()) * (atoms[parent].radius + r);
      const Vec3 c = atoms[parent].centre + dist * dir;
      bool ok = true;
      for (int i = 0; i < n && ok; ++i)
        if (i != parent && (atoms[i].centre - c).norm() < 0.7 * (atoms[i].radius + r)) ok = false;
      if (ok) {
        best = {c, r};
        found = true;
      }
    }
    if (!found) {  // crowded: place it beyond the parent, away from the centroid
      Vec3 centroid = Vec3::Zero();
      for (const Atom& a : atoms) centroid += a.centre;
      centroid /= n;
      Vec3 dir = atoms[parent].centre - centroid;
      if (dir.norm() < 1e-9) dir = Vec3::UnitX();
      best = {atoms[parent].centre + 0.7 * (atoms[parent].radius + r) * dir.normalized(), r};
    }
    atoms.push_back(best);
  }
  return atoms;
}

namespace {

double vdw_radius(std::string el) {
  el.erase(std::remove_if(el.begin(), el.end(), [](char c) { return !std::isalpha(static_cast<unsigned char>(c)); }),
           el.end());
  for (std::size_t i = 0; i < el.size(); ++i)
    el[i] = static_cast<char>(i == 0 ? std::toupper(static_cast<unsigned char>(el[i]))
                                     : std::tolower(static_cast<unsigned char>(el[i])));
  static const std::pair<const char*, double> table[] = {
      {"H", 1.20}, {"C", 1.70}, {"N", 1.55}, {"O", 1.52}, {"F", 1.47}, {"P", 1.80},
      {"S", 1.80}, {"Cl", 1.75}, {"Br", 1.85}, {"I", 1.98}, {"Na", 2.27}, {"K", 2.75},
      {"Mg", 1.73}, {"Ca", 2.31}, {"Fe", 1.94}, {"Zn", 1.39}, {"Se", 1.90}, {"Si", 2.10}};
  for (const auto& [name, r] : table)
    if (el == name) return r;
  return 1.70;
}

bool parse_double(const std::string& s, double& out) {
  const char* b = s.c_str();
  while (*b == ' ') ++b;
  char* e = nullptr;
  out = std::strtod(b, &e);
  if (e == b) return false;
  while (*e == ' ' || *e == '\r') ++e;
  return *e == '\0' && std::isfinite(out);
}

}  // namespace

std::vector<Atom> read_atoms(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError(path + ": cannot open");
  std::string ext = path.size() >= 4 ? path.substr(path.size() - 4) : "";
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  std::vector<Atom> atoms;
  std::string line;
  long lineno = 0;
  if (ext == ".pdb" || ext == ".ent") {
    while (std::getline(in, line)) {
      ++lineno;
      if (line.rfind("ATOM", 0) != 0 && line.rfind("HETATM", 0) != 0) continue;
      if (line.size() < 54) throw ParseError(path, lineno, "ATOM record shorter than 54 columns");
      Vec3 c;
      for (int a = 0; a < 3; ++a)
        if (!parse_double(line.substr(30 + 8 * a, 8), c[a]))
          throw ParseError(path, lineno, "bad coordinate '" + line.substr(30 + 8 * a, 8) + "'");
      std::string el = line.size() >= 78 ? line.substr(76, 2) : "";
      if (el.find_first_not_of(' ') == std::string::npos) el = line.substr(12, 2);
      atoms.push_back({c, vdw_radius(el)});
    }
  } else if (ext == ".xyz") {
    if (!std::getline(in, line)) throw ParseError(path, 1, "empty file");
    lineno = 1;
    double count_d;
    if (!parse_double(line, count_d) || count_d < 1 || count_d != std::floor(count_d))
      throw ParseError(path, 1, "first line must be the atom count");
    const long count = static_cast<long>(count_d);
    if (!std::getline(in, line)) throw ParseError(path, 2, "missing comment line");
    lineno = 2;
    while (static_cast<long>(atoms.size()) < count) {
      if (!std::getline(in, line))
        throw ParseError(path, lineno + 1, "expected " + std::to_string(count) + " atoms, found " +
                                               std::to_string(atoms.size()));
      ++lineno;
      std::istringstream ls(line);
      std::string el, xs, ys, zs;
      if (!(ls >> el >> xs >> ys >> zs)) throw ParseError(path, lineno, "expected 'element x y z'");
      Vec3 c;
      if (!parse_double(xs, c[0]) || !parse_double(ys, c[1]) || !parse_double(zs, c[2]))
        throw ParseError(path, lineno, "bad coordinate");
      atoms.push_back({c, vdw_radius(el)});
    }
  } else {
    throw IoError(path + ": unknown atom list format (expected .xyz or .pdb)");
  }
  if (atoms.empty()) throw ParseError(path, lineno, "no atoms");
  return atoms;
}

}  // namespace hexflow

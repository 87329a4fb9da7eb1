// Deterministic sample meshes (for tests, benchmarks and `hexflow generate`). The same arguments
// and seed give the same mesh on every machine (own RNG transforms, no std:: distributions).
// Orientation: hexes positively oriented, quads counter-clockwise seen from outside.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "mesh/hex_mesh.h"
#include "mesh/quad_mesh.h"

namespace hexflow {

// Deterministic random numbers: uniform in [0,1) and standard normal.
class Rng {
 public:
  explicit Rng(std::uint64_t seed);
  double uniform();
  double normal();
 private:
  std::uint64_t state_;
};

// Cube-sphere quad surface: each face of the cube split n x n, projected onto the sphere of
// `radius` centred at the origin; 6 n^2 quads, 6 n^2 + 2 vertices.
QuadMesh make_cube_sphere(int n, double radius);
// Axis-aligned cube surface of side `side` (centred at the origin), n x n quads per face.
QuadMesh make_cube_surface(int n, double side);
// Moves every vertex along its normal by sigma * r * N(0,1) (r = `scale`).
void add_normal_noise(QuadMesh& mesh, double sigma, std::uint64_t seed);

// Structured grid of nx*ny*nz hexes on the box [lo, hi].
HexMesh make_grid(int nx, int ny, int nz, const Vec3& lo, const Vec3& hi);
// Moves interior vertices by up to `fraction` of the local spacing (uniform in a cube).
void perturb_interior(HexMesh& mesh, double fraction, std::uint64_t seed);
// Adds noise along the boundary normals of a hex mesh (sigma relative to `scale`).
void add_boundary_normal_noise(HexMesh& mesh, double sigma, double scale, std::uint64_t seed);
// O-grid hex ball: a cube core of n^3 hexes and six shells of `shells` layers blended onto the
// sphere of `radius`; no hex has two boundary faces.
HexMesh make_ogrid_ball(int n, int shells, double radius);
// Graded (adaptive) grid on the unit cube: the cell size in x changes by `ratio` across the box.
HexMesh make_graded_grid(int n, double ratio);

}  // namespace hexflow

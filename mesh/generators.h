// Deterministic sample meshes (for tests, benchmarks and `hexflow generate`). The same arguments
// and seed give the same mesh on every machine (own RNG transforms, no std:: distributions).
// Orientation: hexes positively oriented, quads counter-clockwise seen from outside.
// Lengths are in the caller's units; invalid sizes throw OptionsError.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "mesh/hex_mesh.h"
#include "mesh/quad_mesh.h"

namespace hexflow {

// Deterministic random numbers: uniform in [0,1) and standard normal (splitmix64 sequence,
// Box-Muller transform; one normal() consumes two uniforms).
class Rng {
 public:
  explicit Rng(std::uint64_t seed);
  double uniform();
  double normal();
  std::uint64_t next();  // raw 64-bit value
 private:
  std::uint64_t state_;
};

// Cube-sphere quad surface: each face of the cube split n x n, projected onto the sphere of
// `radius` centred at the origin; 6 n^2 quads, 6 n^2 + 2 vertices. The cube lattice is warped by
// tan(pi/4 t) before projection (equal-angle cube sphere: more uniform quads).
QuadMesh make_cube_sphere(int n, double radius);
// Axis-aligned cube surface of side `side` (centred at the origin), n x n quads per face;
// 6 n^2 quads, 6 n^2 + 2 vertices.
QuadMesh make_cube_surface(int n, double side);
// Moves every vertex along its normal by sigma * r * N(0,1) (r = `scale`). Without `scale`, r is
// the mean distance of the vertices from their centroid (the radius, for a sphere).
void add_normal_noise(QuadMesh& mesh, double sigma, std::uint64_t seed);
void add_normal_noise(QuadMesh& mesh, double sigma, double scale, std::uint64_t seed);

// Structured grid of nx*ny*nz hexes on the box [lo, hi]; vertex (i,j,k) has id
// i + (nx+1) (j + (ny+1) k), hex (i,j,k) id i + nx (j + ny k).
HexMesh make_grid(int nx, int ny, int nz, const Vec3& lo, const Vec3& hi);
// Moves interior vertices by up to `fraction` of the local spacing (uniform in a cube); the local
// spacing of a vertex is its shortest edge. Neighbouring moves are independent, so a fraction of
// 0.3 already inverts some hexes (about 0.6 % of a 20^3 grid); 0.1 keeps a grid untangled.
void perturb_interior(HexMesh& mesh, double fraction, std::uint64_t seed);
// Moves each interior vertex by exactly fraction x its mean incident edge length, uniform direction.
void perturb_interior_by_mean_edge(HexMesh& mesh, double fraction, std::uint64_t seed);
// Adds noise along the boundary normals of a hex mesh (sigma relative to `scale`): every boundary
// vertex moves by sigma * scale * N(0,1) along its outward vertex normal.
void add_boundary_normal_noise(HexMesh& mesh, double sigma, double scale, std::uint64_t seed);
// O-grid hex ball: a cube core of n^3 hexes and six shells of `shells` layers blended onto the
// sphere of `radius`; no hex has two boundary faces. n^3 + 6 n^2 shells hexes. shells >= 1.
HexMesh make_ogrid_ball(int n, int shells, double radius);
// Graded (adaptive) grid on the unit cube: n^3 hexes, the cell size in x changes geometrically by
// `ratio` across the box (last cell / first cell = ratio), uniform in y and z.
HexMesh make_graded_grid(int n, double ratio);

// Twists a mesh about the vertical axis through the centre of its bounding box: a vertex at
// height z turns by degrees * (z - zmin) / (zmax - zmin) (positive: counter-clockwise from +z).
void twist_about_z(HexMesh& mesh, double degrees);

// Voxel ball: the cells of a regular grid of spacing 2 radius / n whose centres lie inside the
// sphere of `radius`, boundary vertices projected radially onto the sphere. This is what
// grid-based meshers produce: flat and inverted elements along the boundary.
HexMesh make_voxel_ball(int n, double radius);
// With pillow: the cells whose eight corners all lie inside the sphere, plus one buffer layer of
// hexes from that grid boundary to its radial projection onto the sphere (every boundary hex then
// has exactly one boundary face).
HexMesh make_voxel_ball(int n, double radius, bool pillow);

// Pillowing: a new layer of hexes on every boundary face. Each boundary vertex b gets a twin b'
// (appended after the existing vertices, in the order of topology().boundary_vertices); the hex
// on boundary face [q0 q1 q2 q3] is [q0 q1 q2 q3 q0' q1' q2' q3'], so the new boundary is the
// twins' surface. The twins start at the old positions (a layer of zero thickness): move them
// outward (e.g. onto a smooth surface) to give the layer its thickness. Fields are dropped.
HexMesh add_boundary_layer(const HexMesh& mesh);

// Box [-1,1]^2 x [0, height] with a cylindrical hole of `hole_radius` (< 1) along z: an O-grid of
// 4 n cells around the hole, m cells from the hole to the outer square, nz layers in z. Sharp
// feature edges at the box edges and the hole rims. 4 n m nz hexes.
HexMesh make_box_hole(int n, int m, int nz, double hole_radius, double height);

// An atom of a molecule: centre and radius (same length unit, e.g. angstrom).
struct Atom {
  Vec3 centre;
  double radius = 1.5;
};

// Molecule hex mesh (the paper's use case). The solid is {phi >= 0} with the blobby union
//   phi(x) = ln( sum_a exp(-k (|x - c_a|^2 - r_a^2) / r_a^2) ) / k      (blobbiness k > 0)
// or, with k = 0, the plain union max_a (r_a - |x - c_a|). The grid cells of spacing h whose
// centres lie in the solid are kept (largest face-connected component, cells added where the
// boundary would be non-manifold), then each boundary vertex is moved onto phi = 0 by Newton
// steps along the gradient. Gives the bad and inverted boundary elements of grid-based meshing.
// With pillow, the kept cells are those whose eight corners all lie in the solid (cells are
// removed, not added, where the boundary would be non-manifold), and one buffer layer
// (add_boundary_layer) joins their boundary to its projection onto phi = 0 (closest point, or
// along the grid's outward normal where the closest point is not outward), then up to 20 rounds
// move the vertices of folded boundary quads to the mean of their surface neighbours (projected
// again): the boundary hexes are then mostly thin or skewed rather than folded, as in grid-based
// meshers that pillow and smooth their surface.
struct MoleculeOptions {
  double spacing = 0.4;      // grid spacing h (atom units)
  double blobbiness = 2.0;   // k; 0 = plain union of spheres
  int newton_steps = 8;      // projection steps per boundary vertex
  bool pillow = false;       // buffer layer instead of moving the grid's boundary vertices
  void validate() const;     // throws OptionsError
};
HexMesh make_molecule(const std::vector<Atom>& atoms, const MoleculeOptions& options = {});
// Level set of the molecule surface (see MoleculeOptions), its value and gradient at x.
double molecule_level_set(const std::vector<Atom>& atoms, double blobbiness, const Vec3& x,
                          Vec3* gradient = nullptr);
// `count` random atoms as a chain with branches (each atom touches an earlier one), radii in
// [1.2, 1.9], deterministic for the seed.
std::vector<Atom> random_atoms(int count, std::uint64_t seed);
// Atom list from an .xyz file (count line, comment line, "El x y z" lines) or a .pdb file (ATOM /
// HETATM records); radii from the element's van der Waals radius (1.7 when unknown). Throws
// ParseError (file, line) on malformed input, IoError when the file cannot be opened.
std::vector<Atom> read_atoms(const std::string& path);

}  // namespace hexflow

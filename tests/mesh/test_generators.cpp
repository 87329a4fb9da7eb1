// Sample-mesh generators: counts, orientation, closed boundaries, determinism.
#include <catch2/catch.hpp>

#include <Eigen/LU>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "mesh/errors.h"
#include "mesh/generators.h"

using namespace hexflow;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Smallest corner Jacobian determinant over the mesh (> 0: every hex positively oriented).
double min_corner_det(const HexMesh& mesh) {
  double m = 1e300;
  for (int h = 0; h < static_cast<int>(mesh.num_hexes()); ++h) {
    const auto p = hex_points(mesh, h);
    for (int c = 0; c < 8; ++c) m = std::min(m, hex_corner_frame(p, c).determinant());
  }
  return m;
}

int count_inverted(const HexMesh& mesh) {
  int n = 0;
  for (int h = 0; h < static_cast<int>(mesh.num_hexes()); ++h) {
    const auto p = hex_points(mesh, h);
    for (int c = 0; c < 8; ++c)
      if (hex_corner_frame(p, c).determinant() <= 0) {
        ++n;
        break;
      }
  }
  return n;
}

double total_volume(const HexMesh& mesh) {
  double v = 0;
  for (int h = 0; h < static_cast<int>(mesh.num_hexes()); ++h) v += hex_volume(hex_points(mesh, h));
  return v;
}

// Boundary is a closed, manifold, consistently oriented surface whose enclosed volume is
// positive (outward orientation).
void check_closed_boundary(const HexMesh& mesh) {
  const QuadMesh s = mesh.boundary_surface();
  const QuadTopology& t = s.topology();
  CHECK(t.closed());
  CHECK(t.manifold());
  CHECK(t.misoriented_edges.empty());
  CHECK(enclosed_volume(s) > 0);
  CHECK(mesh.topology().nonmanifold_face_hexes.empty());
}

bool same_points(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i] != b[i]) return false;
  return true;
}

}  // namespace

TEST_CASE("Rng repeats its sequence for a seed and its normals have mean 0 and sd 1 within 3%",
          "[generators]") {
  Rng a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const double x = a.uniform();
    REQUIRE(x == b.uniform());
    REQUIRE(x >= 0.0);
    REQUIRE(x < 1.0);
    if (x != c.uniform()) differs = true;
  }
  CHECK(differs);
  Rng r(7);
  const int n = 20000;
  double s = 0, s2 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    s += x;
    s2 += x * x;
  }
  const double mean = s / n, sd = std::sqrt(s2 / n - mean * mean);
  CHECK(std::abs(mean) < 0.03);
  CHECK(std::abs(sd - 1) < 0.03);
}

TEST_CASE("cube sphere has 6n^2 quads and 6n^2+2 vertices on the sphere, closed and outward",
          "[generators]") {
  const int n = 12;
  const double r = 2.0;
  const QuadMesh m = make_cube_sphere(n, r);
  CHECK(m.num_quads() == 6u * n * n);
  CHECK(m.num_vertices() == 6u * n * n + 2);
  for (const Vec3& p : m.points()) REQUIRE(std::abs(p.norm() - r) < 1e-12);
  const QuadTopology& t = m.topology();
  CHECK(t.closed());
  CHECK(t.manifold());
  CHECK(t.misoriented_edges.empty());
  int inward = 0;
  for (int q = 0; q < static_cast<int>(m.num_quads()); ++q) {
    Vec3 c = Vec3::Zero();
    for (int v : m.quad(q)) c += m.point(v);
    if (quad_normal(m, q).dot(c) <= 0) ++inward;
  }
  CHECK(inward == 0);
  // Inscribed polyhedron: volume a little below the ball's, within 2 %.
  const double ball = 4.0 / 3.0 * kPi * r * r * r;
  CHECK(enclosed_volume(m) < ball);
  CHECK(enclosed_volume(m) > 0.98 * ball);
}

TEST_CASE("cube surface encloses side^3 and has area 6 side^2 to 1e-12", "[generators]") {
  const QuadMesh m = make_cube_surface(5, 3.0);
  CHECK(m.num_quads() == 150u);
  CHECK(m.num_vertices() == 152u);
  CHECK(enclosed_volume(m) == Approx(27.0).epsilon(1e-12));
  CHECK(surface_area(m) == Approx(54.0).epsilon(1e-12));
  CHECK(m.topology().closed());
  CHECK(m.topology().misoriented_edges.empty());
}

TEST_CASE("normal noise moves vertices only along the normal with sd sigma*r within 10%, per seed",
          "[generators]") {
  const QuadMesh clean = make_cube_sphere(20, 1.0);
  QuadMesh a = clean, b = clean, c = clean;
  add_normal_noise(a, 0.02, 5);
  add_normal_noise(b, 0.02, 5);
  add_normal_noise(c, 0.02, 6);
  CHECK(same_points(a.points(), b.points()));
  CHECK_FALSE(same_points(a.points(), c.points()));
  // On a sphere the vertex normal is radial: the tangential part of each move is tiny.
  double s2 = 0, worst_tangent = 0;
  for (std::size_t v = 0; v < a.num_vertices(); ++v) {
    const Vec3 d = a.point(v) - clean.point(v);
    const Vec3 radial = clean.point(v).normalized();
    s2 += d.dot(radial) * d.dot(radial);
    worst_tangent = std::max(worst_tangent, (d - d.dot(radial) * radial).norm());
  }
  const double sd = std::sqrt(s2 / a.num_vertices());
  CHECK(sd == Approx(0.02).epsilon(0.1));
  CHECK(worst_tangent < 0.01 * 0.02 * 6);
  QuadMesh d = clean;
  add_normal_noise(d, 0.01, 3.0, 5);  // explicit scale: sd 0.03
  double t2 = 0;
  for (std::size_t v = 0; v < d.num_vertices(); ++v) t2 += (d.point(v) - clean.point(v)).squaredNorm();
  CHECK(std::sqrt(t2 / d.num_vertices()) == Approx(0.03).epsilon(0.1));
}

TEST_CASE("grid has nx*ny*nz positive hexes filling the box, with a closed outward boundary",
          "[generators]") {
  const HexMesh g = make_grid(3, 4, 5, Vec3(0, 0, 0), Vec3(1, 2, 3));
  CHECK(g.num_hexes() == 60u);
  CHECK(g.num_vertices() == 4u * 5 * 6);
  CHECK(min_corner_det(g) > 0);
  CHECK(total_volume(g) == Approx(6.0).epsilon(1e-12));
  CHECK(g.topology().boundary_faces.size() == 2u * (12 + 20 + 15));
  check_closed_boundary(g);
  CHECK(enclosed_volume(g.boundary_surface()) == Approx(6.0).epsilon(1e-12));
}

TEST_CASE("perturb_interior keeps the boundary, moves interior by <= fraction*h, stays valid at 0.3",
          "[generators]") {
  const HexMesh clean = make_grid(6, 6, 6, Vec3(0, 0, 0), Vec3(1, 1, 1));
  HexMesh a = clean, b = clean, c = clean;
  perturb_interior(a, 0.3, 11);
  perturb_interior(b, 0.3, 11);
  perturb_interior(c, 0.3, 12);
  CHECK(same_points(a.points(), b.points()));
  CHECK_FALSE(same_points(a.points(), c.points()));
  const auto& bnd = clean.topology().is_boundary_vertex;
  int moved = 0;
  double worst = 0;
  for (std::size_t v = 0; v < clean.num_vertices(); ++v) {
    const Vec3 d = a.point(v) - clean.point(v);
    if (bnd[v]) REQUIRE(d.norm() == 0);
    else if (d.norm() > 0) ++moved;
    worst = std::max(worst, d.cwiseAbs().maxCoeff());
  }
  CHECK(moved == 125);
  CHECK(worst <= 0.3 / 6 + 1e-15);
  CHECK(min_corner_det(a) > 0);
}

TEST_CASE("boundary normal noise moves only boundary vertices, deterministically", "[generators]") {
  const HexMesh clean = make_grid(4, 4, 4, Vec3(0, 0, 0), Vec3(1, 1, 1));
  HexMesh a = clean, b = clean;
  add_boundary_normal_noise(a, 0.05, 0.25, 3);
  add_boundary_normal_noise(b, 0.05, 0.25, 3);
  CHECK(same_points(a.points(), b.points()));
  const auto& bnd = clean.topology().is_boundary_vertex;
  int moved = 0;
  for (std::size_t v = 0; v < clean.num_vertices(); ++v) {
    const double d = (a.point(v) - clean.point(v)).norm();
    if (!bnd[v]) REQUIRE(d == 0);
    else if (d > 0) ++moved;
  }
  CHECK(moved == 98);  // 5^3 - 3^3 boundary vertices
}

TEST_CASE("O-grid ball: n^3 + 6n^2 shells positive hexes, boundary on the sphere, one boundary "
          "face per hex", "[generators]") {
  const int n = 4, shells = 3;
  const double r = 1.5;
  const HexMesh b = make_ogrid_ball(n, shells, r);
  CHECK(b.num_hexes() == static_cast<std::size_t>(n * n * n + 6 * n * n * shells));
  CHECK(b.num_vertices() == static_cast<std::size_t>((n + 1) * (n + 1) * (n + 1) + shells * (6 * n * n + 2)));
  CHECK(min_corner_det(b) > 0);
  check_closed_boundary(b);
  const HexTopology& t = b.topology();
  for (int v : t.boundary_vertices) REQUIRE(std::abs(b.point(v).norm() - r) < 1e-12);
  std::vector<int> faces(b.num_hexes(), 0);
  for (int h : t.boundary_face_hex) ++faces[h];
  CHECK(*std::max_element(faces.begin(), faces.end()) == 1);
  const double ball = 4.0 / 3.0 * kPi * r * r * r;
  CHECK(total_volume(b) == Approx(ball).epsilon(0.08));
  CHECK_THROWS_AS(make_ogrid_ball(4, 0, 1.0), OptionsError);
}

TEST_CASE("graded grid: last cell / first cell in x equals the ratio, hexes positive", "[generators]") {
  const int n = 8;
  const HexMesh g = make_graded_grid(n, 4.0);
  CHECK(g.num_hexes() == 512u);
  CHECK(min_corner_det(g) > 0);
  const double first = g.point(1).x() - g.point(0).x();
  const double last = g.point(n).x() - g.point(n - 1).x();
  CHECK(last / first == Approx(4.0).epsilon(1e-12));
  CHECK(g.point(n).x() == 1.0);
  CHECK(total_volume(g) == Approx(1.0).epsilon(1e-12));
}

TEST_CASE("twist turns the top of a grid by the given angle and leaves the bottom", "[generators]") {
  HexMesh g = make_grid(2, 2, 4, Vec3(-1, -1, 0), Vec3(1, 1, 2));
  twist_about_z(g, 90);
  // vertex (2,0,0) = (1,-1,0) stays; (2,0,4) = (1,-1,2) goes to (1,1,2).
  CHECK((g.point(2) - Vec3(1, -1, 0)).norm() < 1e-12);
  const int top = 2 + 3 * (0 + 3 * 4);
  CHECK((g.point(top) - Vec3(1, 1, 2)).norm() < 1e-12);
}

TEST_CASE("voxel ball: closed manifold boundary on the sphere, volume within 5%", "[generators]") {
  const double r = 1.0;
  const HexMesh b = make_voxel_ball(12, r);
  check_closed_boundary(b);
  for (int v : b.topology().boundary_vertices) REQUIRE(std::abs(b.point(v).norm() - r) < 1e-12);
  const double ball = 4.0 / 3.0 * kPi;
  CHECK(total_volume(b) == Approx(ball).epsilon(0.05));
  const HexMesh b2 = make_voxel_ball(12, r);
  CHECK(same_points(b.points(), b2.points()));
}

TEST_CASE("box with hole: 4nm nz positive hexes, volume (4 - pi r^2) h within 1%", "[generators]") {
  const HexMesh m = make_box_hole(8, 4, 3, 0.4, 0.5);
  CHECK(m.num_hexes() == 4u * 8 * 4 * 3);
  CHECK(min_corner_det(m) > 0);
  check_closed_boundary(m);
  CHECK(total_volume(m) == Approx((4 - kPi * 0.16) * 0.5).epsilon(0.01));
}

TEST_CASE("molecule: deterministic for a seed, closed manifold boundary on the level set",
          "[generators]") {
  const auto atoms = random_atoms(6, 1);
  const auto atoms2 = random_atoms(6, 1);
  REQUIRE(atoms.size() == 6u);
  for (std::size_t i = 0; i < atoms.size(); ++i) REQUIRE(atoms[i].centre == atoms2[i].centre);
  MoleculeOptions opt;
  opt.spacing = 0.5;
  const HexMesh m = make_molecule(atoms, opt);
  const HexMesh m2 = make_molecule(atoms2, opt);
  CHECK(m.num_hexes() > 200u);
  CHECK(m.num_hexes() == m2.num_hexes());
  CHECK(same_points(m.points(), m2.points()));
  check_closed_boundary(m);
  int off = 0;
  for (int v : m.topology().boundary_vertices)
    if (std::abs(molecule_level_set(atoms, opt.blobbiness, m.point(v))) > 1e-6) ++off;
  CHECK(off == 0);
  // The level set is the sphere for one atom.
  const std::vector<Atom> one{{Vec3(1, 2, 3), 1.5}};
  CHECK(std::abs(molecule_level_set(one, 2.0, Vec3(1, 2, 4.5))) < 1e-12);
  CHECK(std::abs(molecule_level_set(one, 0.0, Vec3(1, 2, 4.5))) < 1e-12);
  (void)count_inverted;
}

TEST_CASE("read_atoms reads .xyz and .pdb and names the line of a bad record", "[generators]") {
  const std::string xyz = "test_generators_atoms.xyz", pdb = "test_generators_atoms.pdb",
                    bad = "test_generators_bad.xyz";
  {
    std::ofstream f(xyz);
    f << "2\nwater-ish\nO 0.0 0.0 0.0\nH 0.96 0 0\n";
    std::ofstream g(pdb);
    g << "HEADER    TEST\n"
         "ATOM      1  N   ALA A   1      11.104   6.134  -6.504  1.00  0.00           N\n"
         "HETATM    2  C   ALA A   1      11.639   6.071  -5.147  1.00  0.00           C\n"
         "END\n";
    std::ofstream h(bad);
    h << "2\nc\nO 0 0 0\nH 0.96 zz 0\n";
  }
  const auto a = read_atoms(xyz);
  REQUIRE(a.size() == 2u);
  CHECK(a[0].radius == Approx(1.52));
  CHECK(a[1].centre.x() == Approx(0.96));
  const auto p = read_atoms(pdb);
  REQUIRE(p.size() == 2u);
  CHECK(p[0].radius == Approx(1.55));
  CHECK(p[1].centre.z() == Approx(-5.147));
  try {
    read_atoms(bad);
    FAIL("no exception");
  } catch (const ParseError& e) {
    CHECK(e.line() == 4);
  }
  std::remove(xyz.c_str());
  std::remove(pdb.c_str());
  std::remove(bad.c_str());
}

TEST_CASE("boundary layer adds one hex per boundary face, pushed out it is positive and the new "
          "boundary is closed", "[generators]") {
  const HexMesh g = make_grid(3, 3, 3, Vec3(0, 0, 0), Vec3(1, 1, 1));
  HexMesh p = add_boundary_layer(g);
  CHECK(p.num_hexes() == 27u + 54u);
  CHECK(p.num_vertices() == 64u + 56u);
  // Push the twins outward from the centre: the layer gets positive thickness.
  for (std::size_t v = 64; v < p.num_vertices(); ++v)
    p.points()[v] = Vec3(0.5, 0.5, 0.5) + 1.5 * (p.point(static_cast<int>(v)) - Vec3(0.5, 0.5, 0.5));
  CHECK(min_corner_det(p) > 0);
  check_closed_boundary(p);
  std::vector<int> faces(p.num_hexes(), 0);
  for (int h : p.topology().boundary_face_hex) ++faces[h];
  CHECK(*std::max_element(faces.begin(), faces.end()) == 1);
}

TEST_CASE("pillowed ball and molecule: every boundary hex has one boundary face, boundary on the "
          "surface", "[generators]") {
  const HexMesh b = make_voxel_ball(10, 1.0, true);
  check_closed_boundary(b);
  CHECK(count_inverted(b) == 0);
  for (int v : b.topology().boundary_vertices) REQUIRE(std::abs(b.point(v).norm() - 1.0) < 1e-12);
  MoleculeOptions opt;
  opt.spacing = 0.5;
  opt.pillow = true;
  const auto atoms = random_atoms(5, 2);
  const HexMesh m = make_molecule(atoms, opt);
  check_closed_boundary(m);
  std::vector<int> faces(m.num_hexes(), 0);
  for (int h : m.topology().boundary_face_hex) ++faces[h];
  CHECK(*std::max_element(faces.begin(), faces.end()) == 1);
  int off = 0;
  for (int v : m.topology().boundary_vertices)
    if (std::abs(molecule_level_set(atoms, opt.blobbiness, m.point(v))) > 1e-6) ++off;
  CHECK(off == 0);
}

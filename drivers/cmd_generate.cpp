// hexflow generate KIND OUT [--seed S] [size options]: deterministic sample meshes
// (mesh/generators.h) for tests, benchmarks and the demo.
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "drivers/command.h"
#include "report/report_json.h"
#include "drivers/output_check.h"
#include "drivers/pipeline_flags.h"
#include "mesh/errors.h"
#include "mesh/generators.h"
#include "mesh/io/mesh_io.h"

namespace hexflow::cli {
namespace {

struct GenerateArgs {
  std::string kind, output, surface, atoms;
  std::uint64_t seed = 1;
  int n = 0;  // 0: not given (the kind's default)
  double radius = 1.0;
  double noise = -1;    // < 0: the kind's default
  double perturb = -1;  // < 0: the kind's default
  double twist = 0;
  double ratio = 4;
  int atom_count = 20;
  double spacing = 0.35;
  double blobbiness = 2.0;
  bool binary = false, quiet = false, json = false, pillow = false;
  bool n_given = false;
};

// A write failure is the work's failure (exit 1), as in every command.
template <class Mesh>
void write_output(const std::string& path, const Mesh& m, const WriteOptions& wo) {
  try {
    write_mesh(path, m, wo);
  } catch (const IoError& e) {
    throw WorkFailed(e.what());
  }
}

void run(const GenerateArgs& a) {
  if (!is_supported_extension(a.output)) throw UsageError("unsupported output extension: " + a.output);
  const bool quad_kind = a.kind == "sphere";
  if (!quad_kind && !extension_holds_hexes(a.output))
    throw UsageError(a.output + ": this format cannot hold hexahedra (use .vtk, .vtu, .msh, .mesh, .inp, .exo)");
  if (quad_kind && !a.surface.empty()) throw UsageError("--surface applies to hex meshes only");
  if (!a.surface.empty() && !is_supported_extension(a.surface))
    throw UsageError("unsupported surface extension: " + a.surface);
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw UsageError(what);
  };
  need(a.radius > 0, "--radius must be > 0");
  need(!a.n_given || a.n >= 1, "--n must be >= 1, got " + std::to_string(a.n));
  check_outputs({a.atoms}, {{"OUT", a.output}, {"--surface", a.surface}});
  WriteOptions wo;
  wo.binary = a.binary;
  nlohmann::json info;
  info["kind"] = a.kind;
  info["seed"] = a.seed;
  info["output"] = a.output;

  if (quad_kind) {
    const int n = a.n ? a.n : 16;
    const double noise = a.noise >= 0 ? a.noise : 0.02;
    QuadMesh m = make_cube_sphere(n, a.radius);
    if (noise > 0) add_normal_noise(m, noise, a.radius, a.seed);
    write_output(a.output, m, wo);
    const QualitySummary s = mesh_summary(m);
    info["n"] = n;
    info["noise"] = noise;
    info["vertices"] = m.num_vertices();
    info["quality"] = to_json(s);
    if (a.json) std::cout << info.dump(2) << "\n";
    else if (!a.quiet)
      fmt::print("generate sphere: {} quads, {} vertices, noise {} x radius -> {}\n", m.num_quads(),
                 m.num_vertices(), noise, a.output);
    return;
  }

  HexMesh m;
  double noise_scale = 0;  // length the noise sigma is relative to
  double perturb = 0;
  if (a.kind == "ball") {
    const int n = a.n ? a.n : 16;
    m = make_voxel_ball(n, a.radius, a.pillow);
    perturb = a.perturb > 0 ? a.perturb : 0.0;
    info["pillow"] = a.pillow;
    noise_scale = a.radius;
    info["n"] = n;
  } else if (a.kind == "molecule") {
    std::vector<Atom> atoms = a.atoms.empty() ? random_atoms(a.atom_count, a.seed) : read_atoms(a.atoms);
    MoleculeOptions mo;
    mo.spacing = a.spacing;
    mo.blobbiness = a.blobbiness;
    mo.pillow = a.pillow;
    info["pillow"] = a.pillow;
    m = make_molecule(atoms, mo);
    perturb = a.perturb > 0 ? a.perturb : 0.0;
    noise_scale = a.spacing;
    info["atoms"] = atoms.size();
    info["atoms_from"] = a.atoms.empty() ? "random" : a.atoms;
    info["spacing"] = a.spacing;
    info["blobbiness"] = a.blobbiness;
  } else if (a.kind == "box-hole") {
    const int n = a.n ? a.n : 8;
    m = make_box_hole(n, std::max(2, n / 2), std::max(2, n / 2), 0.4, 0.6);
    perturb = a.perturb >= 0 ? a.perturb : 0.3;
    info["n"] = n;
  } else if (a.kind == "grid") {
    const int n = a.n ? a.n : 10;
    m = make_grid(n, n, n, Vec3(0, 0, 0), Vec3(1, 1, 1));
    perturb = a.perturb >= 0 ? a.perturb : 0.35;
    info["n"] = n;
    info["twist"] = a.twist;
  } else if (a.kind == "graded") {
    const int n = a.n ? a.n : 12;
    need(a.ratio > 0, "--ratio must be > 0");
    m = make_graded_grid(n, a.ratio);
    perturb = a.perturb >= 0 ? a.perturb : 0.3;
    info["n"] = n;
    info["ratio"] = a.ratio;
  } else {
    throw UsageError("unknown kind '" + a.kind + "' (sphere, ball, molecule, box-hole, grid, graded)");
  }
  if (perturb > 0) perturb_interior(m, perturb, a.seed);
  if (a.kind == "grid" && a.twist != 0) twist_about_z(m, a.twist);
  const double noise = a.noise >= 0 ? a.noise : 0.0;
  if (noise > 0) {
    if (noise_scale == 0) noise_scale = mean_edge_length(m);
    add_boundary_normal_noise(m, noise, noise_scale, a.seed + 1);
  }
  info["perturb"] = perturb;
  info["noise"] = noise;
  write_output(a.output, m, wo);
  if (!a.surface.empty()) {
    write_output(a.surface, m.boundary_surface(), wo);
    info["surface"] = a.surface;
    info["surface_quads"] = m.topology().surface_quads.size();
  }
  const QualitySummary s = mesh_summary(m);
  info["vertices"] = m.num_vertices();
  info["quality"] = to_json(s);
  if (a.json) {
    std::cout << info.dump(2) << "\n";
  } else if (!a.quiet) {
    fmt::print("generate {}: {} hexes, {} vertices, {} inverted, worst scaled Jacobian {:.4g} -> {}\n",
               a.kind, m.num_hexes(), m.num_vertices(), s.inverted, s.scaled_jacobian.worst, a.output);
    if (!a.surface.empty())
      fmt::print("  boundary: {} quads -> {}\n", m.topology().surface_quads.size(), a.surface);
  }
}

void setup(CLI::App& root) {
  auto a = std::make_shared<GenerateArgs>();
  CLI::App* cmd = root.add_subcommand(
      "generate", "Write a deterministic sample mesh: sphere (quad surface), ball, molecule, "
                  "box-hole, grid, graded (hex meshes)");
  cmd->add_option("KIND", a->kind, "sphere, ball, molecule, box-hole, grid or graded")
      ->required()
      ->check(CLI::IsMember({"sphere", "ball", "molecule", "box-hole", "grid", "graded"}));
  cmd->add_option("OUT", a->output, "output mesh file")->required();
  cmd->add_option("--seed", a->seed, "random seed (noise, perturbation, random atoms)")
      ->capture_default_str();
  cmd->add_option("--n", a->n,
                  "resolution: cells per cube face (sphere, 16), across the ball (16), around a "
                  "quarter of the hole (box-hole, 8), per axis (grid 10, graded 12)");
  cmd->add_option("--radius", a->radius, "sphere / ball radius")->capture_default_str();
  cmd->add_option("--noise", a->noise,
                  "noise along the boundary normals, sd relative to the radius (sphere: 0.02, "
                  "ball: 0), the spacing (molecule: 0) or the mean edge (others: 0)");
  cmd->add_option("--perturb", a->perturb,
                  "random interior moves, fraction of the local spacing (grid 0.35, graded 0.3, "
                  "box-hole 0.3, ball/molecule 0)");
  cmd->add_option("--twist", a->twist, "grid: twist about the vertical axis (degrees)");
  cmd->add_option("--ratio", a->ratio, "graded: cell size ratio across the box")->capture_default_str();
  cmd->add_option("--atoms", a->atoms, "molecule: atom list (.xyz or .pdb); default random atoms");
  cmd->add_option("--atom-count", a->atom_count, "molecule: number of random atoms")
      ->capture_default_str();
  cmd->add_option("--spacing", a->spacing, "molecule: grid spacing (atom units, angstrom)")
      ->capture_default_str();
  cmd->add_option("--blobbiness", a->blobbiness,
                  "molecule: k of the blobby union (0 = plain union of spheres)")
      ->capture_default_str();
  cmd->add_flag("--pillow", a->pillow,
                "ball, molecule: keep the cells whose corners are all inside and add one buffer "
                "layer of hexes out to the smooth surface (instead of moving the grid's boundary)");
  cmd->add_option("--surface", a->surface, "hex kinds: also write the boundary quad surface here");
  cmd->add_flag("--binary", a->binary, "binary output (.vtk binary, .vtu base64)");
  cmd->add_flag("--quiet", a->quiet, "print nothing");
  cmd->add_flag("--json", a->json, "print what was made as JSON");
  cmd->callback([a, cmd] {
    a->n_given = cmd->count("--n") > 0;
    run(*a);
  });
}

}  // namespace

HEXFLOW_COMMAND(60, setup);

}  // namespace hexflow::cli

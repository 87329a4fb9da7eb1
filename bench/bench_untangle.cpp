// Speed of untangling and shape improvement (optimize_hex), boundary fixed:
//   bench_untangle [JOB... | all] [--threads N] [--max-seconds S] [--fraction F] [--seed N]
//                  [--min-sj T] [--max-cond K] [--rings R] [--data DIR] [--dry-run] [--list]
// Jobs (`all` or no job: every one, in this order):
//   Garanzha-style: interior vertices moved by exactly 40 % of their mean edge length in a
//   random direction (perturb_interior_by_mean_edge), boundary fixed; the reference is
//   a foldover-free untangler on 2 threads: 2.7k hexes 22 s, 7.5k 9 s, 32.7k 32 s.
//     grid2.7k grid7.6k grid32k        make_grid on the unit cube: 14^3, 20x20x19, 32^3 (40 %
//                                      inverts only 6 % of a grid's hexes; --fraction 0.46: 20-22 %)
//     ogrid2.8k ogrid7.4k ogrid32k     make_ogrid_ball (n, shells) = (10, 3), (14, 4), (20, 10)
//     pave2 ellipsoid rockerarm cub_fru  files under DIR (default ../shared/data beside the
//                                        repository); a missing file is skipped with a line
//   Mesquite-style:
//     box125k    50^3 grid, perturb_interior(0.301, seed 15): 1,039 inverted hexes; Mesquite
//                reached worst SJ 0.24, worst condition 3.7 in 233 s on one thread
//   Time against the number of bad elements: a 40^3 grid with N random interior vertices moved
//   by 1.2 x their mean edge length in a random direction, the rest untouched:
//     sparse10 sparse100 sparse1000 sparse5000
//   1M hexes with 1 % bad:
//     grid1M     100^3 grid; random interior vertices are moved by 1.2 x mean edge (as above)
//                one at a time until 10,000 hexes (1 %) are bad
// --fraction F replaces the job's perturbation size (Garanzha jobs: share of the mean edge;
// box125k: perturb_interior's fraction; sparse / grid1M: step in mean edges); --seed N its seed.
// --dry-run builds the meshes and prints their counts without optimising.
// Each job prints one markdown row: hexes, inverted before (count and share), bad before
// (inverted, degenerate, scaled Jacobian < 0.2 or condition > 8: OptimizeOptions' defaults),
// threads, seconds of the optimize_hex call alone, inverted after, worst scaled Jacobian and
// worst (valid) condition number before -> after, stop reason, the process's peak RSS (VmHWM)
// so far, and the reference figure from the issue.
#include <fmt/core.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "mesh/generators.h"
#include "mesh/io/mesh_io.h"
#include "metrics/mesh_quality.h"
#include "optimize/optimize_mesh.h"

using namespace hexflow;

namespace {

struct Settings {
  std::optional<double> fraction;
  std::optional<std::uint64_t> seed;
  std::string data_dir;
  bool dry_run = false;
};

// What a job's generator produced: a mesh and a short description of it, or a note that its
// input file is missing.
struct JobMesh {
  HexMesh mesh;
  std::string description;
  bool missing = false;
};

struct Job {
  std::string name;
  std::string reference;  // the figure for this kind of job
  std::function<JobMesh(const Settings&)> make;
};

double fraction_or(const Settings& s, double v) { return s.fraction ? *s.fraction : v; }
std::uint64_t seed_or(const Settings& s, std::uint64_t v) { return s.seed ? *s.seed : v; }

bool is_bad(const HexQuality& q, const OptimizeOptions& o) {
  return o.bad(q.inverted || q.degenerate, q.scaled_jacobian, q.condition);
}

// Mean length of the edges at vertex v.
double mean_edge_at(const HexMesh& mesh, int v) {
  const HexTopology& t = mesh.topology();
  double sum = 0;
  for (int w : t.vertex_vertices.row(v)) sum += (mesh.point(w) - mesh.point(v)).norm();
  return sum / static_cast<double>(t.vertex_vertices.size(v));
}

Vec3 random_unit(Rng& rng) {
  Vec3 d;
  do {
    d = Vec3(rng.normal(), rng.normal(), rng.normal());
  } while (d.norm() < 1e-8);
  return d.normalized();
}

// Interior vertices in a random order (Fisher-Yates with the generators' Rng).
std::vector<int> shuffled_interior(const HexMesh& mesh, Rng& rng) {
  const HexTopology& t = mesh.topology();
  std::vector<int> ids;
  for (std::size_t v = 0; v < mesh.num_vertices(); ++v)
    if (!t.is_boundary_vertex[v] && t.vertex_vertices.size(v) > 0) ids.push_back(static_cast<int>(v));
  for (std::size_t i = ids.size(); i > 1; --i) {
    const std::size_t j = static_cast<std::size_t>(rng.next() % i);
    std::swap(ids[i - 1], ids[j]);
  }
  return ids;
}

// Moves `count` random interior vertices by `step` x their mean edge length (input positions)
// in a random direction; returns how many moved.
int move_random_vertices(HexMesh& mesh, int count, double step, std::uint64_t seed) {
  Rng rng(seed);
  const std::vector<int> ids = shuffled_interior(mesh, rng);
  const int n = std::min<int>(count, static_cast<int>(ids.size()));
  std::vector<Vec3> moved(n);
  for (int i = 0; i < n; ++i)
    moved[i] = mesh.point(ids[i]) + step * mean_edge_at(mesh, ids[i]) * random_unit(rng);
  for (int i = 0; i < n; ++i) mesh.points()[ids[i]] = moved[i];
  return n;
}

// Moves random interior vertices as above, one at a time, until at least `target_bad` hexes are
// bad (judged after each move on the hexes around the vertex); returns how many moved.
int move_until_bad(HexMesh& mesh, long target_bad, double step, std::uint64_t seed,
                   const OptimizeOptions& o) {
  Rng rng(seed);
  const std::vector<int> ids = shuffled_interior(mesh, rng);
  const HexTopology& t = mesh.topology();
  std::vector<char> bad(mesh.num_hexes(), 0);
  long nbad = 0;
  for (std::size_t h = 0; h < mesh.num_hexes(); ++h) {
    bad[h] = is_bad(hex_quality(hex_points(mesh, static_cast<int>(h))), o);
    nbad += bad[h];
  }
  int moved = 0;
  for (int v : ids) {
    if (nbad >= target_bad) break;
    mesh.points()[v] += step * mean_edge_at(mesh, v) * random_unit(rng);
    ++moved;
    for (int h : t.vertex_hexes.row(v)) {
      const char b = is_bad(hex_quality(hex_points(mesh, h)), o);
      nbad += b - bad[h];
      bad[h] = b;
    }
  }
  return moved;
}

// The Garanzha-style perturbation of j.mesh (share of the mean edge, default 0.4, seed 1);
// `what` names the mesh in the description.
void perturb_garanzha(const Settings& s, const std::string& what, JobMesh& j) {
  const double f = fraction_or(s, 0.4);
  const std::uint64_t seed = seed_or(s, 1);
  perturb_interior_by_mean_edge(j.mesh, f, seed);
  j.description = fmt::format("{}, {:g} mean edge, seed {}", what, f, seed);
}

JobMesh garanzha_grid(const Settings& s, int nx, int ny, int nz) {
  JobMesh j;
  j.mesh = make_grid(nx, ny, nz, Vec3(0, 0, 0), Vec3(1, 1, 1));
  perturb_garanzha(s, fmt::format("grid {}x{}x{}", nx, ny, nz), j);
  return j;
}

JobMesh garanzha_ogrid(const Settings& s, int n, int shells) {
  JobMesh j;
  j.mesh = make_ogrid_ball(n, shells, 1.0);
  perturb_garanzha(s, fmt::format("O-grid ball ({}, {})", n, shells), j);
  return j;
}

JobMesh garanzha_file(const Settings& s, const std::string& relative) {
  JobMesh j;
  const std::string path = s.data_dir + "/" + relative;
  if (!std::ifstream(path).good()) {
    j.missing = true;
    j.description = path;
    return j;
  }
  j.mesh = read_hex_mesh(path);
  perturb_garanzha(s, relative.substr(relative.find_last_of('/') + 1), j);
  return j;
}

JobMesh sparse_grid(const Settings& s, int vertices) {
  JobMesh j;
  const int n = 40;
  j.mesh = make_grid(n, n, n, Vec3(0, 0, 0), Vec3(1, 1, 1));
  const double step = fraction_or(s, 1.2);
  const std::uint64_t seed = seed_or(s, 3);
  const int moved = move_random_vertices(j.mesh, vertices, step, seed);
  j.description = fmt::format("grid {}^3, {} vertices moved {:g} mean edge, seed {}", n, moved, step, seed);
  return j;
}

std::string default_data_dir() {
  // bench/bench_untangle.cpp -> <repo>/../shared/data
  std::string here = __FILE__;
  const std::size_t slash = here.find_last_of('/');
  if (slash != std::string::npos && here[0] == '/') {
    const std::string bench = here.substr(0, slash);
    return bench.substr(0, bench.find_last_of('/')) + "/../shared/data";
  }
  return "../shared/data";
}

long peak_rss_kb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::atol(line.c_str() + 6);
  return -1;
}

std::vector<Job> all_jobs() {
  const std::string garanzha = "Garanzha-style 2 threads: ";
  std::vector<Job> jobs;
  jobs.push_back({"grid2.7k", garanzha + "2.7k in 22 s (target 2.2 s)",
                  [](const Settings& s) { return garanzha_grid(s, 14, 14, 14); }});
  jobs.push_back({"grid7.6k", garanzha + "7.5k in 9 s (target 0.9 s)",
                  [](const Settings& s) { return garanzha_grid(s, 20, 20, 19); }});
  jobs.push_back({"grid32k", garanzha + "32.7k in 32 s (target 3.2 s)",
                  [](const Settings& s) { return garanzha_grid(s, 32, 32, 32); }});
  jobs.push_back({"ogrid2.8k", garanzha + "2.7k in 22 s (target 2.2 s)",
                  [](const Settings& s) { return garanzha_ogrid(s, 10, 3); }});
  jobs.push_back({"ogrid7.4k", garanzha + "7.5k in 9 s (target 0.9 s)",
                  [](const Settings& s) { return garanzha_ogrid(s, 14, 4); }});
  jobs.push_back({"ogrid32k", garanzha + "32.7k in 32 s (target 3.2 s)",
                  [](const Settings& s) { return garanzha_ogrid(s, 20, 10); }});
  jobs.push_back({"pave2", garanzha + "2.7k in 22 s (target 2.2 s)",
                  [](const Settings& s) { return garanzha_file(s, "mesquite/hexes/tangled/pave2.e.vtk"); }});
  jobs.push_back({"ellipsoid", garanzha + "7.5k in 9 s (target 0.9 s)",
                  [](const Settings& s) { return garanzha_file(s, "cinolib/ellipsoid.mesh"); }});
  jobs.push_back({"rockerarm", garanzha + "7.5k in 9 s, 32.7k in 32 s",
                  [](const Settings& s) { return garanzha_file(s, "cinolib/rockerarm.mesh"); }});
  jobs.push_back({"cub_fru", garanzha + "7.5k in 9 s, 32.7k in 32 s",
                  [](const Settings& s) { return garanzha_file(s, "mesquite/hexes/untangled/cub_fru.vtk"); }});
  jobs.push_back({"box125k", "Mesquite 1 thread: 233 s, worst SJ 0.24, cond 3.7 (target 23.3 s, SJ >= 0.24)",
                  [](const Settings& s) {
                    JobMesh j;
                    j.mesh = make_grid(50, 50, 50, Vec3(0, 0, 0), Vec3(1, 1, 1));
                    const double f = fraction_or(s, 0.301);
                    const std::uint64_t seed = seed_or(s, 15);
                    perturb_interior(j.mesh, f, seed);
                    j.description = fmt::format("grid 50^3, perturb_interior {:g}, seed {}", f, seed);
                    return j;
                  }});
  for (int v : {10, 100, 1000, 5000})
    jobs.push_back({fmt::format("sparse{}", v), "time against bad elements",
                    [v](const Settings& s) { return sparse_grid(s, v); }});
  jobs.push_back({"grid1M", "1M hexes, 1 % bad", [](const Settings& s) {
                    JobMesh j;
                    const int n = 100;
                    j.mesh = make_grid(n, n, n, Vec3(0, 0, 0), Vec3(1, 1, 1));
                    const double step = fraction_or(s, 1.2);
                    const std::uint64_t seed = seed_or(s, 5);
                    const long target = static_cast<long>(j.mesh.num_hexes() / 100);
                    const int moved = move_until_bad(j.mesh, target, step, seed, OptimizeOptions{});
                    j.description = fmt::format("grid {}^3, {} vertices moved {:g} mean edge, seed {}",
                                                n, moved, step, seed);
                    return j;
                  }});
  return jobs;
}

int usage(const std::vector<Job>& jobs, const std::string& error) {
  if (!error.empty()) fmt::print(stderr, "bench_untangle: {}\n", error);
  fmt::print(stderr,
             "usage: bench_untangle [JOB... | all] [--threads N] [--max-seconds S] [--fraction F]\n"
             "                      [--seed N] [--min-sj T] [--max-cond K] [--rings R] [--data DIR]\n"
             "                      [--dry-run] [--list]\njobs:");
  for (const Job& j : jobs) fmt::print(stderr, " {}", j.name);
  fmt::print(stderr, "\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<Job> jobs = all_jobs();
  Settings settings;
  settings.data_dir = default_data_dir();
  OptimizeOptions options;
  options.max_seconds = 600;
  std::vector<std::string> names;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
        return argv[++i];
      };
      if (a == "--threads") options.threads = std::stoi(value());
      else if (a == "--max-seconds") options.max_seconds = std::stod(value());
      else if (a == "--fraction") settings.fraction = std::stod(value());
      else if (a == "--min-sj") options.min_scaled_jacobian = std::stod(value());
      else if (a == "--rings") options.rings = std::stoi(value());
      else if (a == "--max-cond") options.max_condition = std::stod(value());
      else if (a == "--seed") settings.seed = std::stoull(value());
      else if (a == "--data") settings.data_dir = value();
      else if (a == "--dry-run") settings.dry_run = true;
      else if (a == "--list") {
        for (const Job& j : jobs) fmt::print("{}  ({})\n", j.name, j.reference);
        return 0;
      } else if (a == "-h" || a == "--help") return usage(jobs, "");
      else if (!a.empty() && a[0] == '-') return usage(jobs, "unknown option " + a);
      else names.push_back(a);
    }
    options.validate();
  } catch (const std::exception& e) {
    return usage(jobs, e.what());
  }
  std::vector<const Job*> selected;
  if (names.empty() || std::find(names.begin(), names.end(), "all") != names.end()) {
    for (const Job& j : jobs) selected.push_back(&j);
  } else {
    for (const std::string& n : names) {
      auto it = std::find_if(jobs.begin(), jobs.end(), [&](const Job& j) { return j.name == n; });
      if (it == jobs.end()) return usage(jobs, "unknown job " + n);
      selected.push_back(&*it);
    }
  }
  const int threads = options.threads > 0 ? options.threads : omp_get_max_threads();

  fmt::print("| job | mesh | hexes | inverted before | bad before | threads | seconds | inverted after "
             "| worst SJ before -> after | worst condition before -> after | stop | peak RSS MB | reference |\n");
  fmt::print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  std::vector<std::string> skipped;
  for (const Job* job : selected) {
    JobMesh jm;
    try {
      jm = job->make(settings);
    } catch (const std::exception& e) {
      fmt::print(stderr, "bench_untangle: {}: {}\n", job->name, e.what());
      return 1;
    }
    if (jm.missing) {
      skipped.push_back(fmt::format("{} ({} not found)", job->name, jm.description));
      continue;
    }
    HexMesh& mesh = jm.mesh;
    const std::vector<HexQuality> q = hex_mesh_quality(mesh);
    const QualitySummary before = summarize(q);
    std::size_t bad = 0;
    for (const HexQuality& e : q) bad += is_bad(e, options);
    const double inverted_share = 100.0 * static_cast<double>(before.inverted) / mesh.num_hexes();
    const std::string head = fmt::format("| {} | {} | {} | {} ({:.2f} %) | {} |", job->name, jm.description,
                                         mesh.num_hexes(), before.inverted, inverted_share, bad);
    if (settings.dry_run) {
      fmt::print("{} — | — | — | {:.4f} | {:.3f} | dry run | {:.0f} | {} |\n", head,
                 before.scaled_jacobian.worst, before.condition.worst_valid, peak_rss_kb() / 1024.0,
                 job->reference);
      std::fflush(stdout);
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const OptimizeReport r = optimize_hex(mesh, options);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    fmt::print("{} {} | {:.2f} | {} | {:.4f} -> {:.4f} | {:.3f} -> {:.3f} | {} | {:.0f} | {} |\n", head, threads,
               seconds, r.inverted_after, r.worst_scaled_jacobian_before, r.worst_scaled_jacobian_after,
               r.worst_condition_before, r.worst_condition_after, to_string(r.stop_reason), peak_rss_kb() / 1024.0,
               job->reference);
    std::fflush(stdout);
  }
  for (const std::string& s : skipped) fmt::print("skipped {}\n", s);
  return 0;
}

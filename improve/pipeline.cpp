#include "improve/pipeline.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <map>
#include <cmath>
#include <cstdio>
#include <memory>

#include "mesh/errors.h"
#include "optimize/surface_constraint.h"

namespace hexflow {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}


template <class Q>
std::size_t count_bad(const std::vector<Q>& q, const OptimizeOptions& o) {
  std::size_t n = 0;
  for (const Q& e : q)
    n += o.bad(e.inverted || e.degenerate, e.scaled_jacobian, e.condition);
  return n;
}

double hex_total_volume(const HexMesh& m) {
  double v = 0;
  for (int h = 0; h < static_cast<int>(m.num_hexes()); ++h) v += hex_volume(hex_points(m, h));
  return v;
}

// Enclosed volume of the boundary (hex) or of a closed surface; area of an open surface.
double measure(const HexMesh& m) { return hex_total_volume(m); }
double measure(const QuadMesh& m) {
  return m.topology().closed() ? enclosed_volume(m) : surface_area(m);
}
std::string measure_name(const HexMesh&) { return "volume"; }
std::string measure_name(const QuadMesh& m) { return m.topology().closed() ? "volume" : "area"; }

// Worst condition number used by the criterion: over all elements when none is inverted, else
// over the valid ones.
double worst_condition(const QualitySummary& s) {
  return s.inverted == 0 ? s.condition.worst : s.condition.worst_valid;
}

// a strictly better than b by the pipeline criterion.
bool better(const QualitySummary& a, const QualitySummary& b) {
  if (a.inverted != b.inverted) return a.inverted < b.inverted;
  if (a.scaled_jacobian.worst != b.scaled_jacobian.worst)
    return a.scaled_jacobian.worst > b.scaled_jacobian.worst;
  return worst_condition(a) < worst_condition(b);
}

// Does a result keep the input's average scaled Jacobian (at most kAverageLoss below it)?
// docs/METHOD.md §12: the pipeline trades no average for a better worst element.
bool keeps_average(const QualitySummary& result, const QualitySummary& input) {
  return result.scaled_jacobian.average >= input.scaled_jacobian.average - kAverageLoss;
}

// Is candidate a better than b, for a run on `input`? Fewer inverted elements; then keeping the
// input's average; then the criterion `better` (docs/METHOD.md §12).
bool better_result(const QualitySummary& a, const QualitySummary& b, const QualitySummary& input) {
  if (a.inverted != b.inverted) return a.inverted < b.inverted;
  const bool ka = keeps_average(a, input), kb = keeps_average(b, input);
  if (ka != kb) return ka;
  return better(a, b);
}

// Each stage's work records its own report in the stage.
void run_flow(HexMesh& m, const HexFlowOptions& f, PipelineStage& s) { s.hex_flow = flow_hex(m, f); }
void run_flow(QuadMesh& m, const HexFlowOptions& f, PipelineStage& s) {
  s.surface_flow = flow_surface(m, f.surface);
}
// `start`: the mesh's positions as the stage starts, which the pipeline holds anyway.
void run_optimize(HexMesh& m, OptimizeOptions opt, PipelineStage& s,
                  const std::vector<Vec3>& start) {
  opt.start_points = &start;
  s.optimize = optimize_hex(m, opt);
}
void run_optimize(QuadMesh& m, OptimizeOptions opt, PipelineStage& s,
                  const std::vector<Vec3>& start) {
  opt.start_points = &start;
  s.optimize = optimize_quads(m, opt);
}

HexFlowOptions flow_options(const PipelineOptions& o) {
  HexFlowOptions f = o.flow;
  if (!f.progress) f.progress = o.progress;
  if (!f.surface.progress) f.surface.progress = o.progress;
  return f;
}
OptimizeOptions optimize_options(const PipelineOptions& o) {
  OptimizeOptions p = o.optimize;
  if (!p.progress) p.progress = o.progress;
  return p;
}
// The final smart pass: no denoising, a few tangent and interior steps, smart acceptance.
HexFlowOptions smart_pass_options(const PipelineOptions& o) {
  HexFlowOptions f = flow_options(o);
  f.surface.denoise = false;
  f.surface.tangent_steps = o.final_pass_steps;
  f.surface.smart = true;
  f.interior_steps = o.final_pass_steps;
  f.smart = true;
  return f;
}

int element_node(const HexMesh& m, int e, int k) { return m.hex(e)[k]; }
int element_node(const QuadMesh& m, int e, int k) { return m.quad(e)[k]; }
int element_nodes(const HexMesh&) { return 8; }
int element_nodes(const QuadMesh&) { return 4; }

// Hexes of the mesh on a boundary face turned against the surface around it (a fold of the
// surface, reversed_boundary_faces): hex id -> that face's vertices. None for quad meshes.
std::map<int, Quad> hexes_on_folds(const HexMesh& mesh) {
  std::map<int, Quad> out;
  const HexTopology& t = mesh.topology();
  const std::vector<char> folded = reversed_boundary_faces(mesh);
  for (std::size_t f = 0; f < folded.size(); ++f)
    if (folded[f]) out.emplace(t.boundary_face_hex[f], t.boundary_faces[f]);
  return out;
}
std::map<int, Quad> hexes_on_folds(const QuadMesh&) { return {}; }

// Every element of the result that is still inverted, with the reason: the optimiser's own
// (an element it proved it cannot fix with the given freedom); that its boundary face lies
// where the surface folds over itself and the boundary is held on that surface; or that no
// patch it tried found a position of the free vertices with every corner positive.
template <class Mesh>
std::vector<UnfixableElement> left_inverted(const Mesh& mesh, const std::vector<PipelineStage>& stages,
                                            const PipelineOptions& options) {
  std::vector<UnfixableElement> out;
  const auto q = qualities(mesh);
  std::map<int, UnfixableElement> known;
  for (const PipelineStage& s : stages) {
    if (s.name != "optimize" || !s.optimize) continue;
    for (const UnfixableElement& e : s.optimize->unfixable) known[e.element] = e;
  }
  const char* kind = element_nodes(mesh) == 8 ? "hex " : "quad ";
  const auto& boundary = mesh.topology().is_boundary_vertex;
  const bool any_inverted =
      std::any_of(q.begin(), q.end(), [](const auto& r) { return r.inverted; });
  const std::map<int, Quad> folds = any_inverted ? hexes_on_folds(mesh) : std::map<int, Quad>{};
  for (std::size_t e = 0; e < q.size(); ++e) {
    if (!q[e].inverted) continue;
    const auto it = known.find(static_cast<int>(e));
    if (it != known.end()) {
      out.push_back(it->second);
      continue;
    }
    bool on_boundary = false;
    for (int k = 0; k < element_nodes(mesh); ++k)
      on_boundary = on_boundary || boundary[element_node(mesh, static_cast<int>(e), k)];
    UnfixableElement u;
    u.element = static_cast<int>(e);
    const auto fold = folds.find(static_cast<int>(e));
    if (fold != folds.end() && options.optimize.surface_tolerance == 0 &&
        !options.optimize.fixed_boundary) {
      const Quad& f = fold->second;
      u.reason = kind + std::to_string(e) + ": still inverted; its boundary face (vertices " +
                 std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) +
                 " " + std::to_string(f[3]) +
                 ") faces against the boundary faces around it: the input surface folds over "
                 "itself there, and with the boundary held on that surface no patch the "
                 "optimiser tried unfolds it (let the boundary leave the surface where it "
                 "folds: --surface-tolerance D)";
      out.push_back(u);
      continue;
    }
    u.reason = kind + std::to_string(e) +
               ": still inverted; no patch the optimiser tried (its tangled region as a whole, "
               "then up to " + std::to_string(options.optimize.max_rings) +
               " vertex rings around it, with the barrier and then by its scaled Jacobians) has "
               "a position of its free vertices with every corner positive" +
               (on_boundary && options.optimize.fixed_boundary
                    ? " (it has a vertex on the fixed boundary: try without --fixed-boundary)"
                    : "");
    out.push_back(u);
  }
  return out;
}

template <class Mesh>
struct Candidate {
  std::string name;
  std::vector<Vec3> points;
  QualitySummary summary;
};

// The run's surface domain (docs/METHOD.md §10), built once on the input and passed to both
// stages: hex meshes only (a quad surface is its own surface).
std::unique_ptr<SurfaceDomain> make_domain(const HexMesh& m, const PipelineOptions& o) {
  // Pinned: the options' flags, else the point field fixed_field; and every vertex of a cell
  // that is not a hex (tets, pyramids, wedges kept with the mesh are never distorted), but for
  // a quad that is a face of a hex (gmsh and Exodus files carry their boundary faces as quad
  // cells): it moves with its hex's face, and pinning it would fix the whole boundary.
  SurfaceDomainOptions d = o.surface_domain;
  if (d.pinned.empty() && !o.fixed_field.empty()) d.pinned = pinned_from_field(m, o.fixed_field);
  if (m.num_other_cells() > 0) {
    const OtherCells& oc = m.other_cells();
    std::vector<std::array<int, 4>> faces;  // sorted vertex ids of every hex face
    auto sorted_face = [](const int* q) {
      std::array<int, 4> f{q[0], q[1], q[2], q[3]};
      std::sort(f.begin(), f.end());
      return f;
    };
    for (std::size_t c = 0; c < oc.size(); ++c)
      if (oc.types[c] == 9 /* VTK_QUAD */ && oc.cell_size(c) == 4) {
        faces.reserve(6 * m.num_hexes());
        for (std::size_t h = 0; h < m.num_hexes(); ++h)
          for (int k = 0; k < 6; ++k) {
            int q[4];
            for (int i = 0; i < 4; ++i) q[i] = m.hex(static_cast<int>(h))[kHexFaces[k][i]];
            faces.push_back(sorted_face(q));
          }
        std::sort(faces.begin(), faces.end());
        break;
      }
    if (d.pinned.empty()) d.pinned.assign(m.num_vertices(), 0);
    for (std::size_t c = 0; c < oc.size(); ++c) {
      const int* cell = oc.cell(c);
      if (oc.types[c] == 9 /* VTK_QUAD */ && oc.cell_size(c) == 4 &&
          std::binary_search(faces.begin(), faces.end(), sorted_face(cell)))
        continue;
      for (int k = 0; k < oc.cell_size(c); ++k)
        if (cell[k] >= 0 && static_cast<std::size_t>(cell[k]) < d.pinned.size()) d.pinned[cell[k]] = 1;
    }
  }
  return std::make_unique<SurfaceDomain>(m, d);
}
std::unique_ptr<SurfaceDomain> make_domain(const QuadMesh&, const PipelineOptions& o) {
  if (o.surface_domain.target || !o.surface_domain.pinned.empty())
    throw OptionsError("--surface and fixed vertices apply to hex meshes only");
  return nullptr;
}

// Where the boundary ended: the domain's counts, boundary_vertices_off_surface (farther than
// max(surface_tolerance, 1e-9 of the diagonal)), max_surface_distance_diagonal.
std::optional<SurfaceDomainReport> surface_report(const HexMesh& m, const SurfaceDomain* d,
                                                  const OptimizeOptions& o) {
  SurfaceDomainReport j;
  j.domain = surface_domain_counts(*d);
  const double tol = std::max(o.surface_tolerance, 1e-9 * d->diagonal());
  double worst = 0;
  long off = 0;
  for (int v : m.topology().boundary_vertices) {
    const double x = d->distance(m.point(v));
    worst = std::max(worst, x);
    off += x > tol;
  }
  j.boundary_vertices_off_surface = off;
  j.max_surface_distance_diagonal = d->diagonal() > 0 ? worst / d->diagonal() : 0.0;
  return j;
}
std::optional<SurfaceDomainReport> surface_report(const QuadMesh&, const SurfaceDomain*,
                                                  const OptimizeOptions&) {
  return std::nullopt;
}

template <class Mesh>
PipelineReport run_impl(Mesh& mesh, const PipelineOptions& options_in) {
  options_in.validate();
  const std::unique_ptr<SurfaceDomain> domain = make_domain(mesh, options_in);
  PipelineOptions options = options_in;
  options.flow.domain = domain.get();
  options.optimize.domain = domain.get();
  const auto t_all = Clock::now();
  PipelineReport rep;
  rep.mode = options.mode;
  {
    // The per-element qualities are freed before the stages run (80 bytes per hex).
    const auto q0 = qualities(mesh);
    rep.before = summarize(q0);
    rep.bad_before = count_bad(q0, options.optimize);
  }
  rep.element = rep.before.element;
  rep.measure = measure_name(mesh);
  rep.measure_before = measure(mesh);
  const std::vector<Vec3> input = mesh.points();
  double t_extra = 0;  // seconds of a reused fallback

  // Runs one stage on `mesh` and records it. `start` holds the mesh's positions as the stage
  // begins (the input, or a candidate's): they are put back if the stage fails, so no stage
  // needs a copy of its own.
  auto stage = [&](const std::string& name, const std::vector<Vec3>& start,
                   auto&& work) -> PipelineStage& {
    QualitySummary before;
    std::size_t bad_prev = 0;
    {
      const auto qb = qualities(mesh);
      before = summarize(qb);
      bad_prev = count_bad(qb, options.optimize);
    }
    PipelineStage s;
    s.name = name;
    if (options.progress) options.progress(name, 0, 0);
    const auto t0 = Clock::now();
    try {
      work(s);
    } catch (const OptionsError&) {
      throw;
    } catch (const Error& e) {
      mesh.points() = start;
      s.status = StageStatus::failed;
      s.error = e.what();
    }
    s.seconds = since(t0);
    const auto q = qualities(mesh);
    s.after = summarize(q);
    s.inverted_fixed = static_cast<long long>(before.inverted) - static_cast<long long>(s.after.inverted);
    s.bad_fixed = static_cast<long long>(bad_prev) - static_cast<long long>(count_bad(q, options.optimize));
    rep.stages.push_back(std::move(s));
    return rep.stages.back();
  };

  if (options.mode == PipelineMode::flow) {
    const HexFlowOptions f = flow_options(options);
    PipelineStage& s = stage("flow", input, [&](PipelineStage& st) { run_flow(mesh, f, st); });
    if (s.status != StageStatus::ok) rep.failed = s.error;
  } else if (options.mode == PipelineMode::optimize) {
    const OptimizeOptions p = optimize_options(options);
    PipelineStage& s =
        stage("optimize", input, [&](PipelineStage& st) { run_optimize(mesh, p, st, input); });
    if (s.status != StageStatus::ok) rep.failed = s.error;
  } else {
    std::vector<Candidate<Mesh>> cands;
    // 1. flow on the whole mesh
    const HexFlowOptions f = flow_options(options);
    stage("flow", input, [&](PipelineStage& st) { run_flow(mesh, f, st); });
    Candidate<Mesh> flowed{"flow", mesh.points(), rep.stages.back().after};
    // 2. one optimisation, from the flow's result unless the flow made the mesh worse than the
    //    input (more inverted; as many and a lower worst element; or an average it may not
    //    lose): then from the input (docs/METHOD.md §12).
    const bool from_input = better_result(rep.before, flowed.summary, rep.before);
    if (from_input) mesh.points() = input;
    const OptimizeOptions p = optimize_options(options);
    const std::vector<Vec3>& opt_start = from_input ? input : flowed.points;
    PipelineStage& opt = stage("optimize", opt_start,
                               [&](PipelineStage& st) { run_optimize(mesh, p, st, opt_start); });
    opt.start = from_input ? OptimizeStart::input : OptimizeStart::flow;
    const std::string optimised = from_input ? "optimize" : "flow+optimize";
    cands.push_back({optimised, mesh.points(), opt.after});
    cands.push_back(std::move(flowed));
    // 3. optimisation alone on the input: when already computed (it costs nothing), or when
    //    asked for (fallback)
    if (!from_input && options.precomputed_fallback &&
        options.precomputed_fallback->points.size() == input.size()) {
      // The fallback starts from the input, whose quality is rep.before / rep.bad_before.
      const PrecomputedFallback& pre = *options.precomputed_fallback;
      mesh.points() = pre.points;
      const auto q = qualities(mesh);
      PipelineStage s;
      s.name = "fallback";
      s.seconds = pre.seconds;
      t_extra = pre.seconds;
      s.after = summarize(q);
      s.inverted_fixed = static_cast<long long>(rep.before.inverted) - static_cast<long long>(s.after.inverted);
      s.bad_fixed = static_cast<long long>(rep.bad_before) - static_cast<long long>(count_bad(q, options.optimize));
      s.optimize = pre.report;
      s.reused = true;
      rep.stages.push_back(std::move(s));
      cands.push_back({"optimize", mesh.points(), rep.stages.back().after});
    } else if (options.fallback && !from_input) {
      mesh.points() = input;
      stage("fallback", input, [&](PipelineStage& st) { run_optimize(mesh, p, st, input); });
      cands.push_back({"optimize", mesh.points(), rep.stages.back().after});
    }
    cands.push_back({"input", input, rep.before});
    // 4. selection by better_result (ties go to the earlier candidate)
    std::size_t best = 0;
    for (std::size_t i = 1; i < cands.size(); ++i)
      if (better_result(cands[i].summary, cands[best].summary, rep.before)) best = i;
    mesh.points() = cands[best].points;
    rep.selected = cands[best].name;
    if (rep.stages.back().name == "fallback" && rep.stages.back().status == StageStatus::ok)
      rep.stages.back().status = rep.selected == "optimize" ? StageStatus::kept : StageStatus::discarded;
    // 5. final smart pass
    if (options.final_pass_steps > 0) {
      const HexFlowOptions sp = smart_pass_options(options);
      const QualitySummary sel = cands[best].summary;
      PipelineStage& s =
          stage("smart", cands[best].points, [&](PipelineStage& st) { run_flow(mesh, sp, st); });
      if (s.status == StageStatus::ok) {
        // Kept when not worse by the criterion and, when the selected mesh has no inverted
        // element, without trading its average away (a slightly higher worst element bought
        // with a lower average is no gain then: the optimiser's average stage has already
        // spent what the pass could win).
        if (better_result(sel, s.after, rep.before) ||
            (sel.inverted == 0 &&
             s.after.scaled_jacobian.average < sel.scaled_jacobian.average - kSmartAverageLoss)) {
          mesh.points() = cands[best].points;
          s.status = StageStatus::discarded;
        } else {
          s.status = StageStatus::kept;
          rep.selected += "+smart";
        }
      }
    }
  }

  const auto q1 = qualities(mesh);
  rep.after = summarize(q1);
  rep.bad_after = count_bad(q1, options.optimize);
  // 6. final check (combined): never more inverted elements than the input.
  if (options.mode == PipelineMode::combined && rep.after.inverted > rep.before.inverted) {
    mesh.points() = input;
    rep.after = rep.before;
    rep.bad_after = rep.bad_before;
    rep.selected = "input";
  }
  if (options.mode != PipelineMode::flow && rep.after.inverted > 0)
    rep.left_inverted = left_inverted(mesh, rep.stages, options);
  rep.measure_after = measure(mesh);
  if (domain) rep.surface = surface_report(mesh, domain.get(), options.optimize);
  rep.seconds = since(t_all) + t_extra;
  return rep;
}

template <class Mesh>
void quality_fields(Mesh& mesh) {
  set_quality_fields(mesh.cell_fields(), qualities(mesh));
}

}  // namespace

std::string to_string(PipelineMode mode) {
  switch (mode) {
    case PipelineMode::combined: return "combined";
    case PipelineMode::flow: return "flow";
    case PipelineMode::optimize: return "optimize";
  }
  return "combined";
}

PipelineMode parse_pipeline_mode(const std::string& name) {
  if (name == "combined") return PipelineMode::combined;
  if (name == "flow") return PipelineMode::flow;
  if (name == "optimize") return PipelineMode::optimize;
  throw OptionsError("mode must be combined, flow or optimize (got '" + name + "')");
}

void PipelineOptions::validate() const {
  surface_domain.validate();
  flow.validate();
  optimize.validate();
  if (final_pass_steps < 0)
    throw OptionsError("PipelineOptions", "final_pass_steps",
                       "must be >= 0, got " + std::to_string(final_pass_steps));
}

const char* to_string(StageStatus status) {
  switch (status) {
    case StageStatus::ok: return "ok";
    case StageStatus::kept: return "kept";
    case StageStatus::discarded: return "discarded";
    case StageStatus::failed: return "failed";
  }
  return "ok";
}

std::string PipelineStage::status_text() const {
  return status == StageStatus::failed ? "failed: " + error : to_string(status);
}

double PipelineReport::measure_change() const {
  return measure_before != 0 ? (measure_after - measure_before) / std::abs(measure_before) : 0.0;
}

std::string PipelineReport::brief_report() const {
  std::string s = "pipeline (" + to_string(mode) + ", " + element + ")";
  if (!selected.empty()) s += ": selected " + selected;
  if (!failed.empty()) s += ": failed: " + failed;
  s += "\n  before: " + before.brief_report() + "\n  after:  " + after.brief_report() + "\n";
  for (const PipelineStage& st : stages) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.2f s", st.seconds);
    s += "  " + st.name + ": " + st.status_text() + ", " + buf + ", inverted fixed " +
         std::to_string(st.inverted_fixed) + ", bad fixed " + std::to_string(st.bad_fixed) + "\n";
  }
  s += "  left inverted: " + std::to_string(left_inverted.size()) + "\n";
  return s;
}

PipelineReport run_pipeline(HexMesh& mesh, const PipelineOptions& options) {
  return run_impl(mesh, options);
}
PipelineReport run_pipeline(QuadMesh& mesh, const PipelineOptions& options) {
  return run_impl(mesh, options);
}

QualitySummary mesh_summary(const HexMesh& mesh) { return summarize(hex_mesh_quality(mesh)); }
QualitySummary mesh_summary(const QuadMesh& mesh) { return summarize(quad_mesh_quality(mesh)); }
void add_quality_fields(HexMesh& mesh) { quality_fields(mesh); }
void add_quality_fields(QuadMesh& mesh) { quality_fields(mesh); }

}  // namespace hexflow

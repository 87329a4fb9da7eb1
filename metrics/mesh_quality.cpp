// Mesh-level quality (see mesh_quality.h).
#include "metrics/mesh_quality.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <type_traits>

#include "mesh/huge_pages_detail.h"

namespace hexflow {

namespace {
// Large fresh outputs on huge pages before the first touch (a 1M-hex result is 40 MB; in 4 KiB
// pages its first-touch faults cost more than the metrics themselves).
template <class T>
void size_output(std::vector<T>& out, std::size_t n) {
  if (out.capacity() < n) {
    std::vector<T>().swap(out);
    reserve_huge(out, n);
  }
  out.resize(n);
}
}  // namespace

void hex_mesh_quality(const HexMesh& mesh, std::vector<HexQuality>& out) {
  hex_mesh_quality(mesh.points().data(), mesh.hexes().data(), mesh.num_hexes(), out);
}

namespace {
// Ids: Hex (one element per hex) or std::int64_t (eight per hex). num_points > 0: every chunk's
// vertex ids are checked against [0, num_points) before its hexes are evaluated (the ids are
// then in cache); returns false when some id is not.
template <class Ids>
bool hex_mesh_quality_raw(const Vec3* points, std::size_t num_points, const Ids* hexes,
                          std::size_t n, std::vector<HexQuality>& out) {
  constexpr std::size_t stride = std::is_same_v<Ids, Hex> ? 1 : 8;
  size_output(out, n);
  constexpr std::size_t kChunk = 2048;
  const long chunks = static_cast<long>((n + kChunk - 1) / kChunk);
  int bad = 0;
#pragma omp parallel for schedule(static) if (chunks > 1) reduction(| : bad)
  for (long c = 0; c < chunks; ++c) {
    const std::size_t b = static_cast<std::size_t>(c) * kChunk;
    const std::size_t e = std::min(n, b + kChunk);
    if (num_points > 0) {
      using Id = std::conditional_t<stride == 1, int, Ids>;
      const Id* ids = reinterpret_cast<const Id*>(hexes + b * stride);
      const std::size_t m = 8 * (e - b);
      // A plain loop (the compiler vectorises it where it can; an `omp simd` request that it
      // cannot meet is a warning under clang at -O1).
      std::int64_t lo = ids[0], hi = ids[0];
      for (std::size_t i = 0; i < m; ++i) {
        lo = std::min<std::int64_t>(lo, ids[i]);
        hi = std::max<std::int64_t>(hi, ids[i]);
      }
      if (lo < 0 || static_cast<std::uint64_t>(hi) >= num_points) {
        bad = 1;
        continue;
      }
    }
    hex_quality_range(points, hexes + b * stride, e - b, out.data() + b);
  }
  return bad == 0;
}
}  // namespace

void hex_mesh_quality(const Vec3* points, const Hex* hexes, std::size_t n,
                      std::vector<HexQuality>& out) {
  hex_mesh_quality_raw(points, 0, hexes, n, out);
}
void hex_mesh_quality(const Vec3* points, const std::int64_t* hexes, std::size_t n,
                      std::vector<HexQuality>& out) {
  hex_mesh_quality_raw(points, 0, hexes, n, out);
}
bool hex_mesh_quality_checked(const Vec3* points, std::size_t num_points, const Hex* hexes,
                              std::size_t n, std::vector<HexQuality>& out) {
  return num_points > 0 && hex_mesh_quality_raw(points, num_points, hexes, n, out);
}
bool hex_mesh_quality_checked(const Vec3* points, std::size_t num_points,
                              const std::int64_t* hexes, std::size_t n,
                              std::vector<HexQuality>& out) {
  return num_points > 0 && hex_mesh_quality_raw(points, num_points, hexes, n, out);
}

int histogram_bin(double v, double lo, double hi, int bins) {
  // Clamped in floating point: converting a huge t (an inverted element's 1e30) to int first
  // would be undefined.
  const double t = (v - lo) / (hi - lo) * bins;
  if (!(t >= 0)) return 0;
  if (t >= bins - 1) return bins - 1;
  return static_cast<int>(t);
}

std::vector<HexQuality> hex_mesh_quality(const HexMesh& mesh) {
  std::vector<HexQuality> out;
  hex_mesh_quality(mesh, out);
  return out;
}

std::vector<Vec3> quad_reference_normals(const QuadMesh& mesh) {
  const auto& quads = mesh.quads();
  const auto& pts = mesh.points();
  const std::size_t nq = quads.size();
  std::vector<Vec3> area(nq);
  for (std::size_t q = 0; q < nq; ++q) {
    const Quad& Q = quads[q];
    area[q] = 0.5 * (pts[Q[2]] - pts[Q[0]]).cross(pts[Q[3]] - pts[Q[1]]);
  }
  std::vector<Vec3> normals(nq, Vec3::Zero());
  if (nq == 0) return normals;

  // Planar? Best-fit plane of the quads' vertices.
  Vec3 lo, hi;
  bounding_box(pts, lo, hi);
  const double diag = (hi - lo).norm();
  Vec3 centroid = Vec3::Zero();
  std::size_t count = 0;
  for (const Quad& Q : quads)
    for (int k = 0; k < 4; ++k) centroid += pts[Q[k]], ++count;
  centroid /= static_cast<double>(count);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Quad& Q : quads)
    for (int k = 0; k < 4; ++k) {
      const Vec3 d = pts[Q[k]] - centroid;
      cov += d * d.transpose();
    }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Vec3 plane = eig.eigenvectors().col(0).normalized();
  double max_dist = 0;
  for (const Quad& Q : quads)
    for (int k = 0; k < 4; ++k) max_dist = std::max(max_dist, std::abs(plane.dot(pts[Q[k]] - centroid)));
  if (max_dist <= 1e-9 * diag) {
    double total = 0;
    for (const Vec3& a : area) total += plane.dot(a);
    if (total < 0) plane = -plane;
    std::fill(normals.begin(), normals.end(), plane);
    return normals;
  }

  // Curved surface: orientation of each quad's neighbourhood (the quads around its four
  // vertices, the quad itself included once per vertex).
  const Csr& vq = mesh.topology().vertex_quads;
  for (std::size_t q = 0; q < nq; ++q) {
    Vec3 s = Vec3::Zero();
    for (int k = 0; k < 4; ++k)
      for (int r : vq.row(quads[q][k]))
        s += area[r];
    const double l = s.norm();
    if (l > 0)
      normals[q] = s / l;
    else
      normals[q] = area[q].norm() > 0 ? Vec3(area[q].normalized()) : Vec3::Zero();
  }
  return normals;
}

std::vector<QuadQuality> quad_mesh_quality(const QuadMesh& mesh) {
  const std::vector<Vec3> normals = quad_reference_normals(mesh);
  const auto& quads = mesh.quads();
  const auto& pts = mesh.points();
  const long n = static_cast<long>(quads.size());
  std::vector<QuadQuality> out(quads.size());
#pragma omp parallel for schedule(static) if (n > 4096)
  for (long q = 0; q < n; ++q) {
    std::array<Vec3, 4> p;
    for (int k = 0; k < 4; ++k) p[k] = pts[quads[q][k]];
    out[q] = quad_quality(p, normals[q]);
  }
  return out;
}

namespace {

struct Range {
  double lo, hi;
};
struct MetricSpec {
  bool higher_is_better;
  Range acceptable;
  Range hist;
};
constexpr int kBins = 20;

// Partial statistics of a run of elements; runs of a fixed length (independent of the thread
// count) are merged in order, so the summary is the same on any number of threads. m2 is the sum
// of squared deviations from the run's own mean (the runs' m2 are combined by Chan's formula in
// merge), so a run is read once and the values need not be kept for a second pass.
constexpr std::size_t kRun = 1 << 16;
struct Part {
  std::size_t inverted = 0, degenerate = 0, n_ok = 0, n_valid = 0, count = 0;
  double worst[3] = {0, 0, 0}, best[3] = {0, 0, 0}, worst_valid[3] = {0, 0, 0};
  double sum[3] = {0, 0, 0}, sum_valid[3] = {0, 0, 0};
  double m2[3] = {0, 0, 0}, m2_valid[3] = {0, 0, 0};
  bool any_best[3] = {false, false, false}, any_valid[3] = {false, false, false};
  std::size_t accept[3] = {0, 0, 0};
  std::size_t hist[3][kBins] = {};
};

inline double better_of(bool hi, double a, double b) { return hi ? std::max(a, b) : std::min(a, b); }
inline double worse_of(bool hi, double a, double b) { return hi ? std::min(a, b) : std::max(a, b); }

template <class Q>
void accumulate(const Q* qs, std::size_t n, const MetricSpec (&spec)[3], Part& p) {
  for (std::size_t i = 0; i < n; ++i) {
    const Q& q = qs[i];
    p.inverted += q.inverted;
    p.degenerate += q.degenerate;
    const double v[3] = {q.scaled_jacobian, q.condition, q.oddy};
    if (!q.degenerate) ++p.n_ok;
    if (!q.degenerate && !q.inverted) ++p.n_valid;
    for (int m = 0; m < 3; ++m) {
      const bool hi = spec[m].higher_is_better;
      double w = v[m];
      if (q.degenerate && m == 0) w = std::min(w, 0.0);
      p.worst[m] = p.count == 0 ? w : worse_of(hi, p.worst[m], w);
      if (q.degenerate) continue;
      p.sum[m] += v[m];
      p.best[m] = p.any_best[m] ? better_of(hi, p.best[m], v[m]) : v[m];
      p.any_best[m] = true;
      if (!q.inverted) {
        p.sum_valid[m] += v[m];
        p.worst_valid[m] = p.any_valid[m] ? worse_of(hi, p.worst_valid[m], v[m]) : v[m];
        p.any_valid[m] = true;
      }
      if (v[m] >= spec[m].acceptable.lo && v[m] <= spec[m].acceptable.hi) ++p.accept[m];
      ++p.hist[m][histogram_bin(v[m], spec[m].hist.lo, spec[m].hist.hi, kBins)];
    }
    ++p.count;
  }
  // Squared deviations from this run's means (the run is still in cache).
  double mean[3], mean_valid[3];
  for (int m = 0; m < 3; ++m) {
    mean[m] = p.n_ok ? p.sum[m] / static_cast<double>(p.n_ok) : 0.0;
    mean_valid[m] = p.n_valid ? p.sum_valid[m] / static_cast<double>(p.n_valid) : 0.0;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Q& q = qs[i];
    if (q.degenerate) continue;
    const double v[3] = {q.scaled_jacobian, q.condition, q.oddy};
    for (int m = 0; m < 3; ++m) {
      const double d = v[m] - mean[m];
      p.m2[m] += d * d;
      if (!q.inverted) {
        const double dv = v[m] - mean_valid[m];
        p.m2_valid[m] += dv * dv;
      }
    }
  }
}

// Chan, Golub and LeVeque's pairwise update: the sum of squared deviations of two groups joined,
// from each group's count, sum and own sum of squared deviations.
double joined_m2(std::size_t na, double sa, double m2a, std::size_t nb, double sb, double m2b) {
  if (na == 0) return m2b;
  if (nb == 0) return m2a;
  const double a = static_cast<double>(na), b = static_cast<double>(nb);
  const double d = sb / b - sa / a;
  return m2a + m2b + d * d * (a * b / (a + b));
}

void merge(Part& a, const Part& b, const MetricSpec (&spec)[3]) {
  if (b.count == 0) return;
  for (int m = 0; m < 3; ++m) {
    a.m2[m] = joined_m2(a.n_ok, a.sum[m], a.m2[m], b.n_ok, b.sum[m], b.m2[m]);
    a.m2_valid[m] = joined_m2(a.n_valid, a.sum_valid[m], a.m2_valid[m], b.n_valid, b.sum_valid[m], b.m2_valid[m]);
    const bool hi = spec[m].higher_is_better;
    a.worst[m] = a.count == 0 ? b.worst[m] : worse_of(hi, a.worst[m], b.worst[m]);
    if (b.any_best[m]) a.best[m] = a.any_best[m] ? better_of(hi, a.best[m], b.best[m]) : b.best[m];
    if (b.any_valid[m])
      a.worst_valid[m] =
          a.any_valid[m] ? worse_of(hi, a.worst_valid[m], b.worst_valid[m]) : b.worst_valid[m];
    a.any_best[m] |= b.any_best[m];
    a.any_valid[m] |= b.any_valid[m];
    a.sum[m] += b.sum[m];
    a.sum_valid[m] += b.sum_valid[m];
    a.accept[m] += b.accept[m];
    for (int k = 0; k < kBins; ++k) a.hist[m][k] += b.hist[m][k];
  }
  a.inverted += b.inverted;
  a.degenerate += b.degenerate;
  a.n_ok += b.n_ok;
  a.n_valid += b.n_valid;
  a.count += b.count;
}

// The summary from the parts of consecutive runs of kRun elements (merged in order).
QualitySummary finish(const std::vector<Part>& parts, std::size_t elements, const char* element,
                      const MetricSpec (&spec)[3]) {
  Part all;
  for (const Part& p : parts) merge(all, p, spec);

  QualitySummary s;
  s.element = element;
  s.elements = elements;
  s.inverted = all.inverted;
  s.degenerate = all.degenerate;
  MetricStats* stats[3] = {&s.scaled_jacobian, &s.condition, &s.oddy};
  for (int m = 0; m < 3; ++m) {
    MetricStats& st = *stats[m];
    st.hist_lo = spec[m].hist.lo;
    st.hist_hi = spec[m].hist.hi;
    st.histogram.assign(all.hist[m], all.hist[m] + kBins);
    st.worst = all.worst[m];
    st.best = all.any_best[m] ? all.best[m] : 0.0;
    st.worst_valid = all.any_valid[m] ? all.worst_valid[m] : 0.0;
    st.average = all.n_ok ? all.sum[m] / static_cast<double>(all.n_ok) : 0.0;
    st.average_valid = all.n_valid ? all.sum_valid[m] / static_cast<double>(all.n_valid) : 0.0;
    st.acceptable =
        elements == 0 ? 0.0 : static_cast<double>(all.accept[m]) / static_cast<double>(elements);
  }
  for (int m = 0; m < 3; ++m) {
    stats[m]->stddev = all.n_ok ? std::sqrt(all.m2[m] / static_cast<double>(all.n_ok)) : 0.0;
    stats[m]->stddev_valid = all.n_valid ? std::sqrt(all.m2_valid[m] / static_cast<double>(all.n_valid)) : 0.0;
  }
  return s;
}

template <class Q>
QualitySummary summarize_impl(const std::vector<Q>& qs, const char* element,
                              const MetricSpec (&spec)[3]) {
  const std::size_t runs = (qs.size() + kRun - 1) / kRun;
  std::vector<Part> parts(std::max<std::size_t>(runs, 1));
#pragma omp parallel for schedule(static) if (runs > 1)
  for (long r = 0; r < static_cast<long>(runs); ++r) {
    const std::size_t b = static_cast<std::size_t>(r) * kRun;
    accumulate(qs.data() + b, std::min(kRun, qs.size() - b), spec, parts[static_cast<std::size_t>(r)]);
  }
  return finish(parts, qs.size(), element, spec);
}

constexpr MetricSpec kHexSpec[3] = {{true, {0.5, 1.0}, {-1.0, 1.0}},
                                    {false, {1.0, 8.0}, {1.0, 5.0}},
                                    {false, {0.0, 0.5}, {0.0, 2.0}}};
constexpr MetricSpec kQuadSpec[3] = {{true, {0.3, 1.0}, {-1.0, 1.0}},
                                     {false, {1.0, 4.0}, {1.0, 5.0}},
                                     {false, {0.0, 0.5}, {0.0, 2.0}}};

}  // namespace

QualitySummary summarize(const std::vector<HexQuality>& q) {
  return summarize_impl(q, "hex", kHexSpec);
}
QualitySummary summarize(const std::vector<QuadQuality>& q) {
  return summarize_impl(q, "quad", kQuadSpec);
}

QualitySummary hex_mesh_summary(const HexMesh& mesh) {
  const std::size_t n = mesh.num_hexes();
  const std::size_t runs = (n + kRun - 1) / kRun;
  std::vector<Part> parts(std::max<std::size_t>(runs, 1));
  const Vec3* points = mesh.points().data();
  const Hex* hexes = mesh.hexes().data();
#pragma omp parallel if (runs > 1)
  {
    std::vector<HexQuality> run(std::min(kRun, n));
#pragma omp for schedule(static)
    for (long r = 0; r < static_cast<long>(runs); ++r) {
      const std::size_t b = static_cast<std::size_t>(r) * kRun, len = std::min(kRun, n - b);
      hex_quality_range(points, hexes + b, len, run.data());
      accumulate(run.data(), len, kHexSpec, parts[static_cast<std::size_t>(r)]);
    }
  }
  return finish(parts, n, "hex", kHexSpec);
}

MetricRange acceptable_range(const std::string& element, Metric metric) {
  const auto& spec = element == "quad" ? kQuadSpec : kHexSpec;
  const MetricSpec& m = spec[static_cast<int>(metric)];
  return {m.acceptable.lo, m.acceptable.hi};
}

std::string QualitySummary::brief_report() const {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%zu %s, %zu inverted, %zu degenerate, scaled Jacobian %.4g / %.4g / %.4g",
                elements, element == "quad" ? "quads" : "hexes", inverted, degenerate,
                scaled_jacobian.best, scaled_jacobian.average, scaled_jacobian.worst);
  return buf;
}

namespace {
template <class Q>
void set_quality_fields_impl(Fields& f, const std::vector<Q>& q) {
  const std::size_t n = q.size();
  std::vector<double> sj(n), cond(n), oddy(n), inv(n), deg(n);
  for (std::size_t i = 0; i < n; ++i) {
    sj[i] = q[i].scaled_jacobian;
    cond[i] = q[i].condition;
    oddy[i] = q[i].oddy;
    inv[i] = q[i].inverted ? 1.0 : 0.0;
    deg[i] = q[i].degenerate ? 1.0 : 0.0;
  }
  f["scaled_jacobian"] = std::move(sj);
  f["condition"] = std::move(cond);
  f["oddy"] = std::move(oddy);
  f["inverted"] = std::move(inv);
  f["degenerate"] = std::move(deg);
}
}  // namespace

void set_quality_fields(Fields& f, const std::vector<HexQuality>& q) { set_quality_fields_impl(f, q); }
void set_quality_fields(Fields& f, const std::vector<QuadQuality>& q) { set_quality_fields_impl(f, q); }

}  // namespace hexflow

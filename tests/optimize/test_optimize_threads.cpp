// Determinism: the optimiser, the flow and the combined pipeline give the same bits on 1 and 2
// threads and on a second run (no time budget by default: nothing depends on the clock).
#include <catch2/catch.hpp>

#include <omp.h>

#include <string>

#include "improve/pipeline.h"
#include "mesh/io/mesh_io.h"
#include "optimize/optimize_mesh.h"

using namespace hexflow;

namespace {

std::string data(const std::string& name) { return std::string(HEXFLOW_DATA_DIR) + "/" + name; }

// Number of points whose coordinates differ in any bit.
std::size_t differing(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  REQUIRE(a.size() == b.size());
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) n += !(a[i][0] == b[i][0] && a[i][1] == b[i][1] && a[i][2] == b[i][2]);
  return n;
}

// Runs `work` with OpenMP's default thread count set to `threads`, restoring it afterwards.
template <class F>
auto with_threads(int threads, F&& work) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  auto result = work();
  omp_set_num_threads(saved);
  return result;
}

}  // namespace

TEST_CASE("optimize (sliding boundary) on a noisy ball: 0 points differ between 1 and 2 threads "
          "and between two runs, over >= 2 rounds",
          "[optimize][determinism]") {
  const HexMesh input = read_hex_mesh(data("ball_noise.vtk"));
  OptimizeOptions o;
  auto run = [&](int threads) {
    HexMesh m = input;
    OptimizeOptions oo = o;
    oo.threads = threads;
    const OptimizeReport r = optimize_hex(m, oo);
    return std::make_pair(m.points(), r);
  };
  const auto one = run(1), two = run(2), again = run(2);
  CHECK(one.second.rounds >= 2);
  CHECK(one.second.inverted_after < one.second.inverted_before);
  CHECK(differing(one.first, two.first) == 0);
  CHECK(differing(two.first, again.first) == 0);
  CHECK(one.second.rounds == two.second.rounds);
  CHECK(one.second.patches_accepted == two.second.patches_accepted);
}

TEST_CASE("flow, optimize and combined on a noisy ball: 0 points differ between 1 and 2 threads",
          "[optimize][determinism]") {
  const HexMesh input = read_hex_mesh(data("ball_noise.vtk"));
  for (PipelineMode mode : {PipelineMode::flow, PipelineMode::optimize, PipelineMode::combined}) {
    PipelineOptions o;
    o.mode = mode;
    auto run = [&](int threads) {
      return with_threads(threads, [&] {
        HexMesh m = input;
        run_pipeline(m, o);
        return m.points();
      });
    };
    INFO("mode " << to_string(mode));
    const auto one = run(1), two = run(2);
    CHECK(differing(one, two) == 0);
    CHECK(differing(one, input.points()) > 0);
  }
}

TEST_CASE("combined keeps the average scaled Jacobian within 0.005 of the input's (a noisy ball "
          "and pave2.e), never adds an inverted hex, untangles pave2.e's 4 inverted hexes and "
          "raises its worst above 0.5",
          "[optimize][pipeline]") {
  for (const std::string& name : {std::string("ball_noise.vtk"), std::string("pave2.e.vtk")}) {
    HexMesh m = read_hex_mesh(data(name));
    const QualitySummary before = mesh_summary(m);
    PipelineOptions o;
    const PipelineReport r = run_pipeline(m, o);
    const QualitySummary after = mesh_summary(m);
    INFO(name << ": average " << before.scaled_jacobian.average << " -> "
              << after.scaled_jacobian.average << ", selected " << r.selected);
    CHECK(after.scaled_jacobian.average >= before.scaled_jacobian.average - kAverageLoss);
    CHECK(after.inverted <= before.inverted);
    if (name == "pave2.e.vtk") {
      CHECK(after.inverted == 0);
      CHECK(after.scaled_jacobian.worst > 0.5);
      CHECK(after.scaled_jacobian.average > 0.93);  // the optimiser's average stage
    }
  }
}

TEST_CASE("cub_fru, combined with no budget: the worst scaled Jacobian and the worst condition "
          "number are not worse than the input's, and the average stage's repeated pairs take "
          "the average scaled Jacobian from 0.9231 to > 0.94",
          "[optimize][pipeline]") {
  HexMesh m = read_hex_mesh(data("cub_fru.vtk"));
  const QualitySummary before = mesh_summary(m);
  PipelineOptions o;
  const PipelineReport r = run_pipeline(m, o);
  const QualitySummary after = mesh_summary(m);
  INFO("average " << before.scaled_jacobian.average << " -> " << after.scaled_jacobian.average
                  << ", worst " << before.scaled_jacobian.worst << " -> "
                  << after.scaled_jacobian.worst << ", selected " << r.selected);
  CHECK(after.inverted == 0);
  CHECK(after.scaled_jacobian.worst >= before.scaled_jacobian.worst);
  CHECK(after.scaled_jacobian.average >= before.scaled_jacobian.average);
  CHECK(after.scaled_jacobian.average > 0.94);  // 0.9426 measured; one pair of solves: 0.9305
  CHECK(after.condition.worst <= before.condition.worst);
  const PipelineStage* opt = nullptr;
  for (const PipelineStage& st : r.stages)
    if (st.name == "optimize") opt = &st;
  REQUIRE(opt);
  REQUIRE(opt->optimize);
  REQUIRE(opt->optimize->average_stage);
  CHECK(opt->optimize->average_stage->back().pair >= 3);
}

// Warm-started studies (warm_samples.hpp): the plan is fixed by the design,
// the waves give bitwise the same outputs for any thread count, for a
// resumed run and for a slice of the rows, a failed parent leaves its child
// a cold start, and on the tank case the warm study's indices equal the cold
// study's to the solver's tolerance.
#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <cstring>
#include <map>
#include <stdexcept>

#include "fixtures.hpp"
#include "ancfit/case/case_io.hpp"
#include "ancfit/sensitivity/sensitivity_study.hpp"
#include "ancfit/sensitivity/sobol.hpp"
#include "ancfit/sensitivity/warm_samples.hpp"
#include "support.hpp"

using namespace ancfit;

namespace {

using ancfit::test::bitwise_equal;

// NaN-aware largest |a - b| (NaN in both places counts as equal).
double largest_difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  double d = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    const double x = a.data()[i], y = b.data()[i];
    if (std::isnan(x) && std::isnan(y)) continue;
    d = std::max(d, std::isfinite(x - y) ? std::abs(x - y) : INFINITY);
  }
  return d;
}

Eigen::MatrixXd small_saltelli(int n, unsigned seed = 3) {
  SobolOptions options;
  options.base_samples = n;
  options.seed = seed;
  return saltelli_design({{"a", 0.0, 1.0}, {"b", -5.0, 5.0}, {"c", 100.0, 300.0}}, options);
}

// A stand-in for a warm-started solve whose result remembers where it
// started: y = sum of the parameters + 1e-3 * (the parent's y), state = (y).
// Rows with a < 0.1 fail.
std::vector<double> chained(const std::vector<double>& p, const Eigen::VectorXd* start, Eigen::VectorXd* state) {
  if (p[0] < 0.1) throw std::runtime_error("a < 0.1");
  double y = p[0] + p[1] + p[2];
  if (start) y += 1e-3 * (*start)(0);
  if (state) *state = Eigen::VectorXd::Constant(1, y);
  return {y, start ? 1.0 : 0.0};
}

SampleRunOptions threads(int t) {
  SampleRunOptions o;
  o.threads = t;
  o.progress = false;
  return o;
}

}  // namespace

TEST_CASE("The warm-start plan: parents of earlier waves, nearest in the scaled design", "[sensitivity][warm]") {
  const Eigen::MatrixXd design = small_saltelli(32);  // 160 rows, k = 3
  const WarmStartPlan plan = plan_warm_starts(design);
  REQUIRE(plan.parent.size() == 160);
  CHECK(plan.waves == 7);  // [0,4) [4,8) [8,16) [16,32) [32,64) [64,128) [128,160)
  for (Eigen::Index r = 0; r < kColdStartRows; ++r) CHECK(plan.parent[static_cast<std::size_t>(r)] == -1);
  // The rule, by brute force: the nearest earlier-wave row in the design
  // scaled by the column spans, ties to the lower row.
  Eigen::MatrixXd scaled = design;
  for (Eigen::Index c = 0; c < design.cols(); ++c)
    scaled.col(c) =
        (design.col(c).array() - design.col(c).minCoeff()) / (design.col(c).maxCoeff() - design.col(c).minCoeff());
  int ab_from_a = 0;
  for (Eigen::Index r = kColdStartRows; r < design.rows(); ++r) {
    const auto p = plan.parent[static_cast<std::size_t>(r)];
    REQUIRE(p >= 0);
    REQUIRE(plan.wave[static_cast<std::size_t>(p)] < plan.wave[static_cast<std::size_t>(r)]);
    const double d = (scaled.row(r) - scaled.row(p)).squaredNorm();
    for (Eigen::Index q = 0; q < design.rows(); ++q)
      if (plan.wave[static_cast<std::size_t>(q)] < plan.wave[static_cast<std::size_t>(r)])
        REQUIRE((q < p ? d < (scaled.row(r) - scaled.row(q)).squaredNorm()
                       : d <= (scaled.row(r) - scaled.row(q)).squaredNorm()));
    if (r >= 64 && p == r % 32) ++ab_from_a;  // AB_i row j and its A row j differ in one coordinate
  }
  // Where its A row is the nearest (measured 30 of the 96 AB rows).
  CHECK(ab_from_a > 0);
  // Nothing but the design decides it.
  const WarmStartPlan again = plan_warm_starts(design);
  CHECK(again.parent == plan.parent);
  CHECK(again.wave == plan.wave);
  // A design too small for a second wave.
  CHECK(plan_warm_starts(design.topRows(3)).waves == 1);
}

TEST_CASE("Warm runs: bitwise the same for any thread count, resumed or sliced", "[sensitivity][warm][resume]") {
  const Eigen::MatrixXd design = small_saltelli(32);
  const WarmStartPlan plan = plan_warm_starts(design);
  int failed_one = 0, failed_four = 0;
  const auto one = run_samples_warm(chained, design, plan, 0, design.rows(), threads(1), &failed_one);
  const auto four = run_samples_warm(chained, design, plan, 0, design.rows(), threads(4), &failed_four);
  CHECK(one == four);
  CHECK(failed_one == failed_four);
  CHECK(failed_one > 0);

  // Serially, in design order, by the rule: the parent's y, or a cold start
  // when the parent failed.
  std::vector<std::vector<double>> serial(static_cast<std::size_t>(design.rows()));
  for (Eigen::Index r = 0; r < design.rows(); ++r) {
    const std::vector<double> p = {design(r, 0), design(r, 1), design(r, 2)};
    const Eigen::Index parent = plan.parent[static_cast<std::size_t>(r)];
    Eigen::VectorXd start;
    const bool warm = parent >= 0 && !serial[static_cast<std::size_t>(parent)].empty();
    if (warm) start = Eigen::VectorXd::Constant(1, serial[static_cast<std::size_t>(parent)][0]);
    try {
      serial[static_cast<std::size_t>(r)] = chained(p, warm ? &start : nullptr, nullptr);
    } catch (const std::runtime_error&) {}
  }
  CHECK(one == serial);

  // Resumed: every third row (failed ones too) taken from an earlier run;
  // their states are recomputed where a child needs them.
  std::map<Eigen::Index, SampleOutcome> finished;
  for (Eigen::Index r = 0; r < design.rows(); r += 3)
    finished[r] = {one[static_cast<std::size_t>(r)], one[static_cast<std::size_t>(r)].empty() ? "a < 0.1" : ""};
  SampleRunOptions resume = threads(2);
  resume.finished = &finished;
  std::atomic<int> reported{0}, reported_again{0};  // (Catch's CHECK is not for worker threads)
  resume.on_run = [&](Eigen::Index row, const SampleOutcome&) {
    ++reported;
    if (row % 3 == 0) ++reported_again;
  };
  CHECK(run_samples_warm(chained, design, plan, 0, design.rows(), resume) == one);
  CHECK(reported == static_cast<int>(design.rows()) - static_cast<int>(finished.size()));
  CHECK(reported_again == 0);

  // A slice, as on one MPI rank: its parents lie before it.
  const auto slice = run_samples_warm(chained, design, plan, 100, 130, threads(2));
  CHECK(slice == std::vector<std::vector<double>>(one.begin() + 100, one.begin() + 130));
}

namespace {

using ancfit::test::kTankCase;

// The 250 rpm tank case on 8 elements over three of the fit file's ranges.
SensitivityStudy small_study() {
  return SensitivityStudy(read_case(kTankCase, {"mesh.elements=8"}), {{"hydro.fy_scale", 1.0, 2.0, true, false},
                                                                      {"damping.ratio", 0.01, 0.08, true, true},
                                                                      {"drive.rpm", 200.0, 300.0, true, false}});
}

StudyRunOptions study_run(int threads, bool warm) {
  StudyRunOptions o;
  o.threads = threads;
  o.progress = false;
  o.warm_start = warm;
  return o;
}

}  // namespace

TEST_CASE("A warm Sobol study: bitwise over threads and resumes, the cold indices to tolerance",
          "[sensitivity][warm][resume]") {
  const SensitivityStudy study = small_study();
  SobolOptions options;
  options.base_samples = 8;  // 40 runs
  options.seed = 5;
  options.bootstrap = 50;
  const SobolStudy cold = run_sobol(study, options, study_run(2, false));
  const SobolStudy one = run_sobol(study, options, study_run(1, true));
  const SobolStudy two = run_sobol(study, options, study_run(2, true));
  REQUIRE(cold.failures.empty());
  REQUIRE(one.failures.empty());
  CHECK(one.outputs == two.outputs);
  CHECK(bitwise_equal(one.indices.S1, two.indices.S1));
  CHECK(bitwise_equal(one.indices.ST, two.indices.ST));
  CHECK(bitwise_equal(one.indices.S1_conf, two.indices.S1_conf));
  CHECK(bitwise_equal(one.indices.ST_conf, two.indices.ST_conf));
  CHECK(study_json(study, one)["starts"] == "warm");
  CHECK(study_json(study, cold)["starts"] == "cold");

  // Warm and cold solves meet the same tolerance (1e-10 of the loads): the
  // outputs agree to it, the indices as far as 8 base rows amplify it.
  // Measured: outputs 4.4e-11 relative, S1 9.3e-8, ST 2.6e-8 (the 896-run
  // example: 1.0e-10, 5.6e-11, 3.2e-11; docs/performance.md).
  double output_difference = 0.0;
  for (std::size_t r = 0; r < one.outputs.size(); ++r)
    for (std::size_t o = 0; o < one.outputs[r].size(); ++o) {
      if (o == 2 || o == 3) continue;  // s_at_max_*: on a grid, they may jump
      const double scale = std::max(std::abs(cold.outputs[r][o]), 1e-3);
      output_difference = std::max(output_difference, std::abs(one.outputs[r][o] - cold.outputs[r][o]) / scale);
    }
  INFO("largest relative output difference " << output_difference);
  CHECK(output_difference < 2.5e-10);
  Eigen::MatrixXd s1 = one.indices.S1, s1_cold = cold.indices.S1, st = one.indices.ST, st_cold = cold.indices.ST;
  for (Eigen::Index o : {2, 3})
    s1.row(o).setZero(), s1_cold.row(o).setZero(), st.row(o).setZero(), st_cold.row(o).setZero();
  const double s1_difference = largest_difference(s1, s1_cold), st_difference = largest_difference(st, st_cold);
  INFO("largest index difference S1 " << s1_difference << ", ST " << st_difference);
  CHECK(s1_difference < 5e-7);
  CHECK(st_difference < 5e-7);

  // Resumed from half of the rows (the journal's records), on 2 threads.
  std::map<Eigen::Index, SampleOutcome> finished;
  for (Eigen::Index r = 1; r < one.design.rows(); r += 2) finished[r] = {one.outputs[static_cast<std::size_t>(r)], ""};
  StudyRunOptions resume = study_run(2, true);
  resume.finished = &finished;
  const SobolStudy resumed = run_sobol(study, options, resume);
  CHECK(resumed.outputs == one.outputs);
  CHECK(bitwise_equal(resumed.indices.S1, one.indices.S1));
  CHECK(bitwise_equal(resumed.indices.ST, one.indices.ST));
}

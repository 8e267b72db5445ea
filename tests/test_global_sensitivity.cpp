// Global sensitivity estimators against functions with known answers:
// Ishigami and the Sobol g-function (analytic Sobol indices), linear and
// Ishigami Morris effects (exact for the p = 4 grid), determinism across
// thread counts, failed runs.  With Sobol points the errors are well inside
// the bootstrap intervals (which treat the points as random); over 20 seeds
// the largest Ishigami / g-function error at N = 4096 was 0.0024.
#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

#include "ancfit/general/errors.hpp"
#include "ancfit/sensitivity/morris.hpp"
#include "ancfit/sensitivity/sample_runner.hpp"
#include "ancfit/sensitivity/sobol.hpp"
#include "support.hpp"

using namespace ancfit;

namespace {

const double pi = std::acos(-1.0);

std::vector<ParameterRange> ishigami_ranges() { return {{"x1", -pi, pi}, {"x2", -pi, pi}, {"x3", -pi, pi}}; }

// Second output: the same plus a large offset (S1 must not change).
std::vector<double> ishigami(const std::vector<double>& x) {
  const double f = std::sin(x[0]) + 7.0 * std::pow(std::sin(x[1]), 2) + 0.1 * std::pow(x[2], 4) * std::sin(x[0]);
  return {f, f + 1000.0};
}

struct Analytic {
  std::vector<double> s1, st;
};

// Ishigami, a = 7, b = 0.1 (Sobol' and Levitan 1999).
Analytic ishigami_indices() {
  const double a = 7.0, b = 0.1, p4 = std::pow(pi, 4), p8 = std::pow(pi, 8);
  const double v1 = 0.5 * std::pow(1.0 + b * p4 / 5.0, 2);
  const double v2 = a * a / 8.0;
  const double v13 = b * b * p8 * (1.0 / 18.0 - 1.0 / 50.0);
  const double v = v1 + v2 + v13;
  return {{v1 / v, v2 / v, 0.0}, {(v1 + v13) / v, v2 / v, v13 / v}};
}

const std::vector<double> g_a = {0, 1, 4.5, 9, 99, 99};

std::vector<double> g_function(const std::vector<double>& x) {
  double g = 1.0;
  for (std::size_t i = 0; i < g_a.size(); ++i) g *= (std::abs(4.0 * x[i] - 2.0) + g_a[i]) / (1.0 + g_a[i]);
  return {g};
}

Analytic g_indices() {
  std::vector<double> vi;
  double prod = 1.0;
  for (double a : g_a) {
    vi.push_back(1.0 / (3.0 * (1.0 + a) * (1.0 + a)));
    prod *= 1.0 + vi.back();
  }
  const double v = prod - 1.0;
  Analytic result;
  for (double x : vi) {
    result.s1.push_back(x / v);
    result.st.push_back(x * (prod / (1.0 + x)) / v);
  }
  return result;
}

using ancfit::test::bitwise_equal;

SampleRunOptions quiet(int threads) {
  SampleRunOptions options;
  options.threads = threads;
  options.progress = false;
  return options;
}

}  // namespace

TEST_CASE("Analytic references match the published Ishigami values", "[sensitivity]") {
  const Analytic ref = ishigami_indices();
  CHECK(ref.s1[0] == Approx(0.3139).margin(1e-4));
  CHECK(ref.s1[1] == Approx(0.4424).margin(1e-4));
  CHECK(ref.st[0] == Approx(0.5576).margin(1e-4));
  CHECK(ref.st[2] == Approx(0.2437).margin(1e-4));
}

TEST_CASE("run_samples keeps row order, slices and counts failures", "[sensitivity]") {
  Eigen::MatrixXd samples(50, 2);
  for (int i = 0; i < 50; ++i) samples.row(i) << i, 0.5 * i;
  const ModelFunction f = [](const std::vector<double>& x) -> std::vector<double> {
    if (static_cast<int>(x[0]) % 7 == 3) throw SolverError("no convergence");
    if (static_cast<int>(x[0]) == 12) return {NAN, 1.0};
    return {x[0] + x[1], x[0] * x[1]};
  };
  std::atomic<int> reported{0};
  SampleRunOptions options = quiet(4);
  options.on_failure = [&](Eigen::Index row, const std::string& reason) {
    ++reported;
    if (row == 12) CHECK(reason == "non-finite output");
    if (row == 3) CHECK(reason == "no convergence");
  };
  int failed = -1;
  const auto results = run_samples(f, samples, options, &failed);
  REQUIRE(results.size() == 50);
  CHECK(failed == 8);  // 3, 10, 17, 24, 31, 38, 45 and the NaN at 12
  CHECK(reported == 8);
  for (int i = 0; i < 50; ++i) {
    if (i % 7 == 3 || i == 12) {
      CHECK(results[i].empty());
    } else {
      REQUIRE(results[i].size() == 2);
      CHECK(results[i][0] == 1.5 * i);
      CHECK(results[i][1] == 0.5 * i * i);
    }
  }
  int failed_slice = -1;
  const auto slice = run_samples(f, samples, 20, 35, quiet(3), &failed_slice);
  REQUIRE(slice.size() == 15);
  CHECK(failed_slice == 2);  // 24, 31
  for (int i = 0; i < 15; ++i) CHECK(slice[i] == results[20 + i]);
  CHECK(run_samples(f, samples, 7, 7, quiet(2)).empty());
  CHECK_THROWS_AS(run_samples(f, samples, 40, 51, quiet(2)), std::invalid_argument);
}

TEST_CASE("run_samples takes finished rows as they are and runs only the others", "[sensitivity][resume]") {
  Eigen::MatrixXd samples(20, 1);
  for (int i = 0; i < 20; ++i) samples(i, 0) = i;
  std::atomic<int> calls{0};
  const ModelFunction f = [&calls](const std::vector<double>& x) -> std::vector<double> {
    ++calls;
    if (static_cast<int>(x[0]) == 5) throw SolverError("no convergence");
    return {2.0 * x[0]};
  };
  // A resumed study: rows 0-3 done (row 2 failed, with its reason), row 9 done
  // with outputs f would not give (they must be taken, not recomputed).
  std::map<Eigen::Index, SampleOutcome> finished = {
      {0, {{0.0}, ""}}, {1, {{2.0}, ""}}, {2, {{}, "earlier failure"}}, {3, {{6.0}, ""}}, {9, {{-1.0}, ""}}};
  std::vector<std::pair<Eigen::Index, std::string>> failures;
  std::set<Eigen::Index> ran;
  SampleRunOptions options = quiet(3);
  options.finished = &finished;
  options.on_failure = [&](Eigen::Index row, const std::string& reason) { failures.emplace_back(row, reason); };
  // Recorded on the workers (serialized), checked here: Catch2 2 asserts on
  // the test's thread only.
  std::vector<std::pair<Eigen::Index, SampleOutcome>> outcomes;
  options.on_run = [&](Eigen::Index row, const SampleOutcome& outcome) { outcomes.emplace_back(row, outcome); };
  int failed = -1;
  const auto results = run_samples(f, samples, options, &failed);
  for (const auto& [row, outcome] : outcomes) {
    CHECK(ran.insert(row).second);
    CHECK(outcome.reason.empty() == (row != 5));
    if (row == 5)
      CHECK(outcome.reason == "no convergence");
    else
      CHECK(outcome.outputs == std::vector<double>{2.0 * double(row)});
  }
  CHECK(calls == 15);
  CHECK(ran.size() == 15);
  CHECK(ran.count(2) == 0);
  CHECK(ran.count(9) == 0);
  CHECK(failed == 2);
  std::sort(failures.begin(), failures.end());
  CHECK(failures == std::vector<std::pair<Eigen::Index, std::string>>{{2, "earlier failure"}, {5, "no convergence"}});
  CHECK(results[2].empty());
  CHECK(results[5].empty());
  CHECK(results[9] == std::vector<double>{-1.0});
  CHECK(results[19] == std::vector<double>{38.0});
  // A callback that cannot record (a full disk) stops the runs and is rethrown.
  options.finished = nullptr;
  options.on_run = [](Eigen::Index, const SampleOutcome&) { throw std::runtime_error("journal full"); };
  calls = 0;
  CHECK_THROWS_WITH(run_samples(f, samples, options), "journal full");
  CHECK(calls < 20);
}

TEST_CASE("Saltelli design: blocks A, B, AB_i inside the ranges", "[sensitivity]") {
  const std::vector<ParameterRange> ranges = {{"a", 0, 1}, {"b", -2, 3}, {"c", 10, 10.5}};
  SobolOptions options;
  options.base_samples = 64;
  const Eigen::MatrixXd d = saltelli_design(ranges, options);
  REQUIRE(d.rows() == 64 * 5);
  REQUIRE(d.cols() == 3);
  const Eigen::MatrixXd a = d.topRows(64), b = d.middleRows(64, 64);
  for (int i = 0; i < 3; ++i) {
    CHECK(d.col(i).minCoeff() >= ranges[i].lower);
    CHECK(d.col(i).maxCoeff() < ranges[i].upper);
    Eigen::MatrixXd expected = a;
    expected.col(i) = b.col(i);
    CHECK(d.middleRows((2 + i) * 64, 64) == expected);
    // Balanced: a power-of-2 Sobol net (also shifted) puts 32 points in each half.
    int lower_half = 0;
    for (int j = 0; j < 64; ++j) lower_half += a(j, i) < 0.5 * (ranges[i].lower + ranges[i].upper) ? 1 : 0;
    CHECK(lower_half == 32);
  }
  CHECK(saltelli_design(ranges, options) == d);  // same seed, same design
  options.seed = 2;
  CHECK(saltelli_design(ranges, options) != d);
  options.seed = 0;  // unshifted, points 64..127 of the sequence: a net too
  const Eigen::MatrixXd plain = saltelli_design(ranges, options);
  for (int i = 0; i < 3; ++i) {
    int lower_half = 0;
    for (int j = 0; j < 64; ++j) lower_half += plain(j, i) < 0.5 * (ranges[i].lower + ranges[i].upper) ? 1 : 0;
    CHECK(lower_half == 32);
  }
  CHECK_THROWS_AS(saltelli_design({{"x", 1, 1}}, options), InputError);
}

TEST_CASE("Sobol indices of the Ishigami function, N = 4096", "[sensitivity]") {
  const auto ranges = ishigami_ranges();
  SobolOptions options;
  options.base_samples = 4096;
  const Eigen::MatrixXd design = saltelli_design(ranges, options);
  int failed = -1;
  const auto outputs = run_samples(ishigami, design, quiet(0), &failed);
  CHECK(failed == 0);
  const SobolResult r = sobol_analyse(ranges, options, design, outputs);
  CHECK(r.failed == 0);
  CHECK(r.excluded == 0);
  CHECK(r.used == 4096);
  REQUIRE(r.S1.rows() == 2);
  REQUIRE(r.S1.cols() == 3);
  const Analytic ref = ishigami_indices();
  for (int i = 0; i < 3; ++i) {
    INFO("x" << i + 1 << ": S1 " << r.S1(0, i) << " +- " << r.S1_conf(0, i) << ", ST " << r.ST(0, i) << " +- "
             << r.ST_conf(0, i));
    CHECK(r.S1_conf(0, i) > 0.0);
    CHECK(r.ST_conf(0, i) > 0.0);
    CHECK(r.S1_conf(0, i) < 0.1);
    CHECK(std::abs(r.S1(0, i) - ref.s1[i]) < 0.01);
    CHECK(std::abs(r.ST(0, i) - ref.st[i]) < 0.01);
    CHECK(std::abs(r.S1(0, i) - ref.s1[i]) < 1.5 * r.S1_conf(0, i));
    CHECK(std::abs(r.ST(0, i) - ref.st[i]) < 1.5 * r.ST_conf(0, i));
    // A constant offset of 1000 (std of f is 3.7) changes nothing.
    // Measured 1.3e-15 (was 1e-9); the offset is 270 standard deviations of f,
    // so 100 eps of it is 6e-12.
    CHECK(r.S1(1, i) == Approx(r.S1(0, i)).margin(1e-11));
    CHECK(r.ST(1, i) == Approx(r.ST(0, i)).margin(1e-11));
    CHECK(r.S1_conf(1, i) == Approx(r.S1_conf(0, i)).margin(1e-11));
  }
}

TEST_CASE("Sobol indices of the g-function, a = (0, 1, 4.5, 9, 99, 99)", "[sensitivity]") {
  std::vector<ParameterRange> ranges;
  for (int i = 0; i < 6; ++i) ranges.push_back({"x" + std::to_string(i + 1), 0.0, 1.0});
  SobolOptions options;
  options.base_samples = 4096;
  options.seed = 7;
  const Eigen::MatrixXd design = saltelli_design(ranges, options);
  const SobolResult r = sobol_analyse(ranges, options, design, run_samples(g_function, design, quiet(0)));
  const Analytic ref = g_indices();
  CHECK(ref.s1[0] == Approx(0.7164).margin(1e-4));  // V = 0.46533
  for (int i = 0; i < 6; ++i) {
    INFO("x" << i + 1 << ": S1 " << r.S1(0, i) << " (" << ref.s1[i] << ") +- " << r.S1_conf(0, i) << ", ST "
             << r.ST(0, i) << " (" << ref.st[i] << ") +- " << r.ST_conf(0, i));
    CHECK(std::abs(r.S1(0, i) - ref.s1[i]) < 0.01);
    CHECK(std::abs(r.ST(0, i) - ref.st[i]) < 0.01);
    CHECK(std::abs(r.S1(0, i) - ref.s1[i]) < 1.5 * r.S1_conf(0, i));
    CHECK(std::abs(r.ST(0, i) - ref.st[i]) < 1.5 * r.ST_conf(0, i));
  }
  // The unimportant ones are told apart: ST of x5, x6 tiny, of x1 dominant.
  CHECK(r.ST(0, 4) < 0.001);
  CHECK(r.ST(0, 5) < 0.001);
  CHECK(r.ST(0, 0) > 0.7);
}

TEST_CASE("Same seed, bitwise the same results with 1 and 4 threads", "[sensitivity]") {
  const auto ranges = ishigami_ranges();
  SobolOptions sobol;
  sobol.base_samples = 512;
  const Eigen::MatrixXd design = saltelli_design(ranges, sobol);
  const auto out1 = run_samples(ishigami, design, quiet(1));
  const auto out4 = run_samples(ishigami, design, quiet(4));
  CHECK(out1 == out4);
  const SobolResult r1 = sobol_analyse(ranges, sobol, design, out1);
  const SobolResult r4 = sobol_analyse(ranges, sobol, design, out4);
  CHECK(bitwise_equal(r1.S1, r4.S1));
  CHECK(bitwise_equal(r1.S1_conf, r4.S1_conf));
  CHECK(bitwise_equal(r1.ST, r4.ST));
  CHECK(bitwise_equal(r1.ST_conf, r4.ST_conf));

  MorrisOptions morris;
  morris.trajectories = 30;
  const Eigen::MatrixXd md = morris_design(ranges, morris);
  CHECK(bitwise_equal(md, morris_design(ranges, morris)));
  const MorrisResult m1 = morris_analyse(ranges, morris, md, run_samples(ishigami, md, quiet(1)));
  const MorrisResult m4 = morris_analyse(ranges, morris, md, run_samples(ishigami, md, quiet(4)));
  CHECK(bitwise_equal(m1.mu, m4.mu));
  CHECK(bitwise_equal(m1.mu_star, m4.mu_star));
  CHECK(bitwise_equal(m1.sigma, m4.sigma));
  CHECK(bitwise_equal(m1.mu_star_conf, m4.mu_star_conf));
}

TEST_CASE("Morris design: one-at-a-time steps of Delta on the p-level grid", "[sensitivity]") {
  const std::vector<ParameterRange> ranges = {{"a", 0, 1}, {"b", -2, 4}, {"c", 1, 2}, {"d", 0, 3}};
  for (int levels : {2, 4, 6}) {
    for (int candidates : {0, 40}) {
      MorrisOptions options;
      options.trajectories = 10;
      options.levels = levels;
      options.candidates = candidates;
      const Eigen::MatrixXd d = morris_design(ranges, options);
      REQUIRE(d.rows() == 10 * 5);
      REQUIRE(d.cols() == 4);
      const double delta = levels / (2.0 * (levels - 1));
      for (int t = 0; t < 10; ++t) {
        std::set<int> moved;
        for (int m = 0; m < 4; ++m) {
          int changed = 0;
          for (int i = 0; i < 4; ++i) {
            const double width = ranges[i].upper - ranges[i].lower;
            const double u0 = (d(t * 5 + m, i) - ranges[i].lower) / width;
            // On the grid {0, 1/(p-1), ..., 1}.
            CHECK(std::abs(u0 * (levels - 1) - std::round(u0 * (levels - 1))) < 1e-13);  // measured 8.9e-16 (was 1e-12)
            CHECK(u0 >= 0.0);
            CHECK(u0 <= 1.0);
            const double du = (d(t * 5 + m + 1, i) - d(t * 5 + m, i)) / width;
            if (du != 0.0) {
              ++changed;
              moved.insert(i);
              CHECK(std::abs(du) == Approx(delta));
            }
          }
          CHECK(changed == 1);
        }
        CHECK(moved.size() == 4);
      }
    }
  }
  MorrisOptions bad;
  bad.levels = 3;
  CHECK_THROWS_AS(morris_design(ranges, bad), InputError);
}

TEST_CASE("Morris on a linear function: mu* = |c| range exactly, sigma = 0", "[sensitivity]") {
  const std::vector<ParameterRange> ranges = {{"a", 0, 1}, {"b", -2, 4}, {"c", 1, 2}, {"d", 10, 13}};
  const std::vector<double> c = {2.0, -0.5, 0.0, 3.0};
  const ModelFunction f = [&](const std::vector<double>& x) {
    double y = 1.0;
    for (int i = 0; i < 4; ++i) y += c[i] * x[i];
    return std::vector<double>{y, -2.0 * y};
  };
  for (int candidates : {0, 50}) {
    MorrisOptions options;
    options.trajectories = 12;
    options.candidates = candidates;
    const Eigen::MatrixXd d = morris_design(ranges, options);
    const MorrisResult r = morris_analyse(ranges, options, d, run_samples(f, d, quiet(2)));
    CHECK(r.used == 12);
    for (int i = 0; i < 4; ++i) {
      const double width = ranges[i].upper - ranges[i].lower;
      // Measured 5.3e-15 at most (each was 1e-10).
      CHECK(r.mu(0, i) == Approx(c[i] * width).margin(1e-13));
      CHECK(r.mu_star(0, i) == Approx(std::abs(c[i]) * width).margin(1e-13));
      CHECK(r.mu_star(1, i) == Approx(2.0 * std::abs(c[i]) * width).margin(1e-13));
      CHECK(r.sigma(0, i) == Approx(0.0).margin(1e-13));
      CHECK(r.mu_star_conf(0, i) == Approx(0.0).margin(1e-13));
    }
  }
}

TEST_CASE("Morris on Ishigami: the p = 4 effects, x3 acts only by interaction", "[sensitivity]") {
  // On the grid {-pi, -pi/3, pi/3, pi} with Delta = 2/3 each step of x2 is
  // +-7 (3/4) / (2/3) = +-7.875; x1 steps always raise sin x1 by sqrt(3)/2,
  // times 1 + 0.1 x3^4 with x3 uniform on the grid; x3 steps change x3^4 by
  // pi^4 80/81, times 0.1 sin x1, which is 0 for half the x1 levels.
  const double e1 = 0.75 * std::sqrt(3.0) * (1.0 + 0.05 * std::pow(pi, 4) * 82.0 / 81.0);  // 7.70
  const double e2 = 7.875;
  const double e3 = 0.5 * 0.15 * std::pow(pi, 4) * 80.0 / 81.0 * std::sqrt(3.0) / 2.0;  // 6.25
  const auto ranges = ishigami_ranges();
  MorrisOptions options;
  options.trajectories = 500;
  const Eigen::MatrixXd d = morris_design(ranges, options);
  const MorrisResult r = morris_analyse(ranges, options, d, run_samples(ishigami, d, quiet(0)));
  INFO("mu* " << r.mu_star.row(0) << " +- " << r.mu_star_conf.row(0) << ", sigma " << r.sigma.row(0));
  CHECK(r.mu_star(0, 1) == Approx(e2).epsilon(1e-12));
  CHECK(std::abs(r.mu_star(0, 0) - e1) < 1.5 * r.mu_star_conf(0, 0));
  CHECK(std::abs(r.mu_star(0, 2) - e3) < 1.5 * r.mu_star_conf(0, 2));
  // The bootstrap of a mean: 1.96 std(|EE|) / sqrt(r), and |EE_1| = EE_1.
  CHECK(r.mu_star_conf(0, 0) == Approx(1.959964 * r.sigma(0, 0) / std::sqrt(500.0)).epsilon(0.15));
  // x1 monotonic on the grid: mu = mu*.  x3: mu ~ 0, sigma > mu*.
  CHECK(r.mu(0, 0) == Approx(r.mu_star(0, 0)).epsilon(1e-12));
  CHECK(r.mu_star(0, 2) > 5.0);
  CHECK(std::abs(r.mu(0, 2)) < 0.2 * r.mu_star(0, 2));
  CHECK(r.sigma(0, 2) > 1.2 * r.mu_star(0, 2));
  CHECK(r.sigma(0, 0) < r.mu_star(0, 0));
  // Ranking: x3 is the least influential (as its total index 0.24 says).
  CHECK(r.mu_star(0, 2) < r.mu_star(0, 0));
  CHECK(r.mu_star(0, 2) < r.mu_star(0, 1));
}

TEST_CASE("Failed runs are counted and their rows left out", "[sensitivity]") {
  const auto ranges = ishigami_ranges();
  // Fails for x1 > 2.5 (throws) and x2 < -3 (NaN).
  const ModelFunction f = [](const std::vector<double>& x) {
    if (x[0] > 2.5) throw SolverError("no convergence");
    if (x[1] < -3.0) return std::vector<double>{NAN, 0.0};
    return ishigami(x);
  };
  auto bad = [](const Eigen::MatrixXd& d, Eigen::Index row) { return d(row, 0) > 2.5 || d(row, 1) < -3.0; };

  SECTION("Sobol") {
    SobolOptions options;
    options.base_samples = 2048;
    const Eigen::MatrixXd d = saltelli_design(ranges, options);
    int failed = -1;
    const auto outputs = run_samples(f, d, quiet(3), &failed);
    int expected_failed = 0, expected_excluded = 0;
    for (Eigen::Index row = 0; row < d.rows(); ++row) expected_failed += bad(d, row) ? 1 : 0;
    for (Eigen::Index j = 0; j < 2048; ++j) {
      bool any = false;
      for (int block = 0; block < 5; ++block) any = any || bad(d, block * 2048 + j);
      expected_excluded += any ? 1 : 0;
    }
    REQUIRE(expected_failed > 100);
    CHECK(failed == expected_failed);
    const SobolResult r = sobol_analyse(ranges, options, d, outputs);
    CHECK(r.failed == expected_failed);
    CHECK(r.excluded == expected_excluded);
    CHECK(r.used == 2048 - expected_excluded);
    CHECK(r.S1.allFinite());
    CHECK(r.ST.allFinite());
    CHECK(r.ST_conf.allFinite());
    // Still close to the full-range answer (the domain lost a little of x1, x2).
    const Analytic ref = ishigami_indices();
    for (int i = 0; i < 3; ++i) CHECK(std::abs(r.ST(0, i) - ref.st[i]) < 0.1);
  }
  SECTION("Morris") {
    const ModelFunction linear = [](const std::vector<double>& x) {
      if (x[0] > 3.0) throw std::runtime_error("out of range");
      return std::vector<double>{3.0 * x[0] - x[1] + 0.5 * x[2]};
    };
    MorrisOptions options;
    options.trajectories = 40;
    const Eigen::MatrixXd d = morris_design(ranges, options);
    int failed = -1;
    const auto outputs = run_samples(linear, d, quiet(2), &failed);
    int expected_excluded = 0, expected_failed = 0;
    for (int t = 0; t < 40; ++t) {
      bool any = false;
      for (int m = 0; m < 4; ++m) {
        const bool b = d(t * 4 + m, 0) > 3.0;
        any = any || b;
        expected_failed += b ? 1 : 0;
      }
      expected_excluded += any ? 1 : 0;
    }
    REQUIRE(expected_excluded > 0);
    REQUIRE(expected_excluded < 38);
    CHECK(failed == expected_failed);
    const MorrisResult r = morris_analyse(ranges, options, d, outputs);
    CHECK(r.failed == expected_failed);
    CHECK(r.excluded == expected_excluded);
    CHECK(r.used == 40 - expected_excluded);
    CHECK(r.mu_star(0, 0) == Approx(3.0 * 2 * pi).epsilon(1e-12));
    CHECK(r.mu_star(0, 1) == Approx(2 * pi).epsilon(1e-12));
    CHECK(r.mu_star(0, 2) == Approx(pi).epsilon(1e-12));
  }
  SECTION("Nothing left") {
    const ModelFunction never = [](const std::vector<double>&) -> std::vector<double> { throw SolverError("always"); };
    SobolOptions options;
    options.base_samples = 16;
    const Eigen::MatrixXd d = saltelli_design(ranges, options);
    CHECK_THROWS_AS(sobol_analyse(ranges, options, d, run_samples(never, d, quiet(2))), SolverError);
  }
}

TEST_CASE("The analyses reject designs of the wrong shape", "[sensitivity]") {
  const auto ranges = ishigami_ranges();
  SobolOptions sobol;
  sobol.base_samples = 8;
  const Eigen::MatrixXd d = saltelli_design(ranges, sobol);
  const auto outputs = run_samples(ishigami, d, quiet(1));
  MorrisOptions morris;
  CHECK_THROWS_AS(morris_analyse(ranges, morris, d, outputs), std::invalid_argument);  // 40 rows, steps not OAT
  CHECK_THROWS_AS(sobol_analyse(ranges, sobol, d.topRows(39), outputs), std::invalid_argument);
  CHECK_THROWS_AS(sobol_analyse({ranges[0], ranges[1]}, sobol, d, outputs), std::invalid_argument);
}

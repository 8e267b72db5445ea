// Lack of fit, parameters at a bound (issue 21, items 1 and 2): the tests
// against closed forms, their false alarm rate over replicates of exact
// data, their power on a misspecified twin.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "ancfit/general/random.hpp"
#include "ancfit/problem/adequacy.hpp"
#include "ancfit/fit/fit.hpp"
#include "ancfit/problem/fit_spec.hpp"
#include "ancfit/problem/uncertainty.hpp"
#include "twin_runs.hpp"

using namespace ancfit;

namespace {

// Two-sided 95 % interval of a binomial count (normal approximation with a
// continuity margin, wide enough for the counts used here).
std::pair<double, double> binomial_interval(int trials, double rate) {
  const double mean = trials * rate, sd = std::sqrt(trials * rate * (1.0 - rate));
  return {mean - 2.0 * sd - 1.0, mean + 2.0 * sd + 1.0};
}

// Kolmogorov-Smirnov distance of p-values from the uniform distribution.
double ks_uniform(std::vector<double> p) {
  std::sort(p.begin(), p.end());
  const double n = static_cast<double>(p.size());
  double d = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) d = std::max({d, std::abs((i + 1) / n - p[i]), std::abs(p[i] - i / n)});
  return d;
}

FitResult fit_file(const std::filesystem::path& file) {
  const FitSpec spec = read_fit_spec(file);
  const FitProblem problem(spec);
  FitOptions options;
  options.quiet = true;
  return run_fit(problem, options);
}

}  // namespace

TEST_CASE("chi-square tail probabilities match their closed forms", "[adequacy]") {
  for (double t : {0.01, 0.5, 3.841458820694124, 10.0, 60.0}) {
    CHECK(chi_square_upper_tail(t, 1.0) == Approx(std::erfc(std::sqrt(t / 2.0))).epsilon(1e-12));
    CHECK(chi_square_upper_tail(t, 2.0) == Approx(std::exp(-t / 2.0)).epsilon(1e-12));
    CHECK(chi_square_upper_tail(t, 4.0) == Approx(std::exp(-t / 2.0) * (1.0 + t / 2.0)).epsilon(1e-12));
  }
  CHECK(chi_square_upper_tail(3.841458820694124, 1.0) == Approx(0.05).epsilon(1e-12));
  CHECK(chi_square_upper_tail(0.0, 3.0) == 1.0);
}

TEST_CASE("Ljung-Box and Bartlett keep their level on white noise and see correlated or unequal noise", "[adequacy]") {
  // 29 markers per coordinate, as in a tank run; level 0.05 per test.
  ancfit::SplitMix64 draws(21);
  const int replicates = 2000, n = 29;
  int white_alarms = 0, correlated_found = 0, equal_alarms = 0, unequal_found = 0;
  for (int r = 0; r < replicates; ++r) {
    Eigen::VectorXd white(n), correlated(n);
    double previous = draws.standard_normal();
    for (int i = 0; i < n; ++i) {
      white(i) = draws.standard_normal();
      previous = 0.7 * previous + std::sqrt(1.0 - 0.49) * draws.standard_normal();  // AR(1), rho 0.7
      correlated(i) = previous;
    }
    AdequacyInput in;
    in.sigma_given = false;
    in.parameters = 0;
    in.cases = {{"a", white, correlated, 0.0}};
    const AdequacyResult result = assess_adequacy(in);
    REQUIRE(result.tests.size() == 2);
    white_alarms += result.tests[0].p_value < 0.05;
    correlated_found += result.tests[1].p_value < 0.05;

    // Bartlett over three cases of 58 rows: equal sd, then one case at 1.5x.
    AdequacyInput variances;
    variances.sigma_given = false;
    AdequacyInput unequal;
    unequal.sigma_given = false;
    for (int k = 0; k < 3; ++k) {
      Eigen::VectorXd x(n), y(n);
      for (int i = 0; i < n; ++i) x(i) = draws.standard_normal(), y(i) = draws.standard_normal();
      variances.cases.push_back({"c" + std::to_string(k), x, y, 0.0});
      unequal.cases.push_back(
          {"c" + std::to_string(k), k == 2 ? Eigen::VectorXd(1.5 * x) : x, k == 2 ? Eigen::VectorXd(1.5 * y) : y, 0.0});
    }
    equal_alarms += assess_adequacy(variances).tests.front().p_value < 0.05;
    unequal_found += assess_adequacy(unequal).tests.front().p_value < 0.05;
  }
  const auto [lo, hi] = binomial_interval(replicates, 0.05);
  INFO("Ljung-Box false alarms " << white_alarms << ", Bartlett " << equal_alarms << " of " << replicates
                                 << " (interval " << lo << " .. " << hi << "); power: AR(1) " << correlated_found
                                 << ", 1.5x sd " << unequal_found);
  // Measured: false alarms 5.55 % (Ljung-Box), 4.25 % (Bartlett); power
  // 89.9 % on AR(1) with rho 0.7, 89.5 % on a case with 1.5 times the sd.
  CHECK(white_alarms > lo);
  CHECK(white_alarms < hi);
  CHECK(equal_alarms > lo);
  CHECK(equal_alarms < hi);
  CHECK(correlated_found > 0.85 * replicates);
  CHECK(unequal_found > 0.85 * replicates);
}

TEST_CASE("a held parameter leaves the others' covariance of the reduced problem", "[adequacy][uncertainty]") {
  // A linear model y = a + b t + c t^2 with c held: the covariance of (a, b)
  // is the inverse of J_ab^T J_ab, computed here by hand.
  const int n = 20;
  Eigen::MatrixXd j(n, 3);
  Eigen::VectorXd residual(n);
  for (int i = 0; i < n; ++i) {
    const double t = i / (n - 1.0);
    j.row(i) << 1.0, t, t * t;
    residual(i) = 0.1 * std::sin(7.0 * i);
  }
  UncertaintyInput in;
  in.jacobian = j;
  in.residual = residual;
  in.estimate = Eigen::Vector3d(1.0, 2.0, 5.0);
  in.names = {"a", "b", "c"};
  // b, the middle one, held: the others' entries must land on a and c.
  in.held = {1};
  in.held_notes = {"b is at its upper bound 2."};
  const UncertaintyResult u = analyse_uncertainty(in);
  Eigen::MatrixXd kept(n, 2);
  kept << j.col(0), j.col(2);
  const Eigen::Matrix2d expected = (kept.transpose() * kept).inverse();
  CHECK(u.dof == n - 2);
  CHECK(u.covariance(0, 0) == Approx(expected(0, 0)).epsilon(1e-10));
  CHECK(u.covariance(0, 2) == Approx(expected(0, 1)).epsilon(1e-10));
  CHECK(u.covariance(2, 2) == Approx(expected(1, 1)).epsilon(1e-10));
  CHECK(u.std_error(2) == Approx(std::sqrt(expected(1, 1))).epsilon(1e-10));
  CHECK(std::isnan(u.std_error(1)));
  CHECK(std::isnan(u.ci95[1][0]));
  CHECK(std::isnan(u.covariance(0, 1)));
  CHECK_FALSE(u.identifiable[1]);
  CHECK(u.identifiable[0]);
  CHECK(u.identifiable[2]);
  CHECK(u.held[1]);
  CHECK_FALSE(u.held[2]);
  for (const auto& subset : u.subsets)
    for (int member : subset.members) CHECK(member != 1);
  REQUIRE(u.statements.size() > 3);
  CHECK_THAT(u.statements[0], Catch::Contains("1 of the 3 parameters is at a bound") && Catch::Contains("(b)") &&
                                  Catch::Contains("the other 2 are determined"));
  CHECK(u.statements[2] == "b is at its upper bound 2.");
  for (const auto& s : u.statements) CHECK_THAT(s, !Catch::Contains("All 3"));
}

TEST_CASE("lack of fit on correctly specified twins fires at its nominal rate over 40 replicates",
          "[adequacy][twin][slow][unsanitized]") {
  const test::TwinRuns twins(test::exact_truth());
  const int replicates = 40;
  test::TempDir dir;
  int alarms_005 = 0, alarms_default = 0;
  std::vector<double> chi_square_p;
  for (int seed = 1; seed <= replicates; ++seed) {
    const auto data = twins.write(dir, static_cast<unsigned>(seed));
    const auto file = test::write_twin_fit(dir, "fit.toml", twins.truth(), data, test::demo_parameters(),
                                           "[adequacy]\nlevel = 0.05\n");
    const FitResult result = fit_file(file);
    REQUIRE(result.converged());
    alarms_005 += !result.adequacy.adequate;
    alarms_default += result.adequacy.family_p_value < kDefaultAdequacyLevel;
    REQUIRE(result.adequacy.tests.front().name == "chi-square");
    REQUIRE(result.adequacy.tests.front().case_name.empty());
    chi_square_p.push_back(result.adequacy.tests.front().p_value);
  }
  const double ks = ks_uniform(chi_square_p);
  WARN("false alarms at level 0.05: " << alarms_005 << ", at 1e-3: " << alarms_default << " of " << replicates
                                      << "; KS distance of the overall chi-square p-values from uniform " << ks);
  // Bonferroni over 10 tests keeps the rate at most the level.
  CHECK(alarms_005 <= binomial_interval(replicates, 0.05).second);
  CHECK(alarms_default <= 1);
  // The overall chi-square p-values are uniform: KS critical value at 1 % for
  // 40 draws is 0.252.
  CHECK(ks < 0.252);
}

TEST_CASE("lack of fit fires on the misspecified twin in at least 19 of 20 replicates",
          "[adequacy][twin][slow][unsanitized]") {
  const test::TwinRuns twins(test::misspecified_truth());
  test::TempDir dir;
  int fired = 0;
  double largest_p = 0.0;
  for (int seed = 1; seed <= 20; ++seed) {
    const auto data = twins.write(dir, static_cast<unsigned>(100 + seed));
    const auto file = test::write_twin_fit(dir, "fit.toml", twins.truth(), data, test::demo_parameters());
    const FitResult result = fit_file(file);
    fired += result.adequacy.family_p_value < 1e-3;
    largest_p = std::max(largest_p, result.adequacy.family_p_value);
    if (seed == 1) {
      CHECK_FALSE(result.adequacy.adequate);
      CHECK_THAT(result.adequacy.statements.front(),
                 Catch::Contains("misses a systematic effect") && Catch::Contains("too narrow"));
      CHECK_FALSE(result.adequacy.inadequate_cases.empty());
    }
  }
  WARN("fired in " << fired << " of 20; largest family p " << largest_p);
  CHECK(fired >= 19);
}

TEST_CASE("lack of fit with sigma estimated: quiet on exact twins, weaker on the misspecified twin",
          "[adequacy][twin][slow][unsanitized]") {
  const test::TwinRuns exact(test::exact_truth()), wrong(test::misspecified_truth());
  test::TempDir dir;
  int exact_alarms = 0, wrong_fired = 0;
  for (int seed = 1; seed <= 20; ++seed) {
    const auto quiet = exact.write(dir, static_cast<unsigned>(400 + seed), false);
    const FitResult a = fit_file(test::write_twin_fit(dir, "exact.toml", exact.truth(), quiet, test::demo_parameters(),
                                                      "[adequacy]\nlevel = 0.05\n"));
    REQUIRE_FALSE(a.adequacy.sigma_given);
    exact_alarms += !a.adequacy.adequate;
    const auto loud = wrong.write(dir, static_cast<unsigned>(400 + seed), false);
    const FitResult b = fit_file(test::write_twin_fit(dir, "wrong.toml", wrong.truth(), loud, test::demo_parameters()));
    wrong_fired += !b.adequacy.adequate;
  }
  WARN("sigma estimated: false alarms at 0.05 in " << exact_alarms << " of 20; misspecified fired (1e-3) in "
                                                   << wrong_fired << " of 20");
  CHECK(exact_alarms <= 3);  // binomial(20, 0.05): P(> 3) = 0.016
  // Without sigma there is no chi-square test: measured 12 of 20 (against 20
  // with sigma given); the statement says the test is weaker.
  CHECK(wrong_fired >= 8);
}

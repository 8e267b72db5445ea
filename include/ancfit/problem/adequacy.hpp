// Lack of fit: whether the residuals at the optimum look like the noise the
// uncertainty analysis assumes (docs/calibration.md, "When the model is
// wrong").  Pure statistics on the residuals, no model code.
//
// Tests, each a p-value:
//  * sigma given: the chi-square test of SSR against n - p, overall (every
//    row, material tests included) and per case (dof n_k - p_k, p_k the
//    case's share of the parameters: its per-case ones plus the shared ones
//    in proportion to its rows), upper tail;
//  * sigma estimated: Bartlett's test that the cases' residual variances
//    agree (chi-square with cases - 1 dof; needs two cases);
//  * always: the lag-1 autocorrelation of each case's x and of its y
//    residuals along the pipe (markers ordered by depth), by the Ljung-Box
//    statistic with one lag, Q = n (n + 2) r1^2 / (n - 1) ~ chi2_1.
//    Ljung-Box rather than a runs test: the runs test keeps only the signs
//    and, with the 29 markers of a tank run, loses most of its power.
// The verdict: `inadequate` when the smallest p-value times the number of
// tests (Bonferroni, so that the false alarm rate on an exact model is at
// most `level` whatever the correlation between the tests) is below
// `level`; the cases named are those with a test below level / tests.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace ancfit {

inline constexpr double kDefaultAdequacyLevel = 1e-3;

// P(chi2_dof >= t) for any dof > 0 (a regularized incomplete gamma).
double chi_square_upper_tail(double t, double dof);

struct AdequacyCase {
  std::string name;
  // Residuals (model - data) ordered along the pipe: in units of sigma when
  // sigma is given, in metres otherwise (the weight divided out).
  Eigen::VectorXd x, y;
  double parameter_share = 0.0;  // p_k (see above)
};

struct AdequacyInput {
  std::vector<AdequacyCase> cases;
  bool sigma_given = true;
  int parameters = 0;      // p of the fit
  double other_ssr = 0.0;  // standardized rows not in a case (material tests)
  int other_rows = 0;
  double level = kDefaultAdequacyLevel;
};

struct AdequacyTest {
  std::string name;       // "chi-square", "serial correlation x", "equal variances"
  std::string case_name;  // empty: over every case; equal variances: the case furthest from the pooled variance
  double statistic = 0.0, dof = 0.0, p_value = 1.0;
  double lag1 = 0.0;  // serial-correlation tests: r1
  int n = 0;
};

struct AdequacyResult {
  bool sigma_given = true;
  double level = kDefaultAdequacyLevel;
  std::vector<AdequacyTest> tests;
  double min_p_value = 1.0;
  double family_p_value = 1.0;  // min(1, tests x min p)
  bool adequate = true;
  std::vector<std::string> inadequate_cases;
  // sigma given: SSR / (n - p) and the root mean square residual in sigma
  double reduced_chi_square = 0.0, rms_sigma = 0.0;
  std::vector<std::string> statements;  // the verdict first, then the tests that fired, then warnings
  std::vector<std::string> warnings;    // units, sigma far too large or too small
};

AdequacyResult assess_adequacy(const AdequacyInput& in);

// Keys: verdict ("adequate" | "inadequate"), level, sigma_given,
// family_p_value, min_p_value, tests ([{test, case, statistic, dof,
// p_value, lag1, n}]), inadequate_cases, reduced_chi_square (sigma given),
// statements, warnings.
nlohmann::json to_json(const AdequacyResult& r);

}  // namespace ancfit

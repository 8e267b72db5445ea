// Uncertainty and identifiability from a weighted Jacobian: exact linear
// regression covariances, published t quantiles, rank deficiency stated in
// words, condition numbers, Brun's collinearity index, subset enumeration,
// JSON with null for unbounded values.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "ancfit/general/random.hpp"
#include "ancfit/problem/uncertainty.hpp"

using ancfit::analyse_uncertainty;
using ancfit::collinearity_index;
using ancfit::UncertaintyInput;
using ancfit::UncertaintyResult;
using Catch::Matchers::Contains;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::VectorXd noise(int n, double sigma, unsigned seed) {
  ancfit::SplitMix64 draws(seed);
  Eigen::VectorXd e(n);
  for (int i = 0; i < n; ++i) e(i) = sigma * draws.standard_normal();
  return e;
}

// y = b0 + b1 t + b2 t^2 on t in [0, 1].
Eigen::MatrixXd quadratic_design(int n) {
  Eigen::MatrixXd x(n, 3);
  for (int i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / (n - 1);
    x.row(i) << 1.0, t, t * t;
  }
  return x;
}

bool any_statement(const UncertaintyResult& r, const std::string& text) {
  return std::any_of(r.statements.begin(), r.statements.end(),
                     [&](const std::string& s) { return s.find(text) != std::string::npos; });
}

std::string all_statements(const UncertaintyResult& r) {
  std::string s;
  for (const auto& t : r.statements) s += t + "\n";
  return s;
}

// Columns a, a and c: only the sum of the first two is determined.
UncertaintyInput duplicate_column_input(double sign = 1.0) {
  const int n = 12;
  Eigen::MatrixXd j(n, 3);
  for (int i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / (n - 1);
    j(i, 0) = 30.0 * std::sin(3.0 * t + 0.2);
    j(i, 1) = sign * j(i, 0);
    j(i, 2) = 20.0 * (t - 0.3);
  }
  UncertaintyInput in;
  in.jacobian = j;
  in.residual = noise(n, 1.0, 7);
  in.estimate = Eigen::Vector3d(4.4e7, 1.0e7, 1.75);
  // Put the columns in parameter units: a 100 % change of c10 must not
  // produce a 4.4e7 times larger residual change than one of fy_scale here,
  // the raw derivatives are per Pa.
  in.jacobian.col(0) /= 4.4e7;
  in.jacobian.col(1) /= 4.4e7;
  in.names = {"material.c10", "material.c01", "hydro.fy_scale"};
  in.sigma_given = true;
  return in;
}

}  // namespace

TEST_CASE("linear model, sigma given: covariance is (J^T J)^-1 exactly", "[uncertainty]") {
  const int n = 20;
  const double sigma = 0.02;
  const Eigen::MatrixXd x = quadratic_design(n);
  const Eigen::Vector3d b(1.0, 2.0, -0.5);
  const Eigen::VectorXd y = x * b + noise(n, sigma, 1);
  const Eigen::VectorXd bhat = x.colPivHouseholderQr().solve(y);

  UncertaintyInput in;
  in.jacobian = -x / sigma;  // d((y - X b)/sigma)/db
  in.residual = (y - x * bhat) / sigma;
  in.estimate = bhat;
  in.sigma_given = true;
  const UncertaintyResult r = analyse_uncertainty(in);

  const Eigen::Matrix3d expected = sigma * sigma * (x.transpose() * x).inverse();
  REQUIRE(r.rank == 3);
  REQUIRE(r.dof == 17);
  REQUIRE(r.sigma_convention == "given");
  REQUIRE(r.variance_factor == 1.0);
  for (int j = 0; j < 3; ++j) {
    REQUIRE(r.identifiable[j]);
    for (int k = 0; k < 3; ++k) CHECK(r.covariance(j, k) == Approx(expected(j, k)).epsilon(1e-10));
    CHECK(r.std_error(j) == Approx(std::sqrt(expected(j, j))).epsilon(1e-10));
    // t(0.975, 17) = 2.110 (published table).
    const double half = 0.5 * (r.ci95[j][1] - r.ci95[j][0]);
    CHECK(half / r.std_error(j) == Approx(2.110).margin(5e-4));
    CHECK(0.5 * (r.ci95[j][1] + r.ci95[j][0]) == Approx(bhat(j)).epsilon(1e-14));
  }
  const Eigen::Matrix3d d = expected.diagonal().cwiseSqrt().cwiseInverse().asDiagonal();
  const Eigen::Matrix3d corr = d * expected * d;
  for (int j = 0; j < 3; ++j)
    for (int k = 0; k < 3; ++k) CHECK(r.correlation(j, k) == Approx(corr(j, k)).epsilon(1e-10));
  CHECK(r.ssr == Approx(in.residual.squaredNorm()));
}

TEST_CASE("linear model, sigma estimated: covariance is SSR/(n-p) (X^T X)^-1", "[uncertainty]") {
  const int n = 13;  // dof = 10
  const Eigen::MatrixXd x = quadratic_design(n);
  const Eigen::VectorXd y = x * Eigen::Vector3d(1.0, 2.0, 3.0) + noise(n, 0.05, 2);
  const Eigen::VectorXd bhat = x.colPivHouseholderQr().solve(y);
  const Eigen::VectorXd res = y - x * bhat;

  UncertaintyInput in;
  in.jacobian = -x;
  in.residual = res;
  in.estimate = bhat;
  in.sigma_given = false;
  const UncertaintyResult r = analyse_uncertainty(in);

  const double s2 = res.squaredNorm() / (n - 3);
  const Eigen::Matrix3d expected = s2 * (x.transpose() * x).inverse();
  REQUIRE(r.sigma_convention == "estimated");
  REQUIRE(r.dof == 10);
  CHECK(r.variance_factor == Approx(s2).epsilon(1e-12));
  for (int j = 0; j < 3; ++j) {
    for (int k = 0; k < 3; ++k) CHECK(r.covariance(j, k) == Approx(expected(j, k)).epsilon(1e-10));
    // t(0.975, 10) = 2.228 (published table).
    CHECK((r.ci95[j][1] - bhat(j)) / r.std_error(j) == Approx(2.228).margin(5e-4));
  }
  CHECK(r.t_quantile == Approx(2.228).margin(5e-4));
}

TEST_CASE("Student t quantiles match the published table", "[uncertainty]") {
  CHECK(ancfit::student_t_quantile(0.975, 10) == Approx(2.228).margin(5e-4));
  CHECK(ancfit::student_t_quantile(0.975, 1) == Approx(12.706).margin(5e-4));
  CHECK(ancfit::student_t_quantile(0.975, 30) == Approx(2.042).margin(5e-4));
  CHECK(ancfit::student_t_quantile(0.975, 0) == Approx(1.960).margin(5e-4));  // normal
}

TEST_CASE("columns a, a, c: the pair is not identifiable, the sum is, c has the right error",
          "[uncertainty][identifiability]") {
  const UncertaintyInput in = duplicate_column_input();
  const UncertaintyResult r = analyse_uncertainty(in);
  INFO(all_statements(r));

  REQUIRE(r.rank == 2);
  REQUIRE(r.numerical_rank == 2);
  CHECK_FALSE(r.identifiable[0]);
  CHECK_FALSE(r.identifiable[1]);
  CHECK(r.identifiable[2]);
  CHECK(r.std_error(0) == kInf);
  CHECK(r.std_error(1) == kInf);
  CHECK(r.ci95[0][0] == -kInf);
  CHECK(r.ci95[0][1] == kInf);
  CHECK(r.condition_number == kInf);

  // The third parameter's error is the one of the reduced model [a, c]
  // (c10 + c01 merged into one parameter): it does not touch the null space.
  Eigen::MatrixXd x2(in.jacobian.rows(), 2);
  x2.col(0) = in.jacobian.col(0);
  x2.col(1) = in.jacobian.col(2);
  const Eigen::Matrix2d cov2 = (x2.transpose() * x2).inverse();
  CHECK(r.std_error(2) == Approx(std::sqrt(cov2(1, 1))).epsilon(1e-9));
  CHECK(r.covariance(2, 2) == Approx(cov2(1, 1)).epsilon(1e-9));
  CHECK(std::isnan(r.covariance(0, 2)));
  CHECK(r.covariance(0, 0) == kInf);

  // In parameter units whatever the sizes of the estimates (4.4e7 vs 1e7).
  CHECK(any_statement(r,
                      "only material.c10 + material.c01 is determined; material.c10 - material.c01 is not "
                      "(singular value "));
  CHECK(any_statement(r, "material.c10 is not identifiable"));
  CHECK(any_statement(r, "hydro.fy_scale = 1.75 ± "));
  CHECK(any_statement(r, "The data determine 2 of 3 parameter directions; 1 is not"));
}

TEST_CASE("columns a, -a: the difference is determined, the sum is not", "[identifiability]") {
  const UncertaintyResult r = analyse_uncertainty(duplicate_column_input(-1.0));
  INFO(all_statements(r));
  CHECK_FALSE(r.identifiable[0]);
  CHECK_FALSE(r.identifiable[1]);
  CHECK(r.identifiable[2]);
  CHECK(any_statement(r, "only material.c10 - material.c01 is determined; material.c10 + material.c01 is not"));
}

TEST_CASE("three equal columns: only their sum is determined", "[identifiability]") {
  const int n = 8;
  Eigen::MatrixXd j(n, 3);
  for (int i = 0; i < n; ++i) j.row(i).setConstant(10.0 * std::cos(0.4 * i));
  UncertaintyInput in;
  in.jacobian = j;
  in.residual = Eigen::VectorXd::Zero(n);
  in.estimate = Eigen::Vector3d(1.0, 1.0, 1.0);
  in.names = {"a", "b", "c"};
  const UncertaintyResult r = analyse_uncertainty(in);
  INFO(all_statements(r));
  CHECK(r.rank == 1);
  CHECK(any_statement(r, "only a + b + c is determined; a change of a, b and c that keeps it fixed is not"));
  for (int k = 0; k < 3; ++k) CHECK_FALSE(r.identifiable[k]);
}

TEST_CASE("a parameter with no effect is named as such", "[identifiability]") {
  Eigen::MatrixXd j(5, 2);
  j << 10, 0, 20, 0, 30, 0, 40, 0, 50, 0;
  UncertaintyInput in;
  in.jacobian = j;
  in.residual = Eigen::VectorXd::Zero(5);
  in.estimate = Eigen::Vector2d(2.0, 0.02);
  in.names = {"hydro.fy_scale", "damping.ratio"};
  const UncertaintyResult r = analyse_uncertainty(in);
  INFO(all_statements(r));
  CHECK(r.identifiable[0]);
  CHECK_FALSE(r.identifiable[1]);
  CHECK(r.singular_values(1) == 0.0);
  CHECK(any_statement(r, "damping.ratio is not determined: the residuals do not depend on it (singular value 0 of"));
  // Cov of the first alone: 1 / sum(j^2).
  CHECK(r.std_error(0) == Approx(1.0 / j.col(0).norm()).epsilon(1e-12));
}

TEST_CASE("nearly collinear pair below the noise level is not called determined", "[identifiability]") {
  // Mooney-Rivlin at small strain: c10 and c01 act through c10 + c01 up to
  // a strain-sized difference.  Numerically rank 2, statistically rank 1.
  const int n = 40;
  Eigen::MatrixXd j(n, 2);
  for (int i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / (n - 1);
    j(i, 0) = 5.0 * std::sin(2.0 * t);
    j(i, 1) = j(i, 0) + 1e-4 * std::cos(7.0 * t);
  }
  UncertaintyInput in;
  in.jacobian = j;
  in.residual = noise(n, 1.0, 3);
  in.estimate = Eigen::Vector2d(1.0, 1.0);
  in.names = {"material.c10", "material.c01"};
  const UncertaintyResult r = analyse_uncertainty(in);
  INFO(all_statements(r));
  CHECK(r.numerical_rank == 2);
  CHECK(r.rank == 1);
  CHECK(std::isfinite(r.condition_number));
  CHECK_FALSE(r.identifiable[0]);
  CHECK_FALSE(r.identifiable[1]);
  CHECK(any_statement(r, "only material.c10 + material.c01 is determined; material.c10 - material.c01 is not"));
  CHECK(any_statement(r, "the data fix it only to ±"));
  CHECK(any_statement(r, "times the parameter values"));

  // The purely numerical decision keeps both, with enormous errors.
  in.max_relative_std_error = kInf;
  const UncertaintyResult loose = analyse_uncertainty(in);
  CHECK(loose.rank == 2);
  CHECK(loose.identifiable[0]);
  CHECK(loose.std_error(0) > 100.0);
  CHECK(loose.correlation(0, 1) < -0.99);
  CHECK(any_statement(loose, "are strongly correlated"));
}

TEST_CASE("condition number and singular values of a diagonal Jacobian", "[identifiability]") {
  Eigen::MatrixXd j = Eigen::Vector3d(10.0, 100.0, 1000.0).asDiagonal();
  UncertaintyInput in;
  in.jacobian = j;
  in.residual = Eigen::VectorXd::Zero(3);
  in.estimate = Eigen::Vector3d(1.0, 1.0, 1.0);
  UncertaintyResult r = analyse_uncertainty(in);
  CHECK(r.condition_number == Approx(100.0).epsilon(1e-13));
  CHECK(r.singular_values(0) == Approx(1000.0).epsilon(1e-13));
  CHECK(r.singular_values(2) == Approx(10.0).epsilon(1e-13));
  // Columns are scaled by |estimate|: the third column doubles.
  in.estimate = Eigen::Vector3d(1.0, -1.0, 2.0);
  r = analyse_uncertainty(in);
  CHECK(r.condition_number == Approx(200.0).epsilon(1e-13));
  CHECK(r.singular_values(0) == Approx(2000.0).epsilon(1e-13));
  // Standard errors are back in parameter units: 1/10, 1/100, 1/1000.
  CHECK(r.std_error(0) == Approx(0.1).epsilon(1e-13));
  CHECK(r.std_error(2) == Approx(0.001).epsilon(1e-13));
  // Estimate 0 scales by 1.
  in.estimate = Eigen::Vector3d(0.0, 1.0, 1.0);
  r = analyse_uncertainty(in);
  CHECK(r.scale(0) == 1.0);
  CHECK(r.condition_number == Approx(100.0).epsilon(1e-13));
}

TEST_CASE("Brun collinearity index: orthogonal 1, angle theta 1/sqrt(1 - cos theta)", "[identifiability]") {
  Eigen::MatrixXd ortho(3, 2);
  ortho << 3, 0, 0, 0.5, 0, 0;
  CHECK(collinearity_index(ortho) == Approx(1.0).epsilon(1e-14));
  for (double deg : {10.0, 45.0, 60.0, 89.0}) {
    const double th = deg * std::numbers::pi / 180.0;
    Eigen::MatrixXd m(3, 2);
    m << 2.0, 7.0 * std::cos(th), 0.0, 7.0 * std::sin(th), 0.0, 0.0;
    INFO("theta = " << deg);
    CHECK(collinearity_index(m) == Approx(1.0 / std::sqrt(1.0 - std::cos(th))).epsilon(1e-12));
  }
  Eigen::MatrixXd same(3, 2);
  same << 1, 2, 1, 2, 1, 2;
  CHECK(collinearity_index(same) == kInf);

  // Through analyse_uncertainty: one subset for p = 2, scale-independent.
  UncertaintyInput in;
  const double th = 60.0 * std::numbers::pi / 180.0;
  in.jacobian.resize(3, 2);
  in.jacobian << 20.0, 30.0 * std::cos(th), 0.0, 30.0 * std::sin(th), 0.0, 0.0;
  in.residual = Eigen::VectorXd::Zero(3);
  in.estimate = Eigen::Vector2d(5.0, 0.3);
  const UncertaintyResult r = analyse_uncertainty(in);
  REQUIRE(r.subsets.size() == 1);
  CHECK(r.subsets[0].members == std::vector<int>{0, 1});
  CHECK(r.subsets[0].collinearity_index == Approx(std::sqrt(2.0)).epsilon(1e-12));
  CHECK(r.subsets[0].identifiable);
  CHECK(r.largest_identifiable_subset == std::vector<int>{0, 1});
}

TEST_CASE("every subset of size >= 2: 26 for five parameters", "[identifiability]") {
  const int n = 30, p = 5;
  Eigen::MatrixXd j(n, p);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < p; ++k) j(i, k) = 50.0 * std::cos((k + 1) * 0.3 * i + k);
  UncertaintyInput in;
  in.jacobian = j;
  in.residual = Eigen::VectorXd::Zero(n);
  in.estimate = Eigen::VectorXd::Ones(p);
  const UncertaintyResult r = analyse_uncertainty(in);
  REQUIRE(r.subsets.size() == 26);
  std::set<std::vector<int>> distinct;
  int pairs = 0;
  for (const auto& s : r.subsets) {
    CHECK(s.members.size() >= 2);
    CHECK(std::is_sorted(s.members.begin(), s.members.end()));
    distinct.insert(s.members);
    pairs += s.members.size() == 2;
    CHECK(s.collinearity_index >= 1.0 - 1e-12);
  }
  CHECK(distinct.size() == 26);
  CHECK(pairs == 10);
  CHECK(r.subsets.back().members.size() == 5);
}

TEST_CASE("largest identifiable subset drops one of a collinear pair", "[identifiability]") {
  const int n = 25, p = 4;
  Eigen::MatrixXd j(n, p);
  for (int i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / (n - 1);
    j(i, 0) = 100.0 * std::sin(3.0 * t);
    j(i, 1) = 100.0 * (t - 0.5);
    j(i, 2) = 100.0 * std::cos(5.0 * t);
    j(i, 3) = j(i, 0) + 1.0 * std::cos(11.0 * t);  // angle ~ 0.01 rad with column 0
  }
  UncertaintyInput in;
  in.jacobian = j;
  in.residual = Eigen::VectorXd::Zero(n);
  in.estimate = Eigen::VectorXd::Ones(p);
  in.names = {"a", "b", "c", "d"};
  const UncertaintyResult r = analyse_uncertainty(in);
  INFO(all_statements(r));
  const auto& best = r.largest_identifiable_subset;
  REQUIRE(best.size() == 3);
  CHECK(std::count(best.begin(), best.end(), 1) == 1);
  CHECK(std::count(best.begin(), best.end(), 2) == 1);
  CHECK(std::count(best.begin(), best.end(), 0) + std::count(best.begin(), best.end(), 3) == 1);
  for (const auto& s : r.subsets)
    if (s.members == std::vector<int>{0, 3}) {
      CHECK(s.collinearity_index > 20.0);
      CHECK_FALSE(s.identifiable);
    }
  CHECK(any_statement(r, "Not identifiable together: {a, d}"));
  CHECK(any_statement(r, "Largest identifiable subset (collinearity index <= 20)"));
}

TEST_CASE("JSON has the interface keys and null for unbounded values", "[uncertainty]") {
  const UncertaintyResult r = analyse_uncertainty(duplicate_column_input());
  const nlohmann::json j = ancfit::to_json(r);
  for (const char* key :
       {"covariance", "correlation", "singular_values", "condition_number", "identifiable", "statements", "subsets",
        "std_error", "ci95", "dof", "sigma_convention", "largest_identifiable_subset", "collinearity_threshold"})
    CHECK(j.contains(key));
  CHECK(j["std_error"][0].is_null());
  CHECK(j["std_error"][2].is_number());
  CHECK(j["ci95"][1][0].is_null());
  CHECK(j["ci95"][1][1].is_null());
  CHECK(j["ci95"][2][0].is_number());
  CHECK(j["covariance"][0][0].is_null());
  CHECK(j["covariance"][2][2].is_number());
  CHECK(j["correlation"][0][0] == 1.0);
  CHECK(j["correlation"][0][2].is_null());
  CHECK(j["condition_number"].is_null());
  CHECK(j["identifiable"] == nlohmann::json({false, false, true}));
  CHECK(j["sigma_convention"] == "given");
  CHECK(j["singular_values"].size() == 3);
  REQUIRE(j["subsets"].size() == 4);
  CHECK(j["subsets"][0]["members"] == nlohmann::json({0, 1}));
  CHECK(j["subsets"][0]["member_names"] == nlohmann::json({"material.c10", "material.c01"}));
  CHECK(j["subsets"][0]["collinearity_index"].is_null());
  CHECK_FALSE(j["subsets"][0]["identifiable"].get<bool>());
  // Round trip through text: valid JSON (no NaN/Infinity tokens).
  CHECK_NOTHROW(nlohmann::json::parse(j.dump()));
  CHECK(j.dump().find("NaN") == std::string::npos);
}

TEST_CASE("sigma estimated with n = p: errors unbounded, said in words", "[uncertainty]") {
  UncertaintyInput in;
  in.jacobian = 4.0 * Eigen::Matrix2d::Identity();
  in.residual = Eigen::Vector2d::Zero();
  in.estimate = Eigen::Vector2d(1.0, 2.0);
  in.sigma_given = false;
  const UncertaintyResult r = analyse_uncertainty(in);
  CHECK(r.dof == 0);
  CHECK(r.std_error(0) == kInf);
  CHECK(r.ci95[1][1] == kInf);
  CHECK(r.identifiable[0]);
  CHECK(any_statement(r, "the residual variance cannot be estimated"));
  CHECK(r.correlation(0, 1) == Approx(0.0).margin(1e-15));
  // Sigma given, n = p: the normal quantile.
  in.sigma_given = true;
  const UncertaintyResult g = analyse_uncertainty(in);
  CHECK(g.t_quantile == Approx(1.95996).epsilon(1e-5));
  CHECK(g.std_error(0) == Approx(0.25).epsilon(1e-14));  // (J^T J)^-1 = I/16
  CHECK(g.std_error(1) == Approx(0.25).epsilon(1e-14));
}

TEST_CASE("bad input throws with the field named", "[uncertainty]") {
  UncertaintyInput in;
  in.jacobian = Eigen::MatrixXd::Ones(3, 2);
  in.residual = Eigen::VectorXd::Zero(2);
  in.estimate = Eigen::VectorXd::Ones(2);
  CHECK_THROWS_WITH(analyse_uncertainty(in), Contains("residual"));
  in.residual = Eigen::VectorXd::Zero(3);
  in.names = {"only one"};
  CHECK_THROWS_WITH(analyse_uncertainty(in), Contains("names"));
  in.names.clear();
  in.jacobian(0, 0) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(analyse_uncertainty(in), Contains("non-finite"));
}

TEST_CASE("beyond max_subset_parameters the largest subset is found greedily", "[identifiability]") {
  const int n = 60, p = 14;
  Eigen::MatrixXd j(n, p);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < p; ++k) j(i, k) = 100.0 * std::cos((k + 1) * 0.17 * i + k * k);
  j.col(5) = j.col(4);
  UncertaintyInput in;
  in.jacobian = j;
  in.residual = Eigen::VectorXd::Zero(n);
  in.estimate = Eigen::VectorXd::Ones(p);
  const UncertaintyResult r = analyse_uncertainty(in);
  INFO(all_statements(r));
  CHECK(r.subsets.empty());
  const auto& best = r.largest_identifiable_subset;
  CHECK(best.size() == 13);
  CHECK(std::count(best.begin(), best.end(), 4) + std::count(best.begin(), best.end(), 5) == 1);
  CHECK(any_statement(r, "found greedily"));
  CHECK(any_statement(r, "only p4 + p5 is determined; p4 - p5 is not"));
  // Enumerated, the same answer.
  in.max_subset_parameters = 14;
  const UncertaintyResult full = analyse_uncertainty(in);
  CHECK(full.subsets.size() == (1u << 14) - 14 - 1);
  CHECK(full.largest_identifiable_subset.size() == 13);
}

// A model linear in q = log p: the covariance of q is exactly
// sigma^2 (X^T X)^-1, so a parameter flagged log_scale must come back as
// p sqrt(C_qq) with the interval p exp(-+t sqrt(C_qq)), mixed with a
// parameter analysed in p.
TEST_CASE("log_scale parameters: linearized in log p, reported in p, said once", "[uncertainty]") {
  const int n = 20;
  const double sigma = 0.02;
  const Eigen::MatrixXd x = quadratic_design(n);
  const Eigen::VectorXd y = x * Eigen::Vector3d(0.3, 2.0, -0.5) + noise(n, sigma, 1);
  const Eigen::VectorXd qhat = x.colPivHouseholderQr().solve(y);
  const std::vector<bool> log_scale = {true, false, true};
  UncertaintyInput in;
  in.residual = (y - x * qhat) / sigma;
  in.jacobian = -x / sigma;  // d(residual)/dq
  in.estimate = qhat;
  for (int j = 0; j < 3; ++j)
    if (log_scale[j]) {
      in.estimate(j) = std::exp(qhat(j));
      in.jacobian.col(j) /= in.estimate(j);  // d/dp = d/dq / p
    }
  in.names = {"a", "b", "c"};
  in.log_scale = log_scale;
  const UncertaintyResult r = analyse_uncertainty(in);

  const Eigen::Matrix3d cq = sigma * sigma * (x.transpose() * x).inverse();
  REQUIRE(r.rank == 3);
  CHECK(r.names == std::vector<std::string>{"a", "b", "c"});
  for (int j = 0; j < 3; ++j) {
    const double se_q = std::sqrt(cq(j, j));
    CHECK(r.estimate(j) == in.estimate(j));
    if (log_scale[j]) {
      const double p = in.estimate(j);
      CHECK(r.std_error(j) == Approx(p * se_q).epsilon(1e-10));
      // t(0.975, 17) = 2.110 (published table): the interval is asymmetric in p.
      CHECK(r.ci95[j][0] == Approx(p * std::exp(-2.110 * se_q)).epsilon(3e-4 * se_q));
      CHECK(r.ci95[j][1] == Approx(p * std::exp(2.110 * se_q)).epsilon(3e-4 * se_q));
    } else {
      CHECK(r.std_error(j) == Approx(se_q).epsilon(1e-10));
    }
    for (int k = 0; k < 3; ++k) {
      const double factor = (log_scale[j] ? in.estimate(j) : 1.0) * (log_scale[k] ? in.estimate(k) : 1.0);
      CHECK(r.covariance(j, k) == Approx(cq(j, k) * factor).epsilon(1e-10));
      CHECK(r.correlation(j, k) == Approx(cq(j, k) / std::sqrt(cq(j, j) * cq(k, k))).epsilon(1e-10));
    }
  }
  // One sentence per parameter, a log one's in p; the rest name log(c).
  const std::string text = all_statements(r);
  INFO(text);
  CHECK(any_statement(r, "linearized in log p"));
  CHECK_FALSE(any_statement(r, "log(a) ="));
  CHECK(std::count_if(r.statements.begin(), r.statements.end(),
                      [](const std::string& s) { return s.rfind("a = ", 0) == 0 || s.rfind("c = ", 0) == 0; }) == 2);
  CHECK(any_statement(r, "b and log(c) are strongly correlated"));
  CHECK_FALSE(any_statement(r, "the lack-of-fit test finds it is not"));

  // Held at a bound: the held one keeps its name; the free log one is as before.
  UncertaintyInput held = in;
  held.held = {0};
  held.held_notes = {"a is held."};
  held.model_rejected = true;
  const UncertaintyResult h = analyse_uncertainty(held);
  INFO(all_statements(h));
  CHECK(std::isnan(h.std_error(0)));
  CHECK(h.estimate(2) == in.estimate(2));
  CHECK(any_statement(h, "c = "));
  CHECK(any_statement(h, "linearized in log p"));
  CHECK_FALSE(any_statement(h, "log(a)"));
  // The rejected model is said once, in the overview.
  CHECK_THAT(h.statements[0], Contains("the lack-of-fit test finds it is not"));
  CHECK(std::count_if(h.statements.begin(), h.statements.end(),
                      [](const std::string& s) { return s.find("finds it is not") != std::string::npos; }) == 1);
  UncertaintyInput negative = in;
  negative.estimate(0) = -1.0;
  CHECK_THROWS_WITH(analyse_uncertainty(negative), Contains("log_scale parameter's estimate must be > 0"));
}

// The discrepancy model (issue 21, item 6): kernels and whitening against
// closed forms and dense algebra, the whitened Jacobian against
// differences, and on the misspecified twin the coverage of the truth by
// the intervals of xi and NR over 20 replicates.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <Eigen/Dense>
#include <fstream>
#include <random>
#include <sstream>

#include "ancfit/problem/discrepancy.hpp"
#include "ancfit/fit/fit.hpp"
#include "run_ancfit.hpp"
#include "twin_runs.hpp"

using namespace ancfit;

namespace {

const std::string kGp = "[discrepancy]\nmodel = \"gp\"\n";

FitResult discrepancy_fit_file(const std::filesystem::path& file) {
  const FitProblem problem(read_fit_spec(file));
  FitOptions options;
  options.quiet = true;
  return run_fit(problem, options);
}

}  // namespace

TEST_CASE("discrepancy kernels match their closed forms", "[discrepancy]") {
  CHECK(kernel_correlation(DiscrepancyKernel::Matern52, 0.0) == 1.0);
  CHECK(kernel_correlation(DiscrepancyKernel::Matern52, 1.0) ==
        Approx((1.0 + std::sqrt(5.0) + 5.0 / 3.0) * std::exp(-std::sqrt(5.0))).epsilon(1e-14));
  CHECK(kernel_correlation(DiscrepancyKernel::SquaredExponential, 2.0) == Approx(std::exp(-2.0)).epsilon(1e-14));
  // Matern 5/2 is twice differentiable at 0: rho(r) = 1 - 5 r^2 / 6 + O(r^3).
  const double r = 1e-3;
  CHECK(kernel_correlation(DiscrepancyKernel::Matern52, r) == Approx(1.0 - 5.0 * r * r / 6.0).epsilon(1e-9));
}

TEST_CASE("the whitened residuals are generalized least squares with Sigma + K, and their Jacobian is exact",
          "[discrepancy]") {
  const test::TwinRuns twins(test::exact_truth({200, 300}));
  test::TempDir dir;
  const auto data = twins.write(dir, 2);
  const auto file = test::write_twin_fit(dir, "gp.toml", twins.truth(), data, test::demo_parameters(),
                                         kGp + "amplitude = 0.05\nlength_scale = 0.8\ncase_correlation = 0.6\n");
  const FitProblem problem(read_fit_spec(file));
  REQUIRE(problem.discrepancy_on());
  const std::vector<double> values = {1.7, 0.025, 20.0};
  Eigen::VectorXd whitened;
  Eigen::MatrixXd jacobian;
  problem.residuals(values, whitened, &jacobian);

  // Sigma + K by hand over both cases' markers, per coordinate.
  std::vector<double> s, sx, sy, rx, ry, scale_sq_x, scale_sq_y;
  std::vector<int> which;
  double squares_x = 0, squares_y = 0;
  int count = 0;
  for (int k = 0; k < 2; ++k) {
    const FitCase& fc = problem.cases()[k];
    const ForwardEvaluation model = problem.case_model(k, values);
    for (std::size_t i = 0; i < fc.run.markers.size(); ++i) {
      const TankMarker& m = fc.run.markers[i];
      s.push_back(m.z), sx.push_back(*m.sigma_x), sy.push_back(*m.sigma_y), which.push_back(k);
      rx.push_back(model.x(i) - m.x), ry.push_back(model.y(i) - m.y);
      squares_x += m.x * m.x, squares_y += m.y * m.y, ++count;
    }
  }
  const double ax = 0.05 * std::sqrt(squares_x / count), ay = 0.05 * std::sqrt(squares_y / count);
  const int n = count;
  double gls = 0.0, log_det = 0.0;
  for (int c = 0; c < 2; ++c) {
    Eigen::MatrixXd total(n, n);
    Eigen::VectorXd residual(n);
    for (int i = 0; i < n; ++i) {
      residual(i) = c == 0 ? rx[i] : ry[i];
      for (int j = 0; j < n; ++j) {
        const double d = std::abs(s[i] - s[j]) / 0.8;
        const double rho = (1 + std::sqrt(5.0) * d + 5 * d * d / 3) * std::exp(-std::sqrt(5.0) * d);
        total(i, j) = (c == 0 ? ax * ax : ay * ay) * rho * (which[i] == which[j] ? 1.0 : 0.6);
      }
      total(i, i) += std::pow(c == 0 ? sx[i] : sy[i], 2);
    }
    gls += residual.dot(total.ldlt().solve(residual));
    // log det C = log det(Sigma + K) - sum log sigma^2
    log_det += std::log(total.determinant());
    for (int i = 0; i < n; ++i) log_det -= 2.0 * std::log(c == 0 ? sx[i] : sy[i]);
  }
  CHECK(whitened.squaredNorm() == Approx(gls).epsilon(1e-10));
  CHECK(problem.discrepancy_log_det() == Approx(log_det).epsilon(1e-9));

  // The restricted deviance of the result, |L^-1 e|^2 + log det C + log det
  // (J^T (Sigma + K)^-1 J), against the dense matrices, at the optimum.
  {
    FitOptions options;
    options.quiet = true;
    const FitResult fit = run_fit(problem, options);
    REQUIRE(fit.discrepancy.on);
    std::vector<double> r_x, r_y;
    std::vector<Eigen::RowVectorXd> j_x, j_y;
    for (int k = 0; k < 2; ++k) {
      const FitCase& fc = problem.cases()[k];
      const ForwardEvaluation model =
          fc.model->evaluate(problem.case_values(k, fit.best.values), true, DerivativeMethod::Exact);
      for (std::size_t i = 0; i < fc.run.markers.size(); ++i) {
        r_x.push_back(model.x(i) - fc.run.markers[i].x), r_y.push_back(model.y(i) - fc.run.markers[i].y);
        j_x.push_back(model.dx_dp.row(i)), j_y.push_back(model.dy_dp.row(i));  // both cases: all 3 parameters
      }
    }
    double quadratic = 0.0, log_det_c = 0.0;
    Eigen::MatrixXd information = Eigen::MatrixXd::Zero(3, 3);
    for (int c = 0; c < 2; ++c) {
      Eigen::MatrixXd total(n, n), jac(n, 3);
      Eigen::VectorXd residual(n);
      for (int i = 0; i < n; ++i) {
        residual(i) = c == 0 ? r_x[i] : r_y[i];
        jac.row(i) = c == 0 ? j_x[i] : j_y[i];
        for (int j = 0; j < n; ++j) {
          const double d = std::abs(s[i] - s[j]) / 0.8;
          const double rho = (1 + std::sqrt(5.0) * d + 5 * d * d / 3) * std::exp(-std::sqrt(5.0) * d);
          total(i, j) = (c == 0 ? ax * ax : ay * ay) * rho * (which[i] == which[j] ? 1.0 : 0.6);
        }
        total(i, i) += std::pow(c == 0 ? sx[i] : sy[i], 2);
      }
      quadratic += residual.dot(total.ldlt().solve(residual));
      log_det_c += std::log(total.determinant());
      for (int i = 0; i < n; ++i) log_det_c -= 2.0 * std::log(c == 0 ? sx[i] : sy[i]);
      information += jac.transpose() * total.ldlt().solve(jac);
    }
    const double expected = quadratic + log_det_c + std::log(information.determinant());
    CHECK(fit.discrepancy.deviance == Approx(expected).epsilon(1e-8));
  }

  // The Jacobian against central differences of the whitened residuals.
  for (int j = 0; j < 3; ++j) {
    std::vector<double> plus = values, minus = values;
    const double h = 1e-5 * values[j];
    plus[j] += h, minus[j] -= h;
    Eigen::VectorXd up, down;
    problem.residuals(plus, up, nullptr);
    problem.residuals(minus, down, nullptr);
    const Eigen::VectorXd difference = (up - down) / (2 * h);
    INFO("parameter " << j << ": relative difference " << (jacobian.col(j) - difference).norm() / difference.norm());
    // Measured 1e-8 .. 1e-7 (the central differences of converged solves).
    CHECK((jacobian.col(j) - difference).norm() <= 1e-6 * difference.norm());
  }
}

TEST_CASE("the estimated discrepancy interpolates without noise and vanishes without amplitude", "[discrepancy]") {
  DiscrepancyLayout layout;
  const int n = 12;
  layout.position.resize(n);
  layout.sigma_x = layout.sigma_y = Eigen::VectorXd::Constant(n, 1e-7);
  for (int i = 0; i < n; ++i) layout.position(i) = 0.25 * i, layout.case_of.push_back(0), layout.row.push_back(2 * i);
  layout.scale_x = layout.scale_y = 0.1;
  Eigen::VectorXd rx(n), ry(n);
  for (int i = 0; i < n; ++i) rx(i) = 0.004 * std::sin(layout.position(i)), ry(i) = -0.002 * layout.position(i);
  DiscrepancyHyper h;
  h.amplitude = 0.05;
  h.length_scale = 1.0;
  const EstimatedDiscrepancy near = estimate_discrepancy(layout, h, rx, ry);
  CHECK((near.x - rx).norm() <= 1e-4 * rx.norm());
  CHECK((near.y - ry).norm() <= 1e-4 * ry.norm());
  CHECK(near.x_sd.maxCoeff() <= 1e-6);
  h.amplitude = 0.0;
  const EstimatedDiscrepancy none = estimate_discrepancy(layout, h, rx, ry);
  CHECK(none.x.norm() == 0.0);
  CHECK(none.y_sd.norm() == 0.0);
}

TEST_CASE("discrepancy on the misspecified twin: coverage of xi and NR over 20 replicates",
          "[discrepancy][twin][slow][unsanitized]") {
  const test::TwinRuns wrong(test::misspecified_truth());
  const test::TwinRuns right(test::exact_truth());
  test::TempDir dir;
  const double truth[] = {0.0, 0.02, 22.5};
  int covered[3] = {0, 0, 0}, covered_plain[3] = {0, 0, 0};
  double width_ratio[3] = {0, 0, 0};
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const auto data = wrong.write(dir, 900 + seed);
    const FitResult gp =
        discrepancy_fit_file(test::write_twin_fit(dir, "gp.toml", wrong.truth(), data, test::demo_parameters(), kGp));
    const FitResult plain =
        discrepancy_fit_file(test::write_twin_fit(dir, "plain.toml", wrong.truth(), data, test::demo_parameters()));
    const auto exact_data = right.write(dir, 900 + seed);
    const FitResult exact = discrepancy_fit_file(
        test::write_twin_fit(dir, "exact.toml", right.truth(), exact_data, test::demo_parameters()));
    for (int j = 1; j < 3; ++j) {
      covered[j] += gp.uncertainty.ci95[j][0] <= truth[j] && truth[j] <= gp.uncertainty.ci95[j][1];
      covered_plain[j] += plain.uncertainty.ci95[j][0] <= truth[j] && truth[j] <= plain.uncertainty.ci95[j][1];
      width_ratio[j] += (gp.uncertainty.ci95[j][1] - gp.uncertainty.ci95[j][0]) /
                        (exact.uncertainty.ci95[j][1] - exact.uncertainty.ci95[j][0]) / 20.0;
    }
    if (seed <= 3)
      WARN("seed " << seed << ": gp xi " << gp.best.values[1] << " [" << gp.uncertainty.ci95[1][0] << ", "
                   << gp.uncertainty.ci95[1][1] << "], NR " << gp.best.values[2] << " [" << gp.uncertainty.ci95[2][0]
                   << ", " << gp.uncertainty.ci95[2][1] << "]; hyper " << gp.discrepancy.hyper.amplitude << " "
                   << gp.discrepancy.hyper.case_correlation << " " << gp.discrepancy.hyper.length_scale << " rounds "
                   << gp.discrepancy.rounds << " adequacy " << gp.adequacy.family_p_value);
  }
  WARN("covered: xi " << covered[1] << " (plain " << covered_plain[1] << "), NR " << covered[2] << " (plain "
                      << covered_plain[2] << "); mean width ratio xi " << width_ratio[1] << ", NR " << width_ratio[2]);
  CHECK(covered[1] >= 17);
  CHECK(covered[2] >= 17);
  CHECK(width_ratio[1] <= 4.0);
  CHECK(width_ratio[2] <= 4.0);
}

TEST_CASE("discrepancy on a correctly specified twin: the truth covered at the nominal rate",
          "[discrepancy][twin][slow][unsanitized]") {
  const test::TwinRuns right(test::exact_truth());
  test::TempDir dir;
  const double truth[] = {1.75, 0.02, 22.5};
  int covered[3] = {0, 0, 0};
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const auto data = right.write(dir, 1200 + seed);
    const FitResult gp =
        discrepancy_fit_file(test::write_twin_fit(dir, "gp.toml", right.truth(), data, test::demo_parameters(), kGp));
    for (int j = 0; j < 3; ++j)
      covered[j] += gp.uncertainty.ci95[j][0] <= truth[j] && truth[j] <= gp.uncertainty.ci95[j][1];
  }
  WARN("exact twin with a discrepancy: covered fy " << covered[0] << ", xi " << covered[1] << ", NR " << covered[2]
                                                    << " of 20");
  // 95 % intervals: 17 or more of 20 has probability 0.98.
  for (int j = 0; j < 3; ++j) CHECK(covered[j] >= 17);
}

TEST_CASE("ancfit fit with [discrepancy] writes it, and refuses data without sigma", "[discrepancy][cli]") {
  const test::TwinRuns twins(test::misspecified_truth());
  test::TempDir dir;
  const auto data = twins.write(dir, 77);
  const auto file = test::write_twin_fit(dir, "gp.toml", twins.truth(), data, test::demo_parameters(), kGp);
  const auto out = dir.path() / "out";
  const test::Run run = test::run_ancfit(dir, "fit " + test::shell_quoted(file.string()) + " -o " +
                                                  test::shell_quoted(out.string()) + " --quiet --no-plots");
  INFO(run.out << run.err);
  REQUIRE(run.status == 0);
  std::ifstream in(out / "result.json");
  const nlohmann::json result = nlohmann::json::parse(in);
  const nlohmann::json& d = result["discrepancy"];
  CHECK(d["model"] == "gp");
  CHECK(d["kernel"] == "matern52");
  CHECK(d["case_correlation"] == 0.75);
  CHECK(d["estimated"]["amplitude"] == true);
  CHECK(d["estimated"]["case_correlation"] == false);
  CHECK(d["amplitude"].get<double>() > 0.0);
  CHECK(d["amplitude"].get<double>() < d["bounds"]["max_amplitude"].get<double>());
  CHECK(d["settled"] == true);
  CHECK_THAT(run.out, Catch::Contains("Discrepancy: a Gaussian process (Matern 5/2)"));
  const std::string csv = test::read_text(out / "profiles.csv");
  CHECK_THAT(csv, Catch::StartsWith("case,z,x_measured,y_measured,x_model,y_model,sigma_x,sigma_y,x_discrepancy,"
                                    "y_discrepancy,x_discrepancy_sd,y_discrepancy_sd\n"));
  CHECK_THAT(test::read_text(out / "report.md"), Catch::Contains("## Discrepancy"));

  // design with the discrepancy: the fit's own information now, so the
  // current standard errors are the fit's.
  const test::Run design = test::run_ancfit(dir, "design " + test::shell_quoted(file.string()) +
                                                     " --candidate rpm=275 --quiet --no-plots -o " +
                                                     test::shell_quoted((dir.path() / "design").string()));
  INFO(design.out << design.err);
  REQUIRE(design.status == 0);
  std::ifstream design_in(dir.path() / "design" / "design.json");
  const nlohmann::json study = nlohmann::json::parse(design_in);
  for (const auto& parameter : study["parameters"])
    CHECK(parameter["current_std_error"].get<double>() ==
          Approx(parameter["fit_std_error"].get<double>()).epsilon(1e-6));

  // posterior with the discrepancy samples the fit's likelihood: no sample
  // above the optimum's, and a sample's log posterior is -SSR/2 of the
  // fit's whitened residuals there (a uniform prior).
  const auto post = dir.path() / "post";
  const test::Run posterior = test::run_ancfit(dir, "posterior " + test::shell_quoted(file.string()) +
                                                        " --steps 12 --walkers 6 --burn-in 2 --quiet --no-plots -o " +
                                                        test::shell_quoted(post.string()));
  INFO(posterior.out << posterior.err);
  REQUIRE(posterior.status == 0);
  {
    std::istringstream chains(test::read_text(post / "chains.csv"));
    std::string line;
    std::getline(chains, line);  // header
    std::vector<std::vector<double>> rows;
    while (std::getline(chains, line)) {
      std::vector<double> row;
      std::istringstream cells(line);
      for (std::string cell; std::getline(cells, cell, ',');) row.push_back(std::stod(cell));
      rows.push_back(row);
    }
    REQUIRE(rows.size() > 10);
    const double optimum = -0.5 * result["objective"].get<double>();
    for (const auto& row : rows) CHECK(row[2] <= optimum + 1e-6 * std::abs(optimum));
    const FitProblem problem(read_fit_spec(file));
    FitOptions options;
    options.quiet = true;
    run_fit(problem, options);  // sets the estimated discrepancy
    Eigen::VectorXd r;
    problem.residuals({rows[5][3], rows[5][4], rows[5][5]}, r, nullptr);
    CHECK(rows[5][2] == Approx(-0.5 * r.squaredNorm()).epsilon(1e-8));
  }

  const auto without_sigma = twins.write(dir, 78, false);
  const auto bare = test::write_twin_fit(dir, "bare.toml", twins.truth(), without_sigma, test::demo_parameters(), kGp);
  const test::Run refused = test::run_ancfit(dir, "check " + test::shell_quoted(bare.string()));
  CHECK(refused.status == 2);
  CHECK_THAT(refused.err, Catch::Contains("discrepancy: model = \"gp\" needs sigma_x, sigma_y"));
  const auto typo = test::write_twin_fit(dir, "typo.toml", twins.truth(), data, test::demo_parameters(),
                                         kGp + "case_correlation = \"estimate\"\n");
  const test::Run bad = test::run_ancfit(dir, "check " + test::shell_quoted(typo.string()));
  CHECK(bad.status == 2);
  CHECK_THAT(bad.err, Catch::Contains("discrepancy.case_correlation: expected a number in [0, 0.99] or \"estimated\""));
}

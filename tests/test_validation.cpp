// Validation on held-out runs (issue 21, item 5): the scores against
// closed forms, the prediction's variance against differences of the
// model, and on the misspecified twin the coverage of the variant that holds
// its physics against the flagged verdict of the one that does not.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <fstream>
#include <random>

#include "ancfit/general/random.hpp"
#include "ancfit/fit/fit.hpp"
#include "ancfit/fit/validation.hpp"
#include "run_ancfit.hpp"
#include "twin_runs.hpp"

using namespace ancfit;

TEST_CASE("prediction scores: coverage and log score of Gaussian data are the nominal ones", "[validation]") {
  ancfit::SplitMix64 draws(26);
  const int n = 20000;
  MarkerPrediction p;
  p.x = Eigen::VectorXd::Constant(n, 0.01);
  p.y = Eigen::VectorXd::Constant(n, -0.02);
  p.x_sd = Eigen::VectorXd::Constant(n, 0.003);
  p.y_sd = Eigen::VectorXd::Constant(n, 0.001);
  Eigen::VectorXd x(n), y(n);
  for (int i = 0; i < n; ++i)
    x(i) = 0.01 + 0.003 * draws.standard_normal(), y(i) = -0.02 + 0.001 * draws.standard_normal();
  const PredictionScores s = score_prediction(x, y, p);
  CHECK(s.n == 2 * n);
  // Binomial sd of a coverage over 40000 draws: at most 0.0025.
  CHECK(s.coverage50 == Approx(0.50).margin(0.01));
  CHECK(s.coverage90 == Approx(0.90).margin(0.01));
  CHECK(s.coverage95 == Approx(0.95).margin(0.01));
  // E log N = -1/2 log(2 pi sd^2) - 1/2, averaged over the two sds.
  const double expected = -0.5 - 0.25 * (std::log(2 * M_PI * 9e-6) + std::log(2 * M_PI * 1e-6));
  CHECK(s.log_score == Approx(expected).margin(0.02));
  CHECK(s.rms_standardized == Approx(1.0).margin(0.01));
}

TEST_CASE("the prediction's parameter band is the model's difference quotient times the parameter sd", "[validation]") {
  const test::TwinRuns twins(test::exact_truth({250}));
  test::TempDir dir;
  const auto data = twins.write(dir, 1);
  const FitProblem problem(
      read_fit_spec(test::write_twin_fit(dir, "fit.toml", twins.truth(), data, test::demo_parameters())));
  const std::vector<double> values = {1.75, 0.02, 22.5};
  const Eigen::Index n = static_cast<Eigen::Index>(problem.cases()[0].run.markers.size());
  const Eigen::VectorXd none = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < 3; ++j) {
    Eigen::MatrixXd covariance = Eigen::MatrixXd::Zero(3, 3);
    const double sd = 0.01 * values[j];
    covariance(j, j) = sd * sd;
    const MarkerPrediction p = predict_markers(problem, 0, values, covariance, none, none);
    std::vector<double> plus = values, minus = values;
    const double h = 1e-4 * values[j];
    plus[j] += h;
    minus[j] -= h;
    const ForwardEvaluation up = problem.case_model(0, plus), down = problem.case_model(0, minus);
    const Eigen::VectorXd dx = ((up.x - down.x) / (2 * h)).cwiseAbs() * sd;
    const Eigen::VectorXd dy = ((up.y - down.y) / (2 * h)).cwiseAbs() * sd;
    INFO("parameter " << j << ": |band - difference| " << (p.x_sd - dx).norm() << ", " << (p.y_sd - dy).norm() << " of "
                      << dx.norm() << ", " << dy.norm());
    // Measured relative differences below 1e-6 (central differences of
    // converged solves); the noise term is zero here so sd = parameter sd.
    CHECK((p.x_sd - dx).norm() <= 1e-5 * dx.norm());
    CHECK((p.y_sd - dy).norm() <= 1e-5 * dy.norm());
    CHECK((p.x_sd - p.x_parameter_sd).norm() == 0.0);
  }
}

TEST_CASE("validate: the variant with the twin's physics is covered, the shared lift is flagged",
          "[validation][twin][slow][unsanitized]") {
  const test::TwinRuns twins(test::misspecified_truth());
  test::TempDir dir;
  const int replicates = 20;
  int adequate_covers = 0, adequate_carries = 0, shared_flagged = 0;
  double smallest_coverage = 1.0, largest_shared_coverage = 0.0;
  for (unsigned seed = 1; seed <= replicates; ++seed) {
    const auto data = twins.write(dir, 700 + seed);
    ValidationOptions options;
    options.quiet = true;
    const Validation adequate =
        validate_fit(read_fit_spec(test::write_twin_fit(dir, "per_case.toml", twins.truth(), data,
                                                        test::per_case_lift_with_drag_parameters())),
                     options);
    const Validation shared = validate_fit(
        read_fit_spec(test::write_twin_fit(dir, "shared.toml", twins.truth(), data, test::demo_parameters())), options);
    adequate_covers += adequate.overall.coverage95 >= 0.85;
    adequate_carries += adequate.carries;  // every held-out run covered at 85 % or more
    shared_flagged += !shared.carries;
    smallest_coverage = std::min(smallest_coverage, adequate.overall.coverage95);
    largest_shared_coverage = std::max(largest_shared_coverage, shared.overall.coverage95);
  }
  WARN("per-case lift + drag: 95 % band covers >= 85 % of all held-out data in "
       << adequate_covers << " of " << replicates << " (smallest " << smallest_coverage << "), every run in "
       << adequate_carries << "; shared lift flagged in " << shared_flagged << " (largest coverage "
       << largest_shared_coverage << ")");
  CHECK(adequate_covers == replicates);
  // Run by run, an end rpm held out is an extrapolation of a lift that follows
  // rpm from two cases: measured 14 of 20 with every run at 85 % or more.
  CHECK(adequate_carries >= 10);
  CHECK(shared_flagged == replicates);
}

TEST_CASE("ancfit validate writes its files, refuses one case and an existing result", "[validation][cli]") {
  const test::TwinRuns twins(test::exact_truth());
  test::TempDir dir;
  const auto data = twins.write(dir, 9);
  const auto file = test::write_twin_fit(dir, "fit.toml", twins.truth(), data, test::demo_parameters());
  const auto out = dir.path() / "out";
  const std::string arguments =
      "validate " + test::shell_quoted(file.string()) + " -o " + test::shell_quoted(out.string()) + " --quiet";
  const test::Run run = test::run_ancfit(dir, arguments + " --no-plots");
  INFO(run.out << run.err);
  REQUIRE(run.status == 0);
  std::ifstream in(out / "validation.json");
  const nlohmann::json v = nlohmann::json::parse(in);
  REQUIRE(v["cases"].size() == 3);
  CHECK(v["carries"] == true);
  CHECK(v["overall"]["n"] == 3 * 58);
  CHECK(v["overall"]["coverage_95"].get<double>() >= 0.85);
  CHECK(v["cases"][0]["training"]["adequacy"]["verdict"] == "adequate");
  CHECK(v["cases"][0]["standardized_errors"]["x"].size() == 29);
  CHECK_THAT(test::read_text(out / "predictions.csv"),
             Catch::StartsWith("case,z,x_measured,y_measured,x_predicted,y_predicted,x_sd,y_sd\n"));
  CHECK_THAT(run.out, Catch::Contains("carries to runs it has not seen"));

  const test::Run again = test::run_ancfit(dir, arguments);
  CHECK(again.status == 2);
  CHECK_THAT(again.err, Catch::Contains("exists") && Catch::Contains("--force"));
  const std::string before = test::read_text(out / "predictions.csv");
  const test::Run forced = test::run_ancfit(dir, arguments + " --force --no-plots");
  CHECK(forced.status == 0);
  CHECK(test::read_text(out / "predictions.csv") == before);  // the same inputs, the same predictions

  const auto one = test::write_twin_fit(dir, "one.toml", {twins.truth()[0]}, {data[0]}, test::demo_parameters());
  const test::Run refused = test::run_ancfit(
      dir, "validate " + test::shell_quoted(one.string()) + " -o " + test::shell_quoted((dir.path() / "one").string()));
  CHECK(refused.status == 2);
  CHECK_THAT(refused.err, Catch::Contains(one.string()) && Catch::Contains("at least two [[case]] tables"));
}

TEST_CASE("validate with a discrepancy: the shared lift's band widens to cover the held-out runs",
          "[validation][discrepancy][twin][slow][unsanitized]") {
  const test::TwinRuns twins(test::misspecified_truth());
  test::TempDir dir;
  const int replicates = 20;
  int carries = 0, every_run = 0;
  double smallest = 1.0, mean_coverage = 0.0;
  for (unsigned seed = 1; seed <= replicates; ++seed) {
    const auto data = twins.write(dir, 1700 + seed);
    ValidationOptions options;
    options.quiet = true;
    const Validation v =
        validate_fit(read_fit_spec(test::write_twin_fit(dir, "gp.toml", twins.truth(), data, test::demo_parameters(),
                                                        "[discrepancy]\nmodel = \"gp\"\n")),
                     options);
    carries += v.overall.coverage95 >= 0.85;
    every_run += v.carries;
    smallest = std::min(smallest, v.overall.coverage95);
    mean_coverage += v.overall.coverage95 / replicates;
  }
  WARN("shared lift with a discrepancy: 95 % coverage >= 0.85 in " << carries << " of " << replicates << " (smallest "
                                                                   << smallest << ", mean " << mean_coverage
                                                                   << "); every held-out run at "
                                                                      "85 % or more in "
                                                                   << every_run);
  // The band over all held-out data covers; run by run the end rpm, whose
  // lift error the shared fit cannot follow, often fall short, and the
  // verdict says so.
  CHECK(carries >= 18);
}

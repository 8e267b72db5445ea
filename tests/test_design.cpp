// `ancfit design` (design_study.hpp, issue 11 part 3): the predicted
// covariance against closed forms, the greedy choice against brute force, the
// issue's twin (add the top-ranked run, refit: the standard errors shrink as
// predicted; the bottom-ranked run shrinks them less), posterior samples, and
// the command's errors through the binary.
#include <catch2/catch.hpp>

#include <cstdlib>

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "fixtures.hpp"
#include "ancfit/case/case_io.hpp"
#include "ancfit/problem/synthetic.hpp"
#include "ancfit/data/tank_data.hpp"
#include "ancfit/fit/design_study.hpp"
#include "ancfit/fit/fit.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/format.hpp"
#include "run_ancfit.hpp"
#include "temp_dir.hpp"
#include "twin_runs.hpp"

using namespace ancfit;

namespace {

using ancfit::test::kSource;
const std::string& kCase = ancfit::test::kTankCase;

// The twin: the 250 rpm tank case, truth fy_scale 1.75, xi 0.02, NR 22.5 %;
// data synthesized on 80 elements, fitted on 10 (no inverse crime: synthesize_twin), 1.5 mm
// noise; two free parameters, fy_scale and NR.
const std::vector<std::string> kDesignTruth = {"hydro.fy_scale=1.75", "damping.ratio=0.02",
                                               "bottom_reaction.nr_percent=22.5"};
constexpr double kNoise = 0.0015;

const std::string kParameters = R"(
[[parameter]]
name = "hydro.fy_scale"
initial = 1.5
lower = 0.5
upper = 3.0
[[parameter]]
name = "bottom_reaction.nr_percent"
initial = 10.0
lower = 0.0
upper = 60.0
)";

struct TwinRun {
  std::filesystem::path data;
  std::vector<std::string> conditions;  // e.g. {"drive.rpm=350"}
};

// A synthetic run of the truth (fine mesh) under `conditions`.
TwinRun synthesize(const test::TempDir& dir, const std::string& name, const std::vector<std::string>& conditions,
                   unsigned seed) {
  std::vector<std::string> truth = kDesignTruth;
  truth.insert(truth.end(), conditions.begin(), conditions.end());
  truth.push_back("mesh.elements=10");  // the fit's mesh (write_design_fit): the truth on 80
  const TankRun run = test::synthesize_twin(read_case(kCase, truth), kNoise, seed, truth);
  const auto path = dir.path() / (name + ".csv");
  write_tank_run(run, path);
  return {path, conditions};
}

// A fit file over `runs`, each case the truth under its conditions on 10 elements.
std::filesystem::path write_design_fit(const test::TempDir& dir, const std::string& name,
                                       const std::vector<TwinRun>& runs) {
  std::ostringstream text;
  text << "name = \"design-twin\"\n";
  for (const TwinRun& r : runs) {
    text << "[[case]]\nfile = \"" << kCase << "\"\ndata = \"" << r.data.string() << "\"\nset = [";
    for (const auto& s : kDesignTruth) text << "\"" << s << "\", ";
    for (const auto& s : r.conditions) text << "\"" << s << "\", ";
    text << "\"mesh.elements=10\"]\n";
  }
  text << kParameters;
  return dir.write(name, text.str());
}

FitOptions quiet_fit() {
  FitOptions o;
  o.quiet = true;
  return o;
}

DesignOptions quiet_design(int count = 1, int threads = 2) {
  DesignOptions o;
  o.quiet = true;
  o.count = count;
  o.threads = threads;
  return o;
}

std::string condition_of(const CandidateGrid& g, double v) { return g.key + "=" + format_exact(v); }

}  // namespace

TEST_CASE("design: predicted covariance of a straight-line fit against the direct inverse and the rank-one update",
          "[design][unit]") {
  // y = a + b x observed at x = 0, 1, 2 with sigma 0.5; one more point at x = 4.
  Eigen::MatrixXd j0(3, 2);
  j0 << 1, 0, 1, 1, 1, 2;
  j0 /= 0.5;
  const Eigen::MatrixXd f0 = j0.transpose() * j0;
  Eigen::RowVector2d jc(1.0, 4.0);
  jc /= 0.5;
  const Eigen::MatrixXd f = f0 + jc.transpose() * jc;
  const Eigen::Vector2d unit_scale(1.0, 1.0);

  // Sherman–Morrison: C' = C - C j j^T C / (1 + j^T C j), log det C' = log det C - log(1 + j^T C j).
  const Eigen::Matrix2d c0 = f0.inverse();
  const double gain = 1.0 + (jc * c0 * jc.transpose())(0, 0);
  const Eigen::Matrix2d updated = c0 - c0 * jc.transpose() * jc * c0 / gain;
  const PredictedUncertainty u = predicted_uncertainty(f, 1.0, unit_scale);
  REQUIRE(u.determined);
  CHECK(u.log_det == Approx(std::log(c0.determinant()) - std::log(gain)).epsilon(1e-13));
  CHECK(u.log_det == Approx(std::log(f.inverse().determinant())).epsilon(1e-13));
  CHECK(u.trace == Approx(updated.trace()).epsilon(1e-13));
  CHECK(u.std_error(0) == Approx(std::sqrt(updated(0, 0))).epsilon(1e-13));
  CHECK(u.std_error(1) == Approx(std::sqrt(updated(1, 1))).epsilon(1e-13));
  // By hand: F = 4 [[4, 7], [7, 21]], det F = 16 * 35 = 560, C = [[21, -7], [-7, 4]] / 140.
  CHECK(u.log_det == Approx(-std::log(560.0)).epsilon(1e-14));
  CHECK(u.std_error(0) == Approx(std::sqrt(21.0 / 140.0)).epsilon(1e-14));
  CHECK(u.std_error(1) == Approx(std::sqrt(4.0 / 140.0)).epsilon(1e-14));

  SECTION("the variance factor scales C; the column scaling changes nothing") {
    const PredictedUncertainty s = predicted_uncertainty(f, 2.5, unit_scale);
    CHECK(s.log_det == Approx(u.log_det + 2.0 * std::log(2.5)).epsilon(1e-13));
    CHECK(s.trace == Approx(2.5 * u.trace).epsilon(1e-13));
    // Parameters of very different size: (a, b) in units where a ~ 1e6, b ~ 1e-3.
    const Eigen::Vector2d units(1e6, 1e-3);
    const Eigen::MatrixXd f_units = units.cwiseInverse().asDiagonal() * f * units.cwiseInverse().asDiagonal();
    const PredictedUncertainty w = predicted_uncertainty(f_units, 1.0, units);
    CHECK(w.std_error(0) == Approx(1e6 * u.std_error(0)).epsilon(1e-12));
    CHECK(w.std_error(1) == Approx(1e-3 * u.std_error(1)).epsilon(1e-12));
    CHECK(w.log_det == Approx(u.log_det + 2.0 * std::log(1e6 * 1e-3)).epsilon(1e-12));
  }
  SECTION("a singular information matrix is undetermined, not a huge finite number") {
    Eigen::MatrixXd singular(2, 2);
    singular << 1, 2, 2, 4;
    const PredictedUncertainty s = predicted_uncertainty(singular, 1.0, unit_scale);
    CHECK_FALSE(s.determined);
    CHECK(s.log_det == std::numeric_limits<double>::infinity());
    CHECK(s.std_error(1) == std::numeric_limits<double>::infinity());
  }
  SECTION("averages over samples are the means of the criteria") {
    const PredictedUncertainty a = predicted_uncertainty(f0, 1.0, unit_scale);
    const PredictedUncertainty e = expected_uncertainty({f0, f}, 1.0, unit_scale);
    CHECK(e.log_det == Approx(0.5 * (a.log_det + u.log_det)).epsilon(1e-14));
    CHECK(e.trace == Approx(0.5 * (a.trace + u.trace)).epsilon(1e-14));
    CHECK(e.std_error(1) ==
          Approx(std::sqrt(0.5 * (a.std_error(1) * a.std_error(1) + u.std_error(1) * u.std_error(1)))).epsilon(1e-14));
  }
  SECTION("ranks: ascending, ties by index, +inf then NaN last") {
    const double inf = std::numeric_limits<double>::infinity(), nan = std::nan("");
    CHECK(ascending_ranks({3.0, nan, -1.0, inf, 3.0}) == std::vector<int>{2, 5, 1, 4, 3});
  }
}

TEST_CASE("design: greedy choice of two runs against brute force over the pairs", "[design][unit]") {
  // Three parameters; 6 candidates with rank-one or rank-two information,
  // columns from a fixed integer sequence (no library random numbers).
  const Eigen::Vector3d scale(1.0, 1.0, 1.0);
  Eigen::MatrixXd j0(4, 3);
  j0 << 1, 0.2, 0, 0.3, 1, 0.1, 0, 0.4, 0.5, 0.2, 0, 0.3;
  const Eigen::MatrixXd f0 = j0.transpose() * j0;
  std::vector<std::vector<Eigen::MatrixXd>> candidates;
  unsigned state = 12345;
  const auto next = [&] {
    state = state * 1103515245u + 12345u;
    return static_cast<double>((state >> 16) & 0x7fff) / 32768.0 - 0.5;
  };
  for (int c = 0; c < 6; ++c) {
    Eigen::MatrixXd jc(1 + c % 2, 3);
    for (Eigen::Index i = 0; i < jc.size(); ++i) jc.data()[i] = 2.0 * next();
    candidates.push_back({jc.transpose() * jc});
  }
  const auto log_det = [&](const std::vector<int>& picks) {
    Eigen::MatrixXd f = f0;
    for (int c : picks) f += candidates[c][0];
    return std::log(f.inverse().determinant());  // the direct inverse, not design_criteria's factorization
  };
  const std::vector<GreedyStep> steps = greedy_design({f0}, candidates, 2, 1.0, scale);
  REQUIRE(steps.size() == 2);
  // Step 1 is the best single run, step 2 the best completion of step 1.
  int best_single = 0;
  for (int c = 1; c < 6; ++c)
    if (log_det({c}) < log_det({best_single})) best_single = c;
  CHECK(steps[0].candidate == best_single);
  CHECK(steps[0].uncertainty.log_det == Approx(log_det({best_single})).epsilon(1e-12));
  int best_second = -1;
  double best_pair = std::numeric_limits<double>::infinity();
  std::vector<int> best_overall;
  for (int a = 0; a < 6; ++a)
    for (int b = a + 1; b < 6; ++b) {
      const double v = log_det({a, b});
      if ((a == best_single || b == best_single) && (best_second < 0 || v < log_det({best_single, best_second})))
        best_second = a == best_single ? b : a;
      if (v < best_pair) best_pair = v, best_overall = {a, b};
    }
  CHECK(steps[1].candidate == best_second);
  CHECK(steps[1].uncertainty.log_det == Approx(log_det({best_single, best_second})).epsilon(1e-12));
  // Here greedy finds the best pair (measured: the same pair); in general it
  // is within the submodular bound, gain >= (1 - 1/e) optimal gain.
  const double none = log_det({});
  CHECK((none - steps[1].uncertainty.log_det) >= (1.0 - std::exp(-1.0)) * (none - best_pair));
  CHECK(steps[1].uncertainty.log_det == Approx(best_pair).epsilon(1e-12));

  SECTION("a case where greedy is not optimal: the balanced run first, then no pair of specialists") {
    // F0 = I; a = diag(3, 3) is the best single run (det 16 against 9), but
    // b = diag(8, 0) with c = diag(0, 8) (det 81) beats a with either (48).
    const Eigen::Vector2d unit(1.0, 1.0);
    const Eigen::MatrixXd a = Eigen::Vector2d(3, 3).asDiagonal(), b = Eigen::Vector2d(8, 0).asDiagonal(),
                          c = Eigen::Vector2d(0, 8).asDiagonal();
    const std::vector<GreedyStep> g = greedy_design({Eigen::MatrixXd::Identity(2, 2)}, {{a}, {b}, {c}}, 2, 1.0, unit);
    REQUIRE(g.size() == 2);
    CHECK(g[0].candidate == 0);
    CHECK(g[1].candidate == 1);  // b and c tie: the lower index
    CHECK(g[1].uncertainty.log_det == Approx(-std::log(48.0)).epsilon(1e-14));
    CHECK(std::log(48.0) >= (1.0 - std::exp(-1.0)) * std::log(81.0));  // gains over F0 = I: yet within the bound
  }
}

TEST_CASE("design: --candidate grids, aliases and errors", "[design][unit]") {
  const CandidateGrid rpm = parse_candidate_grid("rpm=150:350:25");
  CHECK(rpm.key == "drive.rpm");
  REQUIRE(rpm.values.size() == 9);
  CHECK(rpm.values.front() == 150.0);
  CHECK(rpm.values.back() == 350.0);
  const CandidateGrid current = parse_candidate_grid("environment.current_speed=0.1:0.3:0.1");
  CHECK(current.values == std::vector<double>{0.1, 0.2, 0.3});  // 0.3 exactly, not 0.30000000000000004
  CHECK(parse_candidate_grid("drive.rpm=200, 300,250").values == std::vector<double>{200, 300, 250});
  CHECK(parse_candidate_grid("rpm=250:250:10").values == std::vector<double>{250});
  const auto message = [](const std::string& spec) {
    try {
      parse_candidate_grid(spec);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(message("rmp=1:2:1"), Catch::Contains("--candidate rmp=1:2:1: rmp: not a numeric case key"));
  CHECK_THAT(message("rpm=350:150:25"), Catch::Contains("expected lo <= hi") && Catch::Contains("lo 350 > hi 150"));
  CHECK_THAT(message("rpm=150:350:0"), Catch::Contains("expected step > 0"));
  CHECK_THAT(message("rpm=150:350"), Catch::Contains("expected lo:hi:step"));
  CHECK_THAT(message("rpm"), Catch::Contains("expected KEY=lo:hi:step or KEY=a,b,c"));
  CHECK_THAT(message("rpm=1,x"), Catch::Contains("expected a finite number, got 'x'"));
  CHECK_THAT(message("rpm=1,1"), Catch::Contains("listed twice"));
  CHECK_THAT(message("rpm=0:1e9:1"), Catch::Contains("at most 1000 values"));
}

TEST_CASE("design: candidate runs are cases times grid points, duplicates once, checked against the markers",
          "[design][unit]") {
  // The demo's three Table 5.2 cases differ only in rpm: with an rpm grid they coincide.
  const FitProblem demo(read_fit_spec(kSource + "/fits/demo.toml"));
  int duplicates = -1;
  const std::vector<CandidateGrid> grids = {parse_candidate_grid("rpm=200,300"),
                                            parse_candidate_grid("environment.current_speed=0.1,0.2,0.3")};
  const std::vector<DesignCandidate> c = make_design_candidates(demo, grids, &duplicates);
  REQUIRE(c.size() == 6);
  CHECK(duplicates == 12);
  // The first grid slowest; the values written into the case.
  CHECK(c[0].values == std::vector<double>{200, 0.1});
  CHECK(c[2].values == std::vector<double>{200, 0.3});
  CHECK(c[3].values == std::vector<double>{300, 0.1});
  CHECK(c[5].run_case.drive.rpm == 300.0);
  CHECK(c[5].run_case.environment.current_speed == 0.3);
  CHECK(c[5].case_index == 0);
  CHECK(c[5].label == "drive.rpm=300, environment.current_speed=0.3 (otherwise as osaka-table52-200rpm)");
  // A grid that lifts the waterline above the first markers is refused, naming the run file.
  try {
    make_design_candidates(demo, {parse_candidate_grid("environment.length_in_air=1.0")});
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK_THAT(e.what(), Catch::Contains("--candidate environment.length_in_air=1 (case osaka-table52-200rpm)") &&
                             Catch::Contains("synthetic_200rpm.csv"));
  }
}

TEST_CASE("design: the top-ranked run added to a twin shrinks the standard errors as predicted, the bottom one less",
          "[design][twin]") {
  // Measured (Release): top run rpm 350 at 0.3 m/s, bottom rpm 150 at
  // 0.15 m/s; the refits' standard errors within 1.0 % (fy_scale) and 1.2 %
  // (NR) of the prediction with the top run, 0.07 % with the bottom one.
  // Tolerance 5 %, a few times that (the issue asks 20 %).
  test::TempDir dir;
  const TwinRun measured = synthesize(dir, "measured", {}, 11);
  const FitProblem problem(read_fit_spec(write_design_fit(dir, "fit.toml", {measured})));
  const FitResult fit = run_fit(problem, quiet_fit());
  REQUIRE(fit.converged());
  const std::vector<CandidateGrid> grids = {parse_candidate_grid("rpm=150,250,350"),
                                            parse_candidate_grid("environment.current_speed=0.15,0.3")};
  const DesignStudy study =
      evaluate_design(problem, fit, grids, make_design_candidates(problem, grids), {}, quiet_design());
  REQUIRE(study.results.size() == 6);
  // With no new run the prediction is the fit's own linearized covariance.
  for (int j = 0; j < 2; ++j) CHECK(study.current.std_error(j) == Approx(fit.uncertainty.std_error(j)).epsilon(1e-6));
  int top = -1, bottom = -1;
  for (int c = 0; c < 6; ++c) {
    if (study.results[c].rank_d == 1) top = c;
    if (study.results[c].rank_d == 6) bottom = c;
    INFO(study.candidates[c].label << ": rank " << study.results[c].rank_d);
  }
  REQUIRE(top >= 0);
  REQUIRE(bottom >= 0);
  const auto refit = [&](int c, unsigned seed) {
    std::vector<std::string> conditions;
    for (std::size_t g = 0; g < grids.size(); ++g)
      conditions.push_back(condition_of(grids[g], study.candidates[c].values[g]));
    const TwinRun added = synthesize(dir, "added" + std::to_string(c), conditions, seed);
    const FitProblem both(read_fit_spec(write_design_fit(dir, "fit" + std::to_string(c) + ".toml", {measured, added})));
    const FitResult result = run_fit(both, quiet_fit());
    REQUIRE(result.converged());
    return result;
  };
  const FitResult with_top = refit(top, 12), with_bottom = refit(bottom, 13);
  for (int j = 0; j < 2; ++j) {
    const double predicted = study.results[top].uncertainty.std_error(j), found = with_top.uncertainty.std_error(j);
    INFO(study.labels[j] << ": SE now " << fit.uncertainty.std_error(j) << ", predicted with "
                         << study.candidates[top].label << " " << predicted << ", refit " << found
                         << "; with the bottom " << study.candidates[bottom].label << " predicted "
                         << study.results[bottom].uncertainty.std_error(j) << ", refit "
                         << with_bottom.uncertainty.std_error(j));
    CHECK(found < fit.uncertainty.std_error(j));
    CHECK(std::abs(found / predicted - 1.0) < 0.05);
    // Measured 0.07 % (the top run 1.0 and 1.2 %).
    CHECK(std::abs(with_bottom.uncertainty.std_error(j) / study.results[bottom].uncertainty.std_error(j) - 1.0) <
          0.005);
    CHECK(with_bottom.uncertainty.std_error(j) > found);
  }
}

TEST_CASE("design: with sigma estimated the prediction carries the fit's variance factor", "[design][twin]") {
  // The twin's run without its sigma columns: s2 = SSR / (n - p) ~ (1.5 mm)^2.
  test::TempDir dir;
  TwinRun measured = synthesize(dir, "measured", {}, 41);
  TankRun run = read_tank_run(measured.data);
  for (TankMarker& m : run.markers) m.sigma_x.reset(), m.sigma_y.reset();
  write_tank_run(run, measured.data);
  const FitProblem problem(read_fit_spec(write_design_fit(dir, "fit.toml", {measured})));
  REQUIRE_FALSE(problem.sigma_given());
  const FitResult fit = run_fit(problem, quiet_fit());
  // Measured: s2 = 2.2546e-6 m^2 (sigma 1.50 mm); an estimate from 56 dof
  // spreads by sqrt(2/56) = 19 %: tolerance 50 %.
  INFO("s2 = " << fit.uncertainty.variance_factor);
  CHECK(fit.uncertainty.variance_factor == Approx(kNoise * kNoise).epsilon(0.5));
  const std::vector<CandidateGrid> grids = {parse_candidate_grid("rpm=350")};
  const DesignStudy study =
      evaluate_design(problem, fit, grids, make_design_candidates(problem, grids), {}, quiet_design());
  CHECK(study.variance_factor == fit.uncertainty.variance_factor);
  for (int j = 0; j < 2; ++j) CHECK(study.current.std_error(j) == Approx(fit.uncertainty.std_error(j)).epsilon(1e-6));
  // The candidate's information in units of the fit's: sigma 1 per marker, scaled by s2.
  const Eigen::MatrixXd f0 = run_information(problem, 0, problem.cases()[0].model->base(), fit.best.values);
  const Eigen::MatrixXd fc = run_information(problem, 0, study.candidates[0].run_case, fit.best.values);
  const Eigen::MatrixXd c = fit.uncertainty.variance_factor * (f0 + fc).inverse();
  CHECK(study.results[0].uncertainty.std_error(0) == Approx(std::sqrt(c(0, 0))).epsilon(1e-10));
  CHECK(study.results[0].uncertainty.std_error(1) == Approx(std::sqrt(c(1, 1))).epsilon(1e-10));
}

namespace {

std::string chains_header(const std::vector<std::string>& labels) {
  std::string header = "iteration,walker,log_posterior";
  for (const std::string& l : labels) header += "," + l;
  return header + "\n";
}

// chains.csv with rows[i] at iteration i / walkers, walker i % walkers.
std::filesystem::path write_chains(const test::TempDir& dir, const std::string& name,
                                   const std::vector<std::string>& labels, const std::vector<std::vector<double>>& rows,
                                   int walkers) {
  std::ostringstream text;
  text << "# written by test_design\n" << chains_header(labels);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    text << i / walkers << "," << i % walkers << ",-12.5";
    for (double v : rows[i]) text << "," << format_exact(v);
    text << "\n";
  }
  dir.write(name + "/chains.csv", text.str());
  return dir.path() / name;
}

}  // namespace

TEST_CASE("design: posterior samples at the estimate give the linearized design; real samples are averaged",
          "[design][posterior]") {
  test::TempDir dir;
  const TwinRun measured = synthesize(dir, "measured", {}, 21);
  const FitProblem problem(read_fit_spec(write_design_fit(dir, "fit.toml", {measured})));
  const FitResult fit = run_fit(problem, quiet_fit());
  const std::vector<CandidateGrid> grids = {parse_candidate_grid("rpm=150,350")};
  const std::vector<DesignCandidate> candidates = make_design_candidates(problem, grids);
  const DesignStudy linear = evaluate_design(problem, fit, grids, candidates, {}, quiet_design(1, 1));
  const std::vector<double>& estimate = fit.best.values;

  // Bitwise the same on two threads as on one.
  CHECK(design_csv(evaluate_design(problem, fit, grids, candidates, {}, quiet_design(1, 2))) == design_csv(linear));

  SECTION("every sample at the estimate") {
    // 4 iterations x 2 walkers; the first half dropped; 3 of the 4 rows left.
    const auto directory =
        write_chains(dir, "at-estimate", linear.labels, std::vector<std::vector<double>>(8, estimate), 2);
    const PosteriorSamples samples = read_posterior_samples(directory, linear.labels, {false, false}, 3);
    CHECK(samples.iterations == 4);
    CHECK(samples.chain_length == 4);
    CHECK(samples.burn_in == 2);
    CHECK(samples.rows_after_burn_in == 4);
    REQUIRE(samples.values.size() == 3);
    CHECK(samples.lines == std::vector<int>{7, 8, 9});  // rows 0, 1, 2 of the 4 kept (lines 7..10)
    for (const auto& s : samples.values) CHECK(s == estimate);
    const DesignStudy bayes = evaluate_design(problem, fit, grids, candidates, samples.values, quiet_design(1, 2));
    CHECK(bayes.method == "posterior");
    REQUIRE(bayes.results.size() == linear.results.size());
    for (std::size_t c = 0; c < linear.results.size(); ++c) {
      CHECK(bayes.results[c].rank_d == linear.results[c].rank_d);
      CHECK(bayes.results[c].rank_a == linear.results[c].rank_a);
      // Means of three equal numbers: equal to round-off of the division.
      CHECK(bayes.results[c].uncertainty.log_det == Approx(linear.results[c].uncertainty.log_det).epsilon(1e-14));
      CHECK(bayes.results[c].uncertainty.trace == Approx(linear.results[c].uncertainty.trace).epsilon(1e-14));
      for (int j = 0; j < 2; ++j)
        CHECK(bayes.results[c].uncertainty.std_error(j) ==
              Approx(linear.results[c].uncertainty.std_error(j)).epsilon(1e-14));
    }
    CHECK(bayes.greedy.front().candidate == linear.greedy.front().candidate);
  }

  SECTION("samples from the linearized Gaussian, burn-in from posterior.json") {
    const Eigen::MatrixXd covariance = fit.uncertainty.covariance;
    const Eigen::MatrixXd root = covariance.llt().matrixL();
    const double z[6][2] = {{0.3, -1.1}, {1.4, 0.2}, {-0.7, 0.9}, {0.5, 0.5}, {-1.2, -0.4}, {0.8, -1.6}};
    std::vector<std::vector<double>> rows;
    for (const auto& zi : z) {
      const Eigen::Vector2d v = Eigen::Vector2d(estimate[0], estimate[1]) + root * Eigen::Vector2d(zi[0], zi[1]);
      rows.push_back({v(0), v(1)});
    }
    const auto directory = write_chains(dir, "gaussian", linear.labels, rows, 2);  // iterations 0..2
    dir.write("gaussian/posterior.json", "{\"burn_in\": 1, \"other\": [1, 2]}\n");
    const PosteriorSamples samples = read_posterior_samples(directory, linear.labels, {false, false}, 2);
    CHECK(samples.burn_in == 1);
    CHECK_THAT(samples.burn_in_source, Catch::Contains("posterior.json"));
    REQUIRE(samples.values.size() == 2);
    // The 4 rows of iterations 1 and 2; rows 0 and 2 of them: z[2] and z[4], read back bit for bit.
    CHECK(samples.values[0] == rows[2]);
    CHECK(samples.values[1] == rows[4]);
    const DesignStudy bayes = evaluate_design(problem, fit, grids, candidates, samples.values, quiet_design(1, 2));
    // Against the criteria computed sample by sample from run_information.
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      double log_det = 0.0, trace = 0.0;
      for (const auto& theta : samples.values) {
        Eigen::MatrixXd f = run_information(problem, 0, problem.cases()[0].model->base(), theta);
        f += run_information(problem, candidates[c].case_index, candidates[c].run_case, theta);
        const PredictedUncertainty u = predicted_uncertainty(f, fit.uncertainty.variance_factor, bayes.scale);
        log_det += u.log_det / 2.0;
        trace += u.trace / 2.0;
      }
      INFO(candidates[c].label << ": linearized log det " << linear.results[c].uncertainty.log_det << ", Bayesian "
                               << bayes.results[c].uncertainty.log_det);
      CHECK(bayes.results[c].uncertainty.log_det == Approx(log_det).epsilon(1e-12));
      CHECK(bayes.results[c].uncertainty.trace == Approx(trace).epsilon(1e-12));
      // Samples one or two SE away: the criteria move, but not by orders of magnitude.
      CHECK(std::abs(bayes.results[c].uncertainty.log_det - linear.results[c].uncertainty.log_det) < 1.0);
    }
  }

  SECTION("a chains.csv that does not match the fit is an error naming the file and line") {
    const auto message = [&](const std::string& name, const std::string& text) {
      dir.write(name + "/chains.csv", text);
      try {
        read_posterior_samples(dir.path() / name, linear.labels, {false, false}, 4);
      } catch (const InputError& e) {
        return std::string(e.what());
      }
      return std::string("no error");
    };
    const std::string header = chains_header(linear.labels);
    CHECK_THAT(message("swapped", "iteration,walker,log_posterior,bottom_reaction.nr_percent,hydro.fy_scale\n"),
               Catch::Contains("chains.csv:1: header: expected 'iteration,walker,log_posterior,hydro.fy_scale,"
                               "bottom_reaction.nr_percent'"));
    CHECK_THAT(message("short", header + "0,0,-1,1.7\n"), Catch::Contains("chains.csv:2: expected 5 cells, got 4"));
    CHECK_THAT(message("nan", header + "0,0,-1,1.7,nan\n"),
               Catch::Contains("chains.csv:2: column bottom_reaction.nr_percent: expected a finite number"));
    CHECK_THAT(message("twice", header + "0,0,-1,1.7,20\n0,0,-1,1.7,20\n"),
               Catch::Contains("chains.csv:3: iteration 0, walker 0 given twice"));
    CHECK_THAT(message("empty", header), Catch::Contains("no samples after the header"));
    CHECK_THAT(message("blank", "# only a comment\n"), Catch::Contains("no header"));
    dir.write("late/posterior.json", "{\"burn_in\": 9}\n");
    CHECK_THAT(message("late", header + "7,0,-1,1.7,20\n8,0,-1,1.7,20\n"),
               Catch::Contains("burn_in: expected at most the last iteration of"));
  }

  SECTION("as ancfit posterior writes it: iterations from burn_in on, a row outside the support skipped") {
    // chains.csv holds iterations 300..302 only; posterior.json's burn_in is
    // the iteration number 300, so every row is kept (the file has 3
    // iterations, fewer than 300: a count would have refused it).
    const std::string header = chains_header(linear.labels);
    std::string text = header;
    for (int i = 300; i < 303; ++i)
      for (int w = 0; w < 2; ++w)
        text += std::to_string(i) + "," + std::to_string(w) + "," + (i == 301 && w == 1 ? "-inf" : "-3.5") + "," +
                format_exact(estimate[0]) + "," + format_exact(estimate[1]) + "\n";
    dir.write("written/chains.csv", text);
    dir.write("written/posterior.json", "{\"burn_in\": 300}\n");
    const PosteriorSamples samples = read_posterior_samples(dir.path() / "written", linear.labels, {false, false}, 8);
    CHECK(samples.burn_in == 300);
    // The chain ran iterations 0..302: 303, of which the file holds the 3 after the burn-in.
    CHECK(samples.iterations == 3);
    CHECK(samples.chain_length == 303);
    CHECK(samples.outside_support == 1);
    CHECK(samples.rows_after_burn_in == 5);
    CHECK(samples.values.size() == 5);
  }
}

TEST_CASE("design: bad command lines exit 2 naming the option or file and what was expected", "[design][cli]") {
  test::TempDir dir;
  const std::string fit = test::shell_quoted(kSource + "/fits/demo.toml");
  const std::string out = " -o " + test::shell_quoted((dir.path() / "out").string()) + " --quiet --no-plots";
  const std::pair<std::string, std::string> bad[] = {
      {"--candidate rmp=150:350:25", "--candidate rmp=150:350:25: rmp: not a numeric case key (expected one of rpm"},
      {"--candidate rpm=350:150:25", "--candidate rpm=350:150:25: expected lo <= hi in KEY=lo:hi:step"},
      {"--candidate rpm=150:350:0", "--candidate rpm=150:350:0: expected step > 0 in KEY=lo:hi:step, got 0"},
      {"--candidate hydro.fy_scale=1:2:0.5", "hydro.fy_scale is a free parameter of the fit"},
      {"--candidate rpm=150:350:25 --candidate drive.rpm=100", "given by two --candidate options"},
      {"--candidate environment.gravity=9.81,-1",
       "--candidate environment.gravity=-1 (case osaka-table52-200rpm): environment.gravity"},
      {"", "missing --candidate"},
      {"--candidate rpm=200 --count 0", "--count: expected an integer >= 1"},
  };
  const test::Run help = test::run_ancfit(dir, "design --help");
  CHECK(help.status == 0);
  CHECK_THAT(help.out, Catch::Contains("ancfit design FIT.toml --candidate") && Catch::Contains("rpm means drive.rpm"));
  for (const auto& [arguments, expected] : bad) {
    const test::Run run = test::run_ancfit(dir, "design " + fit + " " + arguments + out);
    INFO("ancfit design " << arguments << ": " << run.err);
    CHECK(run.status == 2);
    CHECK_THAT(run.err, Catch::Contains(expected));
  }
  // A chains.csv of other parameters: named, with its line, before the fit runs.
  dir.write("post/chains.csv", "iteration,walker,log_posterior,hydro.fy_scale,damping.ratio\n0,0,-1,1.7,0.02\n");
  const test::Run run = test::run_ancfit(dir, "design " + fit + " --candidate rpm=200 --posterior " +
                                                  test::shell_quoted((dir.path() / "post").string()) + out);
  INFO(run.err);
  CHECK(run.status == 2);
  CHECK_THAT(run.err, Catch::Contains((dir.path() / "post" / "chains.csv").string() +
                                      ":1: header: expected 'iteration,walker,log_posterior,hydro.fy_scale,"
                                      "damping.ratio,bottom_reaction.nr_percent'"));
  CHECK_FALSE(std::filesystem::exists(dir.path() / "out" / "design.json"));

  // More than 1e6 forward solves: refused before the fit runs (without
  // --quiet the fit would print its iterations).  The three demo cases
  // differ only in rpm, so 300 rpm values are 300 candidates, + 3 cases.
  std::string chains = "iteration,walker,log_posterior,hydro.fy_scale,damping.ratio,bottom_reaction.nr_percent\n";
  for (int i = 0; i < 7000; ++i) chains += std::to_string(i / 10) + "," + std::to_string(i % 10) + ",-1,1.7,0.02,22\n";
  dir.write("many/chains.csv", chains);
  const test::Run many = test::run_ancfit(
      dir, "design " + fit + " --candidate rpm=150:449:1 --posterior-samples 3400 --no-plots --posterior " +
               test::shell_quoted((dir.path() / "many").string()) + " -o " +
               test::shell_quoted((dir.path() / "out").string()));
  INFO(many.err);
  CHECK(many.status == 2);
  CHECK_THAT(many.err, Catch::Contains("design: 303 runs x 3400 samples = 1030200 forward solves; expected at most "
                                       "1000000"));
  CHECK(many.err.find("iteration") == std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir.path() / "out" / "design.json"));
}

TEST_CASE("design: the command writes design.json, design.csv and report.md and refuses to overwrite them",
          "[design][cli]") {
  test::TempDir dir;
  const TwinRun measured = synthesize(dir, "measured", {}, 31);
  const std::string fit = test::shell_quoted(write_design_fit(dir, "fit.toml", {measured}).string());
  const std::string out = (dir.path() / "out").string();
  const std::string arguments =
      "design " + fit + " --candidate rpm=150:350:100 --count 2 --quiet -o " + test::shell_quoted(out);
  const test::Run run = test::run_ancfit(dir, arguments + " --no-plots");
  INFO(run.err);
  REQUIRE(run.status == 0);
  CHECK_THAT(run.out, Catch::Contains("pick 1:") && Catch::Contains("pick 2:"));
  const nlohmann::json json = nlohmann::json::parse(test::read_text(dir.path() / "out" / "design.json"));
  CHECK(json["method"] == "linearized");
  REQUIRE(json["candidates"].size() == 3);
  CHECK(json["greedy"].size() == 2);
  // A ranks by the relative trace (fy_scale ~1.75 beside NR ~22.5 %: a raw
  // trace would be NR's variance alone), D by log det.
  for (const auto& a : json["candidates"])
    for (const auto& b : json["candidates"]) {
      const double ta = a["trace_relative"].get<double>(), tb = b["trace_relative"].get<double>();
      if (ta < tb) CHECK(a["rank_a"].get<int>() < b["rank_a"].get<int>());
      const double da = a["log_det"].get<double>(), db = b["log_det"].get<double>();
      if (da < db) CHECK(a["rank_d"].get<int>() < b["rank_d"].get<int>());
    }
  // The best by D at an end of the 3-value grid is remarked, and only then.
  bool best_at_edge = false;
  for (const auto& c : json["candidates"])
    if (c["rank_d"] == 1) best_at_edge = c["overrides"]["drive.rpm"] != 250.0;
  const bool remarked = run.out.find("end of the grid of drive.rpm") != std::string::npos;
  CHECK(remarked == best_at_edge);
  CHECK(json["grids"][0]["key"] == "drive.rpm");
  const std::string csv = test::read_text(dir.path() / "out" / "design.csv");
  CHECK(csv.rfind("candidate,case,drive.rpm,se_hydro.fy_scale,se_bottom_reaction.nr_percent,log_det,trace,"
                  "trace_relative,rank_d,rank_a,greedy_step\n",
                  0) == 0);
  CHECK_THAT(test::read_text(dir.path() / "out" / "report.md"), Catch::Contains("## Ranking"));
  const test::Run again = test::run_ancfit(dir, arguments + " --no-plots");
  CHECK(again.status == 2);
  CHECK_THAT(again.err, Catch::Contains("design.json: exists"));
  // --force overwrites; the plot is drawn, or its failure is a warning and not an error.
  const test::Run forced = test::run_ancfit(dir, arguments + " --force");
  INFO(forced.err);
  CHECK(forced.status == 0);
  const auto plot = dir.path() / "out" / "plots" / "predicted_se.png";
  CHECK((std::filesystem::exists(plot) || forced.err.find("warning: plotting failed") != std::string::npos));
  // Plotting that fails after --force (here: a matplotlib that cannot be
  // imported) leaves no plot of the earlier results beside the new ones.
  if (std::filesystem::exists(plot)) {
    dir.write("broken/matplotlib/__init__.py", "raise ImportError('matplotlib broken for the test')\n");
    const char* before = std::getenv("PYTHONPATH");
    const std::string saved = before ? before : "";
    setenv("PYTHONPATH", (dir.path() / "broken").c_str(), 1);
    const test::Run broken = test::run_ancfit(dir, arguments + " --force");
    if (before)
      setenv("PYTHONPATH", saved.c_str(), 1);
    else
      unsetenv("PYTHONPATH");
    INFO(broken.err);
    CHECK(broken.status == 0);
    CHECK_THAT(broken.err,
               Catch::Contains("warning: plotting failed") && Catch::Contains("plots of an earlier run removed from"));
    CHECK_FALSE(std::filesystem::exists(plot));
    CHECK(std::filesystem::exists(dir.path() / "out" / "design.json"));
  }
}

TEST_CASE("design: a fit with a material test counts its rows in the current information", "[design][cli]") {
  // fits/demo_material.toml: the tank runs alone leave c10 and c01 apart
  // undetermined; with the uniaxial test the design's current standard
  // errors are the fit's own (they were +inf before: measured 1e-13 now).
  test::TempDir dir;
  const std::string out = (dir.path() / "out").string();
  const test::Run run =
      test::run_ancfit(dir, "design " + test::shell_quoted(kSource + "/fits/demo_material.toml") +
                                " --candidate rpm=300 --quiet --no-plots -o " + test::shell_quoted(out));
  INFO(run.err);
  REQUIRE(run.status == 0);
  const nlohmann::json json = nlohmann::json::parse(test::read_text(dir.path() / "out" / "design.json"));
  CHECK(json["current"]["determined"] == true);
  REQUIRE(json["parameters"].size() == 5);
  for (const auto& parameter : json["parameters"]) {
    INFO(parameter["name"]);
    const double fit_se = parameter["fit_std_error"].get<double>();
    CHECK(std::isfinite(fit_se));
    CHECK(parameter["current_std_error"].get<double>() == Approx(fit_se).epsilon(1e-9));
  }
}

TEST_CASE("design --posterior reads the chains ancfit posterior writes", "[design][posterior][cli][unsanitized]") {
  // The two commands end to end on the demo: a short chain (burn-in 10 of 20
  // iterations; chains.csv holds iterations 10..19 and posterior.json says
  // burn_in = 10), then the design over 4 of its samples.  The iteration
  // number was read as a count of iterations once, and this refused.
  test::TempDir dir;
  const std::string fit = test::shell_quoted(kSource + "/fits/demo.toml");
  const std::string chains = (dir.path() / "posterior").string();
  const test::Run posterior =
      test::run_ancfit(dir, "posterior " + fit + " --steps 20 --walkers 6 --burn-in 10 --quiet --no-plots -o " +
                                test::shell_quoted(chains));
  INFO(posterior.err);
  REQUIRE(posterior.status == 0);
  const test::Run design = test::run_ancfit(
      dir, "design " + fit + " --candidate rpm=300 --posterior " + test::shell_quoted(chains) +
               " --posterior-samples 4 --quiet --no-plots -o " + test::shell_quoted((dir.path() / "design").string()));
  INFO(design.err);
  REQUIRE(design.status == 0);
  const nlohmann::json json = nlohmann::json::parse(test::read_text(dir.path() / "design" / "design.json"));
  CHECK(json["method"] == "posterior");
  CHECK(json["current"]["determined"] == true);
  // The report counts the burn-in in the chain's 20 iterations, not in the 10 the file holds.
  const std::string report = test::read_text(dir.path() / "design" / "report.md");
  CHECK_THAT(report, Catch::Contains("(burn-in 10 of 20 iterations"));
  // A 20-step chain is not trusted by the sampler: the design says so, on the terminal and in the report.
  CHECK_THAT(design.out, Catch::Contains("WARNING: the chain of " + chains + " is too short to trust"));
  CHECK_THAT(report, Catch::Contains("WARNING: the chain of " + chains + " is too short to trust"));
  CHECK_THAT(design.out, !Catch::Contains("was sampled for"));
  // Chains of another fit file (same parameter names) are named as such.
  nlohmann::json record = nlohmann::json::parse(test::read_text(dir.path() / "posterior" / "posterior.json"));
  record["fit_file"] = "elsewhere/other.toml";
  dir.write("posterior/posterior.json", record.dump());
  const test::Run other =
      test::run_ancfit(dir, "design " + fit + " --candidate rpm=300 --posterior " + test::shell_quoted(chains) +
                                " --posterior-samples 4 --quiet --no-plots --force -o " +
                                test::shell_quoted((dir.path() / "design").string()));
  REQUIRE(other.status == 0);
  CHECK_THAT(other.out, Catch::Contains("was sampled for elsewhere/other.toml, not for"));
}

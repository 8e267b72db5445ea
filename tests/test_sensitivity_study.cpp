// Sensitivity studies of the tank case (`ancfit sensitivity`): local scaled
// sensitivities against central differences, reproducibility over thread
// counts, the physics of the sweeps, the misfit output and the CLI contract.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "fixtures.hpp"
#include "ancfit/case/case_io.hpp"
#include "ancfit/case/parameters.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/format.hpp"
#include "ancfit/problem/forward_model.hpp"
#include "ancfit/sensitivity/sensitivity_study.hpp"
#include "ancfit/problem/synthetic.hpp"
#include "ancfit/data/tank_data.hpp"
#include "ancfit/solvers/simulate.hpp"
#include "ancfit/solvers/summary.hpp"
#include "run_ancfit.hpp"
#include "support.hpp"
#include "temp_dir.hpp"

namespace {

using namespace ancfit;
using ancfit::test::bitwise_equal;
using ancfit::test::read_text;
using ancfit::test::shell_quoted;
using ancfit::test::TempDir;

using ancfit::test::kTankCase;

// The 250 rpm tank case on 8 elements (a solve takes a few hundredths of a second).
Case small_tank(std::vector<std::string> overrides = {}) {
  overrides.insert(overrides.begin(), "mesh.elements=8");
  return read_case(kTankCase, overrides);
}

// The dry weight rho A L g of a case's pipe (5.8139 N for the tank pipe).
double dry_weight(const Case& c) {
  return c.pipe.density * std::numbers::pi / 4.0 *
         (c.pipe.outer_diameter * c.pipe.outer_diameter - c.pipe.inner_diameter * c.pipe.inner_diameter) *
         c.pipe.length * c.environment.gravity;
}

StudyParameter named(const std::string& name) { return {name, 0.0, 0.0, false, false}; }
StudyParameter ranged(const std::string& name, double lower, double upper) { return {name, lower, upper, true, false}; }

StudyRunOptions quiet_study(int threads) {
  StudyRunOptions o;
  o.threads = threads;
  o.progress = false;
  return o;
}

// The status of `ancfit ARGS`, its stderr in *err.
int ancfit_status(const TempDir& dir, const std::string& arguments, std::string* err = nullptr) {
  const ancfit::test::Run run = ancfit::test::run_ancfit(dir, arguments);
  if (err) *err = run.err;
  return run.status;
}

}  // namespace

TEST_CASE("Study: --param and --sweep syntax", "[sensitivity]") {
  const StudyParameter p = parse_parameter_range("damping.ratio=0.01:0.08:log");
  CHECK(p.name == "damping.ratio");
  CHECK(p.lower == 0.01);
  CHECK(p.upper == 0.08);
  CHECK(p.log);
  CHECK_THROWS_AS(parse_parameter_range("hydro.fy_scale=2:1"), InputError);
  CHECK_THROWS_AS(parse_parameter_range("hydro.fy_scale=1"), InputError);
  CHECK_THROWS_AS(parse_parameter_range("damping.ratio=0:0.1:log"), InputError);

  const Sweep s = parse_sweep("hydro.fy_scale=1.0:2.0:0.25");
  CHECK(s.parameter == "hydro.fy_scale");
  REQUIRE(s.values.size() == 5);
  CHECK(s.values.front() == 1.0);
  CHECK(s.values[2] == 1.5);
  CHECK(s.values.back() == 2.0);
  // 0.1 steps do not add up exactly; the end lands on HI all the same.
  const Sweep xi = parse_sweep("damping.ratio=0.01:0.08:0.01");
  REQUIRE(xi.values.size() == 8);
  CHECK(xi.values.back() == 0.08);
  CHECK(parse_sweep("bottom_reaction.nr_percent=20,22.5,35").values == std::vector<double>{20, 22.5, 35});
  CHECK_THROWS_AS(parse_sweep("hydro.fy_scale=1:2:0"), InputError);
  CHECK_THROWS_AS(parse_sweep("hydro.fy_scale=1:2"), InputError);

  CHECK_THROWS_AS(SensitivityStudy(small_tank(), {named("hydro.no_such_key")}), InputError);
  CHECK_THROWS_AS(SensitivityStudy(small_tank(), {named("hydro.fy_scale"), named("hydro.fy_scale")}), InputError);
  const SensitivityStudy study(small_tank(), {named("hydro.fy_scale")});
  CHECK(study.output_names() == study_output_names());
  CHECK_THROWS_AS(study.sampling_ranges("morris"), InputError);  // no range given
}

TEST_CASE("Local scaled sensitivities equal central differences of the forward model", "[sensitivity]") {
  // NR = 20 % so that every parameter has a non-zero value (scale = |p|).
  const Case base = small_tank({"bottom_reaction.nr_percent=20"});
  const std::vector<std::string> names = {"hydro.fy_scale", "damping.ratio", "bottom_reaction.nr_percent",
                                          "material.shear_modulus"};
  std::vector<StudyParameter> parameters;
  for (const auto& n : names) parameters.push_back(named(n));
  const SensitivityStudy study(base, parameters);
  LocalOptions options;
  options.run = quiet_study(2);
  const LocalResult local = run_local(study, options);
  CHECK(local.failures.empty());
  CHECK(local.sigma_source.find("1 mm") != std::string::npos);
  CHECK_FALSE(local.markers_from_data);
  // Markers every 0.1 m below the waterline, down to the deformed bottom
  // (2.998 m: the bending shortens the pipe by more than its weight stretches it).
  const double bottom_z = summary_json(simulate(base))["bottom_z"].get<double>();
  const auto expected_markers = static_cast<std::size_t>(std::floor(bottom_z / 0.1 + 1e-9));
  REQUIRE(expected_markers >= 29);
  REQUIRE(local.marker_z.size() == expected_markers);
  CHECK(local.marker_z.front() == Approx(0.1));
  CHECK(local.marker_z.back() == Approx(0.1 * static_cast<double>(expected_markers)));

  std::vector<MarkerLocation> markers;
  for (double z : local.marker_z) markers.push_back({z, {}});
  const ForwardModel oracle(base, names, markers);
  const ForwardEvaluation central = oracle.evaluate(local.values, true, DerivativeMethod::Central);
  for (std::size_t j = 0; j < names.size(); ++j) {
    INFO(names[j]);
    const auto c = static_cast<Eigen::Index>(j);
    CHECK(local.scale[j] == Approx(std::abs(local.values[j])));
    const double factor = local.scale[j] / 1e-3;  // sigma = 1 mm
    const Eigen::VectorXd fx = factor * central.dx_dp.col(c), fy = factor * central.dy_dp.col(c);
    const double size = std::max(fx.cwiseAbs().maxCoeff(), fy.cwiseAbs().maxCoeff());
    REQUIRE(size > 0.1);  // the parameter moves the markers
    const double error =
        std::max((local.ss_x.col(c) - fx).cwiseAbs().maxCoeff(), (local.ss_y.col(c) - fy).cwiseAbs().maxCoeff());
    CHECK(error / size < 3e-8);  // measured 2.8e-9 (was 1e-5)
    // css: rms over the markers, x and y.
    const double css = std::sqrt((fx.squaredNorm() + fy.squaredNorm()) / static_cast<double>(2 * markers.size()));
    CHECK(local.css(c) == Approx(css).epsilon(3e-8));  // measured 2.6e-9 (was 1e-5)
  }
  // The lift is proportional to fy_scale and (at a 10 % rms shape change)
  // the top carries the same share of it: (p/|F_y|) dF_y/dp = 1.
  const auto o = static_cast<Eigen::Index>(6);  // top_force_y
  CHECK(local.scaled_sensitivity(o, 0) == Approx(1.0).margin(0.02));
  // The scalar outputs' central differences against the envelope theorem
  // (see below): d max|y| / dp = sign(y) dy/dp at the s of the maximum.
  const ForwardModel at_max(base, names, {MarkerLocation{0.0, local.output_values[3]}});
  const ForwardEvaluation exact = at_max.evaluate(local.values, true);
  for (std::size_t j = 0; j < names.size(); ++j) {
    INFO(names[j]);
    const double d = (exact.y(0) < 0.0 ? -1.0 : 1.0) * exact.dy_dp(0, static_cast<Eigen::Index>(j));
    // Measured 6.4e-7 both (was 1e-4): central differences of whole solves.
    CHECK(local.output_derivative(1, static_cast<Eigen::Index>(j)) == Approx(d).epsilon(5e-6));
    CHECK(local.scaled_sensitivity(1, static_cast<Eigen::Index>(j)) ==
          Approx(local.values[j] / local.output_values[1] * d).epsilon(5e-6));
  }
  // A stiffer pipe deflects less.
  CHECK(local.scaled_sensitivity(1, 3) < -0.3);  // max_abs_y vs shear modulus
}

TEST_CASE("Local: a parameter at 0 is scaled by its range, a failed side by a one-sided difference", "[sensitivity]") {
  // xi = 0 and NR = 0: scaled by the range widths.  xi = 0 - h is an
  // impossible case (a failed run), so d/dxi is the one-sided three-point
  // difference; NR = 0 - h is a valid case (a pulling bottom).
  const Case base = small_tank({"damping.ratio=0.0"});
  const SensitivityStudy study(base,
                               {ranged("damping.ratio", 0.0, 0.08), ranged("bottom_reaction.nr_percent", 0.0, 40.0)});
  LocalOptions options;
  options.run = quiet_study(1);
  const LocalResult local = run_local(study, options);
  CHECK(local.scale_basis == std::vector<std::string>{"range", "range"});
  CHECK(local.scale == std::vector<double>{0.08, 40.0});
  REQUIRE(local.failures.size() == 1);
  CHECK(local.failures[0].values[0] < 0.0);
  CHECK_THAT(local.failures[0].reason, Catch::Contains("damping.ratio"));
  CHECK(local.runs == 1 + 1 + 4 + 1);  // base, derivatives, +-h of two, +2h of xi

  // Oracle: the envelope theorem.  max |y| is |y| at the sample s* where it
  // is largest, so d max|y| / dp = sign(y) dy/dp at fixed s = s*, which the
  // forward model gives exactly.
  const double s_star = local.output_values[3];
  const ForwardModel at_max(base, study.parameter_names(), {MarkerLocation{0.0, s_star}});
  const ForwardEvaluation exact = at_max.evaluate(local.values, true);
  const double sign = exact.y(0) < 0.0 ? -1.0 : 1.0;
  CHECK(std::abs(exact.y(0)) == Approx(local.output_values[1]).epsilon(1e-12));
  for (int j = 0; j < 2; ++j) {
    INFO("parameter " << j);
    CHECK(local.output_derivative(1, j) ==
          Approx(sign * exact.dy_dp(0, j)).epsilon(5e-6));  // measured 7.1e-7 (was 1e-4)
  }
  // NR adds an upward bottom force of NR % of the dry weight: F_z at the top
  // changes by 1 % of the dry weight per % of NR (the pipe's dry weight is 5.81 N).
  // Measured 2.1e-4 (was 0.01): the hydrodynamic F_z follows the shape NR changes.
  CHECK(local.output_derivative(7, 1) == Approx(0.01 * dry_weight(base)).epsilon(1e-3));
}

TEST_CASE("Morris: the same seed gives identical results with 1 and 2 threads", "[sensitivity]") {
  const SensitivityStudy study(small_tank(),
                               {ranged("hydro.fy_scale", 1.0, 2.0), ranged("bottom_reaction.nr_percent", 20.0, 35.0)});
  MorrisOptions options;
  options.trajectories = 3;
  options.seed = 7;
  options.bootstrap = 100;
  const MorrisStudy one = run_morris(study, options, quiet_study(1));
  const MorrisStudy two = run_morris(study, options, quiet_study(2));
  CHECK(one.runs == 9);
  CHECK(one.failures.empty());
  CHECK(bitwise_equal(one.design, two.design));
  CHECK(one.outputs == two.outputs);
  CHECK(bitwise_equal(one.indices.mu, two.indices.mu));
  CHECK(bitwise_equal(one.indices.mu_star, two.indices.mu_star));
  CHECK(bitwise_equal(one.indices.sigma, two.indices.sigma));
  CHECK(bitwise_equal(one.indices.mu_star_conf, two.indices.mu_star_conf));
  // fy_scale drives max |y|, NR drives the top F_z, each far more than the other.
  CHECK(one.indices.mu_star(1, 0) > 5.0 * one.indices.mu_star(1, 1));
  CHECK(one.indices.mu_star(7, 1) > 100.0 * one.indices.mu_star(7, 0));
  // F_z is linear in NR: sigma = 0 to round-off, mu* = 15 % of 5.81 N.
  // Measured 2.8e-4 (was 0.01).
  CHECK(one.indices.mu_star(7, 1) == Approx(0.15 * dry_weight(small_tank())).epsilon(1.5e-3));
  const nlohmann::json j = study_json(study, one);
  CHECK(j["mu_star"]["max_abs_y"]["hydro.fy_scale"].get<double>() == one.indices.mu_star(1, 0));
  CHECK(j["seed"] == 7);
}

namespace {

// A Morris result made by hand (no model runs): 2 parameters, the 8 outputs.
MorrisStudy hand_made_morris() {
  MorrisStudy r;
  const Eigen::Index outputs = static_cast<Eigen::Index>(study_output_names().size());
  r.indices.mu = r.indices.mu_star = r.indices.sigma = r.indices.mu_star_conf = Eigen::MatrixXd::Zero(outputs, 2);
  r.indices.mu_star.row(1) << 0.0123456789, 0.00234567;  // max |y|
  r.indices.mu.row(1) << -0.0123456789, 0.0001;
  r.indices.sigma.row(1) << 0.00456789, 0.003;
  r.indices.mu_star_conf.row(1) << 0.000987654, NAN;
  r.indices.used = 5;
  r.options.levels = 4;
  r.runs = 15;
  r.wall_time_s = 1.5;
  r.threads = 2;
  r.seed = 11;
  return r;
}

}  // namespace

TEST_CASE("The study report is a view of the typed result", "[sensitivity]") {
  const SensitivityStudy study(small_tank(),
                               {ranged("hydro.fy_scale", 1.0, 2.0), ranged("bottom_reaction.nr_percent", 20.0, 35.0)});
  MorrisStudy morris = hand_made_morris();
  const auto& i = morris.indices;
  std::string md = study_report(study, morris);
  // The numbers are the struct's, "%.3g" for mu*, "%.2g" for its interval and sigma/mu*.
  CHECK_THAT(md, Catch::Contains("1. `hydro.fy_scale`: mu* = " + format_significant(i.mu_star(1, 0), 3) + " m ± " +
                                 format_significant(i.mu_star_conf(1, 0), 2) + "; lowers max |y|; sigma/mu* = " +
                                 format_significant(i.sigma(1, 0) / i.mu_star(1, 0), 2) + ": monotonic\n"));
  CHECK_THAT(md, Catch::Contains("2. `bottom_reaction.nr_percent`: mu* = " + format_significant(i.mu_star(1, 1), 3) +
                                 " m; raises max |y| (not always in the same direction)"));
  CHECK_THAT(md, Catch::Contains("5 trajectories, 4 levels"));
  CHECK_THAT(md, Catch::Contains("- 15 model runs, 0 failed, 1.5 s on 2 thread(s), seed 11\n"));
  CHECK_THAT(md,
             Catch::Contains("`hydro.fy_scale` (base " +
                             format_significant(get_parameter(study.base(), "hydro.fy_scale"), 6) + ", range 1 to 2)"));
  // Change the result and the report follows it: the ranking swaps.
  morris.indices.mu_star(1, 1) = 0.5;
  morris.failures.push_back({3, {1.0, 20.0}, "a reason"});
  morris.indices.excluded = 1;
  md = study_report(study, morris, "elsewhere.toml");
  CHECK_THAT(md, Catch::Contains("1. `bottom_reaction.nr_percent`: mu* = 0.5 m"));
  CHECK_THAT(md, Catch::Contains("2. `hydro.fy_scale`: mu* = " + format_significant(i.mu_star(1, 0), 3) + " m"));
  CHECK_THAT(md, Catch::Contains("(from `elsewhere.toml`)"));
  CHECK_THAT(md,
             Catch::Contains("**1 run(s) failed** and are left out (1 trajectories dropped, 5 used). First: a reason"));
}

TEST_CASE("The local report writes the css and scaled sensitivities of the result", "[sensitivity]") {
  const SensitivityStudy study(small_tank(), {named("hydro.fy_scale"), named("bottom_reaction.nr_percent")});
  const Eigen::Index outputs = static_cast<Eigen::Index>(study_output_names().size());
  LocalResult r;
  r.values = {1.75, 0.0};
  r.scale = {1.75, 1.0};
  r.scale_basis = {"|p|", "1"};
  r.css = Eigen::Vector2d(0.5, 123.456789);
  r.output_values = std::vector<double>(static_cast<std::size_t>(outputs), 0.25);
  r.output_values[2] = NAN;
  r.scaled_sensitivity = Eigen::MatrixXd::Constant(outputs, 2, 0.01);
  r.scaled_sensitivity(1, 0) = 0.876543;
  r.scaled_sensitivity(0, 1) = -0.0654321;
  r.sigma_source = "assumed 0.001 m";
  const std::string md = study_report(study, r);
  // Ranked by css, "%.6g" for the value and scale, "%.3g" for the css.
  CHECK_THAT(md, Catch::Contains("| 1 | `bottom_reaction.nr_percent` | 0 | 1 (1: the value is 0, no range) | " +
                                 format_significant(r.css(1), 3) +
                                 " |\n| 2 | `hydro.fy_scale` | 1.75 | 1.75 (the value) | 0.5 |\n"));
  CHECK_THAT(md, Catch::Contains("- A 1 % change of `hydro.fy_scale` moves the markers by 0.005 sigma (rms): "
                                 "**hard to estimate from these markers**.\n"));
  CHECK_THAT(md, Catch::Contains("sigma: assumed 0.001 m."));
  CHECK_THAT(md, Catch::Contains("| max_abs_y | 0.25 m | " + format_significant(r.scaled_sensitivity(1, 0), 3) +
                                 " | 0.01 |\n"));
  CHECK_THAT(md, Catch::Contains("| s_at_max_abs_x | n/a |"));
  CHECK_THAT(md, Catch::Contains("- A 1 % increase of `hydro.fy_scale` increases max |y| by " +
                                 format_significant(r.scaled_sensitivity(1, 0), 2) + " %.\n"));
  CHECK_THAT(md, Catch::Contains("- A 1 % increase of `bottom_reaction.nr_percent` decreases max |x| by 0.065 %.\n"));
}

TEST_CASE("Sweeps behave physically on the tank case", "[sensitivity]") {
  const SensitivityStudy study(small_tank(), {named("hydro.fy_scale"), named("bottom_reaction.nr_percent")});
  const OatResult r =
      run_oat(study, {parse_sweep("hydro.fy_scale=1.0:2.0:0.25"), parse_sweep("bottom_reaction.nr_percent=20,35")},
              quiet_study(2), 0.05);
  CHECK(r.runs == 7);
  CHECK(r.failures.empty());
  REQUIRE(r.sweeps.size() == 2);
  const auto& fy = r.sweeps[0].runs;
  REQUIRE(fy.size() == 5);
  for (std::size_t i = 1; i < fy.size(); ++i) {
    INFO("fy_scale " << fy[i].value);
    REQUIRE(fy[i].ok);
    CHECK(fy[i].outputs[1] > fy[i - 1].outputs[1] * 1.05);  // max |y| grows
  }
  // Roughly in proportion: doubling the lift nearly doubles max |y|.
  CHECK(fy.back().outputs[1] / fy.front().outputs[1] == Approx(2.0).margin(0.15));
  // The profile family: s from 0 to L every 0.05 m, the top held at the axis.
  CHECK(fy[0].profile.s.front() == 0.0);
  CHECK(fy[0].profile.s.back() == Approx(3.155));
  CHECK(fy[0].profile.z.front() == Approx(-0.145));

  const auto& nr = r.sweeps[1].runs;
  REQUIRE(nr.size() == 2);
  REQUIRE(nr[0].ok);
  REQUIRE(nr[1].ok);
  // More of the weight on the bottom: more compression, more deflection.
  CHECK(std::max(nr[1].outputs[0] - nr[0].outputs[0], nr[1].outputs[1] - nr[0].outputs[1]) > 1e-3);
  CHECK(nr[1].outputs[0] > nr[0].outputs[0]);
  const nlohmann::json j = study_json(study, r);
  CHECK(j["values"]["hydro.fy_scale"].size() == 5);
  CHECK(j["profiles"]["bottom_reaction.nr_percent"][1]["value"] == 35.0);
}

TEST_CASE("The misfit output is the fit objective against a tank run", "[sensitivity]") {
  const TempDir dir;
  const Case truth = small_tank({"hydro.fy_scale=1.5"});
  const auto run_file = dir.path() / "run.csv";
  write_tank_run(synthesize_run(truth, 0.0, 1), run_file);  // exact markers, no sigma
  const Case base = small_tank();
  const SensitivityStudy study(base, {ranged("hydro.fy_scale", 1.0, 2.0)}, load_study_data(run_file, base));
  REQUIRE(study.output_names().back() == "misfit");
  CHECK(study.outputs({1.5}).back() < 1e-20);  // m^2: the model reproduces its own markers
  const double off = study.outputs({1.0}).back();
  CHECK(off > 1e-4);
  // Unweighted sum of squares against the markers of a run synthesized at
  // fy = 1 on the same 0.1 m depth grid: sum (x1 - x)^2 + (y1 - y)^2 over
  // the data's markers (the pipe at fy = 1 bends less and reaches deeper).
  const TankRun data = read_tank_run(run_file);
  const TankRun at_one = synthesize_run(small_tank({"hydro.fy_scale=1.0"}), 0.0, 1);
  REQUIRE(at_one.markers.size() >= data.markers.size());
  double expected = 0.0;
  for (std::size_t i = 0; i < data.markers.size(); ++i) {
    REQUIRE(at_one.markers[i].z == Approx(data.markers[i].z).margin(1e-12));
    expected +=
        std::pow(at_one.markers[i].x - data.markers[i].x, 2) + std::pow(at_one.markers[i].y - data.markers[i].y, 2);
  }
  CHECK(off == Approx(expected).epsilon(1e-9));
  // Local with data: the data's markers, sigma assumed (the run gives none).
  LocalOptions options;
  options.run = quiet_study(1);
  const LocalResult local = run_local(study, options);
  CHECK(local.markers_from_data);
  CHECK(local.marker_z.size() == data.markers.size());
  CHECK(local.sigma_source.find("gives no sigma") != std::string::npos);
}

TEST_CASE("ancfit sensitivity --method morris writes sensitivity.json with the interface keys", "[sensitivity][cli]") {
  const TempDir dir;
  const auto out = dir.path() / "study";
  const std::string arguments = "sensitivity " + shell_quoted(kTankCase) + " --method morris -o " +
                                shell_quoted(out.string()) +
                                " --param hydro.fy_scale=1:2 --param damping.ratio=0.01:0.08:log"
                                " --trajectories 4 --seed 3 --set mesh.elements=8 --threads 2 --quiet";
  std::string err;
  const bool plots = std::filesystem::exists("/usr/bin/python3");
  const int status = ancfit_status(dir, arguments + (plots ? "" : " --no-plots"), &err);
  INFO(err);
  REQUIRE(status == 0);
  const auto j = nlohmann::json::parse(read_text(out / "sensitivity.json"));
  for (const char* key : {"method", "parameters", "outputs", "mu", "mu_star", "sigma", "mu_star_conf", "failed_runs",
                          "runs", "wall_time_s", "seed"}) {
    INFO(key);
    CHECK(j.contains(key));
  }
  CHECK(j["method"] == "morris");
  CHECK(j["parameters"] == nlohmann::json({"hydro.fy_scale", "damping.ratio"}));
  CHECK(j["outputs"] == nlohmann::json(study_output_names()));
  CHECK(j["runs"] == 12);  // 4 trajectories of 2 + 1 points
  CHECK(j["failed_runs"] == 0);
  CHECK(j["seed"] == 3);
  for (const auto& output : study_output_names())
    for (const char* p : {"hydro.fy_scale", "damping.ratio"}) {
      INFO(output << " " << p);
      CHECK(j["mu_star"][output][p].is_number());
      CHECK(j["mu_star"][output][p].get<double>() >= std::abs(j["mu"][output][p].get<double>()));
    }
  // log sampling: every damping ratio of the design inside [0.01, 0.08].
  const std::string samples = read_text(out / "samples.csv");
  CHECK(samples.rfind("row,hydro.fy_scale,damping.ratio,max_abs_x,", 0) == 0);
  CHECK(read_text(out / "morris.csv").rfind("output,parameter,mu,mu_star,sigma,mu_star_conf\n", 0) == 0);
  CHECK_THAT(read_text(out / "report.md"), Catch::Contains("Ranking by mu*") && Catch::Contains("max |y|"));
  if (plots) CHECK(std::filesystem::exists(out / "plots" / "morris.png"));

  // An existing result is not overwritten without --force.
  CHECK(ancfit_status(dir, arguments + " --no-plots", &err) == 2);
  CHECK_THAT(err, Catch::Contains("--force"));
  CHECK(ancfit_status(dir, arguments + " --no-plots --force") == 0);
  // Bad input: exit 2 naming the option.
  CHECK(ancfit_status(dir,
                      "sensitivity " + shell_quoted(kTankCase) + " --method sobol -o " +
                          shell_quoted((dir.path() / "x").string()) + " --param hydro.fy_scale=2:1",
                      &err) == 2);
  CHECK_THAT(err, Catch::Contains("--param hydro.fy_scale"));
  CHECK(ancfit_status(dir, "sensitivity " + shell_quoted(kTankCase) + " --method magic -o x", &err) == 2);
}

TEST_CASE("mpirun -np 2 ancfit sensitivity gives the serial results", "[sensitivity][cli][mpi]") {
  ancfit::test::require_mpi();
  const TempDir dir;
  const std::string study = "sensitivity " + shell_quoted(kTankCase) +
                            " --method sobol --samples 4 --bootstrap 50 --seed 5 --set mesh.elements=8"
                            " --param hydro.fy_scale=1:2 --param bottom_reaction.nr_percent=20:35"
                            " --threads 1 --quiet --no-plots -o ";
  const auto serial = dir.path() / "serial", spread = dir.path() / "spread";
  std::string err, log;
  REQUIRE(ancfit_status(dir, study + shell_quoted(serial.string()), &err) == 0);
  const int status = ancfit::test::run_ancfit_mpi(dir, study + shell_quoted(spread.string()), log);
  INFO(log);
  REQUIRE(status == 0);
  const auto a = nlohmann::json::parse(read_text(serial / "sensitivity.json"));
  const auto b = nlohmann::json::parse(read_text(spread / "sensitivity.json"));
  CHECK(a["ranks"] == 1);
  CHECK(b["ranks"] == 2);
  CHECK(b["runs"] == 16);  // N (k + 2) = 4 (2 + 2)
  for (const char* key : {"S1", "S1_conf", "ST", "ST_conf", "output_statistics", "failed_runs"}) {
    INFO(key);
    CHECK(a[key] == b[key]);  // every number the same to the last bit (JSON round-trips doubles)
  }
  CHECK(read_text(serial / "samples.csv") == read_text(spread / "samples.csv"));

  // Failed runs (a damping ratio below 0 is not a case) travel with their
  // rows and reasons: rank 1's failures reach rank 0 in row order.
  const std::string failing = "sensitivity " + shell_quoted(kTankCase) +
                              " --method sobol --samples 8 --bootstrap 50 --seed 5 --set mesh.elements=8"
                              " --param hydro.fy_scale=1:2 --param damping.ratio=-0.004:0.05"
                              " --threads 1 --quiet --no-plots -o ";
  const auto serial_failing = dir.path() / "serial-failing", spread_failing = dir.path() / "spread-failing";
  REQUIRE(ancfit_status(dir, failing + shell_quoted(serial_failing.string()), &err) == 0);
  REQUIRE(ancfit::test::run_ancfit_mpi(dir, failing + shell_quoted(spread_failing.string()), log) == 0);
  const auto c = nlohmann::json::parse(read_text(serial_failing / "sensitivity.json"));
  const auto d = nlohmann::json::parse(read_text(spread_failing / "sensitivity.json"));
  REQUIRE(c["failed_runs"] == 4);
  REQUIRE(d["failures"].size() == 4);
  std::set<int> failed_rows;
  for (const auto& f : d["failures"]) failed_rows.insert(f["row"].get<int>());
  CHECK(*failed_rows.begin() < 16);  // rank 0's half (rows 0-15 of 32) and rank 1's
  CHECK(*failed_rows.rbegin() >= 16);
  for (const char* key : {"S1", "ST", "failed_runs", "failures"}) {
    INFO(key);
    CHECK(c[key] == d[key]);
  }
}

// Calibration: exact Jacobians, twin experiments, identifiability, the two
// backends, export, robustness (calibration.md, issue 4).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "fixtures.hpp"
#include "ancfit/case/case_io.hpp"
#include "ancfit/data/force_table_reader.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/fit/fit.hpp"
#include "ancfit/fit/fit_report.hpp"
#include "ancfit/problem/fit_spec.hpp"
#include "ancfit/problem/forward_model.hpp"
#include "ancfit/case/parameters.hpp"
#include "ancfit/solvers/simulate.hpp"
#include "ancfit/problem/synthetic.hpp"
#include "temp_dir.hpp"
#include "twin_runs.hpp"

using namespace ancfit;

namespace {

using ancfit::test::kSource;

std::string tank_case(int rpm) { return kSource + "/experiments/osaka/table52_" + std::to_string(rpm) + "rpm.toml"; }

// The truth of the twin experiments and a small mesh to keep the suite fast.
const std::vector<std::string> kTruth = {"hydro.fy_scale=1.75", "damping.ratio=0.02", "bottom_reaction.nr_percent=22.5",
                                         "mesh.elements=10"};

// Synthetic runs at 200/250/300 rpm with 1.5 mm noise, in a temporary
// directory, synthesized on 8 times the truth's mesh (no inverse crime: the
// fits of kTruth run on 10 elements).
struct Twin {
  test::TempDir dir;
  std::vector<std::string> data;
  explicit Twin(unsigned seed, const std::vector<std::string>& truth = kTruth, double noise = 0.0015) {
    for (int rpm : {200, 250, 300}) {
      const TankRun run = test::synthesize_twin(read_case(tank_case(rpm), truth), noise, seed + rpm, truth);
      const auto path = dir.path() / ("run_" + std::to_string(rpm) + ".csv");
      write_tank_run(run, path);
      data.push_back(path.string());
    }
  }
};

// A fit file over the twin's runs; `parameters` is TOML for the [[parameter]] tables.
std::filesystem::path write_fit(const Twin& twin, const std::string& parameters, const std::string& solver = "",
                                const std::string& name = "fit.toml",
                                const std::vector<std::string>& case_set = kTruth) {
  std::ostringstream text;
  text << "name = \"twin\"\n";
  const int rpms[] = {200, 250, 300};
  for (int i = 0; i < 3; ++i) {
    // The cases carry the truth; the fit overwrites the values it fits.
    text << "[[case]]\nfile = \"" << tank_case(rpms[i]) << "\"\ndata = \"" << twin.data[i] << "\"\nset = [";
    for (const auto& assignment : case_set) text << "\"" << assignment << "\", ";
    text << "]\n";
  }
  text << parameters << "\n[solver]\n" << solver << "\n";
  return twin.dir.write(name, text.str());
}

const std::string kThreeParameters = R"(
[[parameter]]
name = "hydro.fy_scale"
initial = 1.0
lower = 0.5
upper = 3.0
[[parameter]]
name = "damping.ratio"
initial = 0.05
lower = 0.001
upper = 0.2
transform = "log"
[[parameter]]
name = "bottom_reaction.nr_percent"
initial = 10.0
lower = 0.0
upper = 60.0
)";

}  // namespace

TEST_CASE("exact Jacobian equals central differences for every parameter kind", "[fit][jacobian]") {
  const Case base = read_case(tank_case(250), kTruth);
  std::vector<MarkerLocation> markers;
  for (double z : {0.3, 1.0, 1.7, 2.4}) markers.push_back({z, {}});
  markers.push_back({0.0, 1.5});  // one matched by arc length
  const std::vector<std::vector<std::string>> groups = {
      {"hydro.fy_scale", "hydro.fx_scale", "damping.ratio", "bottom_reaction.nr_percent"},
      {"material.c10", "material.c01", "material.bulk_modulus"},
      {"material.shear_modulus", "material.c01_fraction", "pipe.density"},
      {"drive.rpm", "environment.current_speed", "environment.length_in_air", "pipe.outer_diameter"}};
  for (const auto& names : groups) {
    const ForwardModel model(base, names, markers);
    std::vector<double> values;
    for (const auto& n : names) values.push_back(get_parameter(base, n));
    const ForwardEvaluation exact = model.evaluate(values, true, DerivativeMethod::Exact);
    const ForwardEvaluation central = model.evaluate(values, true, DerivativeMethod::Central);
    // Dimensionless sensitivities p dy/dp; a parameter the profile hardly
    // sees (c01_fraction: 1e-6 of the others) is compared on the group's
    // scale, since whole-solve differences of it are round-off.
    std::vector<Eigen::VectorXd> exact_scaled, central_scaled;
    double group = 0.0;
    for (std::size_t j = 0; j < names.size(); ++j) {
      Eigen::VectorXd a(2 * markers.size()), b(2 * markers.size());
      a << exact.dx_dp.col(j), exact.dy_dp.col(j);
      b << central.dx_dp.col(j), central.dy_dp.col(j);
      exact_scaled.push_back(a * values[j]);
      central_scaled.push_back(b * values[j]);
      group = std::max(group, central_scaled.back().norm());
    }
    for (std::size_t j = 0; j < names.size(); ++j) {
      const double size = central_scaled[j].norm();
      const double difference = (exact_scaled[j] - central_scaled[j]).norm();
      const double error = size > 1e-3 * group ? difference / size : difference / group;
      INFO(names[j] << ": |p d profile/dp| = " << size << " m (group " << group << " m), relative difference "
                    << error);
      // Measured 5.8e-7 for material.bulk_modulus (4 % of the group; 7.1e-9
      // with the linear Newton update: the central differences of solves
      // that stop at the round-off floor); was 1e-5.
      CHECK(error < 2e-6);
      // Every parameter here moves the profile (added_mass_coefficient, once
      // in this list, is absent from the steady residual: 0 = 0 proved nothing).
      if (names[j] != "material.c01_fraction") CHECK(size > 1e-3 * group);
    }
  }
}

TEST_CASE("twin experiment without the inverse crime: truth on 240 elements and the fit on the default 30",
          "[fit][twin]") {
  // 0.3 mm marker noise; the fit's cases carry the truth except the mesh
  // (the case files' 30 elastic-line elements) and start from neutral values.
  const std::vector<std::string> fit_cases = {"hydro.fy_scale=1.75", "damping.ratio=0.02",
                                              "bottom_reaction.nr_percent=22.5"};
  const Twin twin(1, fit_cases, 0.0003);  // synthesized on 8 x 30 = 240 elements
  const double expected[] = {1.75, 0.02, 22.5};
  {
    const FitProblem problem(read_fit_spec(write_fit(twin, kThreeParameters, "", "fit.toml", fit_cases)));
    REQUIRE(problem.cases()[0].model->base().mesh.elements == 30);
    const FitResult result = run_fit(problem, test::quiet<FitOptions>());
    for (int j = 0; j < 3; ++j) {
      const double error = (result.best.values[j] - expected[j]) / result.uncertainty.std_error(j);
      INFO(problem.parameters()[j].name << " = " << result.best.values[j] << " +- " << result.uncertainty.std_error(j)
                                        << ", truth " << expected[j] << ", " << error << " standard errors");
      CHECK(result.best.converged);
      CHECK(std::abs(error) < 3.0);
    }
    // The estimated mesh error stays far below the warning level.
    for (const CaseMeshError& m : result.mesh_error) {
      INFO("mesh error " << m.max_sigma << " sigma (" << m.max_m << " m)");
      REQUIRE(m.estimated());
      CHECK(m.max_sigma < 0.1);
    }
  }
}

TEST_CASE("the thesis element on 20 elements is biased and the fit says so through its mesh error", "[fit][twin]") {
  // The same twin (truth on 240 elastic-line elements, 0.3 mm); the fit on
  // 20 continuum elements: the estimates are biased by more than 3 standard
  // errors, the estimated mesh error passes the warning level.
  const std::vector<std::string> fit_cases = {"hydro.fy_scale=1.75", "damping.ratio=0.02",
                                              "bottom_reaction.nr_percent=22.5"};
  const Twin twin(1, fit_cases, 0.0003);
  const double expected[] = {1.75, 0.02, 22.5};
  std::vector<std::string> coarse = fit_cases;
  coarse.push_back("mesh.element=continuum");
  coarse.push_back("mesh.elements=20");
  const FitProblem problem(read_fit_spec(write_fit(twin, kThreeParameters, "", "coarse.toml", coarse)));
  const FitResult result = run_fit(problem, test::quiet<FitOptions>());
  double worst = 0.0;
  for (int j = 0; j < 3; ++j)
    worst = std::max(worst, std::abs(result.best.values[j] - expected[j]) / result.uncertainty.std_error(j));
  INFO("continuum, 20 elements: largest bias " << worst << " standard errors");  // measured 8.1
  CHECK(worst > 3.0);
  for (const CaseMeshError& m : result.mesh_error) {
    INFO("mesh error " << m.max_sigma << " sigma");
    CHECK(m.max_sigma > kFitMeshWarning);
  }
  const auto lines = mesh_error_statements(problem, result);
  REQUIRE(lines.size() == 3);
  CHECK(lines[0].find("WARNING") != std::string::npos);
}

TEST_CASE("c10 and c01 are not separately identifiable but the shear modulus is", "[fit][identifiability]") {
  // On 20 elements: on 10 the element's stiffness error biases the fitted
  // shear modulus by -1.02 % (noise-free twin), 4.2 standard errors at 1.5 mm
  // noise; on 20 by -0.038 % (measured 2026-12-22).
  std::vector<std::string> truth = kTruth;
  truth.back() = "mesh.elements=20";
  const Twin twin(2, truth);
  const Case base = read_case(tank_case(250), truth);
  std::ostringstream both, shear;
  both << "[[parameter]]\nname = \"hydro.fy_scale\"\ninitial = 1.6\nlower = 0.5\nupper = 3.0\n"
       << "[[parameter]]\nname = \"material.c10\"\ninitial = " << 1.2 * base.material.c10
       << "\nlower = " << 0.2 * base.material.c10 << "\nupper = " << 5.0 * base.material.c10 << "\n"
       << "[[parameter]]\nname = \"material.c01\"\ninitial = " << 0.8 * base.material.c01
       << "\nlower = " << 0.1 * base.material.c01 << "\nupper = " << 10.0 * base.material.c01 << "\n";
  const FitProblem separate(read_fit_spec(write_fit(twin, both.str(), "", "both.toml", truth)));
  const FitResult r1 = run_fit(separate, test::quiet<FitOptions>());
  INFO("statements: " << [&] {
    std::string s;
    for (auto& x : r1.uncertainty.statements) s += x + " | ";
    return s;
  }());
  CHECK_FALSE(r1.uncertainty.identifiable[1]);
  CHECK_FALSE(r1.uncertainty.identifiable[2]);
  bool says_sum = false;
  for (const auto& s : r1.uncertainty.statements)
    says_sum |= s.find("material.c10 + material.c01") != std::string::npos && s.find("only") != std::string::npos;
  CHECK(says_sum);

  const double mu = get_parameter(base, "material.shear_modulus");
  shear << "[[parameter]]\nname = \"hydro.fy_scale\"\ninitial = 1.6\nlower = 0.5\nupper = 3.0\n"
        << "[[parameter]]\nname = \"material.shear_modulus\"\ninitial = " << 1.3 * mu << "\nlower = " << 0.3 * mu
        << "\nupper = " << 3.0 * mu << "\ntransform = \"log\"\n";
  const FitProblem combined(read_fit_spec(write_fit(twin, shear.str(), "", "shear.toml", truth)));
  const FitResult r2 = run_fit(combined, test::quiet<FitOptions>());
  INFO("shear modulus " << r2.best.values[1] << " +- " << r2.uncertainty.std_error(1) << ", truth " << mu);
  CHECK(r2.uncertainty.identifiable[1]);
  CHECK(std::abs(r2.best.values[1] - mu) < 3.0 * r2.uncertainty.std_error(1));
}

TEST_CASE("Ceres and NLopt BOBYQA reach the same optimum", "[fit][backends]") {
  const Twin twin(3);
  const std::string two = R"(
[[parameter]]
name = "hydro.fy_scale"
initial = 1.2
lower = 0.5
upper = 3.0
[[parameter]]
name = "bottom_reaction.nr_percent"
initial = 10.0
lower = 0.0
upper = 60.0
)";
  const FitProblem ceres(read_fit_spec(write_fit(twin, two, "backend = \"ceres\"", "ceres.toml")));
  const FitProblem bobyqa(read_fit_spec(
      write_fit(twin, two, "backend = \"nlopt\"\nalgorithm = \"LN_BOBYQA\"\nmax_iterations = 60", "nlopt.toml")));
  const FitResult a = run_fit(ceres, test::quiet<FitOptions>());
  const FitResult b = run_fit(bobyqa, test::quiet<FitOptions>());
  INFO("ceres " << a.best.objective << " at (" << a.best.values[0] << ", " << a.best.values[1] << "), bobyqa "
                << b.best.objective << " at (" << b.best.values[0] << ", " << b.best.values[1] << ") after "
                << b.best.iterations << " evaluations");
  // Measured 1.6e-15 (was 1e-6); 1e-11 leaves the derivative-free optimizer its own path.
  CHECK(std::abs(a.best.objective - b.best.objective) < 1e-11 * a.best.objective);
}

TEST_CASE("exported calibrated case reproduces the fitted profile", "[fit][export]") {
  const Twin twin(4);
  const FitProblem problem(read_fit_spec(write_fit(twin, kThreeParameters)));
  const FitResult result = run_fit(problem, test::quiet<FitOptions>());
  const auto out = twin.dir.path() / "result";
  write_fit_outputs(problem, result, out, false, false);
  CHECK_THROWS_AS(write_fit_outputs(problem, result, out, false, false), InputError);  // no --force
  for (int k = 0; k < 3; ++k) {
    const FitCase& fc = problem.cases()[k];
    const Case exported = read_case(out / "calibrated" / (fc.name + ".toml"));
    std::vector<MarkerLocation> markers;
    for (const auto& m : fc.run.markers) markers.push_back({m.z, {}});
    const ForwardModel fresh(exported, {}, markers);
    const ForwardEvaluation replay = fresh.evaluate({}, false);
    const ForwardEvaluation fitted = problem.case_model(k, result.best.values);
    const double difference =
        std::max((replay.x - fitted.x).lpNorm<Eigen::Infinity>(), (replay.y - fitted.y).lpNorm<Eigen::Infinity>());
    const double scale = std::max(fitted.x.lpNorm<Eigen::Infinity>(), fitted.y.lpNorm<Eigen::Infinity>());
    INFO(fc.name << ": largest difference " << difference << " m of " << scale << " m");
    // Measured 1.1e-11 (the interface promises 1e-9): the fresh Newton
    // solve's own convergence.
    CHECK(difference <= 1e-10 * scale);
  }
}

TEST_CASE("a fit whose forward solve fails at some trial points still finishes", "[fit][robust]") {
  // With more than 0.255 m in air the pipe's bottom rises above the deepest
  // marker: those trial points (here some of the multi-starts) are rejected,
  // not fatal.
  const Twin twin(5);
  const std::string parameters = R"(
[[parameter]]
name = "environment.length_in_air"
initial = 0.2
lower = 0.10
upper = 0.40
)";
  const FitProblem problem(read_fit_spec(write_fit(twin, parameters, "backend = \"ceres\"\nmultistart = 2")));
  FitResult result;
  REQUIRE_NOTHROW(result = run_fit(problem, test::quiet<FitOptions>()));
  INFO("length in air " << result.best.values[0] << " after " << result.failed_evaluations << " failed solves");
  CHECK(result.failed_evaluations > 0);
  CHECK(result.best.values[0] == Approx(0.145).margin(0.01));
  CHECK(result.starts.size() == 3);
}

TEST_CASE("bad fit files are clear errors naming the file and key", "[fit][errors]") {
  const Twin twin(6);
  auto message = [&](const std::string& parameters, const std::string& solver = "") {
    try {
      read_fit_spec(write_fit(twin, parameters, solver, "bad.toml"));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string ok = "[[parameter]]\nname = \"hydro.fy_scale\"\ninitial = 1.0\nlower = 0.5\nupper = 3.0\n";
  CHECK_THAT(message(ok + "colour = 3\n"), Catch::Contains("bad.toml") && Catch::Contains("parameter.0.colour"));
  CHECK_THAT(message("[[parameter]]\nname = \"hydro.fy_scale\"\ninitial = 9.0\nlower = 0.5\nupper = 3.0\n"),
             Catch::Contains("parameter.0.initial"));
  CHECK_THAT(message("[[parameter]]\nname = \"hydro.colour\"\ninitial = 1\nlower = 0\nupper = 2\n"),
             Catch::Contains("parameter.0.name") && Catch::Contains("not a numeric case key"));
  CHECK_THAT(
      message("[[parameter]]\nname = \"hydro.fy_scale\"\ninitial = 1\nlower = 0\nupper = 2\ntransform = \"log\"\n"),
      Catch::Contains("parameter.0.lower"));
  CHECK_THAT(message(ok, "backend = \"scipy\""), Catch::Contains("solver.backend"));
  CHECK_THAT(message(ok, "backend = \"nlopt\"\nalgorithm = \"LN_FOO\""), Catch::Contains("solver.algorithm"));
  const auto missing = twin.dir.write("missing.toml", "[[case]]\nfile = \"nope.toml\"\ndata = \"nope.csv\"\n" + ok);
  CHECK_THROWS_WITH(read_fit_spec(missing), Catch::Contains("case.0.file") && Catch::Contains("no such file"));
}

TEST_CASE("profile-likelihood intervals agree with the linearized ones for a near-linear parameter", "[fit][profile]") {
  const Twin twin(7);
  const std::string two = R"(
[[parameter]]
name = "hydro.fy_scale"
initial = 1.2
lower = 0.5
upper = 3.0
[[parameter]]
name = "bottom_reaction.nr_percent"
initial = 10.0
lower = 0.0
upper = 60.0
)";
  const FitProblem problem(read_fit_spec(write_fit(twin, two)));
  FitOptions options = test::quiet<FitOptions>();
  options.profile_likelihood = true;
  options.profile_points = 7;
  const FitResult result = run_fit(problem, options);
  REQUIRE(result.profiles.size() == 2);
  for (const auto& profile : result.profiles) {
    const int j = profile.parameter;
    const double wald = result.uncertainty.ci95[j][1] - result.uncertainty.ci95[j][0];
    const double width = profile.interval[1] - profile.interval[0];
    INFO(problem.parameters()[j].name << ": profile interval [" << profile.interval[0] << ", " << profile.interval[1]
                                      << "], linearized [" << result.uncertainty.ci95[j][0] << ", "
                                      << result.uncertainty.ci95[j][1] << "]");
    CHECK(profile.bounded_below);
    CHECK(profile.bounded_above);
    CHECK(profile.interval[0] < result.best.values[j]);
    CHECK(profile.interval[1] > result.best.values[j]);
    CHECK(width == Approx(wald).epsilon(0.15));
  }
}

namespace {

// A copy of the shipped force table that the test can spoil, and the 250 rpm
// tank case with the table model reading it, on a small mesh.
struct OwnTable {
  test::TempDir dir;
  std::filesystem::path file = dir.path() / "forces.csv";
  Case base;
  OwnTable() {
    std::filesystem::copy_file(kSource + "/experiments/tables/nominal_forces.csv", file);
    base = read_case(tank_case(250), settings());
  }
  std::vector<std::string> settings() const {
    return {"mesh.elements=10", "hydro.model=table", "hydro.table=" + file.string()};
  }
  // From here on any reading of the table fails.
  void spoil() const {
    dir.write("forces.csv", "not a force table\n");
    REQUIRE_THROWS_AS(read_force_table(file), InputError);
  }
};

}  // namespace

TEST_CASE("a forward model reads its force table once, when it is built", "[fit][table]") {
  const OwnTable own;
  REQUIRE(own.base.hydro.model == HydroModel::Table);
  const std::vector<MarkerLocation> markers = {{0.5, {}}, {1.5, {}}, {0.0, 2.4}};
  const std::vector<std::string> names = {"hydro.fy_scale", "damping.ratio", "drive.rpm"};
  const std::vector<double> values = {1.2, 0.03, 260.0};
  const ForwardModel reference(own.base, names, markers);
  const ForwardEvaluation expected = reference.evaluate(values, true);
  const ForwardModel model(own.base, names, markers);
  own.spoil();
  // One Model per solve and per dR/dp residual: all from the table read above.
  for (const DerivativeMethod method : {DerivativeMethod::Exact, DerivativeMethod::Central}) {
    const ForwardEvaluation again = model.evaluate(values, true, method);
    CHECK(again.x == expected.x);
    CHECK(again.y == expected.y);
    if (method == DerivativeMethod::Exact) CHECK(again.dy_dp == expected.dy_dp);
  }
  CHECK(ForwardModel(own.base, {}, markers, model.force_table()).evaluate({}, false).x.size() == 3);
  CHECK_THROWS_AS(ForwardModel(own.base, {}, markers), InputError);
}

TEST_CASE("a fit reads no file inside its loop", "[fit][table]") {
  const OwnTable own;
  std::vector<std::string> truth_settings = own.settings();
  truth_settings.push_back("hydro.fy_scale=1.5");
  const Case truth = read_case(tank_case(250), truth_settings);
  REQUIRE(truth.hydro.model == HydroModel::Table);
  // Not a twin: data from the fit's own mesh on purpose, so that recovering
  // 1.5 to round-off shows the fit solved the very model read before the spoil.
  write_tank_run(synthesize_run(truth, 0.0, 1), own.dir.path() / "run.csv");
  std::string set;
  for (const auto& assignment : own.settings()) set += "\"" + assignment + "\", ";
  const auto fit_file = own.dir.write("fit.toml", "name = \"own table\"\n[[case]]\nfile = \"" + tank_case(250) +
                                                      "\"\ndata = \"run.csv\"\nset = [" + set +
                                                      "]\n[[parameter]]\nname = \"hydro.fy_scale\"\ninitial = 1.0\n"
                                                      "lower = 0.5\nupper = 3.0\n");
  const FitProblem problem(read_fit_spec(fit_file));
  own.spoil();
  const FitResult result = run_fit(problem, test::quiet<FitOptions>());
  CHECK(result.failed_evaluations == 0);
  CHECK(result.best.converged);
  CHECK(result.best.values[0] == Approx(1.5).epsilon(1e-9));  // measured 6.8e-12 (was 1e-6)
  CHECK(result.mesh_error.at(0).elements == 10);
}

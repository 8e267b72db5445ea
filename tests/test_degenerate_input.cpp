// Degenerate input never reports success: magnitudes that double precision
// cannot resolve or that overflow are solver errors (exit 3) with a message,
// impossible values are input errors (exit 2) naming the key.  Each case here
// was reported "converged after 0 Newton iterations" with NaN forces before.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "fixtures.hpp"
#include "ancfit/case/case_io.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/model/model.hpp"
#include "ancfit/solvers/simulate.hpp"
#include "ancfit/solvers/steady_solver.hpp"
#include "ancfit/solvers/summary.hpp"
#include "run_ancfit.hpp"

namespace {

using ancfit::test::kTankCase;

ancfit::SteadySolution solve_with(const std::string& assignment) {
  const ancfit::Case c = ancfit::read_case(kTankCase, {assignment});
  const ancfit::Model model(c);
  return ancfit::solve_steady(model, ancfit::SteadyOptions::from_case(c));
}

}  // namespace

TEST_CASE("magnitudes double precision cannot carry are solver errors and not results", "[reliability]") {
  // The tank case itself solves (the control).
  CHECK(solve_with("drive.rpm=250").converged);
  using Catch::Matchers::Contains;
  CHECK_THROWS_WITH(solve_with("material.youngs_modulus=1e300"), Contains("not finite"));
  CHECK_THROWS_WITH(solve_with("material.youngs_modulus=1e22"), Contains("round-off floor"));
  CHECK_THROWS_AS(solve_with("material.youngs_modulus=1e-300"), ancfit::SolverError);
  CHECK_THROWS_AS(solve_with("pipe.length=1e300"), ancfit::SolverError);
  CHECK_THROWS_AS(solve_with("environment.current_speed=1e300"), ancfit::SolverError);
}

TEST_CASE("values no solve can use are input errors naming the key", "[reliability]") {
  const auto message = [](const std::string& assignment) {
    try {
      ancfit::read_case(kTankCase, {assignment});
    } catch (const ancfit::InputError& error) {
      return std::string(error.what());
    }
    return std::string("accepted");
  };
  using Catch::Matchers::EndsWith;
  CHECK_THAT(message("mesh.elements=1"), EndsWith("mesh.elements: expected an integer in [2, 10000], got 1"));
  CHECK_THAT(message("mesh.elements=100000"), EndsWith("expected an integer in [2, 10000], got 100000"));
  CHECK_THAT(message("solver.tolerance=1e300"),
             EndsWith("solver.tolerance: expected a number in (0, 0.001], got 1e+300"));
  CHECK_THAT(message("environment.gravity=-1"), EndsWith("environment.gravity: expected a number >= 0, got -1"));
  CHECK_THAT(message("environment.water_density=0"),
             EndsWith("expected a number > 0 with hydro.model = \"crossflow\" (0 is a beam in vacuum: "
                      "hydro.model = \"none\"), got 0"));
  // A beam in vacuum may have no water.
  CHECK_NOTHROW(ancfit::read_case(kTankCase, {"environment.water_density=0", "hydro.model=none"}));
}

TEST_CASE("a solver failure exits 3 with the solver's message and writes no output", "[reliability][cli]") {
  ancfit::test::TempDir dir;
  const auto profile = dir.path() / "p.csv";
  const auto run = ancfit::test::run_ancfit(dir, "simulate " + ancfit::test::shell_quoted(kTankCase) + " -o " +
                                                     ancfit::test::shell_quoted(profile.string()) +
                                                     " --set material.youngs_modulus=1e22 --quiet");
  CHECK(run.status == 3);
  CHECK(run.err.find("ancfit: steady solver: the loads") == 0);
  CHECK(run.err.find("round-off floor") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(profile));
}

TEST_CASE("a damping stage that cannot come in says so with omega gamma_b", "[reliability]") {
  // The 1423 m pipe at the clamped-clamped default reference: the damping
  // path turns back (docs/model-notes.md); the message names the stage and,
  // for the arclength path (stopped here after 30 points to stay fast), the
  // omega gamma_b it reached.
  using Catch::Matchers::Contains;
  const std::string file = std::string(ANCFIT_SOURCE_DIR) + "/experiments/fullscale/fullscale_1423m.toml";
  const ancfit::Case natural = ancfit::read_case(
      file, {"damping.reference_frequency=clamped-clamped", "mesh.elements=20", "solver.damping_path=natural"});
  const ancfit::Model natural_model(natural);
  CHECK_THROWS_WITH(ancfit::solve_steady(natural_model, ancfit::SteadyOptions::from_case(natural)),
                    Contains("current factor 1 and damping factor 0") &&
                        Contains("the internal damping did not come in: omega gamma_b = 615.6"));
  const ancfit::Case c = ancfit::read_case(
      file, {"damping.reference_frequency=clamped-clamped", "mesh.elements=20", "solver.max_path_points=30"});
  const ancfit::Model model(c);
  CHECK_THROWS_WITH(ancfit::solve_steady(model, ancfit::SteadyOptions::from_case(c)),
                    Contains("damping path (pseudo-arclength") && Contains("after 30 points") &&
                        Contains("solver.max_path_points = 30 reached") &&
                        Contains("the internal damping did not come in: omega gamma_b = 615.6"));
}

TEST_CASE("the stability check reaches its perturbed state on the 1423 m pipe",
          "[reliability][stability][unsanitized]") {
  // It stopped with "reached load factor 0" (a continuation from zero load
  // started at the loaded state); now one step from the steady state, the
  // kick quartered when that step fails.
  const ancfit::Case c =
      ancfit::read_case(std::string(ANCFIT_SOURCE_DIR) + "/experiments/fullscale/fullscale_1423m.toml");
  ancfit::SimulateOptions options;
  options.check_stability = true;
  const ancfit::SimulationResult r = ancfit::simulate(c, options);
  const ancfit::SimulationSummary s = ancfit::summarize(r);
  INFO("verdict " << r.stability.verdict << ", amplification " << r.stability.amplification << ", initial deviation "
                  << r.stability.initial_deviation << " m, max |x| " << s.max_abs_x);
  CHECK(r.stability.checked);
  // The kick's state: a deviation of a few percent of the deflection (measured 0.86 m of 31.7 m).
  CHECK(r.stability.initial_deviation > 1e-3 * s.max_abs_x);
  CHECK(r.stability.initial_deviation < 0.1 * s.max_abs_x);
  CHECK(std::isfinite(r.stability.amplification));
}

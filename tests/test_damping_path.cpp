// The steady solver's damping stage by pseudo-arclength (solver.damping_path,
// docs/model-notes.md "The damping path by pseudo-arclength"): the bordering
// derivative, agreement with the natural-parameter path where the path has no
// turning point, and a path through turning points that the natural steps
// cannot follow, against build/damping_path (a second implementation).
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "fixtures.hpp"
#include "ancfit/case/case_io.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/model/assembly.hpp"
#include "ancfit/model/model.hpp"
#include "ancfit/solvers/simulate.hpp"
#include "ancfit/solvers/steady_solver.hpp"
#include "ancfit/solvers/summary.hpp"

using namespace ancfit;

namespace {

using ancfit::test::kSource;

double max_centreline_difference(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double d = 0.0;
  for (Eigen::Index node = 0; node < a.size() / kCoordinatesPerNode; ++node)
    d = std::max(d, (a.segment<3>(kCoordinatesPerNode * node) - b.segment<3>(kCoordinatesPerNode * node))
                        .lpNorm<Eigen::Infinity>());
  return d;
}

}  // namespace

TEST_CASE("dR/d(damping factor) of the bordering agrees with central differences", "[damping_path]") {
  // The solver takes R_lambda as R(lambda + 1) - R(lambda) (R is affine in
  // the damping factor); central differences of the assembled residual are
  // an independent route.  At a bent, twisted state: the 142.3 m pipe's
  // relative equilibrium, at lambda = 0.3.
  const Case c = read_case(kSource + "/experiments/fullscale/tenth_142m.toml", {"mesh.elements=12"});
  const Model model(c);
  SteadySolver solver(model, SteadyOptions::from_case(c));
  const Eigen::VectorXd e = solver.solve().coordinates;
  const double lambda = 0.3, h = 1e-3;
  const Eigen::VectorXd r_lambda = solver.damping_derivative(e, lambda);
  Assembler assembler(model);
  Eigen::VectorXd plus, minus;
  assembler.steady(e, LoadLevel{1.0, 1.0, 1.0, lambda + h}, plus, nullptr);
  assembler.steady(e, LoadLevel{1.0, 1.0, 1.0, lambda - h}, minus, nullptr);
  const auto& free_to_full = model.constraints().free_to_full();
  double difference = 0.0, size = 0.0;
  for (std::size_t i = 0; i < free_to_full.size(); ++i) {
    const double central = (plus(free_to_full[i]) - minus(free_to_full[i])) / (2.0 * h);
    difference = std::max(difference, std::abs(central - r_lambda(static_cast<Eigen::Index>(i))));
    size = std::max(size, std::abs(central));
  }
  INFO("|R_lambda|_inf " << size << " N, difference " << difference << " N");
  CHECK(size > 1.0);                // the damping's force is there
  CHECK(difference < 2e-7 * size);  // measured 6.6e-8 (24 uN of 369 N)
}

TEST_CASE("without a turning point the arclength damping stage ends where the natural one does", "[damping_path]") {
  // The 142.3 m pipe (its whole path fails in one step, so the damping comes
  // in as a stage): no fold between no damping and xi = 0.08.
  const std::string file = kSource + "/experiments/fullscale/tenth_142m.toml";
  const Case natural_case = read_case(file, {"solver.damping_path=natural"});
  const Case arclength_case = read_case(file, {"solver.damping_path=arclength"});
  const SimulationResult natural = simulate(natural_case), arclength = simulate(arclength_case);
  const SimulationSummary s = summarize(arclength);
  CHECK(summarize(natural).path_points == 0);
  CHECK(s.path_points >= 2);  // measured 6
  CHECK(s.turning_points == 0);
  const double difference = max_centreline_difference(natural.coordinates, arclength.coordinates);
  INFO("centreline difference " << difference << " m of peak " << s.max_abs_y << " m");
  // Measured 7e-15 m; the solver's step criterion is 1e-10 L = 1.4e-8 m.
  CHECK(difference < 1e-10);
}

TEST_CASE("at 30 elements the solver's damping path ends where build/damping_path's does", "[damping_path]") {
  // The shipped 1423 m case (no fold): the second implementation's end point,
  // printed as the largest nodal |x|, |y| (2026-12-15): 31.6362 m, 66.4600 m.
  // The summary's max |x| = 31.6521 m is that of the profile between the
  // nodes, the same state: it once read as a different branch.
  const Case c = read_case(kSource + "/experiments/fullscale/fullscale_1423m.toml");
  const Model model(c);
  const SteadySolution solution = solve_steady(model, SteadyOptions::from_case(c));
  CHECK(solution.turning_points == 0);
  double max_x = 0.0, max_y = 0.0;
  for (int node = 0; node < model.mesh().num_nodes(); ++node) {
    max_x = std::max(max_x, std::abs(solution.coordinates(kCoordinatesPerNode * node)));
    max_y = std::max(max_y, std::abs(solution.coordinates(kCoordinatesPerNode * node + 1)));
  }
  INFO("nodal max |x| " << max_x << " m, max |y| " << max_y << " m");
  // Printed to 1e-4 m; measured 3.6e-5 m (31.636164).
  CHECK(std::abs(max_x - 31.6362) < 2e-4);
  CHECK(std::abs(max_y - 66.4600) < 2e-4);
}

TEST_CASE("the arclength damping stage passes the folds where the natural one stops", "[damping_path]") {
  // The 1423 m pipe at 60 elements (xi = 0.05, omega gamma_b = 0.1): the
  // natural steps stop at the first fold (damping factor 0.069); the path
  // reaches lambda = 1 after 10 folds.  The end point against
  // build/damping_path (its own predictor, step control and corrector,
  // 2026-12-15): max nodal |x| 31.7672 m, |y| 66.7951 m, 10 turning points.
  const std::string file = kSource + "/experiments/fullscale/fullscale_1423m.toml";
  const Case natural_case = read_case(file, {"mesh.elements=60", "solver.damping_path=natural"});
  const Model natural_model(natural_case);
  CHECK_THROWS_WITH(solve_steady(natural_model, SteadyOptions::from_case(natural_case)),
                    Catch::Matchers::Contains("damping factor 0.069"));
  const Case c = read_case(file, {"mesh.elements=60"});
  const Model model(c);
  SteadySolver solver(model, SteadyOptions::from_case(c));
  const SteadySolution solution = solver.solve();
  CHECK(solution.turning_points == 10);
  CHECK(solution.turning_points % 2 == 0);  // it ends at lambda = 1, forward
  double max_x = 0.0, max_y = 0.0;
  for (int node = 0; node < model.mesh().num_nodes(); ++node) {
    max_x = std::max(max_x, std::abs(solution.coordinates(kCoordinatesPerNode * node)));
    max_y = std::max(max_y, std::abs(solution.coordinates(kCoordinatesPerNode * node + 1)));
  }
  // The residual at damping factor 1, assembled afresh.
  Eigen::VectorXd residual;
  Assembler(model).steady(solution.coordinates, LoadLevel{}, residual, nullptr);
  double free_residual = 0.0;
  for (int f : model.constraints().free_to_full()) free_residual = std::max(free_residual, std::abs(residual(f)));
  INFO("max |x| " << max_x << " m, max |y| " << max_y << " m, |R| " << free_residual << " N, " << solution.path_points
                  << " points");
  // The round-off band of the Newton corrector, 1e4 eps E A = 2.3e-3 N; measured 1.1e-3 N.
  CHECK(free_residual < 2.5e-3);
  // The reference is printed to 1e-4 m; measured 4.9e-5 / 6.5e-6 m.
  CHECK(std::abs(max_x - 31.7672) < 2e-4);
  CHECK(std::abs(max_y - 66.7951) < 2e-4);
}

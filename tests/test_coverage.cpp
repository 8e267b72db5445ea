// The fit's 95 % intervals and covariance over noise replicates (issue 23,
// suite item 3): a twin whose truth is solved on 8 times the fit's mesh,
// 20 seeds, coverage per parameter and the joint Mahalanobis distance
// against chi-square, not one lucky draw.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "ancfit/case/case_io.hpp"
#include "ancfit/data/tank_data.hpp"
#include "ancfit/fit/fit_solve.hpp"
#include "ancfit/problem/fit_mesh_error.hpp"
#include "ancfit/problem/fit_problem.hpp"
#include "ancfit/problem/fit_spec.hpp"
#include "fixtures.hpp"
#include "twin_runs.hpp"

using namespace ancfit;

namespace {

struct Replicates {
  int covered[2] = {0, 0};                                       // of fy_scale, damping.ratio
  double mahalanobis_sum = 0.0;                                  // sum over replicates of e^T C^-1 e
  double largest_error = 0.0;                                    // in standard errors
  double smallest_mesh_error = 1e300, largest_mesh_error = 0.0;  // sigma, the fit's own estimate
};

// One case (250 rpm) fitted on `elements`, lift and damping free, the truth
// on 8 times as many; 20 noise replicates of 1.5 mm.
Replicates fit_replicates(int elements, int replicates) {
  const std::vector<std::string> truth = {"hydro.fy_scale=1.75", "damping.ratio=0.02",
                                          "bottom_reaction.nr_percent=22.5",
                                          "mesh.elements=" + std::to_string(elements)};
  const Case base = read_case(test::tank_case_file(250), truth);
  const TankRun exact = test::synthesize_twin(base, 0.0, 0, truth);
  const double true_values[] = {1.75, 0.02};
  constexpr double kNoise = 0.0015;
  const test::TempDir dir;
  Replicates r;
  for (int seed = 1; seed <= replicates; ++seed) {
    TankRun run = exact;
    SplitMix64 draws(1000 + seed);
    for (TankMarker& m : run.markers) {
      m.x += kNoise * draws.standard_normal();
      m.y += kNoise * draws.standard_normal();
      m.sigma_x = m.sigma_y = kNoise;
    }
    const auto data = dir.path() / ("run_" + std::to_string(seed) + ".csv");
    write_tank_run(run, data);
    std::ostringstream fit;
    fit << "name = \"coverage\"\n[[case]]\nfile = \"" << test::tank_case_file(250) << "\"\ndata = \"" << data.string()
        << "\"\nset = [";
    for (const std::string& t : truth) fit << "\"" << t << "\", ";
    fit << "]\n[[parameter]]\nname = \"hydro.fy_scale\"\ninitial = 1.5\nlower = 0.5\nupper = 3.0\n"
        << "[[parameter]]\nname = \"damping.ratio\"\ninitial = 0.03\nlower = 0.001\nupper = 0.2\n";
    const FitProblem problem(read_fit_spec(dir.write("fit_" + std::to_string(seed) + ".toml", fit.str())));
    const FitResult result = run_fit(problem, test::quiet<FitOptions>());
    REQUIRE(result.best.converged);
    Eigen::Vector2d error;
    for (int j = 0; j < 2; ++j) {
      error(j) = result.best.values[j] - true_values[j];
      const auto& ci = result.uncertainty.ci95[j];
      r.covered[j] += ci[0] <= true_values[j] && true_values[j] <= ci[1];
      r.largest_error = std::max(r.largest_error, std::abs(error(j)) / result.uncertainty.std_error(j));
    }
    const Eigen::Matrix2d covariance = result.uncertainty.covariance.topLeftCorner<2, 2>();
    r.mahalanobis_sum += error.dot(covariance.ldlt().solve(error));
    REQUIRE(result.mesh_error.at(0).estimated());
    r.smallest_mesh_error = std::min(r.smallest_mesh_error, result.mesh_error[0].max_sigma);
    r.largest_mesh_error = std::max(r.largest_mesh_error, result.mesh_error[0].max_sigma);
  }
  return r;
}

std::string describe(const Replicates& r) {
  std::ostringstream o;
  o << "covered fy " << r.covered[0] << ", xi " << r.covered[1] << " of 20; Mahalanobis sum " << r.mahalanobis_sum
    << "; largest |error| " << r.largest_error << " SE; the fit's mesh error " << r.smallest_mesh_error << "-"
    << r.largest_mesh_error << " sigma";
  return o.str();
}

}  // namespace

TEST_CASE("the fit's intervals cover the truth at their level over 20 noise replicates", "[fit][coverage]") {
  const Replicates r = fit_replicates(16, 20);
  // The sum of 20 chi-square(2) draws is chi-square(40) when the covariance is right.
  const boost::math::chi_squared chi2(40.0);
  const double low = boost::math::quantile(chi2, 0.001), high = boost::math::quantile(chi2, 0.999);
  INFO(describe(r) << " (chi-square(40) 0.1-99.9 %: " << low << "-" << high << ")");
  // Measured (2026-12-22): fy 20, xi 19 of 20, sum 37.9.  P(at most 15 of 20
  // at 95 %) = 0.016: 16 is the bound.
  CHECK(r.covered[0] >= 16);
  CHECK(r.covered[1] >= 16);
  CHECK(r.mahalanobis_sum > low);
  CHECK(r.mahalanobis_sum < high);
  // Below the warning (measured 0.100-0.103 sigma): the fit does not cry wolf.
  CHECK(r.largest_mesh_error < kFitMeshWarning);
}

TEST_CASE("when coverage collapses on a too-coarse mesh the fit's mesh-error warning fires in every replicate",
          "[fit][coverage][mesh]") {
  // The same twin fitted on 8 elements: the element's error biases the
  // estimates by several standard errors (measured: no interval of 20
  // covers, Mahalanobis sum 1290), and the fit must say so each time.
  const Replicates r = fit_replicates(8, 20);
  INFO(describe(r));
  CHECK(r.covered[0] + r.covered[1] <= 10);
  CHECK(r.mahalanobis_sum > boost::math::quantile(boost::math::chi_squared(40.0), 0.999));
  CHECK(r.smallest_mesh_error > kFitMeshWarning);
}

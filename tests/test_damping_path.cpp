// The steady solver's damping stage by pseudo-arclength (solver.damping_path,
// docs/model-notes.md "The damping path by pseudo-arclength"): the bordering
// derivative, agreement with the natural-parameter path where the path has no
// turning point, and a path through turning points that the natural steps
// cannot follow, against build/damping_path (a second implementation).
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "ancfit/case/case_io.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/model/assembly.hpp"
#include "ancfit/model/model.hpp"
#include "ancfit/solvers/simulate.hpp"
#include "ancfit/solvers/steady_solver.hpp"
#include "ancfit/solvers/summary.hpp"

using namespace ancfit;

namespace {

const std::string kSource = ANCFIT_SOURCE_DIR;

double max_centreline_difference(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double d = 0.0;
  for (Eigen::Index node = 0; node < a.size() / kCoordinatesPerNode; ++node)
    d = std::max(d, (a.segment<3>(kCoordinatesPerNode * node) -
                     b.segment<3>(kCoordinatesPerNode * node)).lpNorm<Eigen::Infinity>());
  return d;
}

}  // namespace

TEST_CASE("dR/d(damping factor) of the bordering agrees with central differences",
          "[damping_path]") {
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
  CHECK(size > 1.0);  // the damping's force is there
  CHECK(difference < 1e-6 * size);
}

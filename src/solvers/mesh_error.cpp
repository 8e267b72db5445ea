#include "ancfit/solvers/mesh_error.hpp"

#include <algorithm>
#include <cmath>

#include "ancfit/model/model.hpp"
#include "ancfit/solvers/simulate.hpp"

namespace ancfit {

double element_order(ElementFormulation element) { return element == ElementFormulation::ElasticLine ? 4.0 : 2.0; }

int next_auto_mesh(int elements) {
  // 6, 8, 12, 16, 24, 32, ...: powers of two and 1.5 times them.
  int power = 4;
  while (power * 2 <= elements) power *= 2;
  const int half_step = power + power / 2;
  return elements < half_step ? half_step : 2 * power;
}

int coarser_mesh(int elements) {
  // The ladder 2, 3, 4, then the auto meshes 6, 8, 12, ...: its finest at
  // most 3/4 of `elements`.  3 and 4 keep a small mesh from being compared
  // with 2 elements (6 against 2 understated its error: far from the
  // asymptotic range, the ratio 3^4 makes the difference look small).
  int coarse = 2;
  for (int candidate : {3, 4})
    if (candidate <= elements * 3 / 4) coarse = candidate;
  for (int candidate = 4; (candidate = next_auto_mesh(candidate)) <= elements * 3 / 4;) coarse = candidate;
  return coarse;
}

double richardson_factor(int elements, int coarse_elements, double order) {
  const double extrapolated = 1.0 / (std::pow(static_cast<double>(elements) / coarse_elements, order) - 1.0);
  if (coarse_elements < kAsymptoticElements) return std::max(1.0, extrapolated);
  return 1.0 / (std::pow(static_cast<double>(elements) / coarse_elements, order) - 1.0);
}

std::string MeshErrorEstimate::branch_note() const {
  if (same_branch()) return {};
  return "the damping paths on " + std::to_string(elements) + " and " + std::to_string(coarse_elements) +
         " elements passed " + std::to_string(turning_points) + " and " + std::to_string(coarse_turning_points) +
         " turning points: the two solutions may lie on different branches of the steady states, so their "
         "difference is not the discretization error";
}

MeshErrorEstimate compare_meshes(const SimulationResult& fine, const SimulationResult& coarse) {
  MeshErrorEstimate estimate;
  estimate.elements = fine.model->mesh().num_elements();
  estimate.coarse_elements = coarse.model->mesh().num_elements();
  estimate.order = element_order(fine.model->spec().mesh.element);
  const double factor = richardson_factor(estimate.elements, estimate.coarse_elements, estimate.order);
  // Equal arc lengths on both meshes: 20 points per shortest element of the finer.
  const double ds = fine.model->mesh().shortest_element() / 20.0;
  const Profile a = result_profile(fine, ds), b = result_profile(coarse, ds);
  const std::size_t n = std::min(a.size(), b.size());
  double peak_x_a = 0.0, peak_y_a = 0.0, peak_x_b = 0.0, peak_y_b = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    estimate.profile = std::max(estimate.profile, std::hypot(a.x[i] - b.x[i], a.y[i] - b.y[i]));
    estimate.peak = std::max(estimate.peak, std::hypot(a.x[i], a.y[i]));
    peak_x_a = std::max(peak_x_a, std::abs(a.x[i]));
    peak_y_a = std::max(peak_y_a, std::abs(a.y[i]));
    peak_x_b = std::max(peak_x_b, std::abs(b.x[i]));
    peak_y_b = std::max(peak_y_b, std::abs(b.y[i]));
  }
  estimate.turning_points = fine.turning_points;
  estimate.coarse_turning_points = coarse.turning_points;
  estimate.profile *= factor;
  estimate.max_abs_x = std::abs(peak_x_a - peak_x_b) * factor;
  estimate.max_abs_y = std::abs(peak_y_a - peak_y_b) * factor;
  return estimate;
}

}  // namespace ancfit

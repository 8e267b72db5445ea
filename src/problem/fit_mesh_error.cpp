#include "ancfit/problem/fit_mesh_error.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "ancfit/general/errors.hpp"
#include "ancfit/solvers/mesh_error.hpp"

namespace ancfit {
namespace {

ForwardEvaluation markers_on(const Case& c, const std::shared_ptr<const ForceTable>& table, int elements,
                             const std::vector<MarkerLocation>& markers) {
  Case on = c;
  on.mesh.elements = elements;
  on.mesh.auto_elements = false;
  const ForwardModel model(on, {}, markers, table);
  return model.evaluate({}, false);
}

// Largest Richardson-scaled difference at the markers, in sigma and in m.
void scaled_difference(const ForwardEvaluation& fine, const ForwardEvaluation& coarse, double factor,
                       const Eigen::VectorXd& sigma_x, const Eigen::VectorXd& sigma_y, CaseMeshError& out) {
  for (Eigen::Index i = 0; i < fine.x.size(); ++i) {
    const double dx = factor * std::abs(fine.x(i) - coarse.x(i));
    const double dy = factor * std::abs(fine.y(i) - coarse.y(i));
    out.max_m = std::max({out.max_m, dx, dy});
    out.max_sigma = std::max({out.max_sigma, dx / sigma_x(i), dy / sigma_y(i)});
  }
}

}  // namespace

CaseMeshError case_mesh_error(const Case& c, const std::shared_ptr<const ForceTable>& table,
                              const std::vector<MarkerLocation>& markers, const Eigen::VectorXd& sigma_x,
                              const Eigen::VectorXd& sigma_y) {
  CaseMeshError out;
  out.elements = c.mesh.elements;
  out.coarse_elements = coarser_mesh(c.mesh.elements);
  if (out.coarse_elements >= out.elements) {
    out.note = "not estimated: " + std::to_string(out.elements) + " element(s) leave no coarser mesh to compare with";
    return out;
  }
  try {
    const ForwardEvaluation fine = markers_on(c, table, out.elements, markers);
    const ForwardEvaluation coarse = markers_on(c, table, out.coarse_elements, markers);
    scaled_difference(fine, coarse, richardson_factor(out.elements, out.coarse_elements, element_order(c.mesh.element)),
                      sigma_x, sigma_y, out);
  } catch (const SolverError& error) {
    out.note = "not estimated: a solve on " + std::to_string(out.elements) + " or " +
               std::to_string(out.coarse_elements) + " elements failed (" + error.what() + ")";
  }
  return out;
}

int choose_fit_mesh(const Case& c, const std::shared_ptr<const ForceTable>& table,
                    const std::vector<MarkerLocation>& markers, const Eigen::VectorXd& sigma_x,
                    const Eigen::VectorXd& sigma_y, double tolerance) {
  constexpr int kLargestAutoMesh = 4096;
  const double order = element_order(c.mesh.element);
  std::optional<ForwardEvaluation> previous;
  int previous_elements = 0;
  std::string last_failure;
  for (int elements = 6; elements <= kLargestAutoMesh; elements = next_auto_mesh(elements)) {
    std::optional<ForwardEvaluation> current;
    try {
      current = markers_on(c, table, elements, markers);
    } catch (const SolverError& error) {  // passed over: compare two converged meshes
      last_failure = error.what();
      previous.reset();
      continue;
    }
    if (previous) {
      CaseMeshError estimate;
      scaled_difference(*current, *previous, richardson_factor(elements, previous_elements, order), sigma_x, sigma_y,
                        estimate);
      if (estimate.max_sigma <= tolerance) return elements;
    }
    previous = std::move(current);
    previous_elements = elements;
  }
  throw SolverError(c.name + ": mesh.elements = \"auto\": no mesh up to " + std::to_string(kLargestAutoMesh) +
                    " elements reaches mesh.tolerance " + std::to_string(tolerance) + " sigma at the markers" +
                    (last_failure.empty() ? std::string() : " (last failed solve: " + last_failure + ")"));
}

}  // namespace ancfit

#include "solvers/residual_scale.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ancfit/general/errors.hpp"
#include "ancfit/general/format.hpp"

namespace ancfit {

double free_max_norm(const Eigen::VectorXd& residual, const std::vector<int>& free_to_full) {
  double norm = 0.0;
  for (int full : free_to_full) {
    const double entry = std::abs(residual(full));
    if (!std::isfinite(entry)) return std::numeric_limits<double>::infinity();
    norm = std::max(norm, entry);
  }
  return norm;
}

ResidualScale residual_scale(double tolerance, double loads, double axial_stiffness, const std::string& solver) {
  constexpr double kMaxFloorPerLoad = 1e-3;
  ResidualScale scale;
  scale.round_off = 100.0 * std::numeric_limits<double>::epsilon() * axial_stiffness;
  if (!std::isfinite(loads) || !std::isfinite(scale.round_off))
    throw SolverError(solver + ": the loads (|f| = " + format_number(loads) + " N) or the axial stiffness (E A = " +
                      format_number(axial_stiffness) + " N) are not finite: check the case's magnitudes and units");
  if (loads > 0.0 && scale.round_off > kMaxFloorPerLoad * loads)
    throw SolverError(solver + ": the loads (|f| = " + format_number(loads) +
                      " N at a node) are below the round-off floor of the internal forces "
                      "(100 eps E A = " +
                      format_number(scale.round_off) + " N, E A = " + format_number(axial_stiffness) +
                      " N): the pipe is too stiff for its loads in double precision; check "
                      "the material's units and the pipe's section");
  scale.target = std::max(tolerance * loads, scale.round_off);
  return scale;
}

}  // namespace ancfit

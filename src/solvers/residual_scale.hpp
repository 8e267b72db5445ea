// Private to src/solvers/: the residual norm and the convergence target that
// the steady and the transient Newton iterations share.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace ancfit {

// Max norm of the residual over the free coordinates; infinite when any
// entry is not finite (std::max would drop a NaN and call it converged).
double free_max_norm(const Eigen::VectorXd& residual, const std::vector<int>& free_to_full);

struct ResidualScale {
  double round_off = 0.0;  // 100 eps E A: the floor of the internal forces
  double target = 0.0;     // max(tolerance |f|, round_off)
};

// Throws SolverError naming `solver` when the loads or the stiffness are not
// finite, or when the round-off floor is above 1e-3 of the loads (double
// precision cannot resolve them: E = 1e300 would "converge" unmoved).
ResidualScale residual_scale(double tolerance, double loads, double axial_stiffness, const std::string& solver);

}  // namespace ancfit

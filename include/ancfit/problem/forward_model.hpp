// The forward model as a function of named parameters: model x, y at the
// markers of a tank run, and their exact derivatives.
//
// Derivatives by implicit differentiation of the steady solve: with
// R(e*(p), p) = 0, J de/dp = -dR/dp, one back-substitution per parameter with
// the LU of the last Newton Jacobian.  dR/dp is taken at the fixed solution
// by a central difference of the residual alone (no solve): exact to round-off
// for the parameters that enter R linearly (load scales, NR, xi, gravity,
// densities) and O(h^2) ~ 1e-10 relative for the others.  At a marker's
// measured depth z the model's s moves with p: dx/dp|_z = dx/dp|_s -
// (x_s / z_s) dz/dp|_s.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "ancfit/case/case.hpp"
#include "ancfit/problem/derivative_method.hpp"
#include "ancfit/model/centreline.hpp"
#include "ancfit/model/mesh.hpp"

namespace ancfit {

struct MarkerLocation {
  double z = 0.0;           // measured depth (m)
  std::optional<double> s;  // arc length, when matching by s
};

struct ForwardEvaluation {
  Eigen::VectorXd x, y;          // at the markers
  Eigen::MatrixXd dx_dp, dy_dp;  // markers x parameters (when requested)
  Eigen::VectorXd coordinates;   // the solution
  int newton_iterations = 0;
};

struct ForceTable;
class Model;
class SteadySolver;
struct SteadySolution;

// The case's input files are read once, by the constructor: evaluate() reads
// none (a fit calls it inside its loop, and builds a Model per derivative).
class ForwardModel {
 public:
  // Reads the base case's force table (hydro.model = "table").
  ForwardModel(Case base, std::vector<std::string> parameters, std::vector<MarkerLocation> markers);
  // With the table already read (another ForwardModel's force_table()).
  ForwardModel(Case base, std::vector<std::string> parameters, std::vector<MarkerLocation> markers,
               std::shared_ptr<const ForceTable> table);

  // The case with the parameter values written in.
  Case case_at(const std::vector<double>& values) const;

  // Solves at `values`; throws SolverError (or InputError for impossible
  // values) on failure.  Warm-starts from the previous solution.
  ForwardEvaluation evaluate(const std::vector<double>& values, bool derivatives,
                             DerivativeMethod method = DerivativeMethod::Exact) const;
  // Forgets the previous solution: the next solve starts cold.  A fit calls
  // it before each start, so that a start's result depends on its inputs
  // alone and not on the start before it (a resumed multistart is then
  // bitwise the uninterrupted one).
  void reset_warm_start() const;
  // The next solve starts from `coordinates` (a solution of this model,
  // e.g. at the optimum): `ancfit posterior` warm-starts every evaluation
  // from the same point, so a value does not depend on the one before it.
  void set_warm_start(const Eigen::VectorXd& coordinates) const;

  const std::vector<std::string>& parameters() const { return parameters_; }
  const std::vector<MarkerLocation>& markers() const { return markers_; }
  const Case& base() const { return base_; }
  // Null unless hydro.model = "table".
  const std::shared_ptr<const ForceTable>& force_table() const { return force_table_; }

 private:
  ForwardEvaluation solve(const Case& c, bool derivatives, const std::vector<double>& values) const;
  // The steady solution, warm-started from the previous one when it fits.
  SteadySolution solve_warm(SteadySolver& solver, Eigen::Index coordinates) const;
  // dx/dp, dy/dp at the markers' points of the solution e of `model`.
  void marker_derivatives(const Model& model, SteadySolver& solver, const Eigen::VectorXd& e,
                          const std::vector<DepthPoint>& points, const std::vector<double>& values,
                          ForwardEvaluation& out) const;

  Case base_;
  std::vector<std::string> parameters_;
  std::vector<MarkerLocation> markers_;
  std::shared_ptr<const ForceTable> force_table_;
  mutable std::mutex warm_start_mutex_;
  mutable Eigen::VectorXd warm_start_;
};

}  // namespace ancfit

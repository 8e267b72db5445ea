// Newton solver for the steady problem R(e) = 0 (assembly.hpp): the static
// equilibrium at rpm = 0 and the relative equilibrium of the spinning pipe.
//
// Newton with the exact Jacobian and a banded LU (LAPACK; the pattern is
// fixed); each step applied with the nodal frames and element chords turned
// exactly and shortened to 0.5 rad of turn (solver.newton_update, docs/
// model-notes.md), or linearly; and, when the whole path does not converge
// in one step, continuation along loads -> spin -> current -> internal
// damping with a secant predictor that turns the nodal gradient frames; the
// damping stage by pseudo-arclength through its turning points
// (solver.damping_path).  A failure throws SolverError saying why.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <string>
#include <vector>

#include "ancfit/model/assembly.hpp"
#include "ancfit/solvers/banded_lu.hpp"
#include "ancfit/model/model.hpp"

namespace ancfit {

struct SteadyOptions {
  int max_iterations = 30;   // per load step
  double tolerance = 1e-10;  // |R|_inf <= tolerance * |loads|_inf (or round-off)
  int max_load_steps = 64;
  NewtonUpdate newton_update = NewtonUpdate::Turning;
  DampingPath damping_path = DampingPath::Arclength;
  int max_path_points = 1000;  // of the arclength damping stage
  // Converged also when a full Newton step is below this (positions / L,
  // gradients as they are): the previous iterate was exact to round-off.
  double step_tolerance = 1e-10;
  bool verbose = false;  // one line per iteration on stderr
  // Material phase of the relative equilibrium, rad: the driven top's
  // gradients (and the default start) turned about +z by it.  The centreline
  // of the solution does not depend on it.
  double phase = 0.0;

  // The case's [solver] table (iterations, tolerance, load steps); the rest
  // at the defaults above.  The one place that maps a Case to these options.
  static SteadyOptions from_case(const Case& c);
};

struct SteadySolution {
  Eigen::VectorXd coordinates;  // all coordinates
  Eigen::VectorXd residual;     // full residual at the solution (reactions on prescribed)
  bool converged = false;
  int iterations = 0;
  int load_steps = 0;          // continuation steps tried (arclength steps included)
  double residual_norm = 0.0;  // |R_free|_inf, N
  // The damping stage by pseudo-arclength (0 and 0 when it was not used):
  // converged points on its path and the turning points passed (sign
  // changes of dlambda/ds between successive points).
  int path_points = 0;
  int turning_points = 0;
};

// One stage of the continuation path, in the order they come in.
enum class PathStage { Loads, Spin, Flow, Damping };

class SteadySolver {
 public:
  SteadySolver(const Model& model, const SteadyOptions& options);

  // Solves from `initial` (all coordinates; the prescribed ones are reset to
  // the options' phase) or from the straight pipe at that phase.  Throws
  // SolverError.
  SteadySolution solve(const Eigen::VectorXd* initial = nullptr);

  // The LU of dR/de (free x free) at the last solution: for implicit
  // differentiation, de/dp = -J^-1 dR/dp.
  const BandedLU& factorization();
  const Eigen::SparseMatrix<double>& jacobian() const { return jacobian_; }
  const Assembler& assembler() const { return assembler_; }
  // The last converged point of the arclength damping stage, kept after
  // solve() returns or throws (its coordinates empty when the stage did not
  // run): where a failed path ended, to be examined (modal_stability.hpp;
  // the case with damping.ratio times damping_factor has it as a steady state).
  struct PathPoint {
    Eigen::VectorXd coordinates;  // all coordinates
    double damping_factor = 0.0;  // lambda
    int turning_points = 0;       // passed on the way to it
  };
  const PathPoint& last_path_point() const { return last_path_point_; }
  // dR_free/dlambda at e for damping factor lambda (the last stage's), for tests.
  Eigen::VectorXd damping_derivative(const Eigen::VectorXd& e, double lambda);

 private:
  // The pseudo-arclength constraint of one corrector: the point (e, lambda)
  // lies on the hyperplane through the predicted point normal to the unit
  // tangent, in the scaled norm |dx|_W^2 + theta^2 dlambda^2.
  struct Bordering {
    double lambda = 0.0;          // the damping factor, updated with e
    Eigen::VectorXd tangent;      // free coordinates, unit in the norm with...
    double tangent_lambda = 0.0;  // ...its lambda part
    Eigen::VectorXd predicted;    // free coordinates of the predicted point
    double predicted_lambda = 0.0;
    int max_iterations = 12;  // of the corrector
  };

  // Newton at a fixed factor (border == nullptr), or with the damping factor
  // free under border's constraint; true when converged.  Updates e in place.
  bool newton(Eigen::VectorXd& e, double factor, int& iterations, double& residual_norm, Bordering* border = nullptr);
  // The damping stage by pseudo-arclength from the undamped state e; e ends
  // at the case's damping (jacobian_ and residual_ there).  Throws SolverError.
  void follow_damping_path(Eigen::VectorXd& e, SteadySolution& solution);
  // dR/dlambda of the damping factor at e (free coordinates): exact, the
  // residual is affine in it.
  void compute_damping_derivative(const Eigen::VectorXd& e, double lambda, const Eigen::VectorXd& residual_at_lambda,
                                  Eigen::VectorXd& r_lambda);
  LoadLevel damping_level(double lambda) const;
  double weighted_dot(Eigen::Ref<const Eigen::VectorXd> a, Eigen::Ref<const Eigen::VectorXd> b) const;
  double scaled_norm(const Eigen::VectorXd& free_step) const;
  std::string describe_path(double path) const;

  const Model& model_;
  SteadyOptions options_;
  Assembler assembler_;
  Eigen::SparseMatrix<double> jacobian_;
  BandedLU lu_;
  bool lu_current_ = false;         // lu_ factorizes jacobian_
  Eigen::VectorXd residual_;        // full residual at the last Newton iterate
  double target_ = 0.0;             // N, |R_free|_inf at convergence
  double round_off_ = 0.0;          // N, the round-off floor 100 eps E A in target_
  std::vector<PathStage> stages_;   // the stages on the path, one unit of path each
  double path_end_ = 4.0;           // stages_.size()
  Eigen::VectorXd weight_;          // free coordinates: 1 / L^2 positions, 1 gradients
  double lambda_weight_ = 1.0;      // theta^2 of the arclength norm
  Eigen::VectorXd lambda_scratch_;  // full residual at lambda + 1 (damping_derivative)
  PathPoint last_path_point_;
};

// Convenience: one solve with default options from the case's [solver] table.
SteadySolution solve_steady(const Model& model, const SteadyOptions& options);

}  // namespace ancfit

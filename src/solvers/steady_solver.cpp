#include "ancfit/solvers/steady_solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "ancfit/general/errors.hpp"
#include "solvers/path_predictor.hpp"
#include "solvers/residual_scale.hpp"

namespace ancfit {
namespace {

// The continuation parameter runs over [0, number of stages]: the loads,
// then the spin of the (nearly straight) hanging pipe, then the current,
// then the internal damping (its torque twists a long pipe by radians:
// docs/model-notes.md), each stage over a unit of the path.  A solve tries
// the whole path in one step first.
LoadLevel level(const std::vector<PathStage>& stages, double path) {
  LoadLevel l;  // a stage not on the path changes nothing: its factor stays 1
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const double factor = std::clamp(path - static_cast<double>(i), 0.0, 1.0);
    switch (stages[i]) {
      case PathStage::Loads: l.loads = factor; break;
      case PathStage::Spin: l.spin = factor; break;
      case PathStage::Flow: l.flow = factor; break;
      case PathStage::Damping: l.damping = factor; break;
    }
  }
  return l;
}
constexpr double kFloorBand = 100.0;
// rad: the largest turn of a nodal frame in one Newton iteration (the step is
// shortened to it); measured on the elastica P L^2/EI = 5 at 24 elements:
// 9 iterations at 0.5, 7 at 1, 10 at 0.25, 32 without a limit.
constexpr double kMaxTurnPerIteration = 0.5;

double free_norm(const Eigen::VectorXd& residual, const Constraints& constraints) {
  return free_max_norm(residual, constraints.free_to_full());
}

}  // namespace

std::string SteadySolver::describe_path(double path) const {
  std::ostringstream text;
  const LoadLevel l = level(stages_, path);
  text << "load factor " << l.loads << ", spin factor " << l.spin << ", current factor "
       << l.flow << " and damping factor " << l.damping;
  return text.str();
}

double SteadySolver::scaled_norm(const Eigen::VectorXd& step) const {
  // Positions relative to the pipe length, gradients as they are (dimensionless).
  const double length = model_.mesh().length();
  double norm = 0.0;
  const auto& free_to_full = model_.constraints().free_to_full();
  for (Eigen::Index i = 0; i < step.size(); ++i) {
    const bool position = free_to_full[i] % kCoordinatesPerNode < 3;
    norm = std::max(norm, std::abs(step(i)) / (position ? length : 1.0));
  }
  return norm;
}

SteadyOptions SteadyOptions::from_case(const Case& c) {
  SteadyOptions o;
  o.max_iterations = c.solver.max_iterations;
  o.tolerance = c.solver.tolerance;
  o.max_load_steps = c.solver.max_load_steps;
  o.newton_update = c.solver.newton_update;
  return o;
}

SteadySolver::SteadySolver(const Model& model, const SteadyOptions& options)
    : model_(model), options_(options), assembler_(model) {
  jacobian_ = assembler_.pattern();
  lu_ = BandedLU(jacobian_);
  // Convergence target: a fraction of the loads, but not below the round-off
  // floor of the internal forces (100 eps E A: the stiff stretch modes carry
  // forces of order E A, summed over the quadrature points).
  const double loads = model.loads().constant_force().lpNorm<Eigen::Infinity>();
  const double axial_stiffness = model.material().moduli().youngs * model.section().area();
  const ResidualScale scale =
      residual_scale(options_.tolerance, loads, axial_stiffness, "steady solver");
  round_off_ = scale.round_off;
  target_ = scale.target;
  // Without spin or internal damping the damping stage changes nothing; the
  // turning solver leaves out every stage that changes nothing (no spin, no
  // hydrodynamic force), the linear one (the earlier solver) only that one.
  const DampingParameters& d = model.damping();
  const bool spin = model.omega() != 0.0;
  const bool damping = spin && (d.gamma_b > 0.0 || d.gamma_d > 0.0 || d.gamma_s > 0.0);
  const bool adaptive = options_.newton_update == NewtonUpdate::Turning;
  stages_ = {PathStage::Loads};
  if (spin || !adaptive) stages_.push_back(PathStage::Spin);
  if (model.hydro_force() || !adaptive) stages_.push_back(PathStage::Flow);
  if (damping) stages_.push_back(PathStage::Damping);
  path_end_ = static_cast<double>(stages_.size());
}

bool SteadySolver::newton(Eigen::VectorXd& e, double factor, int& iterations,
                          double& residual_norm) {
  const Constraints& constraints = model_.constraints();
  const int n_free = constraints.num_free();
  Eigen::VectorXd& residual = residual_;
  Eigen::VectorXd trial_residual, rhs(n_free), step(n_free), full_step;
  const bool turning = options_.newton_update == NewtonUpdate::Turning;
  assembler_.steady(e, level(stages_, factor), residual, &jacobian_);
  lu_current_ = false;
  residual_norm = free_norm(residual, constraints);
  const double target = target_, initial_norm = residual_norm;
  for (int iteration = 0; iteration < options_.max_iterations; ++iteration) {
    if (!std::isfinite(residual_norm)) return false;
    if (residual_norm <= target) return true;
    lu_current_ = lu_.factorize(jacobian_);
    if (!lu_current_) return false;
    for (int i = 0; i < n_free; ++i) rhs(i) = -residual(constraints.free_to_full()[i]);
    step = lu_.solve(rhs);
    if (!step.allFinite()) return false;
    ++iterations;
    // Full Newton steps.  A residual-norm or energy line search does harm
    // here: the first step from the straight pipe raises the stiff
    // gradient-stretch forces by orders of magnitude and is still the right
    // step (measured: 5 iterations without, 17 with, for P L^2/EI = 0.1).  A
    // step that diverges is handled by the load continuation; only a step
    // that leaves the domain of the law (non-finite forces) is shortened.
    double alpha = 1.0;
    Eigen::VectorXd trial;
    for (int cut = 0; cut < 10; ++cut) {
      trial = e;
      if (turning) {
        full_step.setZero(e.size());
        for (int i = 0; i < n_free; ++i) full_step(constraints.free_to_full()[i]) = alpha * step(i);
        alpha *= apply_turning_step(constraints, trial, full_step, kMaxTurnPerIteration);
      } else {
        for (int i = 0; i < n_free; ++i) trial(constraints.free_to_full()[i]) += alpha * step(i);
      }
      assembler_.steady(trial, level(stages_, factor), trial_residual, &jacobian_);
      if (trial_residual.allFinite()) break;
      alpha *= 0.5;
    }
    lu_current_ = false;  // jacobian_ now belongs to the trial point
    if (!trial_residual.allFinite()) return false;
    residual.swap(trial_residual);
    e.swap(trial);
    const double previous_norm = residual_norm;
    residual_norm = free_norm(residual, constraints);
    const double scaled_step = alpha * scaled_norm(step);
    if (options_.verbose)
      std::fprintf(stderr, "  newton %2d  path %.8g  |R| %.3e N  step %.3e  alpha %.3g\n",
                   iterations, factor, residual_norm, scaled_step, alpha);
    // A full Newton step this small means the previous iterate was already
    // converged to round-off (quadratic convergence): the residual can sit at
    // the round-off floor of the internal forces, above a tiny load's target.
    if (alpha == 1.0 && scaled_step <= options_.step_tolerance && std::isfinite(residual_norm))
      return true;
    // Within 100 x the round-off floor, a step that no longer reduces |R| by
    // a tenth is round-off, not a convergence failure: the floor estimate
    // 100 eps E A is low for a long, soft pipe (1423 m: Newton stalls at 1e-4
    // to 2e-3 N against 2.3e-5 N, 1e-8 to 1e-7 of the weight of one element).
    // The better of the two iterates is the answer.
    const double band = kFloorBand * round_off_;
    if (residual_norm <= band && previous_norm <= band && residual_norm > 0.9 * previous_norm) {
      if (residual_norm > previous_norm) {
        e.swap(trial);  // trial holds the iterate before this step
        assembler_.steady(e, level(stages_, factor), residual, &jacobian_);
        residual_norm = free_norm(residual, constraints);
      }
      return true;
    }
    // Diverging: give the step back to the continuation early.
    if (iteration >= 4 && residual_norm > 1e3 * std::max(initial_norm, kFloorBand * round_off_))
      return false;
  }
  return residual_norm <= target;
}

SteadySolution SteadySolver::solve(const Eigen::VectorXd* initial) {
  const Constraints& constraints = model_.constraints();
  Eigen::VectorXd e = model_.state_at_phase(options_.phase);
  if (initial) {
    for (int full : constraints.free_to_full()) e(full) = (*initial)(full);
  }
  SteadySolution solution;
  double reached = 0.0, increment = path_end_, residual_norm = 0.0;
  // Secant predictor along the load path from the last two converged states.
  Eigen::VectorXd last_converged = e, previous_converged;
  double previous_reached = -1.0;
  while (reached < path_end_) {
    if (solution.load_steps >= options_.max_load_steps || increment < 1e-6) {
      std::ostringstream message;
      message << "steady solver did not converge: reached " << describe_path(reached) << " after "
              << solution.load_steps << " load steps and " << solution.iterations
              << " Newton iterations (|R| = " << residual_norm << " N, target " << target_
              << " N)";
      if (stages_.back() == PathStage::Damping && reached >= path_end_ - 1.0) {
        // Past the current: the internal damping stage is what failed.
        message << "; the internal damping did not come in: omega gamma_b = "
                << std::abs(model_.omega()) * model_.damping().gamma_b
                << " (its dissipation torque twists a long pipe and the path can turn back; "
                   "see docs/model-notes.md, 'Internal damping of a long pipe')";
      }
      throw SolverError(message.str());
    }
    double factor = std::min(path_end_, reached + increment);
    // No sliver of path left for a step of its own.
    if (options_.newton_update == NewtonUpdate::Turning && path_end_ - factor < 0.25 * increment)
      factor = path_end_;
    ++solution.load_steps;
    e = last_converged;
    if (previous_reached >= 0.0)
      e = predict_on_path(constraints, last_converged, previous_converged,
                          (factor - reached) / (reached - previous_reached));
    const bool converged = newton(e, factor, solution.iterations, residual_norm);
    if (converged) {
      previous_converged.swap(last_converged);
      previous_reached = reached;
      reached = factor;
      last_converged = e;
    }
    // The largest step that converges: double after a success, halve after a
    // failure.  (Tried: the next step from the last one's Newton iterations,
    // sqrt(6 / n) or "keep it after more than 12": on the 1423 m pipe at 20
    // and 36 elements the damping stage then runs into max_load_steps.)
    increment *= converged ? 2.0 : 0.5;
  }
  // The last Newton iterate is the solution: jacobian_ and residual_ are at it.
  solution.coordinates = last_converged;
  solution.residual = residual_;
  solution.residual_norm = free_norm(solution.residual, constraints);
  solution.converged = true;
  return solution;
}

const BandedLU& SteadySolver::factorization() {
  if (!lu_current_) {
    lu_current_ = lu_.factorize(jacobian_);
    if (!lu_current_) throw SolverError("steady solver: the Jacobian at the solution is singular");
  }
  return lu_;
}

SteadySolution solve_steady(const Model& model, const SteadyOptions& options) {
  SteadySolver solver(model, options);
  return solver.solve();
}

}  // namespace ancfit

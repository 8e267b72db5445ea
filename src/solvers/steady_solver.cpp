#include "ancfit/solvers/steady_solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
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
      case PathStage::Loads:
        l.loads = factor;
        break;
      case PathStage::Spin:
        l.spin = factor;
        break;
      case PathStage::Flow:
        l.flow = factor;
        break;
      case PathStage::Damping:
        l.damping = factor;
        break;
    }
  }
  return l;
}
constexpr double kFloorBand = 100.0;
// rad: the largest turn of a nodal frame in one Newton iteration (the step is
// shortened to it); measured on the elastica P L^2/EI = 5 at 24 elements:
// 9 iterations at 0.5, 7 at 1, 10 at 0.25, 32 without a limit.
constexpr double kMaxTurnPerIteration = 0.5;

// Pseudo-arclength damping stage.  Step lengths are fractions of the path's
// straight-line length from lambda = 0 to 1 (follow_damping_path).
constexpr double kFirstArclengthStep = 0.05;
constexpr double kMaxArclengthStep = 0.25;
constexpr double kMinArclengthStep = 1e-9;
// Corrector iterations aimed at per point (the 1423 m pipe's corrector takes
// 4-5 to its round-off band however short the step, so the aim lies above
// that); more than the limit and the step is halved (a long corrector
// drifts to another leg of the path).
constexpr int kCorrectorIterations = 8;
constexpr int kMaxCorrectorIterations = 12;
// Shorter last steps tried when the landing at lambda = 1 fails.
constexpr int kMaxLandingRetries = 8;
// cos of the angle between the tangent and the secant to the corrected
// point below which the point is taken for a jump to another leg.
constexpr double kMinTangentCosine = 0.5;
// lambda below which the path has turned back past the undamped state.
constexpr double kLowestDamping = -0.5;

double free_norm(const Eigen::VectorXd& residual, const Constraints& constraints) {
  return free_max_norm(residual, constraints.free_to_full());
}

}  // namespace

std::string SteadySolver::describe_path(double path) const {
  std::ostringstream text;
  const LoadLevel l = level(stages_, path);
  text << "load factor " << l.loads << ", spin factor " << l.spin << ", current factor " << l.flow
       << " and damping factor " << l.damping;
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
  o.damping_path = c.solver.damping_path;
  o.max_path_points = c.solver.max_path_points;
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
  const ResidualScale scale = residual_scale(options_.tolerance, loads, axial_stiffness, "steady solver");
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

// Long by design: one Newton loop, its line search and its stopping tests on one
// residual and one factorization; the named constants above give their reasons.
bool SteadySolver::newton(Eigen::VectorXd& e, double factor, int& iterations, double& residual_norm,
                          Bordering* border) {
  const Constraints& constraints = model_.constraints();
  const std::vector<int>& free_to_full = constraints.free_to_full();
  const int n_free = constraints.num_free();
  Eigen::VectorXd& residual = residual_;
  Eigen::VectorXd trial_residual, step(n_free), full_step, r_lambda, offset;
  Eigen::MatrixXd rhs(n_free, border ? 2 : 1);
  if (border) r_lambda.resize(n_free), offset.resize(n_free);
  const bool turning = options_.newton_update == NewtonUpdate::Turning;
  const int max_iterations = border ? border->max_iterations : options_.max_iterations;
  // With a border the damping factor is an unknown beside e.
  double lambda = border ? border->lambda : 0.0;
  const auto level_at = [&](double damping) { return border ? damping_level(damping) : level(stages_, factor); };
  const auto converged = [&] {
    if (border) border->lambda = lambda;
    return true;
  };
  assembler_.steady(e, level_at(lambda), residual, &jacobian_);
  lu_current_ = false;
  residual_norm = free_norm(residual, constraints);
  const double target = target_, initial_norm = residual_norm;
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    if (!std::isfinite(residual_norm)) return false;
    if (residual_norm <= target) return converged();
    lu_current_ = lu_.factorize(jacobian_);
    if (!lu_current_) return false;
    for (int i = 0; i < n_free; ++i) rhs(i, 0) = -residual(free_to_full[i]);
    if (border) {
      // R_lambda from the corrector's first iterate only: it changes little
      // over one corrector, and its force-only assembly runs on one thread
      // (2846 elements: it doubled the time per iteration).  The constraint
      // and R are exact, so the corrector still ends on the path.
      if (iteration == 0) compute_damping_derivative(e, lambda, residual, r_lambda);
      rhs.col(1) = -r_lambda;
    }
    lu_.solve_in_place(rhs);  // both right-hand sides on one factorization
    step = rhs.col(0);
    double step_lambda = 0.0;
    if (border) {
      // Keller's bordering: [J R_l; W t_x^T theta^2 t_l] [dx; dl] = -[R; g]
      // with dx = a + dl b, J a = -R, J b = -R_l (docs/model-notes.md).
      for (int i = 0; i < n_free; ++i) offset(i) = e(free_to_full[i]) - border->predicted(i);
      const double g = weighted_dot(border->tangent, offset) +
                       lambda_weight_ * border->tangent_lambda * (lambda - border->predicted_lambda);
      step_lambda = (-g - weighted_dot(border->tangent, step)) /
                    (weighted_dot(border->tangent, rhs.col(1)) + lambda_weight_ * border->tangent_lambda);
      step += step_lambda * rhs.col(1);
    }
    if (!step.allFinite() || !std::isfinite(step_lambda)) return false;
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
        for (int i = 0; i < n_free; ++i) full_step(free_to_full[i]) = alpha * step(i);
        alpha *= apply_turning_step(constraints, trial, full_step, kMaxTurnPerIteration);
      } else {
        for (int i = 0; i < n_free; ++i) trial(free_to_full[i]) += alpha * step(i);
      }
      // The damping factor takes the same fraction of its step as e.
      assembler_.steady(trial, level_at(lambda + alpha * step_lambda), trial_residual, &jacobian_);
      if (trial_residual.allFinite()) break;
      alpha *= 0.5;
    }
    lu_current_ = false;  // jacobian_ now belongs to the trial point
    if (!trial_residual.allFinite()) return false;
    residual.swap(trial_residual);
    e.swap(trial);
    const double previous_lambda = lambda;
    lambda += alpha * step_lambda;
    const double previous_norm = residual_norm;
    residual_norm = free_norm(residual, constraints);
    const double scaled_step = alpha * std::max(scaled_norm(step), std::abs(step_lambda));
    if (options_.verbose) {
      if (border)
        std::fprintf(stderr, "  newton %2d  damping %.8g  |R| %.3e N  step %.3e  alpha %.3g\n", iterations, lambda,
                     residual_norm, scaled_step, alpha);
      else
        std::fprintf(stderr, "  newton %2d  path %.8g  |R| %.3e N  step %.3e  alpha %.3g\n", iterations, factor,
                     residual_norm, scaled_step, alpha);
    }
    // A full Newton step this small means the previous iterate was already
    // converged to round-off (quadratic convergence): the residual can sit at
    // the round-off floor of the internal forces, above a tiny load's target.
    if (alpha == 1.0 && scaled_step <= options_.step_tolerance && std::isfinite(residual_norm)) return converged();
    // Within 100 x the round-off floor, a step that no longer reduces |R| by
    // a tenth is round-off, not a convergence failure: the floor estimate
    // 100 eps E A is low for a long, soft pipe (1423 m: Newton stalls at 1e-4
    // to 2e-3 N against 2.3e-5 N, 1e-8 to 1e-7 of the weight of one element).
    // The better of the two iterates is the answer.
    const double band = kFloorBand * round_off_;
    if (residual_norm <= band && previous_norm <= band && residual_norm > 0.9 * previous_norm) {
      if (residual_norm > previous_norm) {
        e.swap(trial);  // trial holds the iterate before this step
        lambda = previous_lambda;
        assembler_.steady(e, level_at(lambda), residual, &jacobian_);
        residual_norm = free_norm(residual, constraints);
      }
      return converged();
    }
    // Diverging: give the step back to the continuation early.
    if (iteration >= 4 && residual_norm > 1e3 * std::max(initial_norm, kFloorBand * round_off_)) return false;
  }
  if (residual_norm <= target) return converged();
  return false;
}

LoadLevel SteadySolver::damping_level(double lambda) const {
  // Every other stage complete; lambda is not clamped (a corrector may
  // overshoot 1 or, past a fold, go below 0).
  LoadLevel l = level(stages_, path_end_ - 1.0);
  l.damping = lambda;
  return l;
}

double SteadySolver::weighted_dot(Eigen::Ref<const Eigen::VectorXd> a, Eigen::Ref<const Eigen::VectorXd> b) const {
  return (a.array() * weight_.array() * b.array()).sum();
}

void SteadySolver::compute_damping_derivative(const Eigen::VectorXd& e, double lambda,
                                              const Eigen::VectorXd& residual_at_lambda, Eigen::VectorXd& r_lambda) {
  // The viscous force is linear in the material rate lambda omega G e, and
  // nothing else depends on lambda: R is affine in it, so a difference over
  // a unit of lambda is its derivative to round-off (no Jacobian needed).
  assembler_.steady(e, damping_level(lambda + 1.0), lambda_scratch_, nullptr);
  const std::vector<int>& free_to_full = model_.constraints().free_to_full();
  r_lambda.resize(static_cast<Eigen::Index>(free_to_full.size()));
  for (std::size_t i = 0; i < free_to_full.size(); ++i)
    r_lambda(static_cast<Eigen::Index>(i)) = lambda_scratch_(free_to_full[i]) - residual_at_lambda(free_to_full[i]);
}

Eigen::VectorXd SteadySolver::damping_derivative(const Eigen::VectorXd& e, double lambda) {
  Eigen::VectorXd residual, r_lambda;
  assembler_.steady(e, damping_level(lambda), residual, nullptr);
  compute_damping_derivative(e, lambda, residual, r_lambda);
  return r_lambda;
}

// Long by design: the pseudo-arclength predictor, the bordered corrector and the
// step control share the path's state (point, tangent, step, fold count); split,
// each piece would take and return all of it.
void SteadySolver::follow_damping_path(Eigen::VectorXd& e, SteadySolution& solution) {
  last_path_point_ = PathPoint{};
  const Constraints& constraints = model_.constraints();
  const std::vector<int>& free_to_full = constraints.free_to_full();
  const int n_free = constraints.num_free();
  const bool turning = options_.newton_update == NewtonUpdate::Turning;
  const double length = model_.mesh().length();
  weight_.resize(n_free);
  for (int i = 0; i < n_free; ++i)
    weight_(i) = free_to_full[i] % kCoordinatesPerNode < 3 ? 1.0 / (length * length) : 1.0;
  const auto free_part = [&](const Eigen::VectorXd& full, Eigen::VectorXd& out) {
    for (int i = 0; i < n_free; ++i) out(i) = full(free_to_full[i]);
  };
  const double omega_gamma = std::abs(model_.omega()) * model_.damping().gamma_b;

  // The tangent at the undamped state: J z = -R_lambda, t = (z, 1) normalized.
  assembler_.steady(e, damping_level(0.0), residual_, &jacobian_);
  lu_current_ = lu_.factorize(jacobian_);
  if (!lu_current_)
    throw SolverError(
        "steady solver: the Jacobian at the undamped relative equilibrium is singular; the "
        "damping path (solver.damping_path = \"arclength\") cannot start there");
  Eigen::VectorXd r_lambda(n_free);
  compute_damping_derivative(e, 0.0, residual_, r_lambda);
  Eigen::MatrixXd rate = -r_lambda;
  lu_.solve_in_place(rate);
  // theta^2: lambda weighted by the state's change per unit of damping at
  // the start, so that the first tangent is at 45 degrees whatever the
  // range (omega gamma_b = 0.1 or 616) and the step lengths below are
  // fractions of the path's straight-line length `range`.
  const double state_rate = std::sqrt(weighted_dot(rate.col(0), rate.col(0)));
  lambda_weight_ = state_rate > 0.0 && std::isfinite(state_rate) ? state_rate * state_rate : 1.0;
  const double range = std::sqrt(2.0 * lambda_weight_);
  Bordering border;
  border.max_iterations = std::min(options_.max_iterations, kMaxCorrectorIterations);
  border.tangent = rate.col(0) / range;
  border.tangent_lambda = 1.0 / range;
  border.predicted.resize(n_free);
  double ds = kFirstArclengthStep * range;
  const double max_ds = kMaxArclengthStep * range, min_ds = kMinArclengthStep * range;

  Eigen::VectorXd last = e, previous, trial, full_step, free_trial(n_free), free_last(n_free), secant(n_free);
  double lambda_last = 0.0, lambda_previous = 0.0, ds_last = 0.0, residual_norm = 0.0;
  Eigen::VectorXd before_previous, tangent_before;
  double lambda_before_previous = 0.0, ds_before_last = 0.0, tangent_lambda_before = 0.0;
  int landing_retries = 0, turning_retaken = 0;
  bool forward_retaken = true;
  // The path can fold back for good (clamped-clamped reference: up to
  // omega gamma_b = 0.140 at 60 elements, then down again): report the most.
  double lambda_most = 0.0;
  bool forward = true;  // sign of dlambda/ds on the last leg
  const auto fail = [&](const std::string& why) {
    std::ostringstream message;
    message << "steady solver did not converge: the damping path (pseudo-arclength, "
               "solver.damping_path = \"arclength\") reached "
            << describe_path(path_end_ - 1.0 + std::clamp(lambda_last, 0.0, 1.0))
            << " (omega gamma_b = " << omega_gamma * lambda_last << ", at most " << omega_gamma * lambda_most
            << " on the way) after " << solution.path_points << " points, " << solution.turning_points
            << " turning points and " << solution.iterations << " Newton iterations: " << why
            << "; the internal damping did not come in: omega gamma_b = " << omega_gamma
            << " (its dissipation torque twists a long pipe; see docs/model-notes.md, "
               "'Internal damping of a long pipe')";
    throw SolverError(message.str());
  };
  for (;;) {
    if (solution.path_points >= options_.max_path_points)
      fail("solver.max_path_points = " + std::to_string(options_.max_path_points) + " reached");
    if (ds < min_ds) fail("its step length fell below 1e-9 of the path's range");
    ++solution.load_steps;
    // Predictor: along the first tangent (frames turned), then the
    // rotation-aware secant of the last two points.
    double lambda_predicted = 0.0;
    if (solution.path_points == 0) {
      trial = last;
      full_step.setZero(last.size());
      for (int i = 0; i < n_free; ++i) full_step(free_to_full[i]) = ds * border.tangent(i);
      // Frames turned exactly along the tangent, by at most pi (then the
      // damping's share shrinks with it).
      double taken = 1.0;
      if (turning)
        taken = apply_turning_step(constraints, trial, full_step, std::numbers::pi);
      else
        trial += full_step;
      lambda_predicted = taken * ds * border.tangent_lambda;
    } else {
      const double ratio = ds / ds_last;
      trial = predict_on_path(constraints, last, previous, ratio);
      lambda_predicted = lambda_last + ratio * (lambda_last - lambda_previous);
    }
    free_part(trial, border.predicted);
    border.predicted_lambda = lambda_predicted;
    border.lambda = lambda_predicted;
    int iterations = 0;
    bool accepted = newton(trial, 0.0, iterations, residual_norm, &border);
    solution.iterations += iterations;
    double step_length = 0.0, step_lambda = 0.0;
    if (accepted) {
      free_part(trial, free_trial);
      free_part(last, free_last);
      secant = free_trial - free_last;
      step_lambda = border.lambda - lambda_last;
      step_length = std::sqrt(weighted_dot(secant, secant) + lambda_weight_ * step_lambda * step_lambda);
      const double cosine =
          step_length > 0.0
              ? (weighted_dot(border.tangent, secant) + lambda_weight_ * border.tangent_lambda * step_lambda) /
                    step_length
              : -1.0;
      // A corrector that lands far off the tangent has jumped to another leg
      // of the path (several coexist at one damping): take a shorter step.
      accepted = cosine >= kMinTangentCosine;
    }
    if (!accepted) {
      ds *= 0.5;
      continue;
    }
    const int turning_before = solution.turning_points;
    const bool forward_before = forward;
    ++solution.path_points;
    if (step_lambda != 0.0 && (step_lambda > 0.0) != forward) {
      ++solution.turning_points;
      forward = step_lambda > 0.0;
    }
    // What a retaken last step (a failed landing, below) restores.
    before_previous = previous;
    lambda_before_previous = lambda_previous;
    ds_before_last = ds_last;
    tangent_before = border.tangent;
    tangent_lambda_before = border.tangent_lambda;
    turning_retaken = turning_before;
    forward_retaken = forward_before;
    previous.swap(last);
    last = trial;
    lambda_previous = lambda_last;
    lambda_last = border.lambda;
    lambda_most = std::max(lambda_most, lambda_last);
    ds_last = step_length;
    last_path_point_.coordinates = last;
    last_path_point_.damping_factor = lambda_last;
    last_path_point_.turning_points = solution.turning_points;
    border.tangent = secant / step_length;
    border.tangent_lambda = step_lambda / step_length;
    if (options_.verbose)
      std::fprintf(stderr, "damping path point %d: damping %.8g (omega gamma_b %.4g), %d iterations, ds %.3g\n",
                   solution.path_points, lambda_last, omega_gamma * lambda_last, iterations, step_length / range);
    if (lambda_last >= 1.0) {
      // Past the case's damping: Newton at lambda = 1 from the point between
      // the last two that the secant puts there.
      e = predict_on_path(constraints, last, previous, (1.0 - lambda_last) / (lambda_last - lambda_previous));
      int landing = 0;
      const bool landed = newton(e, path_end_, landing, residual_norm);
      solution.iterations += landing;
      if (landed) return;
      // The secant's point was too far from the path (a long last step
      // across a bend): step back to the point before and retake the step
      // at half the length, so that the next crossing of lambda = 1 lands
      // from closer (the 1423 m pipe on 120 elements graded 8 crossed at
      // 1.0058 and the landing failed; issue 23).
      if (++landing_retries > kMaxLandingRetries)
        fail("Newton at damping factor 1 did not converge from the path's points around it (" +
             std::to_string(kMaxLandingRetries) + " shorter last steps tried)");
      last.swap(previous);
      previous = before_previous;
      lambda_last = lambda_previous;
      lambda_previous = lambda_before_previous;
      ds_last = ds_before_last;
      border.tangent = tangent_before;
      border.tangent_lambda = tangent_lambda_before;
      --solution.path_points;
      solution.turning_points = turning_retaken;
      forward = forward_retaken;
      last_path_point_ = PathPoint{last, lambda_last, solution.turning_points};
      ds = 0.5 * step_length;
      continue;
    }
    // (The 1423 m pipe on 40 elements graded 8 turns back at 0.988 of its
    // damping; on 60 and more it converges.)
    if (lambda_last < kLowestDamping)
      fail(
          "the path turned back past the undamped state, so no steady state connected to the undamped one has "
          "the case's damping on this mesh (a finer mesh may have one)");
    // The next step from the corrector's effort: about kCorrectorIterations a point.
    ds = std::min(max_ds, step_length * std::clamp(double(kCorrectorIterations) / std::max(iterations, 1), 0.5, 2.0));
  }
}

SteadySolution SteadySolver::solve(const Eigen::VectorXd* initial) {
  last_path_point_ = PathPoint{};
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
  // Where the natural-parameter steps end: the whole path, or, with the
  // arclength damping stage once the whole path failed in one step, the
  // undamped state (the damping stage then follows by arclength).
  double natural_end = path_end_;
  const bool arclength = options_.damping_path == DampingPath::Arclength && stages_.back() == PathStage::Damping;
  while (reached < natural_end) {
    if (solution.load_steps >= options_.max_load_steps || increment < 1e-6) {
      std::ostringstream message;
      message << "steady solver did not converge: reached " << describe_path(reached) << " after "
              << solution.load_steps << " load steps and " << solution.iterations
              << " Newton iterations (|R| = " << residual_norm << " N, target " << target_ << " N)";
      if (stages_.back() == PathStage::Damping && reached >= path_end_ - 1.0) {
        // Past the current: the internal damping stage is what failed.
        message << "; the internal damping did not come in: omega gamma_b = "
                << std::abs(model_.omega()) * model_.damping().gamma_b
                << " (its dissipation torque twists a long pipe and the path can turn back; "
                   "see docs/model-notes.md, 'Internal damping of a long pipe')";
      }
      throw SolverError(message.str());
    }
    double factor = std::min(natural_end, reached + increment);
    // No sliver of path left for a step of its own.
    if (options_.newton_update == NewtonUpdate::Turning && natural_end - factor < 0.25 * increment)
      factor = natural_end;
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
    } else if (arclength) {
      natural_end = std::min(natural_end, std::max(reached, path_end_ - 1.0));
    }
    // The largest step that converges: double after a success, halve after a
    // failure.  (Tried: the next step from the last one's Newton iterations,
    // sqrt(6 / n) or "keep it after more than 12": on the 1423 m pipe at 20
    // and 36 elements the damping stage then runs into max_load_steps.)
    increment *= converged ? 2.0 : 0.5;
  }
  if (reached < path_end_) follow_damping_path(last_converged, solution);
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

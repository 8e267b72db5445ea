#include "ancfit/solvers/transient_solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <sstream>

#include "ancfit/general/errors.hpp"
#include "solvers/residual_scale.hpp"

namespace ancfit {

TransientOptions TransientOptions::from_case(const Case& c) {
  TransientOptions o;
  o.time_step = c.transient.time_step;
  o.end_time = c.transient.end_time;
  o.ramp_time = c.transient.ramp_time;
  o.spectral_radius = c.transient.spectral_radius;
  o.steady_tolerance = c.transient.steady_tolerance;
  o.average_revolutions = c.transient.average_revolutions;
  o.max_iterations = std::max(c.solver.max_iterations, 10);
  return o;
}

double Ramp::value(double t) const {
  if (t >= ramp_time) return 1.0;
  if (t <= 0.0) return 0.0;
  return 0.5 * (1.0 - std::cos(std::numbers::pi * t / ramp_time));
}
double Ramp::rate(double t) const {
  if (t >= ramp_time || t <= 0.0) return 0.0;
  return 0.5 * std::numbers::pi / ramp_time * std::sin(std::numbers::pi * t / ramp_time);
}
double Ramp::integral(double t) const {
  if (t <= 0.0) return 0.0;
  if (t >= ramp_time) return 0.5 * ramp_time + (t - ramp_time);
  return 0.5 * t - ramp_time / (2.0 * std::numbers::pi) * std::sin(std::numbers::pi * t / ramp_time);
}

TransientSolver::TransientSolver(const Model& model, const TransientOptions& options)
    : model_(model), options_(options), assembler_(model), ramp_{options.ramp_time} {
  const double rho = std::clamp(options.spectral_radius, 0.0, 1.0);
  alpha_m_ = (2.0 * rho - 1.0) / (rho + 1.0);
  alpha_f_ = rho / (rho + 1.0);
  gamma_ = 0.5 + alpha_f_ - alpha_m_;
  beta_ = 0.25 * (gamma_ + 0.5) * (gamma_ + 0.5);
  iteration_matrix_ = assembler_.pattern();
  lu_ = BandedLU(iteration_matrix_);
  const double loads = model.loads().constant_force().lpNorm<Eigen::Infinity>();
  const double axial_stiffness = model.material().moduli().youngs * model.section().area();
  target_ = residual_scale(options.tolerance, loads, axial_stiffness, "transient solver").target;
}

double TransientSolver::load_factor(double t) const { return ramp_.value(t); }
double TransientSolver::drive_angle(double t) const { return model_.omega() * ramp_.integral(t); }

void TransientSolver::set_prescribed(double t) {
  // The driven top: gradients turned about +z by theta(t).
  const double omega = model_.omega();
  const double theta = drive_angle(t), theta_rate = omega * ramp_.value(t), theta_acceleration = omega * ramp_.rate(t);
  const Eigen::VectorXd at_phase = model_.state_at_phase(theta);
  for (int full : model_.constraints().prescribed_coordinates()) {
    e_(full) = at_phase(full);
    edot_(full) = 0.0;
    eddot_(full) = 0.0;
  }
  // Velocities and accelerations of the turned gradients of the top node.
  for (int gradient : {6, 9}) {
    const Eigen::Vector3d g = at_phase.segment<3>(gradient);
    const Eigen::Vector3d turned(-g.y(), g.x(), 0.0);  // d g / d theta
    for (int i = 0; i < 3; ++i) {
      const int full = gradient + i;
      if (!model_.constraints().prescribed(full)) continue;
      edot_(full) = theta_rate * turned(i);
      eddot_(full) = theta_acceleration * turned(i) - theta_rate * theta_rate * Eigen::Vector3d(g.x(), g.y(), 0.0)(i);
    }
  }
}

void TransientSolver::consistent_accelerations(double factor) {
  // M eddot = -F(e, edot) on the free coordinates.
  Eigen::VectorXd zero_free = eddot_;
  for (int full : model_.constraints().free_to_full()) zero_free(full) = 0.0;
  assembler_.transient(e_, edot_, zero_free, factor, 0.0, 0.0, residual_, &iteration_matrix_);
  if (!lu_.factorize(iteration_matrix_)) throw SolverError("transient solver: singular mass matrix");
  const auto& free_to_full = model_.constraints().free_to_full();
  Eigen::VectorXd rhs(free_to_full.size());
  for (std::size_t i = 0; i < free_to_full.size(); ++i) rhs(i) = -residual_(free_to_full[i]);
  const Eigen::VectorXd free_acceleration = lu_.solve(rhs);
  eddot_ = zero_free;
  for (std::size_t i = 0; i < free_to_full.size(); ++i) eddot_(free_to_full[i]) = free_acceleration(i);
  algorithmic_ = eddot_;
}

void TransientSolver::start_at_rest() {
  time_ = 0.0;
  e_ = model_.state_at_phase(0.0);
  edot_ = Eigen::VectorXd::Zero(e_.size());
  eddot_ = Eigen::VectorXd::Zero(e_.size());
  set_prescribed(0.0);
  consistent_accelerations(load_factor(0.0));
}

void TransientSolver::start_from(const Eigen::VectorXd& e, const Eigen::VectorXd& edot) {
  ramp_.ramp_time = 0.0;
  time_ = 0.0;
  e_ = e;
  edot_ = edot;
  eddot_ = Eigen::VectorXd::Zero(e_.size());
  set_prescribed(0.0);
  consistent_accelerations(1.0);
}

void TransientSolver::step() {
  const double h = options_.time_step;
  const double t = time_ + h;
  const auto& free_to_full = model_.constraints().free_to_full();
  const Eigen::Index n_free = static_cast<Eigen::Index>(free_to_full.size());
  // Predictor with eddot_{n+1} = eddot_n.
  const Eigen::VectorXd e_old = e_, edot_old = edot_, a_old = algorithmic_;
  // eddot_{n+1} starts at eddot_n; a_{n+1} follows it with weight beta'.
  Eigen::VectorXd a_new = (eddot_ - alpha_m_ * a_old) / (1.0 - alpha_m_);
  e_ = e_old + h * edot_old + h * h * ((0.5 - beta_) * a_old + beta_ * a_new);
  edot_ = edot_old + h * ((1.0 - gamma_) * a_old + gamma_ * a_new);
  set_prescribed(t);
  const double factor = load_factor(t);
  const double beta_prime = (1.0 - alpha_f_) / (1.0 - alpha_m_);
  const double c_velocity = h * gamma_ * beta_prime, c_position = h * h * beta_ * beta_prime;
  Eigen::VectorXd rhs(n_free);
  const double length = model_.mesh().length();
  for (int iteration = 0;; ++iteration) {
    assembler_.transient(e_, edot_, eddot_, factor, c_velocity, c_position, residual_, &iteration_matrix_);
    const double norm = free_max_norm(residual_, free_to_full);
    if (!std::isfinite(norm)) break;  // reported below
    if (norm <= target_ && iteration > 0) break;
    if (iteration >= options_.max_iterations) {
      std::ostringstream message;
      message << "transient solver: Newton did not converge at t = " << t << " s (|R| = " << norm << " N after "
              << iteration << " iterations); try a smaller transient.time_step";
      throw SolverError(message.str());
    }
    if (!lu_.factorize(iteration_matrix_))
      throw SolverError("transient solver: singular iteration matrix at t = " + std::to_string(t));
    for (Eigen::Index i = 0; i < n_free; ++i) rhs(i) = -residual_(free_to_full[i]);
    const Eigen::VectorXd delta = lu_.solve(rhs);
    double scaled = 0.0;
    for (Eigen::Index i = 0; i < n_free; ++i) {
      const int full = free_to_full[i];
      eddot_(full) += delta(i);
      a_new(full) += beta_prime * delta(i);
      e_(full) += c_position * delta(i);
      edot_(full) += c_velocity * delta(i);
      const bool position = full % kCoordinatesPerNode < 3;
      scaled = std::max(scaled, c_position * std::abs(delta(i)) / (position ? length : 1.0));
    }
    ++newton_iterations_;
    if (options_.verbose)
      std::fprintf(stderr, "  t %.5f  newton %d  |R| %.3e N  step %.3e\n", t, iteration + 1, norm, scaled);
    if (scaled <= 1e-13) {
      assembler_.transient(e_, edot_, eddot_, factor, c_velocity, c_position, residual_, nullptr);
      break;
    }
  }
  if (!residual_.allFinite()) throw SolverError("transient solver: non-finite forces at t = " + std::to_string(t));
  for (int full : model_.constraints().prescribed_coordinates()) a_new(full) = eddot_(full);
  algorithmic_.swap(a_new);
  time_ = t;
}

}  // namespace ancfit

namespace ancfit {

TransientResult run_transient(const Model& model, const TransientOptions& options, const TransientObserver& observer) {
  TransientSolver solver(model, options);
  solver.start_at_rest();
  TransientResult result;
  const double omega = std::abs(model.omega());
  // Averaging window: one revolution, or 1 s without spin.
  const double window = omega > 0.0 ? 2.0 * std::numbers::pi / omega : 1.0;
  const Eigen::Index n = model.mesh().num_coordinates();
  Eigen::VectorXd window_sum = Eigen::VectorXd::Zero(n), residual_sum = Eigen::VectorXd::Zero(n);
  double window_time = 0.0;
  std::vector<Eigen::VectorXd> window_means, residual_means;
  const int nodes = model.mesh().num_nodes();
  auto lateral_peak = [&](const Eigen::VectorXd& e) {
    double peak = 0.0;
    for (int node = 0; node < nodes; ++node) peak = std::max(peak, e.segment<2>(Mesh::node_offset(node)).norm());
    return peak;
  };
  auto centreline_change = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    double change = 0.0;
    for (int node = 0; node < nodes; ++node)
      change = std::max(change, (a.segment<3>(Mesh::node_offset(node)) - b.segment<3>(Mesh::node_offset(node))).norm());
    return change;
  };
  result.last_change = std::numeric_limits<double>::infinity();
  while (solver.time() < options.end_time - 1e-12) {
    solver.step();
    ++result.steps;
    if (observer) observer(solver.time(), solver.coordinates(), solver.velocities());
    if (solver.time() <= options.ramp_time) continue;
    window_sum += options.time_step * solver.coordinates();
    residual_sum += options.time_step * solver.residual();
    window_time += options.time_step;
    if (window_time < window - 0.5 * options.time_step) continue;
    window_means.push_back(window_sum / window_time);
    residual_means.push_back(residual_sum / window_time);
    window_sum.setZero();
    residual_sum.setZero();
    window_time = 0.0;
    const std::size_t k = window_means.size();
    if (k >= 2) {
      const double peak = std::max(lateral_peak(window_means.back()), 1e-12);
      result.last_change = centreline_change(window_means[k - 1], window_means[k - 2]) / peak;
      if (options.verbose)
        std::fprintf(stderr, "  t %.3f s  revolution %zu  profile change %.3e\n", solver.time(), k, result.last_change);
      if (options.stop_when_steady && result.last_change < options.steady_tolerance &&
          static_cast<int>(k) >= options.average_revolutions) {
        result.settled = true;
        break;
      }
    }
  }
  result.time = solver.time();
  result.newton_iterations = solver.newton_iterations();
  result.final_coordinates = solver.coordinates();
  const std::size_t k = window_means.size();
  const std::size_t used = std::min<std::size_t>(k, std::max(options.average_revolutions, 1));
  if (used == 0) {
    result.averaged_coordinates = solver.coordinates();
    result.averaged_residual = solver.residual();
  } else {
    result.averaged_coordinates = Eigen::VectorXd::Zero(n);
    result.averaged_residual = Eigen::VectorXd::Zero(n);
    for (std::size_t i = k - used; i < k; ++i) {
      result.averaged_coordinates += window_means[i] / static_cast<double>(used);
      result.averaged_residual += residual_means[i] / static_cast<double>(used);
    }
  }
  return result;
}

}  // namespace ancfit

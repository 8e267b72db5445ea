// Implicit generalized-alpha time integration (Chung & Hulbert 1993, in the
// form of Arnold & Brüls 2007: equilibrium at t_{n+1}, second order, the
// high-frequency dissipation set by the spectral radius rho_infinity) with
// Newton iterations on the accelerations (model.md §8).
//
// The drive turns the top about +z by theta(t) with rpm ramped smoothly over
// ramp_time; the loads (gravity, NR, user loads, hydrodynamics) ramp with it,
// so a run may start from the straight pipe at rest.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <functional>

#include "ancfit/model/assembly.hpp"
#include "ancfit/solvers/banded_lu.hpp"
#include "ancfit/model/model.hpp"

namespace ancfit {

struct TransientOptions {
  double time_step = 2e-3;
  double end_time = 30.0;
  double ramp_time = 2.0;
  double spectral_radius = 0.8;
  double steady_tolerance = 1e-4;  // revolution-averaged profile change / peak
  int average_revolutions = 2;
  bool stop_when_steady = true;
  int max_iterations = 25;
  double tolerance = 1e-8;  // |R|_inf <= tolerance * |loads|_inf (or round-off)
  bool verbose = false;
  static TransientOptions from_case(const Case& c);
};

// Smooth ramp 0 -> 1 over ramp_time (C1): 1/2 (1 - cos(pi t / T)).
struct Ramp {
  double ramp_time = 0.0;
  double value(double t) const;
  double rate(double t) const;
  double integral(double t) const;  // of value, from 0
};

class TransientSolver {
 public:
  TransientSolver(const Model& model, const TransientOptions& options);

  // Straight pipe at rest at t = 0 (loads and drive ramp from zero).
  void start_at_rest();
  // From a given state at t = 0 with the drive already at full speed
  // (ramp off): e.g. a steady solution with edot = omega G e.
  void start_from(const Eigen::VectorXd& e, const Eigen::VectorXd& edot);

  // One step; throws SolverError when Newton fails.
  void step();

  double time() const { return time_; }
  const Eigen::VectorXd& coordinates() const { return e_; }
  const Eigen::VectorXd& velocities() const { return edot_; }
  const Eigen::VectorXd& accelerations() const { return eddot_; }
  // Full residual after the last step: support reactions at prescribed coordinates.
  const Eigen::VectorXd& residual() const { return residual_; }
  int newton_iterations() const { return newton_iterations_; }
  double load_factor(double t) const;
  double drive_angle(double t) const;

 private:
  void set_prescribed(double t);
  void consistent_accelerations(double factor);

  const Model& model_;
  TransientOptions options_;
  Assembler assembler_;
  Ramp ramp_;
  double alpha_m_, alpha_f_, gamma_, beta_;
  double time_ = 0.0;
  Eigen::VectorXd e_, edot_, eddot_, algorithmic_, residual_;
  Eigen::SparseMatrix<double> iteration_matrix_;
  BandedLU lu_;
  double target_ = 0.0;
  int newton_iterations_ = 0;
};

struct TransientResult {
  bool settled = false;  // the revolution-averaged profile stopped changing
  double time = 0.0;     // s, simulated
  int steps = 0;
  int newton_iterations = 0;
  double last_change = 0.0;              // relative change of the last revolution average
  Eigen::VectorXd averaged_coordinates;  // mean over the last revolutions
  Eigen::VectorXd averaged_residual;     // mean reactions over the same window
  Eigen::VectorXd final_coordinates;
};

// Observer called after every step with (t, e, edot).
using TransientObserver = std::function<void(double, const Eigen::VectorXd&, const Eigen::VectorXd&)>;

// Runs from rest to a steady profile or end_time (model.md §8).
TransientResult run_transient(const Model& model, const TransientOptions& options,
                              const TransientObserver& observer = {});

}  // namespace ancfit

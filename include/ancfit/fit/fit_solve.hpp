// Calibration: the solution of a FitProblem (fit_problem.hpp) with Ceres
// (trust region, exact Jacobian) or NLopt, seeded multi-start, profile
// likelihood, and the uncertainty and mesh error at the optimum.
#pragma once

#include <Eigen/Core>
#include <array>
#include <atomic>
#include <string>
#include <vector>

#include "ancfit/fit/fit_mesh_error.hpp"
#include "ancfit/fit/fit_problem.hpp"
#include "ancfit/fit/uncertainty.hpp"

namespace ancfit {

struct FitOptimum {
  std::vector<double> values;
  double objective = 0.0;  // sum of squared weighted residuals
  bool converged = false;
  int iterations = 0;
  std::string message;
};

struct FitResult {
  FitOptimum best;
  std::vector<FitOptimum> starts;          // every start of a multistart, in order
  std::vector<FitOptimum> distinct_optima; // clustered
  UncertaintyResult uncertainty;
  Eigen::VectorXd residual;                // weighted, at the best point
  std::vector<double> case_objective, case_objective_x, case_objective_y;
  int failed_evaluations = 0;
  // Per case, at the best point: the estimated discretization error of the
  // model at the markers (fit_mesh_error.hpp), in units of sigma (given, or
  // estimated as sqrt(SSR/(n - p)) when the data give none).
  std::vector<CaseMeshError> mesh_error;
  bool interrupted = false;
  double wall_time_s = 0.0;
  // What result.json, report.md and the calibrated files call converged.
  bool converged() const { return best.converged && !interrupted; }
  // Profile likelihood (on request): per parameter, grid and objective.
  struct Profile {
    int parameter;
    std::vector<double> values, objective;
    std::array<double, 2> interval{0, 0};
    bool bounded_below = false, bounded_above = false;
  };
  std::vector<Profile> profiles;
};

struct FitOptions {
  bool quiet = false;
  bool profile_likelihood = false;
  int profile_points = 11;
  const std::atomic<bool>* interrupt = nullptr;  // set by a signal handler: stop, keep the best
};

FitResult run_fit(const FitProblem& problem, const FitOptions& options);

// Objective split and uncertainty at given values (also used after a fit).
void analyse_at(const FitProblem& problem, const std::vector<double>& values, FitResult& result);

}  // namespace ancfit

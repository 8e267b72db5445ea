// Morris elementary effects (Morris 1991; mu* by Campolongo et al. 2007):
// the trajectory design and its analysis.  The workflow, the determinism, the
// handling of failed runs and the bootstrap intervals: sample_runner.hpp.
//
//   auto design  = morris_design(ranges, options);             // r (k + 1) x k
//   auto outputs = run_samples(model, design, run_options);
//   auto indices = morris_analyse(ranges, options, design, outputs);
#pragma once

#include <Eigen/Core>
#include <vector>

#include "ancfit/sensitivity/sample_runner.hpp"

namespace ancfit {

struct MorrisOptions {
  int trajectories = 20;  // r >= 2
  int levels = 4;         // p, even >= 2; grid {0, 1/(p-1), ..., 1} of each range
  unsigned seed = 1;      // design (random trajectories) and bootstrap
  // > trajectories: generate this many random trajectories and keep the
  // `trajectories` that are most spread out (Campolongo et al. 2007 distance,
  // greedy selection; cost ~ candidates^2 (k + 1)^2 k); 0 = plain random
  // trajectories.
  int candidates = 0;
  int bootstrap = 500;  // resamples for mu_star_conf; 0 = none
  double confidence = 0.95;
};

// r (k + 1) x k design in physical units: r trajectories of k + 1 points, each
// point differing from the previous one in exactly one parameter by
// Delta = p / (2 (p - 1)) of its range (up or down), every parameter moved
// once per trajectory in random order.
Eigen::MatrixXd morris_design(const std::vector<ParameterRange>& ranges, const MorrisOptions& options);

// All matrices outputs x parameters.  The elementary effect is
// EE = (f(after) - f(before)) / (step as a fraction of the range), so for
// f = sum c_i x_i, EE_i = c_i (upper_i - lower_i).
struct MorrisResult {
  Eigen::MatrixXd mu;            // mean of EE
  Eigen::MatrixXd mu_star;       // mean of |EE|
  Eigen::MatrixXd sigma;         // standard deviation of EE (n - 1 denominator)
  Eigen::MatrixXd mu_star_conf;  // bootstrap half-width for mu_star
  int failed = 0;                // failed runs in the design
  int excluded = 0;              // trajectories dropped because one of their runs failed
  int used = 0;                  // trajectories the estimates are from
};

// `outputs` as returned by run_samples for `design` (a morris_design; also
// checked: one parameter changes per step).  Throws std::invalid_argument on
// mismatched shapes, ancfit::SolverError if fewer than 2 trajectories are
// left.
MorrisResult morris_analyse(const std::vector<ParameterRange>& ranges, const MorrisOptions& options,
                            const Eigen::MatrixXd& design, const std::vector<std::vector<double>>& outputs);

}  // namespace ancfit

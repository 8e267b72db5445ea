// The optimal-design criteria of `ancfit design` (docs/calibration.md,
// "Designing the next run"): the covariance a fit would have after adding
// candidate runs, predicted from Fisher information matrices, and the greedy
// choice of several runs.  Pure linear algebra: no model code (the
// information matrices come from run_design.hpp).
//
// Conventions:
//
// * Information.  F = J^T J of the weighted residuals (1/sigma, sqrt of the
//   case weight) in parameter units; information of independent runs adds.
//   The predicted covariance is C = s2 F^-1 with s2 the fit's variance factor
//   (1 when sigma is given, SSR/(n - p) when estimated: uncertainty.hpp),
//   so that with no new run C is the fit's own linearized covariance.
// * Criteria.  D: log det C (lower is better: the volume of the confidence
//   ellipsoid); A: trace C (lower is better: the sum of the variances, in
//   parameter units, so dominated by the parameter with the largest unit; the
//   per-parameter standard errors sqrt(C_jj) are reported beside it).
// * Conditioning.  F is factored as D F D with D = diag(scale) (|estimate|,
//   1 where 0, as the fit's uncertainty does) so that parameters of very
//   different units (c10 in Pa beside a dimensionless fy_scale) do not lose
//   digits; the criteria are then mapped back exactly (log det C = p log s2
//   - log det(D F D) + 2 sum log d_j).
// * Undetermined.  When the smallest eigenvalue of D F D is not above
//   kDesignEigenvalueTolerance times the largest (a singular value ratio of
//   1e-7: below it the fit's own rank decision would drop a direction), the
//   covariance is unbounded: log det, trace and the standard errors are +inf.
// * Averages (Bayesian design over posterior samples): the D criterion is the
//   mean of log det C over the samples, A the mean of trace C, the standard
//   error sqrt(mean C_jj); any undetermined sample makes the mean +inf.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace ancfit {

inline constexpr double kDesignEigenvalueTolerance = 1e-14;

struct PredictedUncertainty {
  double log_det = 0.0;       // log det C, parameter units
  double trace = 0.0;         // trace C, parameter units
  Eigen::VectorXd std_error;  // sqrt(C_jj)
  bool determined = true;     // false: F singular, everything above +inf
};

// C = s2 F^-1 from one information matrix (p x p, symmetric).  Throws
// std::invalid_argument for a size mismatch or a non-positive scale.
PredictedUncertainty predicted_uncertainty(const Eigen::MatrixXd& information, double variance_factor,
                                           const Eigen::VectorXd& scale);

// The same averaged over samples (one information matrix per sample).
PredictedUncertainty expected_uncertainty(const std::vector<Eigen::MatrixXd>& information, double variance_factor,
                                          const Eigen::VectorXd& scale);

// Ranks 1..n of `values` ascending (lower is better); ties and the order of
// equal values by index; NaN after +inf, both last.
std::vector<int> ascending_ranks(const std::vector<double>& values);

// One step of a greedy design: the candidate added and the criteria of
// the design so far (current runs plus every pick up to this one).
struct GreedyStep {
  int candidate = -1;
  PredictedUncertainty uncertainty;
};

// `count` runs chosen one at a time, each the candidate (not chosen before)
// whose addition gives the smallest mean log det C; ties to the lower index.
// current[s]: the information of the runs done, at sample s;
// candidates[c][s]: candidate c's own information at sample s.  A candidate
// whose information is not finite (its solve failed) is never chosen.  Stops
// early when no candidate is left.  The mean log det over samples is what is
// minimized, so one sample gives the linearized greedy D-optimal design.
std::vector<GreedyStep> greedy_design(const std::vector<Eigen::MatrixXd>& current,
                                      const std::vector<std::vector<Eigen::MatrixXd>>& candidates, int count,
                                      double variance_factor, const Eigen::VectorXd& scale);

}  // namespace ancfit

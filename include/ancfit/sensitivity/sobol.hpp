// Sobol indices (Saltelli et al. 2010 sampling): the Saltelli design and its
// analysis.  The workflow, the determinism, the handling of failed runs and
// the bootstrap intervals: sample_runner.hpp.
//
//   auto design  = saltelli_design(ranges, options);          // N (k + 2) x k
//   auto outputs = run_samples(model, design, run_options);
//   auto indices = sobol_analyse(ranges, options, design, outputs);
#pragma once

#include <Eigen/Core>
#include <vector>

#include "ancfit/sensitivity/sample_runner.hpp"

namespace ancfit {

struct SobolOptions {
  int base_samples = 1024;  // N; a power of 2 keeps the Sobol points balanced
  // Random digital shift (XOR) of the Sobol sequence, per dimension, from this
  // seed; 0 = the unshifted sequence (see saltelli_design).  Also seeds the
  // bootstrap.
  unsigned seed = 1;
  int bootstrap = 500;  // resamples for the *_conf; 0 = none
  double confidence = 0.95;
};

// N (k + 2) x k design in physical units, in blocks of N rows:
// rows [0, N) = A, [N, 2N) = B, [(2 + i) N, (3 + i) N) = AB_i (A with column i
// taken from B).  A and B are the first and last k coordinates of a 2k
// dimensional Sobol sequence (boost::random::sobol, Joe-Kuo directions):
// points 0 .. N-1 digitally shifted, or with seed = 0 the unshifted points
// N .. 2N-1 (clear of the origin).  Either is a balanced net for N = 2^m.
Eigen::MatrixXd saltelli_design(const std::vector<ParameterRange>& ranges, const SobolOptions& options);

// All matrices outputs x parameters, with V the variance of [f_A; f_B]
// (2N values, 1/(2N) normalization):
//   S1_i = mean(f_B (f_ABi - f_A)) / V        (Saltelli et al. 2010)
//   ST_i = mean((f_A - f_ABi)^2) / (2 V)      (Jansen 1999)
// An output with V = 0 (constant) has undefined indices: NaN.
struct SobolResult {
  Eigen::MatrixXd S1, S1_conf;  // first order, bootstrap half-width
  Eigen::MatrixXd ST, ST_conf;  // total, bootstrap half-width
  int failed = 0;               // failed runs in the design
  int excluded = 0;             // base rows j dropped: A_j, B_j or some AB_ij failed
  int used = 0;                 // base rows the estimates are from
};

// `outputs` as returned by run_samples for `design` (a saltelli_design).
// Throws std::invalid_argument on mismatched shapes, ancfit::SolverError if
// fewer than 2 base rows are left.
SobolResult sobol_analyse(const std::vector<ParameterRange>& ranges, const SobolOptions& options,
                          const Eigen::MatrixXd& design, const std::vector<std::vector<double>>& outputs);

}  // namespace ancfit

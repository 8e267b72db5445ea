// Global sensitivity analysis on scalar model outputs: Morris elementary
// effects and Sobol indices (calibration.md §6), independent of the model.
//
// The model is a function from a parameter vector (in the physical units of
// the ranges) to a vector of scalar outputs (max x, max y, misfit, ...).  The
// workflow is always design -> evaluate -> analyse:
//
//   auto design  = saltelli_design(ranges, options);          // N (k + 2) x k
//   auto outputs = run_samples(model, design, run_options);   // one row each
//   auto indices = sobol_analyse(ranges, options, design, outputs);
//
// The three steps are separate so that a caller can store the design, split
// the evaluation over processes (run_samples over a row range [begin, end)
// on each MPI rank, then gather the rows in order) and analyse later.
//
// Determinism: the designs and the bootstrap use their own seeded generators
// and portable integer arithmetic (no std::*_distribution, no std::shuffle),
// and run_samples stores result i at index i, so the same seed gives bitwise
// identical designs, outputs and indices for any thread count, provided the
// model function is pure (its outputs depend only on its arguments; e.g. no
// warm start from whatever run a thread did before).
//
// Failed runs: the model may throw (any exception) or return non-finite
// values; the run is recorded as failed (an empty result).  The analysis
// drops every Morris trajectory / Sobol base row that contains a failed run,
// estimates from the rest and reports both counts.
//
// Confidence intervals ("*_conf"): half-width of a normal-approximation
// bootstrap interval, z * (standard deviation of the bootstrap replicates,
// n - 1 denominator) with z = Phi^-1((1 + confidence) / 2) (1.96 for 0.95),
// as SALib reports them.  Resampling is over Morris trajectories / Sobol base
// rows, with replacement.  bootstrap = 0 disables it (conf = NaN).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace ancfit {

// Uniform range of one parameter, in its physical units; lower < upper.
struct ParameterRange {
  std::string name;
  double lower = 0.0;
  double upper = 1.0;
};

// Parameter vector (size k, physical units) -> outputs (same size every run).
// Called concurrently from several threads: it must be thread-safe.  May
// throw: the run is then recorded as failed.
using ModelFunction = std::function<std::vector<double>(const std::vector<double>& parameters)>;

// ---------------------------------------------------------------------------
// Evaluation

struct SampleRunOptions {
  int threads = 0;       // worker threads; 0 = std::thread::hardware_concurrency()
  bool progress = true;  // "done/total, failed, elapsed, ETA" on stderr
  // Called (serialized, from a worker thread) for each failed run with its row
  // index in `samples` and the reason (the exception's what(), or
  // "non-finite output"), e.g. to write a line to a log.  Optional.
  std::function<void(Eigen::Index row, const std::string& reason)> on_failure;
};

// Evaluates f at every row of `samples` (N x k) on a pool of threads.
// results[i] belongs to row i; it is empty if that run failed (f threw or
// returned a NaN/inf).  `failed`, when not null, receives the number of failed
// runs.
std::vector<std::vector<double>> run_samples(const ModelFunction& f, const Eigen::MatrixXd& samples,
                                             const SampleRunOptions& options = {},
                                             int* failed = nullptr);

// The same for the rows [begin, end) only: results[i] belongs to row
// begin + i.  For splitting a design over processes; concatenating the slices
// in row order gives exactly the result of the full call.
std::vector<std::vector<double>> run_samples(const ModelFunction& f, const Eigen::MatrixXd& samples,
                                             Eigen::Index begin, Eigen::Index end,
                                             const SampleRunOptions& options = {},
                                             int* failed = nullptr);

// ---------------------------------------------------------------------------
// Morris elementary effects (Morris 1991; mu* by Campolongo et al. 2007)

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
                            const Eigen::MatrixXd& design,
                            const std::vector<std::vector<double>>& outputs);

// ---------------------------------------------------------------------------
// Sobol indices (Saltelli et al. 2010 sampling)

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
  int failed = 0;    // failed runs in the design
  int excluded = 0;  // base rows j dropped: A_j, B_j or some AB_ij failed
  int used = 0;      // base rows the estimates are from
};

// `outputs` as returned by run_samples for `design` (a saltelli_design).
// Throws std::invalid_argument on mismatched shapes, ancfit::SolverError if
// fewer than 2 base rows are left.
SobolResult sobol_analyse(const std::vector<ParameterRange>& ranges, const SobolOptions& options,
                          const Eigen::MatrixXd& design,
                          const std::vector<std::vector<double>>& outputs);

// ---------------------------------------------------------------------------
// Internals shared by the estimators (defined in sample_runner.cpp).
namespace gsa_detail {

// Throws ancfit::InputError unless every range is finite with lower < upper.
void check_ranges(const std::vector<ParameterRange>& ranges, const char* method);
// Uniform integer in [0, n) from one 32-bit draw, the same on every platform.
std::size_t uniform_index(std::uint64_t draw, std::size_t n);  // draw < 2^32 (mt19937)
// Phi^-1((1 + confidence) / 2); throws InputError unless 0 < confidence < 1.
double two_sided_z(double confidence);
// Number of outputs (size of the first non-empty result; 0 if none) and, per
// run, whether it is usable (non-empty, that size, all finite).
int usable_runs(const std::vector<std::vector<double>>& outputs, std::vector<char>& usable);
// Sample standard deviation (n - 1) of values.
double sample_std(const std::vector<double>& values);

}  // namespace gsa_detail

}  // namespace ancfit

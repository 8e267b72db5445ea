// The affine-invariant ensemble sampler of Goodman & Weare (2010) with the
// stretch move, updated in the parallel "red-blue" split (Foreman-Mackey et
// al. 2013): the walkers are two halves, each half moved against the other
// one's current positions, so the walkers of a half are evaluated
// concurrently.  Generic: it samples any log density given as a functor
// (`ancfit posterior` gives the log posterior of a fit, posterior.hpp).
//
// Stretch move for walker k of half h: a partner j drawn uniformly from the
// other half, z from g(z) ~ 1/sqrt(z) on [1/a, a] (z = ((a - 1) u + 1)^2 / a),
// the proposal Y = X_j + z (X_k - X_j), accepted with probability
// min(1, z^(d-1) p(Y) / p(X_k)).
//
// Reproducibility: every random number of walker k in iteration i comes
// from its own stream, SplitMix64 seeded by (seed, i, k) (walker_stream), and
// the log density is a function of the point alone, so a run is bitwise the
// same on any number of threads, and a run continued from the state after
// iteration i (a resume) is bitwise the uninterrupted one.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include "ancfit/general/journal.hpp"
#include "ancfit/general/random.hpp"

namespace ancfit {

// The stream of walker `walker` in iteration `iteration` (-1 and below are
// free for the caller, e.g. the initial ball).
SplitMix64 walker_stream(std::uint64_t seed, long iteration, long walker);

// The log density at x: -inf outside its support, NaN where it cannot be
// evaluated (a failed forward solve); the sampler rejects both, and a caller
// can count the failures by the NaNs.  `worker` in [0, threads) names the
// calling thread, for functors that keep per-thread state (a forward model
// each); the value must not depend on it.
using LogDensity = std::function<double(int worker, const Eigen::VectorXd& x)>;

// Evaluates the log density at every row of `points` (the proposals of a
// half-step, or the start).  The default is evaluate_log_density on this
// process's threads; `ancfit posterior` under mpirun gives one that spreads
// the rows over the ranks.  It must return the values the default would,
// bit for bit, on every process that runs the sampler.
using BatchEvaluator =
    std::function<Eigen::VectorXd(const LogDensity& log_density, const Eigen::MatrixXd& points, int threads)>;

struct EnsembleState {
  long iteration = -1;          // the iteration that produced this state; -1: the start
  Eigen::MatrixXd positions;    // walkers x dimension
  Eigen::VectorXd log_density;  // per walker
  std::vector<char> accepted;   // per walker: its move of this iteration was accepted
};

// An iteration's journal record ({"iteration", "positions" (walker-major),
// "log_density", "accepted", "failed"}; docs/journal.md) and back, with the
// forward solves that failed in it: InputError naming the journal and the
// iteration when the record is damaged or out of order.
nlohmann::json journal_record(const EnsembleState& s, long failed);
EnsembleState read_ensemble_state(JournalRecord& record, long expected_iteration, long steps, int walkers,
                                  int parameters, long& failed);

struct EnsembleOptions {
  long steps = 0;  // run up to and including iteration steps - 1
  std::uint64_t seed = 1;
  int threads = 1;                               // walkers of a half evaluated concurrently
  double stretch = 2.0;                          // a of g(z)
  const std::atomic<bool>* interrupt = nullptr;  // set: stop after the current iteration
  BatchEvaluator evaluate_batch;                 // empty: evaluate_log_density on `threads`
};

// Called after each iteration with its state (e.g. to journal it).  If it
// throws, the run stops with that exception.
using IterationCallback = std::function<void(const EnsembleState&)>;

// Advances `state` (the start, iteration -1, or a state after iteration i)
// to iteration steps - 1, calling `after_iteration` after each; returns the
// last state.  Throws std::invalid_argument for an odd number of walkers,
// fewer than 4, a state whose sizes disagree, or a walker whose log density
// is not finite (a start must be inside the support).
EnsembleState advance_ensemble(const LogDensity& log_density, EnsembleState state, const EnsembleOptions& options,
                               const IterationCallback& after_iteration = {});

// Evaluates the log density at every row of `points` on `threads` threads.
Eigen::VectorXd evaluate_log_density(const LogDensity& log_density, const Eigen::MatrixXd& points, int threads);

}  // namespace ancfit

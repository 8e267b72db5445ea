// Bayesian calibration by MCMC (`ancfit posterior`, issue 11 part 1;
// docs/calibration.md "Posterior sampling").
//
// * Likelihood: the fit's Gaussian one.  The FitProblem's residuals are
//   weighted by sqrt(weight)/sigma, so log L = -SSR / (2 s2) with s2 = 1
//   when the tank runs give sigma, and s2 = SSR_opt / (n - p), fixed at the
//   optimum, when they do not (the fit's variance factor: the posterior is
//   then conditional on that residual variance, like the linearized
//   intervals it is compared with).
// * Priors: uniform within each [[parameter]]'s bounds (default), or
//   prior = "normal" with prior_mean, prior_sd (parameter units), truncated
//   to the bounds.  Outside the bounds the posterior is 0: the model is not
//   evaluated there.
// * Coordinates: the walkers move in the optimizer's coordinates (log p for
//   transform = "log"), where the stretch move sees a better-shaped density;
//   the sampled density carries the Jacobian term sum log(dp/dq) so that the
//   prior is the one stated, in p.  Everything written is in p.
// * Start: the fit (run_fit) to the optimum, then the walkers in a ball of
//   ball_scale times the linearized covariance about it, each point redrawn
//   (from its own stream) until it is inside the bounds with a finite
//   posterior.
// * Sampler: ensemble_sampler.hpp, walkers on threads, each thread with its
//   own FitProblem (the forward models keep warm-start state).  Every
//   evaluation warm-starts from the optimum's solution, so a value depends
//   on its point alone: the chains are bitwise the same on any number of
//   threads and after a resume.  Under mpirun the CLI gives an
//   evaluate_batch that spreads each half-step's walkers over the ranks
//   (src/cli/posterior_ranks.hpp): the same chain again.
// * Diagnostics (chain_diagnostics.hpp), after burn-in: acceptance, tau per
//   parameter, ESS = N K / tau, split R-hat.  The run is "too short to
//   trust" when N < 50 tau (emcee's rule), R-hat > 1.01 (Vehtari et al.
//   2021), burn-in < 3 tau, or a tau's window never closed.
#pragma once

#include <Eigen/Core>
#include <array>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "ancfit/fit/ensemble_sampler.hpp"
#include "ancfit/problem/fit_problem.hpp"
#include "ancfit/fit/fit_solve.hpp"

namespace ancfit {

struct PosteriorOptions {
  int walkers = 0;    // 0: max(8, 4 p), even
  long steps = 5000;  // iterations of the ensemble (the demo is trusted from about 4600)
  long burn_in = -1;  // iterations left out of the estimates; -1: steps / 4
  std::uint64_t seed = 1;
  int threads = 2;                               // walkers evaluated concurrently (one FitProblem each)
  double ball_scale = 0.1;                       // the start: this times the linearized standard deviations
  int predictive_samples = 100;                  // samples (thinned evenly) the bands are evaluated at
  bool quiet = false;                            // no progress line
  const std::atomic<bool>* interrupt = nullptr;  // stop after the current iteration
  // How the start and each half-step's proposals are evaluated (empty: on
  // `threads` threads here).  `ancfit posterior` under mpirun spreads them
  // over the ranks; every rank then runs this function alike and gets the
  // same chain, bit for bit.
  BatchEvaluator evaluate_batch;
  // Resuming: the states after iterations 0, 1, ..., m - 1 as journaled, and
  // the failed forward solves of each; the run continues from the last.
  std::vector<EnsembleState> recorded;
  std::vector<long> recorded_failures;
  // Called after each iteration run now, with its failed forward solves
  // (e.g. to journal it).  If it throws, the run stops with that exception.
  std::function<void(const EnsembleState&, long failed)> on_iteration;
};

// The walkers of a problem with p parameters by default.
int default_walkers(int parameters);

struct PosteriorParameter {
  std::string label;
  // Linearized (the fit): estimate, standard error, t-based 95 % interval.
  double estimate = 0, std_error = 0;
  std::array<double, 2> ci95{0, 0};
  // Posterior (after burn-in, parameter units).
  double mean = 0, sd = 0, median = 0, mcse = 0;  // mcse: sd / sqrt(ESS), the mean's Monte-Carlo error
  std::array<double, 2> credible95{0, 0};         // 2.5 % and 97.5 % quantiles
  double tau = 0, ess = 0, rhat = 0;
  bool tau_windowed = false;
};

// Model and predictive quantiles at one marker of one case.
struct PredictiveMarker {
  int case_index = 0;
  double z = 0, x_measured = 0, y_measured = 0;
  double sigma_x = 0, sigma_y = 0;                       // the noise sd of the likelihood (sigma sqrt(s2 / weight))
  std::array<double, 3> x_model{}, y_model{};            // 2.5 %, 50 %, 97.5 % of the model over the samples
  std::array<double, 2> x_predictive{}, y_predictive{};  // 2.5 %, 97.5 % of model + noise
};

struct PosteriorResult {
  FitResult fit;                    // the optimum and its linearization
  std::vector<std::string> labels;  // FitProblem parameter labels
  std::string sigma_convention;     // "given" | "estimated"
  double variance_factor = 1.0;     // s2
  int walkers = 0;
  long steps = 0, burn_in = 0, completed = 0;  // completed: iterations in `states`
  long resumed = 0;                            // iterations taken from the journal
  std::uint64_t seed = 0;
  // After each iteration 0 .. completed-1: the positions in the sampler's
  // coordinates and its log density (with the Jacobian term).
  std::vector<EnsembleState> states;
  long failed_evaluations = 0;  // forward solves that failed while sampling (rejected moves)
  double acceptance = 0;        // after burn-in
  std::vector<PosteriorParameter> parameters;
  bool trusted = false;
  // When not trusted (and not interrupted): a chain length that would be,
  // said in `warnings` with the --resume --steps that extends this chain.
  long suggested_steps = 0;
  std::vector<std::string> warnings;  // "too short to trust: ..." first
  std::vector<PredictiveMarker> predictive;
  int predictive_evaluations = 0, predictive_failures = 0;
  bool interrupted = false;
  double wall_time_s = 0;
};

// The fit of `problem`, then the sampler (resuming from options.recorded).
// InputError for options out of range (walkers odd or < max(4, 2 p), steps
// < 1, burn_in >= steps, threads < 1) and when sigma is to be estimated but
// n - p <= 0; SolverError when no start with a finite posterior is found.
PosteriorResult run_posterior(const FitProblem& problem, const PosteriorOptions& options);

// The walker's position in parameter units, and the log posterior density
// of the parameters (the sampler's less its Jacobian term), up to a constant.
Eigen::VectorXd parameter_values(const FitProblem& problem, const Eigen::VectorXd& internal);
double parameter_log_posterior(const FitProblem& problem, const Eigen::VectorXd& internal, double log_density);

// DIR/chains.csv (header `iteration,walker,log_posterior,<labels>`, the
// iterations from burn_in on, %.17g), DIR/posterior.json, DIR/predictive.csv,
// DIR/report.md, all atomically; then the plots (DIR/plots/, a failure is a
// warning) unless !plots.
void write_posterior_outputs(const FitProblem& problem, const PosteriorResult& result,
                             const std::filesystem::path& directory, bool plots);

}  // namespace ancfit

// Bayesian calibration by MCMC: the log posterior of a fit, the start, the
// sampler on threads, the diagnostics and the predictive bands (posterior.hpp).
#include "ancfit/fit/posterior.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>

#include "ancfit/fit/chain_diagnostics.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/progress_line.hpp"

namespace ancfit {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kNotANumber = std::numeric_limits<double>::quiet_NaN();

// The prior of each free parameter (a per-case one has its [[parameter]]'s).
std::vector<const FitParameterSpec*> parameter_priors(const FitProblem& problem) {
  std::vector<const FitParameterSpec*> priors;
  for (const FreeParameter& p : problem.parameters()) {
    const FitParameterSpec* found = nullptr;
    for (const FitParameterSpec& s : problem.spec().parameters)
      if (s.name == p.name) found = &s;
    priors.push_back(found);
  }
  return priors;
}

// sum log(dp/dq): the density of q when p has the stated density.
double log_jacobian(const FitProblem& problem, const Eigen::VectorXd& internal) {
  double sum = 0.0;
  for (int j = 0; j < problem.num_parameters(); ++j) sum += std::log(problem.internal_derivative(j, internal(j)));
  return sum;
}

// The log posterior in the sampler's coordinates, with one FitProblem per
// thread and every forward solve warm-started from the optimum's solution.
class PosteriorDensity {
 public:
  PosteriorDensity(const FitProblem& problem, int threads, std::vector<Eigen::VectorXd> optimum_solutions,
                   double variance_factor)
      : problem_(problem),
        optimum_solutions_(std::move(optimum_solutions)),
        variance_factor_(variance_factor),
        priors_(parameter_priors(problem)) {
    // The workers read the same files; their meshes are the ones the main
    // problem chose (mesh.elements = "auto" is not chosen again) and each
    // solves its cases in turn (the threads are over walkers).
    FitSpec spec = problem.spec();
    spec.solver.threads = 1;
    for (std::size_t k = 0; k < spec.cases.size(); ++k)
      spec.cases[k].overrides.push_back("mesh.elements=" +
                                        std::to_string(problem.cases()[k].model->base().mesh.elements));
    for (int t = 0; t < threads; ++t) {
      workers_.push_back(std::make_unique<FitProblem>(spec));
      // The fit's estimated discrepancy, not the starting one: the same likelihood.
      if (problem.discrepancy_on()) workers_.back()->set_discrepancy(problem.discrepancy_hyper());
    }
  }

  double log_prior(const Eigen::VectorXd& p) const {
    double sum = 0.0;
    for (int j = 0; j < problem_.num_parameters(); ++j) {
      const FreeParameter& fp = problem_.parameters()[j];
      if (!(p(j) >= fp.lower && p(j) <= fp.upper)) return -kInfinity;  // NaN too
      const FitParameterSpec* s = priors_[j];
      if (s && s->prior == ParameterPrior::Normal) {
        const double u = (p(j) - s->prior_mean) / s->prior_sd;
        sum -= 0.5 * u * u;
      }
    }
    return sum;
  }

  double operator()(int worker, const Eigen::VectorXd& internal) const {
    const Eigen::VectorXd p = parameter_values(problem_, internal);
    const double prior = log_prior(p);
    if (!std::isfinite(prior)) return -kInfinity;
    const FitProblem& w = *workers_[worker];
    for (std::size_t k = 0; k < w.cases().size(); ++k) w.cases()[k].model->set_warm_start(optimum_solutions_[k]);
    // A failed solve is NaN (ensemble_sampler.hpp): rejected, and counted
    // by run_posterior from the values, wherever they were computed.
    Eigen::VectorXd r;
    try {
      w.residuals(std::vector<double>(p.data(), p.data() + p.size()), r, nullptr);
    } catch (const SolverError&) {
      return kNotANumber;
    } catch (const InputError&) {
      return kNotANumber;
    }
    const double ssr = r.squaredNorm();
    if (!std::isfinite(ssr)) return kNotANumber;
    return prior - 0.5 * ssr / variance_factor_ + log_jacobian(problem_, internal);
  }

  // The model of case k at p (for the bands), warm-started as above.
  ForwardEvaluation model(int worker, int k, const Eigen::VectorXd& p) const {
    const FitProblem& w = *workers_[worker];
    w.cases()[k].model->set_warm_start(optimum_solutions_[k]);
    return w.case_model(k, std::vector<double>(p.data(), p.data() + p.size()));
  }

 private:
  const FitProblem& problem_;
  std::vector<Eigen::VectorXd> optimum_solutions_;
  double variance_factor_;
  std::vector<const FitParameterSpec*> priors_;
  std::vector<std::unique_ptr<FitProblem>> workers_;
};

// The ball's covariance in the sampler's coordinates: the linearized one
// mapped by dq/dp; a parameter without a finite variance (not identifiable)
// gets 1 % of its (transformed) bound range, uncorrelated.
Eigen::MatrixXd start_covariance(const FitProblem& problem, const FitResult& fit, const Eigen::VectorXd& q0) {
  const int p = problem.num_parameters();
  Eigen::MatrixXd c(p, p);
  std::vector<bool> finite(p);
  for (int j = 0; j < p; ++j)
    finite[j] = std::isfinite(fit.uncertainty.covariance(j, j)) && fit.uncertainty.covariance(j, j) > 0.0;
  for (int i = 0; i < p; ++i)
    for (int j = 0; j < p; ++j) {
      if (finite[i] && finite[j]) {
        c(i, j) = fit.uncertainty.covariance(i, j) /
                  (problem.internal_derivative(i, q0(i)) * problem.internal_derivative(j, q0(j)));
      } else if (i == j) {
        const FreeParameter& fp = problem.parameters()[j];
        const double range = problem.to_internal(j, fp.upper) - problem.to_internal(j, fp.lower);
        c(i, j) = std::pow(0.01 * range, 2);
      } else {
        c(i, j) = 0.0;
      }
    }
  return c;
}

Eigen::MatrixXd start_factor(const Eigen::MatrixXd& covariance) {
  Eigen::LLT<Eigen::MatrixXd> llt(covariance);
  if (llt.info() == Eigen::Success && llt.matrixL().toDenseMatrix().allFinite()) return llt.matrixL();
  return covariance.diagonal().cwiseSqrt().asDiagonal();  // a singular linearization: its variances alone
}

// The start: every walker in the ball about the optimum, redrawn from its
// own stream (iteration -1 - attempt) until its posterior is finite.
EnsembleState start_ensemble(const LogDensity& density, const BatchEvaluator& evaluate, const Eigen::VectorXd& q0,
                             const Eigen::MatrixXd& factor, int walkers, const PosteriorOptions& options) {
  const int p = static_cast<int>(q0.size());
  EnsembleState s;
  s.positions.resize(walkers, p);
  const auto draw = [&](int k, int attempt) {
    SplitMix64 stream = walker_stream(options.seed, -1 - attempt, k);
    Eigen::VectorXd z(p);
    for (int j = 0; j < p; ++j) z(j) = stream.standard_normal();
    return Eigen::VectorXd(q0 + options.ball_scale * factor * z);
  };
  for (int k = 0; k < walkers; ++k) s.positions.row(k) = draw(k, 0).transpose();
  s.log_density = evaluate(density, s.positions, options.threads);
  for (int k = 0; k < walkers; ++k) {
    for (int attempt = 1; !std::isfinite(s.log_density(k)); ++attempt) {
      if (attempt == 100)
        throw SolverError("posterior: no start for walker " + std::to_string(k) +
                          " with a finite posterior in 100 draws about the optimum (every forward solve failed "
                          "or every draw left the bounds)");
      s.positions.row(k) = draw(k, attempt).transpose();
      s.log_density(k) = density(0, s.positions.row(k).transpose());
    }
  }
  return s;
}

std::string short_number(double value, int digits = 3) {
  std::ostringstream o;
  o.precision(digits);
  o << value;
  return o.str();
}

// A parameter's posterior before it is summarized: none (NaN, null in
// posterior.json), which is what a chain with fewer than 4 iterations after
// burn-in (one interrupted early) reports, rather than zeros.
PosteriorParameter unsummarized() {
  PosteriorParameter s;
  s.mean = s.sd = s.median = s.mcse = s.tau = s.ess = s.rhat = kNotANumber;
  s.credible95 = {kNotANumber, kNotANumber};
  return s;
}

// Diagnostics and summaries after burn-in, the trust decision.
void summarize(const FitProblem& problem, PosteriorResult& r) {
  const int p = problem.num_parameters();
  const long kept = r.completed - r.burn_in;
  const UncertaintyResult& u = r.fit.uncertainty;
  r.parameters.assign(p, unsummarized());
  long accepted = 0, moves = 0;
  for (long i = r.burn_in; i < r.completed; ++i)
    for (char a : r.states[i].accepted) accepted += a, ++moves;
  r.acceptance = moves ? double(accepted) / double(moves) : std::numeric_limits<double>::quiet_NaN();
  for (int j = 0; j < p; ++j) {
    PosteriorParameter& s = r.parameters[j];
    s.label = r.labels[j];
    s.estimate = r.fit.best.values[j];
    s.std_error = u.std_error(j);
    s.ci95 = u.ci95[j];
    if (kept < 4) continue;
    Eigen::MatrixXd series(kept, r.walkers);
    for (long i = 0; i < kept; ++i)
      for (int k = 0; k < r.walkers; ++k)
        series(i, k) = problem.from_internal(j, r.states[r.burn_in + i].positions(k, j));
    std::vector<double> values(series.data(), series.data() + series.size());
    s.mean = series.mean();
    s.sd = std::sqrt((series.array() - s.mean).square().sum() / double(series.size() - 1));
    s.median = quantile(values, 0.5);
    s.credible95 = {quantile(values, 0.025), quantile(values, 0.975)};
    const ParameterChainDiagnostics d = diagnose_chain(s.label, series);
    s.tau = d.tau;
    s.tau_windowed = d.tau_windowed;
    s.ess = double(series.size()) / d.tau;
    s.mcse = s.sd / std::sqrt(s.ess);
    s.rhat = d.rhat;
  }
  // The trust decision (chain_diagnostics.hpp), its reasons first among the warnings.
  std::vector<ParameterChainDiagnostics> diagnostics;
  for (const PosteriorParameter& s : r.parameters) diagnostics.push_back({s.label, s.tau, s.tau_windowed, s.rhat});
  const ChainTrust trust = decide_trust(diagnostics, r.burn_in, r.completed, r.interrupted);
  r.trusted = trust.trusted;
  r.warnings.clear();
  for (const std::string& reason : trust.reasons) r.warnings.push_back("too short to trust: " + reason);
  if (trust.suggested_steps > 0) {
    // The burn-in of the same share, named: a --burn-in given before stays otherwise.
    r.suggested_steps = trust.suggested_steps;
    r.warnings.push_back(
        "about " + std::to_string(trust.suggested_steps) + " iterations (tau up to " + short_number(trust.longest_tau) +
        ") would be long enough: ancfit posterior --resume --steps " + std::to_string(trust.suggested_steps) +
        " --burn-in " + std::to_string(trust.suggested_burn_in) +
        " extends this chain, bitwise as a run of that length from the start");
  }
  if (kept >= 4 && (r.acceptance < 0.1 || r.acceptance > 0.8))
    r.warnings.push_back("acceptance " + short_number(r.acceptance) +
                         " is unusual for the stretch move (0.2-0.5 expected)");
  for (int j = 0; j < p && kept >= 4; ++j) {
    const FreeParameter& fp = problem.parameters()[j];
    const PosteriorParameter& s = r.parameters[j];
    const double near = 0.01 * (fp.upper - fp.lower);
    if (s.credible95[0] - fp.lower < near || fp.upper - s.credible95[1] < near)
      r.warnings.push_back(s.label + ": the 95 % credible interval reaches a bound; the prior's bound shapes it");
  }
  if (r.failed_evaluations > 0)
    r.warnings.push_back(std::to_string(r.failed_evaluations) +
                         " forward solves failed while sampling (those moves were rejected)");
}

// Model and predictive quantiles at every marker from samples thinned evenly.
void predictive_bands(const FitProblem& problem, const PosteriorDensity& density, PosteriorResult& r,
                      const PosteriorOptions& options) {
  const long kept = r.completed - r.burn_in;
  const long available = kept * r.walkers;
  if (available <= 0 || options.predictive_samples <= 0) return;
  const long count = std::min<long>(options.predictive_samples, available);
  std::vector<Eigen::VectorXd> samples;
  for (long i = 0; i < count; ++i) {
    const long flat = (i * available) / count;  // iteration-major
    const EnsembleState& s = r.states[r.burn_in + flat / r.walkers];
    samples.push_back(parameter_values(problem, s.positions.row(flat % r.walkers).transpose()));
  }
  const int cases = static_cast<int>(problem.cases().size());
  std::vector<std::vector<ForwardEvaluation>> models(count, std::vector<ForwardEvaluation>(cases));
  std::vector<char> failed(count, 0);
  Eigen::MatrixXd index(count, 1);
  for (long i = 0; i < count; ++i) index(i, 0) = double(i);
  // evaluate_log_density hands out the rows to the threads; the value is unused.
  evaluate_log_density(
      [&](int worker, const Eigen::VectorXd& row) {
        const long i = static_cast<long>(row(0));
        try {
          for (int k = 0; k < cases; ++k) models[i][k] = density.model(worker, k, samples[i]);
        } catch (const SolverError&) {
          failed[i] = 1;
        } catch (const InputError&) {
          failed[i] = 1;
        }
        return 0.0;
      },
      index, options.threads);
  r.predictive_evaluations = static_cast<int>(count);
  r.predictive_failures = static_cast<int>(std::count(failed.begin(), failed.end(), 1));
  for (int k = 0; k < cases; ++k) {
    const FitCase& fc = problem.cases()[k];
    const double noise_scale = std::sqrt(r.variance_factor / fc.weight);
    for (std::size_t m = 0; m < fc.run.markers.size(); ++m) {
      PredictiveMarker pm;
      pm.case_index = k;
      pm.z = fc.run.markers[m].z;
      pm.x_measured = fc.run.markers[m].x;
      pm.y_measured = fc.run.markers[m].y;
      pm.sigma_x = fc.sigma_x(m) * noise_scale;
      pm.sigma_y = fc.sigma_y(m) * noise_scale;
      std::vector<double> x, y, x_noisy, y_noisy;
      for (long i = 0; i < count; ++i) {
        if (failed[i]) continue;
        // The noise of sample i at marker m from its own stream (far below the walkers' ball streams).
        SplitMix64 stream = walker_stream(options.seed, -1000000 - i, 1000 * k + static_cast<long>(m));
        x.push_back(models[i][k].x(m));
        y.push_back(models[i][k].y(m));
        x_noisy.push_back(x.back() + pm.sigma_x * stream.standard_normal());
        y_noisy.push_back(y.back() + pm.sigma_y * stream.standard_normal());
      }
      pm.x_model = {quantile(x, 0.025), quantile(x, 0.5), quantile(x, 0.975)};
      pm.y_model = {quantile(y, 0.025), quantile(y, 0.5), quantile(y, 0.975)};
      pm.x_predictive = {quantile(x_noisy, 0.025), quantile(x_noisy, 0.975)};
      pm.y_predictive = {quantile(y_noisy, 0.025), quantile(y_noisy, 0.975)};
      r.predictive.push_back(pm);
    }
  }
  if (r.predictive_failures > 0)
    r.warnings.push_back(std::to_string(r.predictive_failures) + " of " + std::to_string(count) +
                         " forward solves for the predictive bands failed; the bands leave them out");
}

}  // namespace

int default_walkers(int parameters) {
  const int walkers = std::max(8, 4 * parameters);
  return walkers + walkers % 2;
}

Eigen::VectorXd parameter_values(const FitProblem& problem, const Eigen::VectorXd& internal) {
  Eigen::VectorXd p(internal.size());
  for (Eigen::Index j = 0; j < internal.size(); ++j) p(j) = problem.from_internal(static_cast<int>(j), internal(j));
  return p;
}

double parameter_log_posterior(const FitProblem& problem, const Eigen::VectorXd& internal, double log_density) {
  return log_density - log_jacobian(problem, internal);
}

// Long by design: the fit, the start (or the journal's last state), the ensemble
// and the diagnostics in the order they depend on each other.
PosteriorResult run_posterior(const FitProblem& problem, const PosteriorOptions& options) {
  const auto began = std::chrono::steady_clock::now();
  const int p = problem.num_parameters();
  PosteriorResult r;
  r.walkers = options.walkers > 0 ? options.walkers : default_walkers(p);
  r.steps = options.steps;
  r.burn_in = options.burn_in >= 0 ? options.burn_in : options.steps / 4;
  r.seed = options.seed;
  if (r.walkers % 2 != 0 || r.walkers < 4 || r.walkers < 2 * p)
    throw InputError("--walkers: expected an even number >= max(4, 2 x parameters) = " +
                     std::to_string(std::max(4, 2 * p)) + ", got " + std::to_string(r.walkers));
  if (options.steps < 1) throw InputError("--steps: expected an integer >= 1, got " + std::to_string(options.steps));
  if (r.burn_in >= options.steps)
    throw InputError("--burn-in: expected fewer iterations than --steps (" + std::to_string(options.steps) + "), got " +
                     std::to_string(r.burn_in));
  if (options.threads < 1) throw InputError("--threads: expected an integer >= 1");
  for (const FreeParameter& fp : problem.parameters()) r.labels.push_back(fp.label);

  // The fit: the optimum, its linearized covariance, its solutions.
  FitOptions fit_options;
  fit_options.quiet = true;
  r.fit = run_fit(problem, fit_options);
  if (!r.fit.best.converged && !options.quiet)
    std::fprintf(stderr, "ancfit: warning: the fit did not converge (%s); sampling from its best point\n",
                 r.fit.best.message.c_str());
  r.sigma_convention = problem.sigma_given() ? "given" : "estimated";
  r.variance_factor = problem.sigma_given() ? 1.0 : r.fit.uncertainty.variance_factor;
  if (!(std::isfinite(r.variance_factor) && r.variance_factor > 0.0))
    throw InputError(problem.spec().source.string() +
                     ": the tank runs give no sigma and the residual variance SSR/(n - p) cannot be estimated "
                     "(n - p = " +
                     std::to_string(r.fit.uncertainty.dof) + ", SSR = " + short_number(r.fit.uncertainty.ssr) +
                     "): give sigma_x, sigma_y in the data");
  problem.reset_warm_starts();
  std::vector<Eigen::VectorXd> optimum_solutions;
  for (int k = 0; k < static_cast<int>(problem.cases().size()); ++k)
    optimum_solutions.push_back(problem.case_model(k, r.fit.best.values).coordinates);
  const PosteriorDensity density(problem, options.threads, optimum_solutions, r.variance_factor);
  const LogDensity log_density = [&density](int worker, const Eigen::VectorXd& q) { return density(worker, q); };
  const BatchEvaluator evaluate =
      options.evaluate_batch ? options.evaluate_batch : BatchEvaluator(evaluate_log_density);

  // The start, or the journal's last state.
  EnsembleState state;
  long failures_before = 0;
  if (!options.recorded.empty()) {
    r.states = options.recorded;
    r.resumed = static_cast<long>(options.recorded.size());
    for (long f : options.recorded_failures) failures_before += f;
    state = r.states.back();
    if (state.positions.rows() != r.walkers || state.positions.cols() != p)
      throw InputError("posterior: the journal's states have " + std::to_string(state.positions.rows()) +
                       " walkers of " + std::to_string(state.positions.cols()) + " parameters, expected " +
                       std::to_string(r.walkers) + " of " + std::to_string(p));
  } else {
    Eigen::VectorXd q0(p);
    for (int j = 0; j < p; ++j) q0(j) = problem.to_internal(j, r.fit.best.values[j]);
    state = start_ensemble(log_density, evaluate, q0, start_factor(start_covariance(problem, r.fit, q0)), r.walkers,
                           options);
  }

  EnsembleOptions e;
  e.steps = options.steps;
  e.seed = options.seed;
  e.threads = options.threads;
  e.interrupt = options.interrupt;
  long failures = 0;  // failed forward solves while sampling: the NaNs among the proposals' values
  e.evaluate_batch = [&](const LogDensity& f, const Eigen::MatrixXd& points, int threads) {
    const Eigen::VectorXd values = evaluate(f, points, threads);
    failures += static_cast<long>(values.array().isNaN().count());
    return values;
  };
  const long to_run = std::max(0L, options.steps - (state.iteration + 1));
  std::unique_ptr<ProgressLine> progress;
  if (!options.quiet && to_run > 0) progress = std::make_unique<ProgressLine>("samples:", to_run * r.walkers);
  long done = 0, failures_seen = 0;
  const auto after = [&](const EnsembleState& s) {
    const long failed_now = failures - failures_seen;
    failures_seen = failures;
    r.states.push_back(s);
    if (options.on_iteration) options.on_iteration(s, failed_now);
    r.failed_evaluations += failed_now;
    ++done;
    if (progress) progress->update(done * r.walkers, r.failed_evaluations);
  };
  state = advance_ensemble(log_density, state, e, after);
  r.failed_evaluations += failures_before;
  r.completed = static_cast<long>(r.states.size());
  r.interrupted = r.completed < options.steps;
  if (r.interrupted && r.burn_in >= r.completed) r.burn_in = r.completed / 4;
  summarize(problem, r);
  predictive_bands(problem, density, r, options);
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  return r;
}

}  // namespace ancfit

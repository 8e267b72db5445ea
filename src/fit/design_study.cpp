// `ancfit design`: the information of the candidate runs on threads, the
// criteria, ranks and the greedy choice (design_study.hpp).  The files it
// writes are in design_report.cpp.
#include "ancfit/fit/design_study.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include "ancfit/problem/fit_problem.hpp"
#include "ancfit/problem/forward_model.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/parallel.hpp"
#include "ancfit/general/progress_line.hpp"
#include "ancfit/general/format.hpp"

namespace ancfit {
namespace {

// Each item is a forward solve with its Jacobian and a p x p matrix kept:
// at most 1e6 of them, checked before the fit too (run_design).
void check_design_size(long runs, long samples) {
  constexpr long kMaxItems = 1000000;
  if (runs * samples > kMaxItems)
    throw InputError("design: " + std::to_string(runs) + " runs x " + std::to_string(samples) +
                     " samples = " + std::to_string(runs * samples) + " forward solves; expected at most " +
                     std::to_string(kMaxItems) + " (fewer candidates or --posterior-samples)");
}

using Clock = std::chrono::steady_clock;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

PredictedUncertainty failed_uncertainty(Eigen::Index p) {
  PredictedUncertainty u;
  u.log_det = u.trace = kNaN;
  u.std_error = Eigen::VectorXd::Constant(p, kNaN);
  u.determined = false;
  return u;
}

}  // namespace

Eigen::MatrixXd run_information(const FitProblem& problem, int case_index, const Case& run_case,
                                const std::vector<double>& values) {
  const FitCase& fc = problem.cases()[case_index];
  // Its own model: a fresh one starts cold, and no other thread touches it.
  const ForwardModel model(run_case, fc.model->parameters(), fc.model->markers(), fc.model->force_table());
  const DerivativeMethod method = problem.spec().solver.jacobian;
  const ForwardEvaluation e = model.evaluate(problem.case_values(case_index, values), true, method);
  const Eigen::Index m = e.x.size();
  const double root_weight = std::sqrt(fc.weight);
  // The rows of FitProblem::case_residuals' Jacobian.
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(2 * m, problem.num_parameters());
  for (Eigen::Index i = 0; i < m; ++i)
    for (std::size_t local = 0; local < fc.parameter_index.size(); ++local) {
      const int j = fc.parameter_index[local];
      jacobian(2 * i, j) = root_weight * e.dx_dp(i, local) / fc.sigma_x(i);
      jacobian(2 * i + 1, j) = root_weight * e.dy_dp(i, local) / fc.sigma_y(i);
    }
  problem.whiten_case(case_index, jacobian);  // with a discrepancy: the run's markers have its case's
  return jacobian.transpose() * jacobian;
}

namespace {

// The study's description of the fit it starts from: labels, estimate,
// scales, s2, the samples and the candidates.
DesignStudy describe_start(const FitProblem& problem, const FitResult& fit, const std::vector<CandidateGrid>& grids,
                           std::vector<DesignCandidate> candidates, const std::vector<std::vector<double>>& samples) {
  const int p = problem.num_parameters();
  DesignStudy study;
  study.name = problem.spec().name;
  study.fit_file = problem.spec().source;
  for (const FreeParameter& fp : problem.parameters()) study.labels.push_back(fp.label);
  study.estimate = Eigen::Map<const Eigen::VectorXd>(fit.best.values.data(), p);
  study.scale = study.estimate.cwiseAbs();
  for (int j = 0; j < p; ++j)
    if (study.scale(j) == 0.0) study.scale(j) = 1.0;
  study.fit_std_error = fit.uncertainty.std_error;
  study.variance_factor = fit.uncertainty.variance_factor;
  // s2 multiplies every predicted covariance alike, so the ranking does not
  // depend on it; one that is 0 (an exact fit, sigma estimated) or +inf
  // (dof <= 0) would make every criterion -inf or +inf and rank nothing.
  if (!(study.variance_factor > 0.0) || !std::isfinite(study.variance_factor)) {
    study.notes.push_back("the fit's variance factor is " + format_significant(study.variance_factor, 4) +
                          " (sigma estimated): the criteria and standard errors are for s2 = 1, relative; the "
                          "ranking does not depend on s2");
    study.variance_factor = 1.0;
  }
  study.sigma_given = problem.sigma_given();
  study.fit_converged = fit.converged();
  study.objective = fit.best.objective;
  study.adequacy = fit.adequacy;
  study.method = samples.empty() ? "linearized" : "posterior";
  study.samples = samples.empty() ? std::vector<std::vector<double>>{fit.best.values} : samples;
  for (const auto& s : study.samples)
    if (static_cast<int>(s.size()) != p) throw std::invalid_argument("evaluate_design: a sample of the wrong size");
  study.grids = grids;
  study.candidates = std::move(candidates);
  return study;
}

// The information of every unit (the fit's cases, then the candidates) at
// every sample, on threads; a failed solve leaves NaN and its reason.
struct InformationTable {
  int n_cases = 0, n_samples = 0;
  std::vector<Eigen::MatrixXd> information;  // unit-major: unit * n_samples + sample
  std::vector<std::string> failure;          // empty where the solve succeeded
  const Eigen::MatrixXd& at(int unit, int s) const { return information[index(unit, s)]; }
  const std::string& why(int unit, int s) const { return failure[index(unit, s)]; }
  std::size_t index(int unit, int s) const { return static_cast<std::size_t>(unit) * n_samples + s; }
};

InformationTable tabulate_information(const FitProblem& problem, DesignStudy& study, const DesignOptions& options) {
  const int p = problem.num_parameters();
  InformationTable table;
  table.n_cases = static_cast<int>(problem.cases().size());
  table.n_samples = static_cast<int>(study.samples.size());
  const int n_units = table.n_cases + static_cast<int>(study.candidates.size());
  const long n_items = static_cast<long>(n_units) * table.n_samples;
  check_design_size(n_units, table.n_samples);
  table.information.resize(static_cast<std::size_t>(n_items));
  table.failure.resize(static_cast<std::size_t>(n_items));
  study.threads = std::max(1, static_cast<int>(std::min<long>(
                                  options.threads > 0 ? options.threads : problem.spec().solver.threads, n_items)));
  std::optional<ProgressLine> progress;
  if (!options.quiet) progress.emplace("design: forward solves", n_items);
  std::atomic<long> done{0}, failed{0};
  parallel_for(n_items, study.threads, [&](int, long item) {
    const int unit = static_cast<int>(item / table.n_samples), s = static_cast<int>(item % table.n_samples);
    const int n_cases = table.n_cases;
    const int k = unit < n_cases ? unit : study.candidates[unit - n_cases].case_index;
    const Case& run_case =
        unit < n_cases ? problem.cases()[k].model->base() : study.candidates[unit - n_cases].run_case;
    try {
      table.information[item] = run_information(problem, k, run_case, study.samples[s]);
    } catch (const SolverError& e) {
      table.failure[item] = e.what();
    } catch (const InputError& e) {  // a sample's values impossible for the case
      table.failure[item] = e.what();
    }
    if (!table.failure[item].empty()) {
      table.information[item] = Eigen::MatrixXd::Constant(p, p, kNaN);
      ++failed;
    }
    const long now_done = ++done;
    if (progress) progress->update(now_done, failed.load());
  });
  study.forward_solves = static_cast<int>(n_items);
  study.failed_solves = static_cast<int>(failed.load());
  return table;
}

// Samples at which a fit case fails carry no current information: dropped
// (with a note); SolverError when none is left.
std::vector<int> kept_samples(const FitProblem& problem, const InformationTable& table, DesignStudy& study) {
  std::vector<int> kept;
  for (int s = 0; s < table.n_samples; ++s) {
    int bad = -1;
    for (int k = 0; k < table.n_cases && bad < 0; ++k)
      if (!table.why(k, s).empty()) bad = k;
    if (bad < 0) {
      kept.push_back(s);
      continue;
    }
    study.notes.push_back("sample " + std::to_string(s + 1) + " dropped: the fit case " + problem.cases()[bad].name +
                          " failed there (" + table.why(bad, s) + ")");
  }
  if (kept.empty())
    throw SolverError(study.method == "linearized"
                          ? "design: the forward solve of a fit case failed at the estimate: " + table.failure[0]
                          : "design: the forward solve of a fit case failed at every posterior sample");
  return kept;
}

// The fit's own information at each kept sample.
std::vector<Eigen::MatrixXd> current_information(const FitProblem& problem, const InformationTable& table,
                                                 const DesignStudy& study, const std::vector<int>& kept) {
  const int p = problem.num_parameters();
  std::vector<Eigen::MatrixXd> current;
  for (int s : kept) {
    Eigen::MatrixXd f = Eigen::MatrixXd::Zero(p, p);
    for (int k = 0; k < table.n_cases; ++k) f += table.at(k, s);
    // With a discrepancy the fit's cases are whitened together (their
    // discrepancies are correlated): their information is the fit's own
    // J^T J, material tests included, not the sum of per-case blocks.  A
    // candidate run is added with its own discrepancy alone (run_information):
    // its correlation with the fit's runs is left out, an approximation of
    // either sign (docs/calibration.md).
    if (problem.discrepancy_on()) {
      problem.reset_warm_starts();
      Eigen::VectorXd r;
      Eigen::MatrixXd j;
      problem.residuals(study.samples[s], r, &j);
      current.push_back(j.transpose() * j);
      continue;
    }
    // The fit's material tests inform it too (their rows are closed form).
    for (int t = 0; t < static_cast<int>(problem.material_tests().size()); ++t) {
      Eigen::VectorXd r;
      Eigen::MatrixXd j;
      problem.material_test_residuals(t, study.samples[s], r, &j);
      f += j.transpose() * j;
    }
    current.push_back(f);
  }
  return current;
}

// Each candidate's expected uncertainty with the fit's runs, its D and A
// ranks; `own` receives each candidate's information at the kept samples.
void rank_candidates(const InformationTable& table, const std::vector<int>& kept,
                     const std::vector<Eigen::MatrixXd>& current, DesignStudy& study,
                     std::vector<std::vector<Eigen::MatrixXd>>& own) {
  const int n_candidates = static_cast<int>(study.candidates.size());
  const Eigen::Index p = study.scale.size();
  own.assign(n_candidates, {});
  study.results.resize(n_candidates);
  std::vector<double> log_det, trace_relative;
  for (int c = 0; c < n_candidates; ++c) {
    DesignCandidateResult& r = study.results[c];
    std::vector<Eigen::MatrixXd> with;
    for (std::size_t i = 0; i < kept.size(); ++i) {
      const int unit = table.n_cases + c;
      const std::string& why = table.why(unit, kept[i]);
      if (!why.empty() && !r.failed) {
        r.failed = true;
        r.failure = why;
      }
      own[c].push_back(table.at(unit, kept[i]));
      with.push_back(current[i] + table.at(unit, kept[i]));
    }
    if (r.failed) {
      r.uncertainty = failed_uncertainty(p);
      r.trace_relative = kNaN;
      for (Eigen::MatrixXd& f : own[c]) f.setConstant(kNaN);
      study.notes.push_back("candidate " + std::to_string(c + 1) + " (" + study.candidates[c].label +
                            ") failed: " + r.failure);
    } else {
      r.uncertainty = expected_uncertainty(with, study.variance_factor, study.scale);
      r.trace_relative = r.uncertainty.std_error.cwiseQuotient(study.scale).squaredNorm();
    }
    log_det.push_back(r.uncertainty.log_det);
    trace_relative.push_back(r.trace_relative);
  }
  // A ranks by the squared standard errors relative to the scales: a raw
  // trace adds Pa^2 to %^2, and the parameter with the largest unit decides.
  const std::vector<int> rank_d = ascending_ranks(log_det), rank_a = ascending_ranks(trace_relative);
  for (int c = 0; c < n_candidates; ++c) study.results[c].rank_d = rank_d[c], study.results[c].rank_a = rank_a[c];
}

// The notes on the study as a whole, and the best candidate per parameter.
void summarize_design(DesignStudy& study) {
  const Eigen::Index p = study.scale.size();
  const int n_candidates = static_cast<int>(study.candidates.size());
  study.best_per_parameter.assign(p, -1);
  for (int j = 0; j < p; ++j)
    for (int c = 0; c < n_candidates; ++c) {
      const double se = study.results[c].uncertainty.std_error(j);
      const int best = study.best_per_parameter[j];
      if (std::isfinite(se) && (best < 0 || se < study.results[best].uncertainty.std_error(j)))
        study.best_per_parameter[j] = c;
    }

  if (!study.fit_converged)
    study.notes.push_back("the fit did not converge: the ranking is at its last point, not at an optimum");
  // The best run at an end of a grid of 3 or more values: the optimum may lie beyond it.
  for (int c = 0; c < n_candidates; ++c) {
    if (study.results[c].rank_d != 1 || study.results[c].failed) continue;
    for (std::size_t g = 0; g < study.grids.size(); ++g) {
      const std::vector<double>& values = study.grids[g].values;
      if (values.size() < 3) continue;
      const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
      const double v = study.candidates[c].values[g];
      if (v == *lo || v == *hi)
        study.notes.push_back("the best candidate by D (" + study.candidates[c].label + ") is at the " +
                              (v == *lo ? "lower" : "upper") + " end of the grid of " + study.grids[g].key + " (" +
                              format_significant(v, 6) + "): a run beyond it may be better still; widen the grid");
    }
  }
  if (!study.current.determined)
    study.notes.push_back(
        "the fit's own runs do not determine every parameter (their information is singular): "
        "only a candidate that determines all of them gets finite criteria");
  if (study.method == "linearized" && study.current.determined)
    for (int j = 0; j < p; ++j) {
      const double a = study.current.std_error(j), b = study.fit_std_error(j);
      if (!(std::abs(a - b) <= 1e-3 * std::abs(b)))
        study.notes.push_back("the current standard error of " + study.labels[j] + " (" + format_significant(a, 4) +
                              ") differs from the fit's (" + format_significant(b, 4) +
                              "): the fit's rank decision dropped a direction the design keeps");
    }
}

}  // namespace

DesignStudy evaluate_design(const FitProblem& problem, const FitResult& fit, const std::vector<CandidateGrid>& grids,
                            std::vector<DesignCandidate> candidates, const std::vector<std::vector<double>>& samples,
                            const DesignOptions& options) {
  const auto started = Clock::now();
  if (options.count < 1) throw InputError("--count: expected an integer >= 1, got " + std::to_string(options.count));
  DesignStudy study = describe_start(problem, fit, grids, std::move(candidates), samples);
  const InformationTable table = tabulate_information(problem, study, options);
  const std::vector<int> kept = kept_samples(problem, table, study);
  const std::vector<Eigen::MatrixXd> current = current_information(problem, table, study, kept);
  study.current = expected_uncertainty(current, study.variance_factor, study.scale);
  std::vector<std::vector<Eigen::MatrixXd>> own;
  rank_candidates(table, kept, current, study, own);
  study.greedy = greedy_design(current, own, options.count, study.variance_factor, study.scale);
  for (std::size_t i = 0; i < study.greedy.size(); ++i)
    study.results[study.greedy[i].candidate].greedy_step = static_cast<int>(i) + 1;
  if (static_cast<int>(study.greedy.size()) < options.count)
    study.notes.push_back("--count " + std::to_string(options.count) + ": only " + std::to_string(study.greedy.size()) +
                          " candidates could be chosen (a run is chosen only when, with the runs before "
                          "it, every parameter is determined: finite log det)");
  summarize_design(study);
  study.wall_time_s = std::chrono::duration<double>(Clock::now() - started).count();
  return study;
}

DesignStudy run_design(const FitSpec& spec, const std::vector<CandidateGrid>& grids,
                       const std::optional<std::filesystem::path>& posterior_directory, int posterior_samples,
                       const DesignOptions& options) {
  const auto started = Clock::now();
  if (options.count < 1) throw InputError("--count: expected an integer >= 1, got " + std::to_string(options.count));
  const FitProblem problem(spec);
  int duplicates = 0;
  std::vector<DesignCandidate> candidates = make_design_candidates(problem, grids, &duplicates);
  std::optional<PosteriorSamples> posterior;
  if (posterior_directory) {
    std::vector<std::string> labels;
    std::vector<bool> positive;
    for (const FreeParameter& fp : problem.parameters()) {
      labels.push_back(fp.label);
      positive.push_back(fp.transform == ParameterTransform::Log);
    }
    posterior = read_posterior_samples(*posterior_directory, labels, positive, posterior_samples);
  }
  check_design_size(static_cast<long>(problem.cases().size() + candidates.size()),
                    posterior ? static_cast<long>(posterior->values.size()) : 1L);
  FitOptions fit_options;
  fit_options.quiet = options.quiet;
  const FitResult fit = run_fit(problem, fit_options);
  if (!options.quiet)
    std::fprintf(
        stderr, "design: %zu candidate runs%s at %s\n", candidates.size(),
        duplicates ? (" (" + std::to_string(duplicates) + " duplicates dropped)").c_str() : "",
        posterior ? (std::to_string(posterior->values.size()) + " posterior samples").c_str() : "the estimate");
  DesignStudy study = evaluate_design(problem, fit, grids, std::move(candidates),
                                      posterior ? posterior->values : std::vector<std::vector<double>>{}, options);
  study.posterior = posterior;
  study.duplicates_removed = duplicates;
  if (duplicates)
    study.notes.push_back(std::to_string(duplicates) +
                          " candidate runs identical to an earlier one (the same case, "
                          "markers and sigma, differing only in name) were listed once");
  if (posterior && posterior->outside_support > 0)
    study.notes.push_back(std::to_string(posterior->outside_support) + " rows of " + posterior->chains.string() +
                          " with log_posterior = -inf (outside the prior's support) skipped");
  if (posterior && posterior->trusted == false)
    study.notes.push_back("WARNING: the chain of " + posterior_directory->string() +
                          " is too short to trust (its posterior.json: trusted = false): its samples may not "
                          "represent the posterior; run ancfit posterior --resume with more --steps first");
  std::error_code error;
  if (posterior && !posterior->fit_file.empty() &&
      std::filesystem::weakly_canonical(posterior->fit_file, error) !=
          std::filesystem::weakly_canonical(spec.source, error))
    study.notes.push_back("WARNING: the chain of " + posterior_directory->string() + " was sampled for " +
                          posterior->fit_file + ", not for " + spec.source.string() +
                          ": the parameters' names agree, the cases and data may not");
  if (posterior && posterior->rows_after_burn_in < posterior_samples)
    study.notes.push_back("--posterior-samples " + std::to_string(posterior_samples) + ": only " +
                          std::to_string(posterior->rows_after_burn_in) + " samples after the burn-in; all used");
  study.wall_time_s = std::chrono::duration<double>(Clock::now() - started).count();
  return study;
}

}  // namespace ancfit

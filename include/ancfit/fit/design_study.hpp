// `ancfit design`: which tank run to do next (docs/calibration.md,
// "Designing the next run").  The fit of a fit file, then for every candidate
// run (design_candidates.hpp) the covariance the fit would have with that run
// added, predicted from the exact Jacobian of the forward model at the
// estimate (design_criteria.hpp), ranked by D (log det) and A (trace), with a
// greedy choice of --count runs; or, with posterior samples
// (posterior_samples.hpp), the criteria averaged over the samples (Bayesian
// D- and A-optimality) instead of taken at the estimate alone.
//
// Every information matrix is one forward solve with derivatives, solved
// cold (from the straight pipe) by a ForwardModel made for it alone: a
// solve's numbers depend on its run and parameter values only, never on
// which thread solved it or what it solved before, so the study is bitwise
// the same on any number of threads, and posterior samples all equal to the
// estimate give the linearized numbers.  The fit cases are re-solved the
// same way for the current information F0 (at the estimate it equals the
// fit's own J^T J up to the warm start's round-off).
#pragma once

#include "ancfit/problem/adequacy.hpp"

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ancfit/fit/design_candidates.hpp"
#include "ancfit/fit/design_criteria.hpp"
#include "ancfit/fit/fit_solve.hpp"
#include "ancfit/problem/fit_spec.hpp"
#include "ancfit/fit/posterior_samples.hpp"

namespace ancfit {

inline constexpr int kDefaultPosteriorSamples = 16;

struct DesignOptions {
  int count = 1;       // runs chosen greedily
  int threads = 0;     // 0: the fit file's solver.threads
  bool quiet = false;  // progress on stderr otherwise
};

struct DesignCandidateResult {
  PredictedUncertainty uncertainty;  // fit runs plus this candidate
  double trace_relative = 0.0;       // sum_j (se_j / scale_j)^2: A without the units
  int rank_d = 0, rank_a = 0;        // 1 = best
  int greedy_step = 0;               // 1.. when --count chose it, 0 otherwise
  bool failed = false;               // a forward solve of it failed
  std::string failure;
};

struct DesignStudy {
  std::string name;
  std::filesystem::path fit_file;
  std::vector<std::string> labels;  // the fit's parameters
  Eigen::VectorXd estimate, scale, fit_std_error;
  double variance_factor = 1.0;
  bool sigma_given = true, fit_converged = false;
  double objective = 0.0;
  AdequacyResult adequacy;  // lack of fit of the fit the design starts from
  std::string method;       // "linearized" | "posterior"
  std::optional<PosteriorSamples> posterior;
  std::vector<std::vector<double>> samples;  // where the information is evaluated
  std::vector<CandidateGrid> grids;
  std::vector<DesignCandidate> candidates;
  int duplicates_removed = 0;
  PredictedUncertainty current;                // the fit's runs alone
  std::vector<DesignCandidateResult> results;  // per candidate
  std::vector<GreedyStep> greedy;
  std::vector<int> best_per_parameter;  // candidate with the smallest se_j (-1: none)
  std::vector<std::string> notes;
  int threads = 1, forward_solves = 0, failed_solves = 0;
  double wall_time_s = 0.0;
};

// J^T J of the weighted residuals of `run_case` with fit case k's markers,
// sigma, weight and parameters (global p x p; zero rows and columns for
// parameters the case does not have), at the global parameter values
// `values`: one cold forward solve with the fit's derivative method.
// Throws SolverError / InputError as ForwardModel::evaluate.
Eigen::MatrixXd run_information(const FitProblem& problem, int case_index, const Case& run_case,
                                const std::vector<double>& values);

// The study given the fit (its best point is the estimate) and the
// candidates made from `grids`: information of the fit cases and of every
// candidate at each of `samples` (empty: at the
// estimate alone, the linearized design), criteria, ranks, the greedy
// choice.  A candidate whose solve fails at some sample is marked failed and
// ranked last; a sample at which a fit case fails is dropped (a note says
// so); no sample left is a SolverError.
DesignStudy evaluate_design(const FitProblem& problem, const FitResult& fit, const std::vector<CandidateGrid>& grids,
                            std::vector<DesignCandidate> candidates, const std::vector<std::vector<double>>& samples,
                            const DesignOptions& options);

// Everything from a fit file: the candidates and the posterior samples are
// checked first (bad input fails before the fit's minutes), then run_fit,
// then evaluate_design.
DesignStudy run_design(const FitSpec& spec, const std::vector<CandidateGrid>& grids,
                       const std::optional<std::filesystem::path>& posterior_directory, int posterior_samples,
                       const DesignOptions& options);

nlohmann::json design_json(const DesignStudy& study);
std::string design_csv(const DesignStudy& study);
std::string design_markdown(const DesignStudy& study);
// DIR/design.json, DIR/design.csv, DIR/report.md, each atomically (DIR
// created); then, when `plots`, DIR/plots/predicted_se.{png,svg} by
// tools/plot_design.py (a failure is a warning).
void write_design(const DesignStudy& study, const std::filesystem::path& directory, bool plots);

}  // namespace ancfit

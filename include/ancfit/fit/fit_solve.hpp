// Calibration: the solution of a FitProblem (fit_problem.hpp) with Ceres
// (trust region, exact Jacobian) or NLopt, seeded multi-start, profile
// likelihood, and the uncertainty and mesh error at the optimum.
#pragma once

#include <Eigen/Core>
#include <array>
#include <atomic>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "ancfit/general/journal.hpp"
#include "ancfit/problem/adequacy.hpp"
#include "ancfit/problem/fit_mesh_error.hpp"
#include "ancfit/problem/fit_problem.hpp"
#include "ancfit/problem/uncertainty.hpp"

namespace ancfit {

struct FitOptimum {
  std::vector<double> values;
  double objective = 0.0;  // sum of squared weighted residuals
  bool converged = false;
  int iterations = 0;
  std::string message;
};

// Where a parameter's estimate sits against the bounds of the fit file
// (within 1e-6 of the range, in the optimizer's coordinates).
enum class AtBound { None, Lower, Upper };
const char* to_string(AtBound);

// The discrepancy at the best point ([discrepancy] model = "gp"): its
// hyperparameters (estimated ones by maximizing the marginal likelihood at
// the parameters, alternating with the GLS fit of the parameters at them,
// until both settle), and its estimate at each case's markers.
struct DiscrepancyResult {
  bool on = false;
  DiscrepancyHyper hyper;
  DiscrepancyBounds bounds;
  int rounds = 0;                               // fits of the parameters after the first
  bool settled = true;                          // the alternation reached its tolerance
  double deviance = 0.0;                        // -2 log marginal likelihood less its constant, at the end
  double amplitude_x = 0.0, amplitude_y = 0.0;  // m: the amplitude times each coordinate's RMS deflection
  bool amplitude_at_max = false;
  bool length_scale_at_lower = false, length_scale_at_upper = false;
  std::vector<EstimatedDiscrepancy> cases;  // per case, in the file order of its markers
  std::vector<std::string> statements;
};

struct FitResult {
  FitOptimum best;
  std::vector<FitOptimum> starts;           // every start of a multistart, in order
  std::vector<FitOptimum> distinct_optima;  // clustered
  // Parameters at a bound are held there for the uncertainty (held), and
  // every interval is clipped to the bounds (interval_clipped says where).
  UncertaintyResult uncertainty;
  std::vector<AtBound> at_bound;       // per parameter
  std::vector<bool> interval_clipped;  // per parameter: ci95 reached past a bound
  AdequacyResult adequacy;             // lack of fit at the best point
  DiscrepancyResult discrepancy;
  Eigen::VectorXd residual;  // weighted, at the best point
  std::vector<double> case_objective, case_objective_x, case_objective_y;
  std::vector<double> material_test_objective;  // per [[material_test]], in file order
  int failed_evaluations = 0;
  // Per case, at the best point: the estimated discretization error of the
  // model at the markers (fit_mesh_error.hpp), in units of sigma (given, or
  // estimated as sqrt(SSR/(n - p)) when the data give none).
  std::vector<CaseMeshError> mesh_error;
  // The model at the best point, computed once, last (the views read it:
  // profiles.csv, result.json's material tests).  Per case at its markers;
  // per [[material_test]] point its nominal stress and free stretch (NaN
  // where the law has no free stretch, which a point the fit evaluated
  // cannot be).
  struct CaseModel {
    Eigen::VectorXd x, y;
  };
  std::vector<CaseModel> case_models;
  struct MaterialTestModel {
    std::vector<double> nominal_stress, lateral_stretch;
  };
  std::vector<MaterialTestModel> material_test_models;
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

// One start of a multistart as a journal keeps it: its optimum and the
// forward solves it rejected (summed into FitResult::failed_evaluations).
struct FinishedStart {
  FitOptimum optimum;
  int failed_evaluations = 0;
};
// Its journal record ({"start", "values", "objective", "converged",
// "iterations", "message", "failed_evaluations"}; docs/journal.md) and back:
// InputError naming the journal and the start when the record is damaged.
nlohmann::json journal_record(int start, const FinishedStart& s);
std::pair<int, FinishedStart> read_finished_start(JournalRecord& record, int starts, int parameters);

struct FitOptions {
  bool quiet = false;
  bool profile_likelihood = false;
  int profile_points = 11;
  const std::atomic<bool>* interrupt = nullptr;  // set by a signal handler: stop, keep the best
  // Resuming: starts already finished, by index (0: the fit file's initial
  // values, then the seeded points), taken as they are instead of solved.
  const std::map<int, FinishedStart>* finished_starts = nullptr;
  // Called after each start solved now and not interrupted (e.g. to journal
  // it).  If it throws, the fit stops with that exception.
  std::function<void(int start, const FinishedStart& finished)> on_start;
};

// The number of starts of a fit: 1 + solver.multistart.
int fit_start_count(const FitProblem& problem);

// Every start, and the analysis after them, begins with cold forward solves
// (FitProblem::reset_warm_starts): a start's result depends on its start
// point alone, so a fit resumed with finished_starts ends bitwise as the
// uninterrupted one.  NLopt's stochastic algorithms are seeded per start
// (solver.seed and the start's index) for the same reason.
// With options.interrupt set, the starts not begun are left out (those in
// finished_starts are still taken) and the result is marked interrupted.
FitResult run_fit(const FitProblem& problem, const FitOptions& options);

// Start `index` alone (0 <= index < fit_start_count), exactly as run_fit
// solves it, with the forward solves it rejected: for running the starts
// elsewhere (e.g. on other MPI processes) and handing them to run_fit as
// finished_starts.  Prints no "start i of N" line; options.on_start is not
// called.
FinishedStart solve_fit_start(const FitProblem& problem, int index, const FitOptions& options);

// Objective split and uncertainty at given values (also used after a fit).
void analyse_at(const FitProblem& problem, const std::vector<double>& values, FitResult& result);

}  // namespace ancfit

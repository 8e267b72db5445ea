// The optimizers: Ceres (trust region on the residual vector, exact
// Jacobian) and NLopt (on the objective, exact gradient for LD_*), seeded
// multi-start, and the uncertainty analysis at the optimum.
#include "ancfit/fit/fit_solve.hpp"

#include <ceres/ceres.h>
#include <Eigen/Cholesky>
#include <nlopt.hpp>

#include <boost/random/sobol.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <sstream>

#include "ancfit/general/errors.hpp"
#include "ancfit/general/format.hpp"

namespace ancfit {
namespace {

using Clock = std::chrono::steady_clock;

struct Log {
  explicit Log(bool be_quiet) : quiet(be_quiet) {}
  bool quiet;
  Clock::time_point start = Clock::now();
  std::mutex mutex;
  std::atomic<int> failures{0};
  std::string first_failure;  // why the first solve failed: said when every start fails
  void failure(const std::string& what) {
    ++failures;
    std::lock_guard<std::mutex> lock(mutex);
    if (first_failure.empty()) first_failure = what;
    if (quiet) return;
    std::fprintf(stderr, "  rejected step: %s\n", what.c_str());
  }
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - start).count(); }
};

// One tank run as a Ceres residual block over its own parameters (1-D
// blocks in the optimizer's transformed coordinates).
class CaseCost final : public ceres::CostFunction {
 public:
  CaseCost(const FitProblem& problem, int k, Log& log) : problem_(problem), k_(k), log_(log) {
    const FitCase& fc = problem.cases()[k];
    set_num_residuals(2 * static_cast<int>(fc.run.markers.size()));
    for (std::size_t i = 0; i < fc.parameter_index.size(); ++i) mutable_parameter_block_sizes()->push_back(1);
  }

  bool Evaluate(double const* const* internal, double* residuals, double** jacobians) const override {
    const FitCase& fc = problem_.cases()[k_];
    std::vector<double> p(problem_.num_parameters(), 0.0);
    for (std::size_t i = 0; i < fc.parameter_index.size(); ++i) {
      const int j = fc.parameter_index[i];
      p[j] = problem_.from_internal(j, internal[i][0]);
    }
    Eigen::VectorXd r;
    Eigen::MatrixXd jacobian;
    try {
      problem_.case_residuals(k_, p, r, jacobians ? &jacobian : nullptr);
    } catch (const std::exception& error) {
      log_.failure("case '" + fc.name + "': " + error.what());
      return false;  // Ceres shrinks the trust region and tries again
    }
    Eigen::Map<Eigen::VectorXd>(residuals, r.size()) = r;
    if (jacobians) {
      for (std::size_t i = 0; i < fc.parameter_index.size(); ++i) {
        if (!jacobians[i]) continue;
        const int j = fc.parameter_index[i];
        const double chain = problem_.internal_derivative(j, internal[i][0]);
        for (Eigen::Index row = 0; row < r.size(); ++row) jacobians[i][row] = jacobian(row, j) * chain;
      }
    }
    return true;
  }

 private:
  const FitProblem& problem_;
  int k_;
  Log& log_;
};

// One material test as a Ceres residual block over the free material
// parameters (material_parameter_index), in the optimizer's coordinates.
class MaterialTestCost final : public ceres::CostFunction {
 public:
  MaterialTestCost(const FitProblem& problem, int t, Log& log) : problem_(problem), t_(t), log_(log) {
    set_num_residuals(static_cast<int>(problem.material_tests()[t].data.points.size()));
    for (std::size_t i = 0; i < problem.material_parameter_index().size(); ++i)
      mutable_parameter_block_sizes()->push_back(1);
  }

  bool Evaluate(double const* const* internal, double* residuals, double** jacobians) const override {
    const std::vector<int>& index = problem_.material_parameter_index();
    // The other parameters do not enter the material: any value will do.
    std::vector<double> p(problem_.num_parameters(), 0.0);
    for (int j = 0; j < problem_.num_parameters(); ++j) p[j] = problem_.parameters()[j].initial;
    for (std::size_t i = 0; i < index.size(); ++i) p[index[i]] = problem_.from_internal(index[i], internal[i][0]);
    Eigen::VectorXd r;
    Eigen::MatrixXd jacobian;
    try {
      problem_.material_test_residuals(t_, p, r, jacobians ? &jacobian : nullptr);
    } catch (const std::exception& error) {
      log_.failure(std::string("material test: ") + error.what());
      return false;
    }
    Eigen::Map<Eigen::VectorXd>(residuals, r.size()) = r;
    if (jacobians) {
      for (std::size_t i = 0; i < index.size(); ++i) {
        if (!jacobians[i]) continue;
        const double chain = problem_.internal_derivative(index[i], internal[i][0]);
        for (Eigen::Index row = 0; row < r.size(); ++row) jacobians[i][row] = jacobian(row, index[i]) * chain;
      }
    }
    return true;
  }

 private:
  const FitProblem& problem_;
  int t_;
  Log& log_;
};

// Every row at once (FitProblem::residuals) over every parameter: with a
// discrepancy the cases' rows are whitened together, so they are one block.
class AllRowsCost final : public ceres::CostFunction {
 public:
  AllRowsCost(const FitProblem& problem, Log& log) : problem_(problem), log_(log) {
    set_num_residuals(problem.num_residuals());
    for (int j = 0; j < problem.num_parameters(); ++j) mutable_parameter_block_sizes()->push_back(1);
  }

  bool Evaluate(double const* const* internal, double* residuals, double** jacobians) const override {
    std::vector<double> p(problem_.num_parameters());
    for (int j = 0; j < problem_.num_parameters(); ++j) p[j] = problem_.from_internal(j, internal[j][0]);
    Eigen::VectorXd r;
    Eigen::MatrixXd jacobian;
    try {
      problem_.residuals(p, r, jacobians ? &jacobian : nullptr);
    } catch (const std::exception& error) {
      log_.failure(error.what());
      return false;
    }
    Eigen::Map<Eigen::VectorXd>(residuals, r.size()) = r;
    if (jacobians)
      for (int j = 0; j < problem_.num_parameters(); ++j) {
        if (!jacobians[j]) continue;
        const double chain = problem_.internal_derivative(j, internal[j][0]);
        for (Eigen::Index row = 0; row < r.size(); ++row) jacobians[j][row] = jacobian(row, j) * chain;
      }
    return true;
  }

 private:
  const FitProblem& problem_;
  Log& log_;
};

class Progress final : public ceres::IterationCallback {
 public:
  Progress(Log& log, const std::atomic<bool>* interrupt) : log_(log), interrupt_(interrupt) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (!log_.quiet)
      std::fprintf(stderr, "  iteration %3d  objective %.6e  |step| %.2e  elapsed %.1f s\n", s.iteration, 2.0 * s.cost,
                   s.step_norm, log_.elapsed());
    // Stop with the last accepted iterate as a usable solution (SOLVER_ABORT
    // would make Ceres call it unusable and lose it).
    if (interrupt_ && interrupt_->load()) return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    return ceres::SOLVER_CONTINUE;
  }

 private:
  Log& log_;
  const std::atomic<bool>* interrupt_;
};

// The robust loss of [solver] loss for one residual block (null: least
// squares); the problem takes ownership.
ceres::LossFunction* make_loss(const FitSolverSpec& s) {
  switch (s.loss) {
    case RobustLoss::Huber:
      return new ceres::HuberLoss(s.loss_scale > 0 ? s.loss_scale : kHuberDefaultScale);
    case RobustLoss::Cauchy:
      return new ceres::CauchyLoss(s.loss_scale > 0 ? s.loss_scale : kCauchyDefaultScale);
    case RobustLoss::None:
      break;
  }
  return nullptr;
}

// `fixed` >= 0 holds that parameter at its start value (profile likelihood).
FitOptimum solve_ceres(const FitProblem& problem, const std::vector<double>& start, Log& log, const FitOptions& options,
                       int fixed = -1) {
  const FitSolverSpec& s = problem.spec().solver;
  const int p = problem.num_parameters();
  std::vector<double> internal(p);
  for (int j = 0; j < p; ++j) internal[j] = problem.to_internal(j, start[j]);
  ceres::Problem::Options problem_options;
  ceres::Problem ceres_problem(problem_options);
  if (problem.discrepancy_on()) {
    std::vector<double*> blocks;
    for (int j = 0; j < p; ++j) blocks.push_back(&internal[j]);
    ceres_problem.AddResidualBlock(new AllRowsCost(problem, log), make_loss(s), blocks);
  }
  for (int k = 0; k < static_cast<int>(problem.cases().size()) && !problem.discrepancy_on(); ++k) {
    std::vector<double*> blocks;
    for (int j : problem.cases()[k].parameter_index) blocks.push_back(&internal[j]);
    ceres_problem.AddResidualBlock(new CaseCost(problem, k, log), make_loss(s), blocks);
  }
  for (int t = 0; t < static_cast<int>(problem.material_tests().size()) && !problem.discrepancy_on(); ++t) {
    std::vector<double*> blocks;
    for (int j : problem.material_parameter_index()) blocks.push_back(&internal[j]);
    ceres_problem.AddResidualBlock(new MaterialTestCost(problem, t, log), make_loss(s), blocks);
  }
  for (int j = 0; j < p; ++j) {
    if (!ceres_problem.HasParameterBlock(&internal[j])) continue;
    if (j == fixed) {
      ceres_problem.SetParameterBlockConstant(&internal[j]);
      continue;
    }
    ceres_problem.SetParameterLowerBound(&internal[j], 0, problem.to_internal(j, problem.parameters()[j].lower));
    ceres_problem.SetParameterUpperBound(&internal[j], 0, problem.to_internal(j, problem.parameters()[j].upper));
  }
  ceres::Solver::Options solver_options;
  solver_options.trust_region_strategy_type =
      s.trust_region == TrustRegion::Dogleg ? ceres::DOGLEG : ceres::LEVENBERG_MARQUARDT;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = s.max_iterations;
  solver_options.function_tolerance = s.tolerances.function;
  solver_options.gradient_tolerance = s.tolerances.gradient;
  solver_options.parameter_tolerance = s.tolerances.parameter;
  solver_options.num_threads = s.threads;
  solver_options.logging_type = ceres::SILENT;
  Progress progress(log, options.interrupt);
  solver_options.callbacks.push_back(&progress);
  solver_options.update_state_every_iteration = true;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &ceres_problem, &summary);
  FitOptimum out;
  out.values.resize(p);
  for (int j = 0; j < p; ++j) out.values[j] = problem.from_internal(j, internal[j]);
  out.objective = 2.0 * summary.final_cost;
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  // A start whose very first forward solve fails leaves Ceres with no cost.
  if (summary.termination_type == ceres::FAILURE || !summary.IsSolutionUsable())
    out.objective = std::numeric_limits<double>::infinity();
  out.iterations = static_cast<int>(summary.iterations.size());
  out.message = summary.message;
  return out;
}

struct NloptData {
  const FitProblem* problem = nullptr;
  Log* log = nullptr;
  const FitOptions* options = nullptr;
  int evaluations = 0;
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_values;
  nlopt::opt* opt = nullptr;
};

double nlopt_objective(unsigned n, const double* internal, double* gradient, void* raw) {
  auto& d = *static_cast<NloptData*>(raw);
  const FitProblem& problem = *d.problem;
  std::vector<double> p(n);
  for (unsigned j = 0; j < n; ++j) p[j] = problem.from_internal(static_cast<int>(j), internal[j]);
  ++d.evaluations;
  if (d.options->interrupt && d.options->interrupt->load() && d.opt) d.opt->force_stop();
  Eigen::VectorXd r;
  Eigen::MatrixXd jacobian;
  try {
    problem.residuals(p, r, gradient ? &jacobian : nullptr);
  } catch (const std::exception& error) {
    d.log->failure(error.what());
    if (gradient) std::fill(gradient, gradient + n, 0.0);
    return 1e300;  // a failed solve is a very bad point, not a crash
  }
  const double objective = r.squaredNorm();
  if (gradient) {
    const Eigen::VectorXd g = 2.0 * jacobian.transpose() * r;
    for (unsigned j = 0; j < n; ++j) gradient[j] = g(j) * problem.internal_derivative(static_cast<int>(j), internal[j]);
  }
  if (objective < d.best) d.best = objective, d.best_values = p;
  if (!d.log->quiet && d.evaluations % 10 == 0)
    std::fprintf(stderr, "  evaluation %4d  objective %.6e (best %.6e)  elapsed %.1f s\n", d.evaluations, objective,
                 d.best, d.log->elapsed());
  return objective;
}

FitOptimum solve_nlopt(const FitProblem& problem, const std::vector<double>& start, Log& log,
                       const FitOptions& options) {
  const FitSolverSpec& s = problem.spec().solver;
  const unsigned n = static_cast<unsigned>(problem.num_parameters());
  nlopt::opt opt(s.nlopt_algorithm.c_str(), n);
  std::vector<double> lower(n), upper(n), x(n);
  for (unsigned j = 0; j < n; ++j) {
    lower[j] = problem.to_internal(static_cast<int>(j), problem.parameters()[j].lower);
    upper[j] = problem.to_internal(static_cast<int>(j), problem.parameters()[j].upper);
    x[j] = problem.to_internal(static_cast<int>(j), start[j]);
  }
  opt.set_lower_bounds(lower);
  opt.set_upper_bounds(upper);
  NloptData data;
  data.problem = &problem;
  data.log = &log;
  data.options = &options;
  data.opt = &opt;
  opt.set_min_objective(nlopt_objective, &data);
  opt.set_xtol_rel(s.tolerances.xtol_rel);
  opt.set_ftol_rel(s.tolerances.ftol_rel);
  opt.set_maxeval(10 * s.max_iterations);
  if (s.nlopt_algorithm == "G_MLSL_LDS") {
    nlopt::opt local(s.local_algorithm.c_str(), n);
    local.set_xtol_rel(s.tolerances.local_xtol_rel);
    local.set_ftol_rel(s.tolerances.local_ftol_rel);
    opt.set_local_optimizer(local);
  }
  FitOptimum out;
  double value = 0.0;
  try {
    const nlopt::result result = opt.optimize(x, value);
    out.converged = result > 0;
    out.message = std::string("nlopt: ") + nlopt_result_to_string(static_cast<nlopt_result>(result));
  } catch (const std::exception& error) {
    out.message = std::string("nlopt stopped: ") + error.what();
  }
  out.values = data.best_values.empty() ? start : data.best_values;
  out.objective = data.best;
  out.iterations = data.evaluations;
  return out;
}

// Seeded quasi-random starts inside the bounds (Sobol' points in the
// optimizer's coordinates); the first start is the fit file's initial values.
std::vector<std::vector<double>> starts(const FitProblem& problem) {
  const int p = problem.num_parameters();
  std::vector<std::vector<double>> out;
  std::vector<double> initial;
  for (const auto& fp : problem.parameters()) initial.push_back(fp.initial);
  out.push_back(initial);
  const int extra = problem.spec().solver.multistart;
  if (extra == 0) return out;
  boost::random::sobol engine(p);
  engine.discard(static_cast<std::uintmax_t>(problem.spec().solver.seed) * p);
  const double scale = 1.0 / (static_cast<double>(engine.max()) + 1.0);
  for (int i = 0; i < extra; ++i) {
    std::vector<double> point(p);
    for (int j = 0; j < p; ++j) {
      const double u = (static_cast<double>(engine()) + 0.5) * scale;
      const double lo = problem.to_internal(j, problem.parameters()[j].lower);
      const double hi = problem.to_internal(j, problem.parameters()[j].upper);
      point[j] = problem.from_internal(j, lo + u * (hi - lo));
    }
    out.push_back(point);
  }
  return out;
}

bool same_optimum(const FitProblem& problem, const FitOptimum& a, const FitOptimum& b) {
  for (int j = 0; j < problem.num_parameters(); ++j) {
    const double lo = problem.to_internal(j, problem.parameters()[j].lower);
    const double hi = problem.to_internal(j, problem.parameters()[j].upper);
    const double d = std::abs(problem.to_internal(j, a.values[j]) - problem.to_internal(j, b.values[j]));
    if (d > 1e-3 * (hi - lo)) return false;
  }
  return true;
}

// Profile likelihood (Raue et al. 2009): each parameter on a grid over
// +-4 standard errors (clipped to its bounds; the whole range when it is
// not identifiable), the others re-optimized from the best point; the 95 %
// interval is where the objective rises by less than chi2_1(0.95) = 3.841
// (times the variance factor when sigma is estimated).  A flat profile
// means the parameter is not identifiable.
void profile_likelihood(const FitProblem& problem, const FitOptions& options, Log& log, FitResult& result) {
  const double threshold = 3.841458820694124 * result.uncertainty.variance_factor;
  const int points = std::max(options.profile_points, 3);
  for (int j = 0; j < problem.num_parameters(); ++j) {
    const FreeParameter& fp = problem.parameters()[j];
    const double estimate = result.best.values[j], se = result.uncertainty.std_error(j);
    double lo = fp.lower, hi = fp.upper;
    if (std::isfinite(se)) lo = std::max(lo, estimate - 4.0 * se), hi = std::min(hi, estimate + 4.0 * se);
    FitResult::Profile profile;
    profile.parameter = j;
    for (int k = 0; k < points; ++k) {
      std::vector<double> start = result.best.values;
      start[j] = lo + (hi - lo) * k / (points - 1);
      if (!log.quiet) std::fprintf(stderr, "profile %s = %.6g\n", fp.label.c_str(), start[j]);
      const FitOptimum o = solve_ceres(problem, start, log, options, j);
      profile.values.push_back(start[j]);
      profile.objective.push_back(o.objective);
    }
    // Interval: linear interpolation of the crossings on each side of the best point.
    const double best = result.best.objective;
    profile.interval = {lo, hi};
    for (int k = 0; k + 1 < points; ++k) {
      const double a = profile.objective[k] - best - threshold, b = profile.objective[k + 1] - best - threshold;
      if (!(std::isfinite(a) && std::isfinite(b)) || (a > 0.0) == (b > 0.0)) continue;
      const double crossing = profile.values[k] + (profile.values[k + 1] - profile.values[k]) * a / (a - b);
      if (crossing <= estimate)
        profile.interval[0] = crossing, profile.bounded_below = true;
      else if (!profile.bounded_above)
        profile.interval[1] = crossing, profile.bounded_above = true;
    }
    result.profiles.push_back(profile);
  }
}

// Each parameter against its bounds, in the optimizer's coordinates.
std::vector<AtBound> bound_sides(const FitProblem& problem, const std::vector<double>& values) {
  std::vector<AtBound> sides;
  for (int j = 0; j < problem.num_parameters(); ++j) {
    const FreeParameter& fp = problem.parameters()[j];
    const double lo = problem.to_internal(j, fp.lower), hi = problem.to_internal(j, fp.upper);
    const double q = problem.to_internal(j, values[j]), tolerance = 1e-6 * (hi - lo);
    sides.push_back(q <= lo + tolerance ? AtBound::Lower : q >= hi - tolerance ? AtBound::Upper : AtBound::None);
  }
  return sides;
}

std::string held_note(const FreeParameter& fp, double value, AtBound side) {
  const std::string bound = format_significant(side == AtBound::Lower ? fp.lower : fp.upper, 6);
  return fp.label + " = " + format_significant(value, 6) + " is at its " + to_string(side) + " bound " + bound +
         ": the data pull it " + (side == AtBound::Lower ? "below" : "past") +
         " the bound, so it is held there, with no interval of its own; the other parameters' "
         "uncertainty is computed as for " +
         fp.label + " fixed at " + bound + ", and their estimates may be biased by making up for it.  If " + bound +
         " is not a physical limit, widen the bound; if it is, the model or the data miss something "
         "(a run that belongs to another case, or physics the fit does not free).";
}

// No interval past a bound: each ci95 clipped to [lower, upper].
void clip_intervals(const FitProblem& problem, UncertaintyResult& u, FitResult& result) {
  result.interval_clipped.assign(problem.num_parameters(), false);
  for (int j = 0; j < problem.num_parameters(); ++j) {
    const FreeParameter& fp = problem.parameters()[j];
    auto& ci = u.ci95[j];
    if (!std::isfinite(ci[0]) || !std::isfinite(ci[1])) continue;
    if (ci[0] < fp.lower || ci[1] > fp.upper) result.interval_clipped[j] = true;
    ci = {std::max(ci[0], fp.lower), std::min(ci[1], fp.upper)};
    if (result.interval_clipped[j])
      u.statements.push_back("The 95 % interval of " + fp.label + " reaches its " +
                             (ci[0] <= fp.lower ? "lower bound " + format_significant(fp.lower, 6)
                                                : "upper bound " + format_significant(fp.upper, 6)) +
                             " and is clipped there; a linearized interval is not reliable that near a "
                             "bound (fit --profile-likelihood gives one that is).");
  }
}

// The residuals of each case along the pipe (by depth), for the lack-of-fit
// tests: in sigma when given, in metres otherwise (the weight divided out).
AdequacyInput adequacy_input(const FitProblem& problem, const Eigen::VectorXd& r,
                             const std::vector<AtBound>& at_bound) {
  AdequacyInput in;
  in.sigma_given = problem.sigma_given();
  // The free ones: a parameter held at a bound is fixed; a discrepancy's
  // estimated settings are fitted to the same residuals.
  in.parameters = 0;
  for (AtBound side : at_bound) in.parameters += side == AtBound::None;
  if (problem.discrepancy_on()) in.parameters += problem.discrepancy_bounds().estimated();
  in.level = problem.spec().adequacy.level;
  int case_rows = 0, shared = 0;
  for (const FitCase& fc : problem.cases()) case_rows += 2 * static_cast<int>(fc.run.markers.size());
  for (const FreeParameter& fp : problem.parameters()) shared += fp.case_index < 0 ? 1 : 0;
  Eigen::Index row = 0;
  for (int k = 0; k < static_cast<int>(problem.cases().size()); ++k) {
    const FitCase& fc = problem.cases()[k];
    const Eigen::Index n = static_cast<Eigen::Index>(fc.run.markers.size());
    std::vector<Eigen::Index> order(n);
    for (Eigen::Index i = 0; i < n; ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](Eigen::Index a, Eigen::Index b) { return fc.run.markers[a].z < fc.run.markers[b].z; });
    AdequacyCase c;
    c.name = fc.name;
    c.x.resize(n);
    c.y.resize(n);
    const double unweight = 1.0 / std::sqrt(fc.weight);
    for (Eigen::Index i = 0; i < n; ++i) {
      c.x(i) = r(row + 2 * order[i]) * unweight;
      c.y(i) = r(row + 2 * order[i] + 1) * unweight;
    }
    int own = 0;
    for (const FreeParameter& fp : problem.parameters()) own += fp.case_index == k ? 1 : 0;
    c.parameter_share = own + (case_rows > 0 ? shared * 2.0 * n / case_rows : 0.0);
    row += 2 * n;
    in.cases.push_back(std::move(c));
  }
  for (const FitMaterialTest& test : problem.material_tests()) {
    const Eigen::Index n = static_cast<Eigen::Index>(test.data.points.size());
    in.other_ssr += r.segment(row, n).squaredNorm() / test.weight;
    in.other_rows += static_cast<int>(n);
    row += n;
  }
  return in;
}

}  // namespace

namespace {

// The discrepancy's hyperparameters in the optimizer's coordinates: the
// amplitude as it is (a fraction), the length scale in log, the correlation
// between cases as it is.
struct HyperObjective {
  const FitProblem* problem = nullptr;
  Eigen::MatrixXd rows;               // the cases' weighted standardized residuals, then their Jacobian
  Eigen::MatrixXd other_information;  // the material tests' J^T J (no discrepancy)
  DiscrepancyHyper fixed;
  int evaluations = 0;
};

// The estimated ones of `h` in the optimizer's coordinates (hyper_from's inverse).
std::vector<double> hyper_coordinates(const DiscrepancyBounds& b, const DiscrepancyHyper& h) {
  std::vector<double> x;
  if (b.estimate_amplitude) x.push_back(h.amplitude);
  if (b.estimate_length_scale) x.push_back(std::log(h.length_scale));
  if (b.estimate_case_correlation) x.push_back(h.case_correlation);
  return x;
}

DiscrepancyHyper hyper_from(const DiscrepancyBounds& b, const DiscrepancyHyper& fixed, const double* x) {
  DiscrepancyHyper h = fixed;
  int i = 0;
  if (b.estimate_amplitude) h.amplitude = x[i++];
  if (b.estimate_length_scale) h.length_scale = std::exp(x[i++]);
  if (b.estimate_case_correlation) h.case_correlation = x[i++];
  return h;
}

// -2 log of the restricted marginal likelihood less its constant:
//   |L^-1 e|^2 + log det C + log det(J^T C^-1 J).
// The last (REML) term: without it the likelihood ignores that the
// parameters were fitted to the same residuals and sets the amplitude too
// small (the parameters absorb what the discrepancy cannot be told from).
// A tiny ridge, relative to each diagonal entry, keeps an undetermined
// combination (c10 - c01) from sending it to -inf.
double hyper_deviance(unsigned, const double* x, double*, void* raw) {
  auto& d = *static_cast<HyperObjective*>(raw);
  ++d.evaluations;
  const FitProblem& problem = *d.problem;
  const DiscrepancyHyper h = hyper_from(problem.discrepancy_bounds(), d.fixed, x);
  const Whitening w = make_whitening(problem.discrepancy_layout(), h);
  Eigen::MatrixXd rows = d.rows;
  apply_whitening(problem.discrepancy_layout(), w, rows);
  const Eigen::Index p = rows.cols() - 1;
  Eigen::MatrixXd information = d.other_information;
  information.noalias() += rows.rightCols(p).transpose() * rows.rightCols(p);
  // Relative to each diagonal entry (the parameters' units differ by 1e4).
  information.diagonal() = (information.diagonal().array() * (1.0 + 1e-12) + 1e-300).matrix();
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(information);
  return rows.col(0).squaredNorm() + w.log_det + ldlt.vectorD().array().abs().log().sum();
}

// The cases' rows of case_residuals (not whitened) with their Jacobian, at
// `values`: column 0 the residuals, then one column per parameter.
Eigen::MatrixXd case_rows(const FitProblem& problem, const std::vector<double>& values) {
  const int p = problem.num_parameters();
  int n = 0;
  for (const FitCase& fc : problem.cases()) n += 2 * static_cast<int>(fc.run.markers.size());
  Eigen::MatrixXd rows(n, 1 + p);
  Eigen::Index row = 0;
  for (int k = 0; k < static_cast<int>(problem.cases().size()); ++k) {
    Eigen::VectorXd r;
    Eigen::MatrixXd j;
    problem.case_residuals(k, values, r, &j);
    rows.block(row, 0, r.size(), 1) = r;
    rows.block(row, 1, r.size(), p) = j;
    row += r.size();
  }
  return rows;
}

// The restricted likelihood's data at `values`: the cases' rows and the
// material tests' information.
HyperObjective hyper_objective(const FitProblem& problem, const std::vector<double>& values) {
  HyperObjective data;
  data.problem = &problem;
  data.fixed = problem.discrepancy_hyper();
  data.rows = case_rows(problem, values);
  data.other_information = Eigen::MatrixXd::Zero(problem.num_parameters(), problem.num_parameters());
  for (int t = 0; t < static_cast<int>(problem.material_tests().size()); ++t) {
    Eigen::VectorXd r;
    Eigen::MatrixXd j;
    problem.material_test_residuals(t, values, r, &j);
    data.other_information += j.transpose() * j;
  }
  return data;
}

// The estimated hyperparameters at `values` (BOBYQA on the restricted
// marginal likelihood: one forward solve with derivatives per case, then
// milliseconds).
DiscrepancyHyper estimate_hyper(const FitProblem& problem, const std::vector<double>& values, double& deviance) {
  const DiscrepancyBounds& b = problem.discrepancy_bounds();
  HyperObjective data = hyper_objective(problem, values);
  std::vector<double> x, lower, upper;
  const auto add = [&](double start, double lo, double hi) {
    x.push_back(std::clamp(start, lo + 0.02 * (hi - lo), hi - 0.02 * (hi - lo)));  // off the bounds to begin
    lower.push_back(lo);
    upper.push_back(hi);
  };
  const DiscrepancyHyper& now = data.fixed;
  if (b.estimate_amplitude) add(now.amplitude, 0.0, b.max_amplitude);
  if (b.estimate_length_scale)
    add(std::log(now.length_scale), std::log(b.length_scale_lower), std::log(b.length_scale_upper));
  if (b.estimate_case_correlation) add(now.case_correlation, 0.0, b.max_case_correlation);
  nlopt::opt opt(nlopt::LN_BOBYQA, static_cast<unsigned>(x.size()));
  opt.set_lower_bounds(lower);
  opt.set_upper_bounds(upper);
  opt.set_min_objective(hyper_deviance, &data);
  opt.set_xtol_abs(1e-7);
  opt.set_ftol_abs(1e-9);
  opt.set_maxeval(2000);
  double value = 0.0;
  try {
    opt.optimize(x, value);
  } catch (const std::exception&) {
    value = hyper_deviance(static_cast<unsigned>(x.size()), x.data(), nullptr, &data);  // where NLopt stopped
  }
  deviance = value;
  return hyper_from(b, data.fixed, x.data());
}

// The largest change between two hyperparameter sets, as a fraction of its
// range (log range for the length scale).
double hyper_change(const DiscrepancyBounds& b, const DiscrepancyHyper& a, const DiscrepancyHyper& c) {
  double change = 0.0;
  if (b.estimate_amplitude) change = std::max(change, std::abs(a.amplitude - c.amplitude) / b.max_amplitude);
  if (b.estimate_length_scale)
    change = std::max(change, std::abs(std::log(a.length_scale / c.length_scale)) /
                                  std::log(b.length_scale_upper / b.length_scale_lower));
  if (b.estimate_case_correlation)
    change = std::max(change, std::abs(a.case_correlation - c.case_correlation) / b.max_case_correlation);
  return change;
}

std::string millimetres(double metres) { return format_significant(1000.0 * metres, 3) + " mm"; }

// The discrepancy's part of the result at the best point: its estimate per
// case and the sentences.
void describe_discrepancy(const FitProblem& problem, const std::vector<double>& values, FitResult& result) {
  DiscrepancyResult& d = result.discrepancy;
  const DiscrepancyBounds& b = problem.discrepancy_bounds();
  const DiscrepancyLayout& layout = problem.discrepancy_layout();
  d.on = true;
  d.hyper = problem.discrepancy_hyper();
  d.bounds = b;
  d.amplitude_x = d.hyper.amplitude * layout.scale_x;
  d.amplitude_y = d.hyper.amplitude * layout.scale_y;
  const double tolerance = 1e-3;
  d.amplitude_at_max = b.estimate_amplitude && d.hyper.amplitude >= (1.0 - tolerance) * b.max_amplitude;
  d.length_scale_at_lower =
      b.estimate_length_scale && std::log(d.hyper.length_scale / b.length_scale_lower) < tolerance;
  d.length_scale_at_upper =
      b.estimate_length_scale && std::log(b.length_scale_upper / d.hyper.length_scale) < tolerance;
  // data - model in the layout's order, then the estimate back to each case's file order.
  const std::size_t n = layout.size();
  Eigen::VectorXd rx(n), ry(n);
  std::vector<ForwardEvaluation> models;
  for (int k = 0; k < static_cast<int>(problem.cases().size()); ++k) models.push_back(problem.case_model(k, values));
  for (std::size_t i = 0; i < n; ++i) {
    const int k = layout.case_of[i];
    const Eigen::Index m = layout.marker[i];
    rx(i) = problem.cases()[k].run.markers[m].x - models[k].x(m);
    ry(i) = problem.cases()[k].run.markers[m].y - models[k].y(m);
  }
  const EstimatedDiscrepancy joint = estimate_discrepancy(layout, d.hyper, rx, ry);
  d.cases.assign(problem.cases().size(), {});
  for (std::size_t k = 0; k < problem.cases().size(); ++k) {
    const Eigen::Index m = static_cast<Eigen::Index>(problem.cases()[k].run.markers.size());
    d.cases[k] = {Eigen::VectorXd::Zero(m), Eigen::VectorXd::Zero(m), Eigen::VectorXd::Zero(m),
                  Eigen::VectorXd::Zero(m)};
  }
  for (std::size_t i = 0; i < n; ++i) {
    EstimatedDiscrepancy& c = d.cases[layout.case_of[i]];
    const Eigen::Index m = layout.marker[i];
    const Eigen::Index at = static_cast<Eigen::Index>(i);
    c.x(m) = joint.x(at), c.y(m) = joint.y(at), c.x_sd(m) = joint.x_sd(at), c.y_sd(m) = joint.y_sd(at);
  }
  const char* kernel =
      problem.spec().discrepancy.kernel == DiscrepancyKernel::Matern52 ? "Matern 5/2" : "squared exponential";
  std::ostringstream s;
  s << "Discrepancy: a Gaussian process (" << kernel << ") along the pipe, amplitude "
    << format_significant(100.0 * d.hyper.amplitude, 3) << " % of the RMS deflection (x " << millimetres(d.amplitude_x)
    << ", y " << millimetres(d.amplitude_y) << ")" << (b.estimate_amplitude ? "" : " (fixed)") << ", length scale "
    << format_significant(d.hyper.length_scale, 3) << " m" << (b.estimate_length_scale ? "" : " (fixed)")
    << ", correlation between cases " << format_significant(d.hyper.case_correlation, 3)
    << (b.estimate_case_correlation || problem.cases().size() < 2 ? "" : " (fixed)");
  if (b.estimated() > 0)
    s << "; estimated by the restricted marginal likelihood (" << d.rounds << (d.rounds == 1 ? " round" : " rounds")
      << " of refitting the parameters" << (d.settled ? "" : ", NOT settled") << ")";
  s << ".  The parameters' intervals include it.";
  d.statements = {s.str()};
  if (d.amplitude_at_max)
    d.statements.push_back(
        "WARNING: the amplitude is at its upper bound (max_amplitude = " + format_significant(b.max_amplitude, 3) +
        "): the discrepancy is as large as allowed and may absorb what the parameters should "
        "explain; free more physics (compare --variant) rather than raising the bound.");
  if (d.length_scale_at_lower)
    d.statements.push_back("The length scale is at its lower bound " + format_significant(b.length_scale_lower, 3) +
                           " m: the discrepancy is as rough as the markers allow, which is noise rather than a "
                           "model error; the sigmas may be too small.");
  if (d.length_scale_at_upper)
    d.statements.push_back("The length scale is at its upper bound " + format_significant(b.length_scale_upper, 3) +
                           " m: the discrepancy is one smooth shape over the whole pipe, the kind the parameters "
                           "also make, so the two are confounded and the intervals widen for it.");
  if (!d.settled)
    d.statements.push_back("WARNING: the alternation of hyperparameters and parameters did not settle in " +
                           std::to_string(d.rounds) + " rounds: the estimates are those of the last round.");
  HyperObjective at = hyper_objective(problem, values);
  std::vector<double> x = hyper_coordinates(b, d.hyper);
  x.push_back(0.0);  // never read: hyper_from reads only the estimated ones
  d.deviance = hyper_deviance(static_cast<unsigned>(x.size() - 1), x.data(), nullptr, &at);
  if (b.estimated() > 0)
    d.statements.push_back(
        "The starts' objectives (distinct_optima) are at the starting discrepancy settings; "
        "the objective and everything else at the estimated ones.");
}

}  // namespace

const char* to_string(AtBound side) {
  switch (side) {
    case AtBound::Lower:
      return "lower";
    case AtBound::Upper:
      return "upper";
    case AtBound::None:
      break;
  }
  return "none";
}

// Long by design: the objective per case, the bounds held, the log transform of
// the linearization and its mapping back, on one residual and Jacobian.
void analyse_at(const FitProblem& problem, const std::vector<double>& values, FitResult& result) {
  Eigen::VectorXd r;
  Eigen::MatrixXd jacobian;
  problem.residuals(values, r, &jacobian);
  result.residual = r;
  result.case_objective.clear();
  result.case_objective_x.clear();
  result.case_objective_y.clear();
  Eigen::Index row = 0;
  for (const FitCase& fc : problem.cases()) {
    double x = 0.0, y = 0.0;
    for (std::size_t i = 0; i < fc.run.markers.size(); ++i, row += 2)
      x += r(row) * r(row), y += r(row + 1) * r(row + 1);
    result.case_objective.push_back(x + y);
    result.case_objective_x.push_back(x);
    result.case_objective_y.push_back(y);
  }
  result.material_test_objective.clear();
  for (const FitMaterialTest& test : problem.material_tests()) {
    const Eigen::Index n = static_cast<Eigen::Index>(test.data.points.size());
    result.material_test_objective.push_back(r.segment(row, n).squaredNorm());
    row += n;
  }
  result.at_bound = bound_sides(problem, values);
  UncertaintyInput in;
  for (int j = 0; j < problem.num_parameters(); ++j)
    if (result.at_bound[j] != AtBound::None) {
      in.held.push_back(j);
      in.held_notes.push_back(held_note(problem.parameters()[j], values[j], result.at_bound[j]));
    }
  in.jacobian = jacobian;
  in.residual = r;
  in.estimate = Eigen::Map<const Eigen::VectorXd>(values.data(), values.size());
  for (const auto& fp : problem.parameters()) in.names.push_back(fp.label);
  in.sigma_given = problem.sigma_given();
  // Parameters fitted in log p are linearized in log p as well: the interval
  // exp(log p +- t se_log) is asymmetric in p, as the likelihood of a scale
  // parameter is (UncertaintyInput::log_scale).
  for (const FreeParameter& fp : problem.parameters()) in.log_scale.push_back(fp.transform == ParameterTransform::Log);
  result.adequacy = assess_adequacy(adequacy_input(problem, r, result.at_bound));
  in.model_rejected = !result.adequacy.adequate;
  UncertaintyResult u = analyse_uncertainty(in);
  clip_intervals(problem, u, result);
  result.uncertainty = u;
}

namespace {

// Ceres reports failed starts through glog as well; we log them ourselves.
void quiet_glog() {
  static const bool quiet = [] {
    FLAGS_minloglevel = 2;
    return true;
  }();
  (void)quiet;
}

// Start `index` of `start_points`, from cold forward solves (the one code
// path of run_fit and solve_fit_start).
FitOptimum solve_start(const FitProblem& problem, const std::vector<std::vector<double>>& start_points,
                       std::size_t index, Log& log, const FitOptions& options) {
  problem.reset_warm_starts();
  if (problem.spec().solver.backend == FitBackend::Ceres)
    return solve_ceres(problem, start_points[index], log, options);
  // NLopt's own generator (CRS, ISRES, MLSL) is seeded from the clock
  // unless told: a seed per start makes each start reproducible.
  nlopt::srand(static_cast<unsigned long>(problem.spec().solver.seed) * 1000003ul + index);
  return solve_nlopt(problem, start_points[index], log, options);
}

}  // namespace

namespace {

// Hyperparameters and parameters in turn (the first fit, the starts', is
// at the starting hyperparameters): estimate the hyperparameters at the
// best point, refit the parameters from there at them, until the
// hyperparameters move less than kHyperTolerance of their range (log
// range for l): 2 % of the range is well inside their own uncertainty (the
// amplitude from 174 residuals: about 20 %), and a refit for less moves the
// parameters by a small fraction of their standard errors.
constexpr int kMaxDiscrepancyRounds = 20;
constexpr double kHyperTolerance = 2e-2;

void fit_discrepancy(const FitProblem& problem, const FitOptions& options, Log& log, FitResult& result) {
  DiscrepancyResult& d = result.discrepancy;
  d.rounds = 0;
  d.settled = true;
  if (problem.discrepancy_bounds().estimated() == 0) return;
  d.settled = false;
  for (int round = 0; round <= kMaxDiscrepancyRounds; ++round) {
    if (options.interrupt && options.interrupt->load()) return;
    problem.reset_warm_starts();
    double deviance = 0.0;
    const DiscrepancyHyper before = problem.discrepancy_hyper();
    const DiscrepancyHyper hyper = estimate_hyper(problem, result.best.values, deviance);
    // The last allowed round has no refit: keep the settings the best point was fitted at.
    if (round == kMaxDiscrepancyRounds) return;
    problem.set_discrepancy(hyper);
    if (!log.quiet)
      std::fprintf(stderr, "discrepancy: amplitude %.3g, length scale %.3g m, correlation %.3g (deviance %.6g)\n",
                   hyper.amplitude, hyper.length_scale, hyper.case_correlation, deviance);
    if (round > 0 && hyper_change(problem.discrepancy_bounds(), before, hyper) < kHyperTolerance) {
      d.settled = true;
      return;
    }
    problem.reset_warm_starts();
    const FitOptimum refit = problem.spec().solver.backend == FitBackend::Ceres
                                 ? solve_ceres(problem, result.best.values, log, options)
                                 : solve_nlopt(problem, result.best.values, log, options);
    ++d.rounds;
    if (std::isfinite(refit.objective)) result.best = refit;
  }
}

}  // namespace

int fit_start_count(const FitProblem& problem) { return 1 + problem.spec().solver.multistart; }

FinishedStart solve_fit_start(const FitProblem& problem, int index, const FitOptions& options) {
  quiet_glog();
  problem.reset_discrepancy();
  const auto start_points = starts(problem);
  if (index < 0 || index >= static_cast<int>(start_points.size()))
    throw std::out_of_range("solve_fit_start: start " + std::to_string(index) + " of " +
                            std::to_string(start_points.size()));
  Log log(options.quiet);
  FinishedStart out;
  out.optimum = solve_start(problem, start_points, static_cast<std::size_t>(index), log, options);
  out.failed_evaluations = log.failures.load();
  return out;
}

namespace {

// FitResult::case_models and material_test_models at the best point.
void model_at_best(const FitProblem& problem, FitResult& result) {
  for (int k = 0; k < static_cast<int>(problem.cases().size()); ++k) {
    const ForwardEvaluation model = problem.case_model(k, result.best.values);
    result.case_models.push_back({model.x, model.y});
  }
  if (problem.material_tests().empty()) return;
  const MaterialSpec material = problem.material_at(result.best.values);
  for (const FitMaterialTest& test : problem.material_tests()) {
    FitResult::MaterialTestModel& m = result.material_test_models.emplace_back();
    for (const MaterialTestPoint& p : test.data.points) {
      double stress = NAN, lateral = NAN;
      try {
        const HomogeneousStress h = homogeneous_stress(material, test.data.test, p.stretch);
        stress = h.nominal_stress, lateral = h.lateral_stretch;
      } catch (const SolverError&) {}
      m.nominal_stress.push_back(stress);
      m.lateral_stretch.push_back(lateral);
    }
  }
}

// The analysis at the best point: the discrepancy's hyperparameters (when
// modelled), the uncertainty, and each case's mesh error there.
void analyse_best_point(const FitProblem& problem, const FitOptions& options, Log& log, FitResult& result) {
  result.mesh_error.clear();
  if (problem.discrepancy_on()) fit_discrepancy(problem, options, log, result);
  problem.reset_warm_starts();  // the same analysis whichever start ran last
  analyse_at(problem, result.best.values, result);
  if (problem.discrepancy_on()) describe_discrepancy(problem, result.best.values, result);
  result.best.objective = result.residual.squaredNorm();
  // The discretization error per case at the best point, in sigma (the
  // estimated one when the data give none).
  const double sigma_unit = problem.sigma_given() ? 1.0 : std::sqrt(result.uncertainty.variance_factor);
  for (int k = 0; k < static_cast<int>(problem.cases().size()); ++k) {
    const FitCase& fc = problem.cases()[k];
    CaseMeshError error = case_mesh_error(fc.model->case_at(problem.case_values(k, result.best.values)),
                                          fc.model->force_table(), fc.model->markers(), fc.sigma_x, fc.sigma_y);
    // Residuals are sqrt(w) (model - data): the estimated noise of case k is
    // sqrt(s2 / w_k) metres.
    if (!problem.sigma_given())
      error.max_sigma =
          sigma_unit > 0.0 && std::isfinite(sigma_unit) ? error.max_m * std::sqrt(fc.weight) / sigma_unit : NAN;
    result.mesh_error.push_back(error);
  }
}

}  // namespace

FitResult run_fit(const FitProblem& problem, const FitOptions& options) {
  quiet_glog();
  problem.reset_discrepancy();  // every run from the same hyperparameters
  Log log(options.quiet);
  FitResult result;
  const auto start_points = starts(problem);
  const auto stopped = [&] { return options.interrupt && options.interrupt->load(); };
  int earlier_failures = 0;  // of the starts taken from options.finished_starts
  for (std::size_t i = 0; i < start_points.size(); ++i) {
    const int index = static_cast<int>(i);
    FitOptimum optimum;
    const FinishedStart* known = nullptr;
    if (options.finished_starts) {
      const auto it = options.finished_starts->find(index);
      if (it != options.finished_starts->end()) known = &it->second;
    }
    if (known) {
      optimum = known->optimum;
      earlier_failures += known->failed_evaluations;
    } else if (stopped() && !result.starts.empty()) {
      continue;  // interrupted: the starts not begun are left out (finished ones are still taken)
    } else {
      if (!options.quiet && start_points.size() > 1)
        std::fprintf(stderr, "start %zu of %zu\n", i + 1, start_points.size());
      const int failures_before = log.failures.load();
      optimum = solve_start(problem, start_points, i, log, options);
      if (!stopped() && options.on_start) options.on_start(index, {optimum, log.failures.load() - failures_before});
    }
    result.starts.push_back(optimum);
    if (result.starts.size() == 1 || optimum.objective < result.best.objective) result.best = optimum;
  }
  if (stopped()) result.interrupted = true;
  for (const FitOptimum& o : result.starts) {
    bool known = false;
    for (FitOptimum& d : result.distinct_optima)
      if (same_optimum(problem, o, d)) {
        known = true;
        if (o.objective < d.objective) d = o;
      }
    if (!known) result.distinct_optima.push_back(o);
  }
  std::sort(result.distinct_optima.begin(), result.distinct_optima.end(),
            [](const FitOptimum& a, const FitOptimum& b) { return a.objective < b.objective; });
  if (!std::isfinite(result.best.objective))
    throw SolverError("fit: every start failed (forward solves did not converge at the starting values" +
                      (log.first_failure.empty() ? std::string() : "; the first: " + log.first_failure) + ")");
  analyse_best_point(problem, options, log, result);
  // mesh.elements = "auto" was decided at the starting values; a mesh that
  // misses its tolerance at the optimum is chosen again there and the fit
  // repeated from the optimum (issue 23: the demo's 16 elements gave 0.234
  // sigma at the optimum).  Twice at most: each round only grows a mesh.
  for (int round = 0; round < 2 && !stopped() && problem.rechoose_auto_meshes(result.best.values, result.mesh_error);
       ++round) {
    problem.reset_warm_starts();
    const FitOptimum refit = solve_start(problem, {result.best.values}, 0, log, options);
    if (std::isfinite(refit.objective)) result.best = refit;
    analyse_best_point(problem, options, log, result);
  }
  // Interrupted (during the starts or after them): the best point now,
  // without the minutes of profiles; profiles cut short would be too narrow.
  const auto interrupted = [&] { return options.interrupt && options.interrupt->load(); };
  if (options.profile_likelihood && !interrupted()) profile_likelihood(problem, options, log, result);
  if (interrupted()) {
    result.interrupted = true;
    result.profiles.clear();
  }
  model_at_best(problem, result);
  result.failed_evaluations = earlier_failures + log.failures.load();
  result.wall_time_s = log.elapsed();
  return result;
}

nlohmann::json journal_record(int start, const FinishedStart& s) {
  return {{"start", start},
          {"values", exact_doubles(s.optimum.values)},
          {"objective", exact_double(s.optimum.objective)},
          {"converged", s.optimum.converged},
          {"iterations", s.optimum.iterations},
          {"message", s.optimum.message},
          {"failed_evaluations", s.failed_evaluations}};
}

std::pair<int, FinishedStart> read_finished_start(JournalRecord& record, int starts, int parameters) {
  const int start = record.index("start", starts);
  const std::string& where = record.where();
  FinishedStart s;
  s.optimum.values = record.exact_doubles("values");
  if (static_cast<int>(s.optimum.values.size()) != parameters)
    throw InputError(where + ": " + std::to_string(s.optimum.values.size()) + " values for " +
                     std::to_string(parameters) + " parameters");
  s.optimum.objective = record.exact_double("objective");
  // A field of the wrong type is a damaged journal, named as such.
  const nlohmann::json& r = record.fields();
  // The counts checked before get<int>(): a float out of int's range (1e300) would be cast past it.
  const auto count = [&](const char* key) {
    return !r.contains(key) || is_integer_in(r[key], 0, std::numeric_limits<int>::max());
  };
  try {
    if (!count("iterations") || !count("failed_evaluations")) throw InputError("count");
    s.optimum.converged = r.value("converged", false);
    s.optimum.iterations = r.value("iterations", 0);
    s.optimum.message = r.value("message", std::string());
    s.failed_evaluations = r.value("failed_evaluations", 0);
  } catch (const std::exception&) {
    throw InputError(where +
                     ": expected converged (true/false), iterations, failed_evaluations "
                     "(integers >= 0) and message (text): the journal is damaged; run with --force to start over");
  }
  return {start, s};
}

}  // namespace ancfit

// Evaluating a design of the study on a thread pool, and the Morris and Sobol
// drivers: design -> evaluate -> analyse.
#include <algorithm>

#include "ancfit/general/errors.hpp"
#include "ancfit/sensitivity/sensitivity_study.hpp"
#include "ancfit/sensitivity/warm_samples.hpp"
#include "sensitivity/study_support.hpp"

namespace ancfit {
using namespace study_detail;

std::vector<std::vector<double>> evaluate_design(const SensitivityStudy& study, const Eigen::MatrixXd& design,
                                                 Eigen::Index begin, Eigen::Index end, const StudyRunOptions& options,
                                                 std::vector<FailedRun>* failures) {
  SampleRunOptions run;
  run.threads = options.threads;
  run.progress = options.progress;
  run.finished = options.finished;
  run.on_run = options.on_run;
  std::vector<FailedRun> found;
  run.on_failure = [&](Eigen::Index row, const std::string& reason) {
    std::vector<double> values(static_cast<std::size_t>(design.cols()));
    for (Eigen::Index c = 0; c < design.cols(); ++c) values[static_cast<std::size_t>(c)] = design(row, c);
    found.push_back({row, study.physical(values), reason});
  };
  std::vector<std::vector<double>> results;
  if (options.warm_start) {
    // The plan is made from the whole design, so that a slice [begin, end)
    // (MPI) and a resumed study start each row from the same parent.
    const WarmModelFunction f = [&study](const std::vector<double>& row, const Eigen::VectorXd* start,
                                         Eigen::VectorXd* state) {
      return study.outputs_from(study.physical(row), start, state);
    };
    results = run_samples_warm(f, design, plan_warm_starts(design), begin, end, run);
  } else {
    const ModelFunction f = [&study](const std::vector<double>& row) { return study.outputs(study.physical(row)); };
    results = run_samples(f, design, begin, end, run);
  }
  std::sort(found.begin(), found.end(), [](const FailedRun& a, const FailedRun& b) { return a.row < b.row; });
  if (failures) failures->insert(failures->end(), found.begin(), found.end());
  return results;
}

namespace {

template <typename Analyse>
void analyse_or_explain(GlobalStudy& out, const char* method, const Analyse& analyse) {
  try {
    analyse();
  } catch (const SolverError& error) {
    // The analyses' own messages may already name the method ("morris: only 0 of 2 ...").
    const std::string what = error.what(), prefix = std::string(method) + ": ";
    std::string message = (what.rfind(prefix, 0) == 0 ? what : prefix + what) + "; " +
                          std::to_string(out.failures.size()) + " of " + std::to_string(out.runs) + " runs failed";
    if (!out.failures.empty()) message += " (first: " + out.failures.front().reason + ")";
    throw SolverError(message);
  }
}

template <typename Result>
Result run_global(const SensitivityStudy& study, const decltype(Result::options)& options, const StudyRunOptions& run) {
  const auto start = Clock::now();
  Result out;
  out.options = options;
  out.seed = options.seed;
  out.design = study_design(study, options);
  out.outputs = evaluate_design(study, out.design, 0, out.design.rows(), run, &out.failures);
  out.runs = static_cast<int>(out.design.rows());
  out.warm_start = run.warm_start;
  out.threads = resolved_threads(run.threads, static_cast<std::size_t>(out.runs));
  analyse_study(study, out);
  out.wall_time_s = seconds_since(start);
  return out;
}

}  // namespace

Eigen::MatrixXd study_design(const SensitivityStudy& study, const MorrisOptions& options) {
  return morris_design(study.sampling_ranges("morris"), options);
}

Eigen::MatrixXd study_design(const SensitivityStudy& study, const SobolOptions& options) {
  return saltelli_design(study.sampling_ranges("sobol"), options);
}

void analyse_study(const SensitivityStudy& study, MorrisStudy& out) {
  out.runs = static_cast<int>(out.design.rows());
  analyse_or_explain(out, "morris", [&] {
    out.indices = morris_analyse(study.sampling_ranges("morris"), out.options, out.design, out.outputs);
  });
}

void analyse_study(const SensitivityStudy& study, SobolStudy& out) {
  out.runs = static_cast<int>(out.design.rows());
  analyse_or_explain(out, "sobol", [&] {
    out.indices = sobol_analyse(study.sampling_ranges("sobol"), out.options, out.design, out.outputs);
  });
}

MorrisStudy run_morris(const SensitivityStudy& study, const MorrisOptions& options, const StudyRunOptions& run) {
  return run_global<MorrisStudy>(study, options, run);
}

SobolStudy run_sobol(const SensitivityStudy& study, const SobolOptions& options, const StudyRunOptions& run) {
  return run_global<SobolStudy>(study, options, run);
}

}  // namespace ancfit

// Global sensitivity analysis on scalar model outputs, independent of the
// model (calibration.md §6): this file evaluates a design; morris.hpp and
// sobol.hpp make the designs and analyse the outputs.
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
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "ancfit/general/journal.hpp"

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

// What one run gave: its outputs, or (reason not empty) why it failed.
struct SampleOutcome {
  std::vector<double> outputs;
  std::string reason;
};
// A run's journal record ({"run", "outputs"} or {"run", "failed": reason};
// docs/journal.md) and back: InputError naming the journal and the run when
// the record is damaged or has another count of outputs (`outputs` 0: any
// number but none).
nlohmann::json journal_record(Eigen::Index row, const SampleOutcome& outcome);
std::pair<Eigen::Index, SampleOutcome> read_sample_outcome(JournalRecord& record, Eigen::Index rows,
                                                           std::size_t outputs);

struct SampleRunOptions {
  int threads = 0;       // worker threads; 0 = std::thread::hardware_concurrency()
  bool progress = true;  // "done/total, failed, elapsed, ETA" on stderr
  // Called (serialized, from a worker thread) for each failed run with its row
  // index in `samples` and the reason (the exception's what(), or
  // "non-finite output"), e.g. to write a line to a log.  Optional.
  std::function<void(Eigen::Index row, const std::string& reason)> on_failure;
  // Resuming (a journal, journal.hpp): the outcomes of rows already run,
  // taken as they are instead of calling f.  A failed one stays failed: it is
  // counted and passed to on_failure again (before the pool starts).  The
  // progress line counts the other rows only.  Optional.
  const std::map<Eigen::Index, SampleOutcome>* finished = nullptr;
  // Called (serialized, from a worker thread) when a run that f was called
  // for has finished, with its outcome, e.g. to journal it.  If it throws,
  // no further runs start and run_samples rethrows after the pool is done.
  std::function<void(Eigen::Index row, const SampleOutcome& outcome)> on_run;
};

// Evaluates f at every row of `samples` (N x k) on a pool of threads.
// results[i] belongs to row i; it is empty if that run failed (f threw or
// returned a NaN/inf).  `failed`, when not null, receives the number of failed
// runs.
std::vector<std::vector<double>> run_samples(const ModelFunction& f, const Eigen::MatrixXd& samples,
                                             const SampleRunOptions& options = {}, int* failed = nullptr);

// The same for the rows [begin, end) only: results[i] belongs to row
// begin + i.  For splitting a design over processes; concatenating the slices
// in row order gives exactly the result of the full call.
std::vector<std::vector<double>> run_samples(const ModelFunction& f, const Eigen::MatrixXd& samples, Eigen::Index begin,
                                             Eigen::Index end, const SampleRunOptions& options = {},
                                             int* failed = nullptr);

}  // namespace ancfit

// Parallel evaluation of a model over the rows of a design, and the small
// helpers shared by the Morris and Sobol estimators.
#include <algorithm>
#include <atomic>
#include <boost/math/distributions/normal.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include "ancfit/general/errors.hpp"
#include "ancfit/general/parallel.hpp"
#include "ancfit/sensitivity/sample_runner.hpp"
#include "sensitivity/gsa_detail.hpp"
#include "ancfit/general/progress_line.hpp"

namespace ancfit {

std::vector<std::vector<double>> run_samples(const ModelFunction& f, const Eigen::MatrixXd& samples,
                                             const SampleRunOptions& options, int* failed) {
  return run_samples(f, samples, 0, samples.rows(), options, failed);
}

// Long by design: the checks of the row range, the workers and the failure
// bookkeeping of one pass over the rows.
std::vector<std::vector<double>> run_samples(const ModelFunction& f, const Eigen::MatrixXd& samples, Eigen::Index begin,
                                             Eigen::Index end, const SampleRunOptions& options, int* failed) {
  if (begin < 0 || end < begin || end > samples.rows())
    throw std::invalid_argument("run_samples: row range [" + std::to_string(begin) + ", " + std::to_string(end) +
                                ") outside the " + std::to_string(samples.rows()) + " samples");
  if (!f) throw std::invalid_argument("run_samples: empty model function");
  const long rows = static_cast<long>(end - begin);
  std::vector<std::vector<double>> results(static_cast<std::size_t>(rows));
  if (failed) *failed = 0;
  if (rows == 0) return results;

  std::atomic<long> done{0}, failures{0};
  std::mutex failure_mutex;
  auto report_failure = [&](Eigen::Index row, const std::string& reason) {
    ++failures;
    if (!options.on_failure) return;
    std::lock_guard lock(failure_mutex);
    try {
      options.on_failure(row, reason);
    } catch (...) {
      // A logging callback must not take the pool down.
    }
  };
  // The rows to run (relative to begin); the finished ones are filled in now.
  std::vector<long> todo;
  for (long i = 0; i < rows; ++i) {
    const SampleOutcome* known = nullptr;
    if (options.finished) {
      const auto it = options.finished->find(begin + i);
      if (it != options.finished->end()) known = &it->second;
    }
    if (!known)
      todo.push_back(i);
    else if (known->reason.empty())
      results[static_cast<std::size_t>(i)] = known->outputs;
    else
      report_failure(begin + i, known->reason);
  }
  const long earlier_failures = failures.load();  // the progress line counts this call's
  const long total = static_cast<long>(todo.size());
  long threads = options.threads > 0 ? options.threads : static_cast<long>(std::thread::hardware_concurrency());
  threads = std::max(1L, std::min(threads, std::max(total, 1L)));
  ProgressLine progress("samples:", total);
  std::exception_ptr run_error;  // from on_run; under failure_mutex

  std::atomic<bool> stop{false};  // after an on_run error: the claimed rows are skipped
  const auto work = [&](int, long n) {
    if (stop) return;
    std::vector<double> parameters(static_cast<std::size_t>(samples.cols()));
    {
      const long i = todo[static_cast<std::size_t>(n)];
      const Eigen::Index row = begin + i;
      for (Eigen::Index c = 0; c < samples.cols(); ++c) parameters[static_cast<std::size_t>(c)] = samples(row, c);
      std::string reason;
      try {
        std::vector<double> y = f(parameters);
        for (double v : y)
          if (!std::isfinite(v)) {
            reason = "non-finite output";
            break;
          }
        if (reason.empty()) results[static_cast<std::size_t>(i)] = std::move(y);
      } catch (const std::exception& e) {
        reason = e.what();
        if (reason.empty()) reason = "exception";
      } catch (...) {
        reason = "unknown exception";
      }
      if (!reason.empty()) {
        results[static_cast<std::size_t>(i)].clear();
        report_failure(row, reason);
      }
      if (options.on_run) {
        std::lock_guard lock(failure_mutex);
        try {
          if (!run_error) options.on_run(row, {results[static_cast<std::size_t>(i)], reason});
        } catch (...) {
          // E.g. the journal cannot be written: stop here rather than run on
          // without a record of what was done.
          run_error = std::current_exception();
          stop = true;
        }
      }
      const long finished = ++done;
      if (options.progress) progress.update(finished, failures.load() - earlier_failures);
    }
  };

  if (total > 0) parallel_for(total, static_cast<int>(threads), work);
  if (run_error) std::rethrow_exception(run_error);

  if (failed) *failed = static_cast<int>(failures.load());
  return results;
}

namespace gsa_detail {

void check_ranges(const std::vector<ParameterRange>& ranges, const char* method) {
  if (ranges.empty()) throw InputError(std::string(method) + ": no parameters");
  for (const auto& range : ranges)
    if (!std::isfinite(range.lower) || !std::isfinite(range.upper) || !(range.lower < range.upper))
      throw InputError(std::string(method) + ": parameter '" + range.name +
                       "': expected finite bounds with lower < upper, got [" + std::to_string(range.lower) + ", " +
                       std::to_string(range.upper) + "]");
}

int check_analysis_input(const std::vector<ParameterRange>& ranges, int bootstrap, const Eigen::MatrixXd& design,
                         const std::vector<std::vector<double>>& outputs, const std::string& method, int extra) {
  check_ranges(ranges, method.c_str());
  if (bootstrap < 0) throw InputError(method + ": bootstrap must be >= 0, got " + std::to_string(bootstrap));
  const int k = static_cast<int>(ranges.size());
  const std::string function = method + "_analyse";
  if (design.cols() != k)
    throw std::invalid_argument(function + ": design has " + std::to_string(design.cols()) + " columns for " +
                                std::to_string(k) + " parameters");
  if (design.rows() == 0 || design.rows() % (k + extra) != 0)
    throw std::invalid_argument(function + ": design rows (" + std::to_string(design.rows()) +
                                ") are not a positive multiple of k + " + std::to_string(extra) + " = " +
                                std::to_string(k + extra));
  if (static_cast<Eigen::Index>(outputs.size()) != design.rows())
    throw std::invalid_argument(function + ": " + std::to_string(outputs.size()) + " outputs for " +
                                std::to_string(design.rows()) + " design rows");
  return static_cast<int>(design.rows() / (k + extra));
}

std::size_t uniform_index(std::uint64_t draw, std::size_t n) {
  // Multiply-shift (Lemire); the bias, at most n / 2^32, is immaterial here.
  return static_cast<std::size_t>((draw * n) >> 32);
}

double two_sided_z(double confidence) {
  if (!(confidence > 0.0 && confidence < 1.0))
    throw InputError("sensitivity: confidence must be in (0, 1), got " + std::to_string(confidence));
  return boost::math::quantile(boost::math::normal(), 0.5 + 0.5 * confidence);
}

int usable_runs(const std::vector<std::vector<double>>& outputs, std::vector<char>& usable) {
  std::size_t n_outputs = 0;
  for (const auto& y : outputs)
    if (!y.empty()) {
      n_outputs = y.size();
      break;
    }
  usable.assign(outputs.size(), 0);
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const auto& y = outputs[i];
    bool ok = n_outputs > 0 && y.size() == n_outputs;
    for (std::size_t j = 0; ok && j < y.size(); ++j) ok = std::isfinite(y[j]);
    usable[i] = ok ? 1 : 0;
  }
  return static_cast<int>(n_outputs);
}

double sample_std(const std::vector<double>& values) {
  const std::size_t n = values.size();
  if (n < 2) return NAN;
  double mean = 0.0;
  for (double v : values) mean += v;
  mean /= double(n);
  double sum = 0.0;
  for (double v : values) sum += (v - mean) * (v - mean);
  return std::sqrt(sum / double(n - 1));
}

}  // namespace gsa_detail

nlohmann::json journal_record(Eigen::Index row, const SampleOutcome& outcome) {
  nlohmann::json record = {{"run", row}};
  if (outcome.reason.empty())
    record["outputs"] = exact_doubles(outcome.outputs);
  else
    record["failed"] = outcome.reason;
  return record;
}

std::pair<Eigen::Index, SampleOutcome> read_sample_outcome(JournalRecord& record, Eigen::Index rows,
                                                           std::size_t outputs) {
  const Eigen::Index row = record.index("run", static_cast<int>(rows));
  const std::string& where = record.where();
  const nlohmann::json& r = record.fields();
  SampleOutcome outcome;
  if (r.contains("failed")) {
    outcome.reason = r["failed"].is_string() ? r["failed"].get<std::string>() : std::string();
    if (outcome.reason.empty()) throw InputError(where + ": expected \"failed\" a reason");
  } else {
    outcome.outputs = record.exact_doubles("outputs");
    if (outputs > 0 ? outcome.outputs.size() != outputs : outcome.outputs.empty())
      throw InputError(where + ": " + std::to_string(outcome.outputs.size()) + " outputs, expected " +
                       std::to_string(outputs));
  }
  return {row, outcome};
}

}  // namespace ancfit

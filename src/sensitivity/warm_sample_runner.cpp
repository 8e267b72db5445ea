// A design evaluated wave by wave, each run warm-started from its parent's
// state (warm_samples.hpp has the rule and why it is deterministic).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "ancfit/general/parallel.hpp"
#include "ancfit/sensitivity/warm_samples.hpp"
#include "ancfit/general/progress_line.hpp"

namespace ancfit {

// Long by design: the waves, the workers of a wave and the warm starts they
// hand on share one schedule (warm_start_plan) and one progress count.
std::vector<std::vector<double>> run_samples_warm(const WarmModelFunction& f, const Eigen::MatrixXd& samples,
                                                  const WarmStartPlan& plan, Eigen::Index begin, Eigen::Index end,
                                                  const SampleRunOptions& options, int* failed) {
  const Eigen::Index all = samples.rows();
  if (begin < 0 || end < begin || end > all)
    throw std::invalid_argument("run_samples_warm: row range [" + std::to_string(begin) + ", " + std::to_string(end) +
                                ") outside the " + std::to_string(all) + " samples");
  if (!f) throw std::invalid_argument("run_samples_warm: empty model function");
  if (static_cast<Eigen::Index>(plan.parent.size()) != all || static_cast<Eigen::Index>(plan.wave.size()) != all)
    throw std::invalid_argument("run_samples_warm: the plan is for " + std::to_string(plan.parent.size()) +
                                " rows, the design has " + std::to_string(all));
  const auto at = [](auto& v, Eigen::Index i) -> auto& { return v[static_cast<std::size_t>(i)]; };
  std::vector<std::vector<double>> results(static_cast<std::size_t>(end - begin));
  if (failed) *failed = 0;
  if (begin == end) return results;

  std::atomic<long> failures{0}, done{0};
  std::mutex callback_mutex;
  auto report_failure = [&](Eigen::Index row, const std::string& reason) {
    ++failures;
    if (!options.on_failure) return;
    std::lock_guard lock(callback_mutex);
    try {
      options.on_failure(row, reason);
    } catch (...) {
      // A logging callback must not take the pool down.
    }
  };
  auto known = [&](Eigen::Index row) -> const SampleOutcome* {
    if (!options.finished) return nullptr;
    const auto it = options.finished->find(row);
    return it != options.finished->end() ? &it->second : nullptr;
  };

  // The rows asked for (reported), and every row whose state they need
  // (solved again, not reported).  A parent known to have failed has no
  // state: its child starts cold, as it did in the run that recorded it.
  std::vector<char> report(static_cast<std::size_t>(all), 0), solve(static_cast<std::size_t>(all), 0);
  for (Eigen::Index row = begin; row < end; ++row) {
    const SampleOutcome* outcome = known(row);
    if (!outcome) {
      at(report, row) = at(solve, row) = 1;
    } else if (outcome->reason.empty()) {
      at(results, row - begin) = outcome->outputs;
    } else {
      report_failure(row, outcome->reason);
    }
  }
  const long earlier_failures = failures.load();  // the progress line counts this call's
  std::vector<char> needs_state(static_cast<std::size_t>(all), 0);
  std::vector<int> last_use(static_cast<std::size_t>(all), -1);  // wave of the last child solved
  for (Eigen::Index row = all - 1; row >= 0; --row) {            // children come after their parents
    if (!at(solve, row)) continue;
    const Eigen::Index parent = at(plan.parent, row);
    if (parent < 0) continue;
    const SampleOutcome* outcome = known(parent);
    if (outcome && !outcome->reason.empty()) continue;
    at(solve, parent) = 1;
    at(needs_state, parent) = 1;
    at(last_use, parent) = std::max(at(last_use, parent), at(plan.wave, row));
  }

  long total = 0;
  for (char r : report) total += r;
  ProgressLine progress("samples:", total);
  std::vector<std::optional<Eigen::VectorXd>> state(static_cast<std::size_t>(all));
  std::exception_ptr run_error;  // from on_run; under callback_mutex
  std::atomic<bool> stop{false};
  const long requested = options.threads > 0 ? options.threads : static_cast<long>(std::thread::hardware_concurrency());

  for (int wave = 0; wave < plan.waves && !stop; ++wave) {
    std::vector<Eigen::Index> rows;
    for (Eigen::Index row = 0; row < all; ++row)
      if (at(solve, row) && at(plan.wave, row) == wave) rows.push_back(row);
    const auto work = [&](int, std::size_t n) {
      if (stop) return;  // after an on_run error: the claimed rows are skipped
      std::vector<double> parameters(static_cast<std::size_t>(samples.cols()));
      {
        const Eigen::Index row = rows[n];
        for (Eigen::Index c = 0; c < samples.cols(); ++c) parameters[static_cast<std::size_t>(c)] = samples(row, c);
        // The parent ran in an earlier wave: its state is final (or absent: it failed).
        const Eigen::Index parent = at(plan.parent, row);
        const Eigen::VectorXd* start = parent >= 0 && at(state, parent) ? &*at(state, parent) : nullptr;
        Eigen::VectorXd solved;
        std::vector<double> y;
        std::string reason;
        try {
          y = f(parameters, start, at(needs_state, row) ? &solved : nullptr);
          for (double v : y)
            if (!std::isfinite(v)) {
              reason = "non-finite output";
              break;
            }
        } catch (const std::exception& e) {
          reason = e.what();
          if (reason.empty()) reason = "exception";
        } catch (...) {
          reason = "unknown exception";
        }
        if (!reason.empty())
          y.clear();
        else if (at(needs_state, row))
          at(state, row) = std::move(solved);  // only this thread writes it
        if (!at(report, row)) return;
        if (!reason.empty()) report_failure(row, reason);
        at(results, row - begin) = y;
        if (options.on_run) {
          std::lock_guard lock(callback_mutex);
          try {
            if (!run_error) options.on_run(row, {y, reason});
          } catch (...) {
            // E.g. the journal cannot be written: stop rather than run on
            // without a record of what was done.
            run_error = std::current_exception();
            stop = true;
          }
        }
        const long finished = ++done;
        if (options.progress) progress.update(finished, failures.load() - earlier_failures);
      }
    };
    parallel_for(rows.size(), static_cast<int>(std::min<long>(requested, 1L << 20)), work);
    // States no later wave starts from.
    for (Eigen::Index row = 0; row < all; ++row)
      if (at(state, row) && at(last_use, row) <= wave) at(state, row).reset();
  }
  if (run_error) std::rethrow_exception(run_error);

  if (failed) *failed = static_cast<int>(failures.load());
  return results;
}

}  // namespace ancfit

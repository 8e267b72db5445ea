#include "fit_ranks.hpp"

#include <cstdint>
#include <cstdio>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "common.hpp"
#include "record_bytes.hpp"

namespace ancfit::cli {

namespace {

enum class Outcome : std::int32_t { finished = 0, stopped = 1, not_run = 2 };

struct StartRecord {
  int start = 0;
  Outcome outcome = Outcome::not_run;
  FinishedStart result;
};

std::string pack(const StartRecord& r) {
  const FitOptimum& o = r.result.optimum;
  RecordWriter w;
  w.put<std::int32_t>(r.start).put<std::int32_t>(static_cast<std::int32_t>(r.outcome)).put<double>(o.objective);
  w.put<std::int32_t>(o.converged ? 1 : 0).put<std::int32_t>(o.iterations);
  w.put<std::int32_t>(r.result.failed_evaluations).put_doubles(o.values).put_text(o.message);
  return w.take_bytes();
}

StartRecord unpack(const std::string& bytes) {
  StartRecord r;
  FitOptimum& o = r.result.optimum;
  RecordReader in(bytes, "fit: a start's record from another rank");
  r.start = in.take<std::int32_t>();
  r.outcome = static_cast<Outcome>(in.take<std::int32_t>());
  o.objective = in.take<double>();
  o.converged = in.take<std::int32_t>() != 0;
  o.iterations = in.take<std::int32_t>();
  r.result.failed_evaluations = in.take<std::int32_t>();
  o.values = in.take_doubles();
  o.message = in.take_text();
  in.finish();
  return r;
}

}  // namespace

// Long by design: rank 0 receiving starts as they finish (to journal them) while
// solving its own, and the other ranks sending theirs, on one set of requests.
std::map<int, FinishedStart> spread_starts(const FitProblem& problem, const FitOptions& options,
                                           const std::map<int, FinishedStart>& finished, const Processes& processes,
                                           const std::function<void(int, const FinishedStart&)>& on_finished,
                                           std::atomic<bool>& interrupt) {
  const int size = processes.size(), rank = processes.rank();
  const int total = fit_start_count(problem);
  // The journal's starts, from rank 0 to all: every rank then lists the same
  // starts to run and deals them out the same way.
  RecordWriter journaled;
  if (rank == 0)
    for (const auto& entry : finished) journaled.put<std::int32_t>(entry.first);
  std::string known = journaled.take_bytes();
  processes.broadcast(known, "fit: the journal's starts");
  std::set<int> skip;
  for (RecordReader in(known, "fit: the journal's starts"); !in.done();) skip.insert(in.take<std::int32_t>());
  std::vector<int> todo;
  for (int i = 0; i < total; ++i)
    if (!skip.count(i)) todo.push_back(i);

  std::map<int, FinishedStart> all;
  if (rank == 0) all = finished;
  bool stopped = false;
  const auto keep = [&](const StartRecord& r) {  // rank 0
    if (r.outcome == Outcome::not_run) {
      stopped = true;
      return;
    }
    all[r.start] = r.result;
    if (r.outcome == Outcome::stopped) {
      stopped = true;
      return;
    }
    try {
      if (on_finished) on_finished(r.start, r.result);
    } catch (const std::exception& error) {
      processes.abort(error.what(), exit_status_of(error));
    }
  };
  int expected = 0, received = 0;  // rank 0: the other ranks' records
  for (std::size_t k = 0; k < todo.size(); ++k) expected += static_cast<int>(k % static_cast<std::size_t>(size)) != 0;
  RecordStream stream(processes);
  const auto receive = [&](bool wait) {  // rank 0: the records that came (or the next one)
    while (received < expected) {
      const std::optional<std::string> bytes = stream.receive(wait);
      if (!bytes) return;
      ++received;
      try {
        keep(unpack(*bytes));
      } catch (const std::exception& error) {
        processes.abort(error.what(), kExitInternal);
      }
      if (wait) return;
    }
  };

  FitOptions local = options;
  local.quiet = options.quiet || rank != 0;  // one rank's iterations on the terminal
  local.finished_starts = nullptr;
  local.on_start = nullptr;
  for (std::size_t k = static_cast<std::size_t>(rank); k < todo.size(); k += static_cast<std::size_t>(size)) {
    StartRecord r;
    r.start = todo[k];
    if (!interrupt.load()) {
      if (!options.quiet) {
        std::fprintf(stderr, "start %d of %d on rank %d\n", r.start + 1, total, rank);
        std::fflush(stderr);
      }
      try {
        r.result = solve_fit_start(problem, r.start, local);
      } catch (const std::exception& error) {
        processes.abort(
            "fit: start " + std::to_string(r.start + 1) + " on rank " + std::to_string(rank) + ": " + error.what(),
            exit_status_of(error));
      }
      r.outcome = interrupt.load() ? Outcome::stopped : Outcome::finished;
    }
    if (rank == 0) {
      keep(r);
      receive(false);
    } else {
      stream.post(pack(r));
    }
  }
  if (rank != 0) {
    stream.finish();
    return {};
  }
  while (received < expected) receive(true);
  if (stopped) interrupt = true;
  return all;
}

}  // namespace ancfit::cli

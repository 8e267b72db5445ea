#include "fit_ranks.hpp"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <list>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "common.hpp"

#ifdef ANCFIT_WITH_MPI
#include <mpi.h>
#endif

namespace ancfit::cli {

#ifdef ANCFIT_WITH_MPI
namespace {

constexpr int kStartTag = 12;

enum class Outcome : std::int32_t { finished = 0, stopped = 1, not_run = 2 };

struct StartRecord {
  int start = 0;
  Outcome outcome = Outcome::not_run;
  FinishedStart result;
};

template <typename T>
void put(std::string& bytes, const T& value) {
  bytes.append(reinterpret_cast<const char*>(&value), sizeof value);
}

template <typename T>
T take(const std::string& bytes, std::size_t& at) {
  T value;
  if (at + sizeof value > bytes.size())
    throw std::runtime_error("fit: a start's record from another rank is cut short");
  std::memcpy(&value, bytes.data() + at, sizeof value);
  at += sizeof value;
  return value;
}

// The record as bytes: the doubles' bits as they are (the ranks run the same
// binary on the same architecture), so rank 0 has exactly what was computed.
std::string pack(const StartRecord& r) {
  const FitOptimum& o = r.result.optimum;
  std::string bytes;
  put<std::int32_t>(bytes, r.start);
  put<std::int32_t>(bytes, static_cast<std::int32_t>(r.outcome));
  put<double>(bytes, o.objective);
  put<std::int32_t>(bytes, o.converged ? 1 : 0);
  put<std::int32_t>(bytes, o.iterations);
  put<std::int32_t>(bytes, r.result.failed_evaluations);
  put<std::int32_t>(bytes, static_cast<std::int32_t>(o.values.size()));
  for (double v : o.values) put<double>(bytes, v);
  put<std::int32_t>(bytes, static_cast<std::int32_t>(o.message.size()));
  bytes += o.message;
  return bytes;
}

StartRecord unpack(const std::string& bytes) {
  StartRecord r;
  FitOptimum& o = r.result.optimum;
  std::size_t at = 0;
  r.start = take<std::int32_t>(bytes, at);
  r.outcome = static_cast<Outcome>(take<std::int32_t>(bytes, at));
  o.objective = take<double>(bytes, at);
  o.converged = take<std::int32_t>(bytes, at) != 0;
  o.iterations = take<std::int32_t>(bytes, at);
  r.result.failed_evaluations = take<std::int32_t>(bytes, at);
  const auto values = take<std::int32_t>(bytes, at);
  for (std::int32_t i = 0; i < values; ++i) o.values.push_back(take<double>(bytes, at));
  const auto length = static_cast<std::size_t>(take<std::int32_t>(bytes, at));
  if (at + length != bytes.size()) throw std::runtime_error("fit: a start's record from another rank is malformed");
  o.message = bytes.substr(at, length);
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
  std::vector<int> known;
  if (rank == 0)
    for (const auto& entry : finished) known.push_back(entry.first);
  int count = static_cast<int>(known.size());
  MPI_Bcast(&count, 1, MPI_INT, 0, MPI_COMM_WORLD);
  known.resize(static_cast<std::size_t>(count));
  MPI_Bcast(known.data(), count, MPI_INT, 0, MPI_COMM_WORLD);
  const std::set<int> skip(known.begin(), known.end());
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
  const auto receive = [&](bool wait) {  // rank 0: the records that came (or the next one)
    while (received < expected) {
      MPI_Status status;
      int ready = 1;
      if (wait)
        MPI_Probe(MPI_ANY_SOURCE, kStartTag, MPI_COMM_WORLD, &status);
      else
        MPI_Iprobe(MPI_ANY_SOURCE, kStartTag, MPI_COMM_WORLD, &ready, &status);
      if (!ready) return;
      int length = 0;
      MPI_Get_count(&status, MPI_BYTE, &length);
      std::string bytes(static_cast<std::size_t>(length), '\0');
      MPI_Recv(bytes.data(), length, MPI_BYTE, status.MPI_SOURCE, kStartTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      ++received;
      try {
        keep(unpack(bytes));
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
  std::list<std::string> outgoing;  // alive until their sends complete
  std::vector<MPI_Request> requests;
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
      outgoing.push_back(pack(r));
      requests.emplace_back();
      MPI_Isend(outgoing.back().data(), static_cast<int>(outgoing.back().size()), MPI_BYTE, 0, kStartTag,
                MPI_COMM_WORLD, &requests.back());
    }
  }
  if (rank != 0) {
    MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
    return {};
  }
  while (received < expected) receive(true);
  if (stopped) interrupt = true;
  return all;
}

#else

std::map<int, FinishedStart> spread_starts(const FitProblem&, const FitOptions&, const std::map<int, FinishedStart>&,
                                           const Processes& processes,
                                           const std::function<void(int, const FinishedStart&)>&, std::atomic<bool>&) {
  processes.abort("fit: built without MPI", kExitInternal);
}

#endif

}  // namespace ancfit::cli

// The MPI world of a command started by mpirun (a build with ANCFIT_WITH_MPI),
// else one process.  Every MPI call of the CLI is in processes.cpp: the
// commands exchange records (record_bytes.hpp) through the collectives and
// the stream below, whatever they carry.  Without MPI the collectives are
// never reached (size 1) and abort if they are.
#pragma once

#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ancfit::cli {

class Processes {
 public:
  // MPI_Init (MPI_THREAD_FUNNELED: only this thread calls MPI) when a
  // launcher started the process (OMPI_COMM_WORLD_SIZE, PMI_SIZE or
  // PMIX_RANK set); otherwise nothing.
  Processes();
  ~Processes();
  Processes(const Processes&) = delete;
  Processes& operator=(const Processes&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool active() const { return active_; }
  // Prints "ancfit: <message>" and stops every process (MPI_Abort), or
  // exits with `status` on one process: an error on one rank while the
  // others wait for it must not hang them.
  [[noreturn]] void abort(const std::string& message, int status) const;
  // Collective: every process runs `body` guarded as run_guarded does
  // (common.hpp), then they agree.  Returns 0 when it succeeded everywhere;
  // otherwise the exit status this process is to return, the message printed
  // once: by rank 0 when it failed there (the other ranks, which usually
  // failed alike, stay quiet), else by each failing rank, prefixed "rank R: ".
  int agree(const std::string& command, const std::function<void()>& body) const;

  // Collectives, called by every rank in the same order.  A record too long
  // for MPI's int counts stops every process with a message naming `what`.
  // Each rank's record to rank 0, which gets them in rank order; the other
  // ranks get an empty list.
  std::vector<std::string> gather(const std::string& mine, const std::string& what) const;
  // Each rank's record to every rank, in rank order.
  std::vector<std::string> all_gather(const std::string& mine, const std::string& what) const;
  // Rank 0's `text` to every rank.
  void broadcast(std::string& text, const std::string& what) const;
  // The elementwise maximum over the ranks (every rank passes as many).
  std::vector<std::uint64_t> all_max(const std::vector<std::uint64_t>& mine) const;

 private:
  int rank_ = 0, size_ = 1;
  bool active_ = false;
};

// Records to rank 0 one at a time while every rank goes on working (the fit's
// starts, journaled as they end): the other ranks post() each record without
// waiting and finish() before they return; rank 0 takes them in the order
// they arrive.
class RecordStream {
 public:
  explicit RecordStream(const Processes& processes);
  ~RecordStream();
  RecordStream(const RecordStream&) = delete;
  RecordStream& operator=(const RecordStream&) = delete;
  // Not on rank 0: sends `record` to rank 0 (kept alive until sent).
  void post(std::string record);
  // Not on rank 0: returns when every posted record has been sent.
  void finish();
  // Rank 0: the next record that has arrived, from any rank; with `wait`,
  // waits for one.  nullopt when none has arrived (never with `wait`).
  std::optional<std::string> receive(bool wait);

 private:
  struct Pending;
  const Processes& processes_;
  std::unique_ptr<Pending> pending_;
};

// The exit status of a message-carrying exception (common.hpp's mapping).
int exit_status_of(const std::exception& error);

}  // namespace ancfit::cli

// The MPI world of a command started by mpirun (a build with ANCFIT_WITH_MPI),
// else one process.  Every MPI call of the CLI is in processes.cpp,
// fit_ranks.cpp and posterior_ranks.cpp; without MPI they compile to the
// one-process case.
#pragma once

#include <exception>
#include <functional>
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

 private:
  int rank_ = 0, size_ = 1;
  bool active_ = false;
};

// The exit status of a message-carrying exception (common.hpp's mapping).
int exit_status_of(const std::exception& error);

}  // namespace ancfit::cli

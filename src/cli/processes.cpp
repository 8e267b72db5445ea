#include "processes.hpp"

#include <algorithm>
#include <cstdlib>
#include <string>

#include "ancfit/general/errors.hpp"
#include "common.hpp"

#ifdef ANCFIT_WITH_MPI
#include <mpi.h>
#endif

namespace ancfit::cli {

Processes::Processes() {
#ifdef ANCFIT_WITH_MPI
  if (std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK")) {
    int initialized = 0;
    MPI_Initialized(&initialized);
    int provided = MPI_THREAD_SINGLE;
    if (initialized)
      MPI_Query_thread(&provided);
    else
      MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    active_ = true;
    // The worker threads never call MPI, but they exist while the main
    // thread does: an MPI without MPI_THREAD_FUNNELED does not allow that.
    if (provided < MPI_THREAD_FUNNELED)
      abort("this MPI provides thread support level " + std::to_string(provided) +
                ", below MPI_THREAD_FUNNELED, which ancfit needs (run without mpirun, or with an MPI "
                "built with thread support)",
            kExitInternal);
  }
#endif
}

Processes::~Processes() {
#ifdef ANCFIT_WITH_MPI
  if (active_) MPI_Finalize();
#endif
}

void Processes::abort(const std::string& message, int status) const {
  print_error(message);
#ifdef ANCFIT_WITH_MPI
  if (active_) MPI_Abort(MPI_COMM_WORLD, status);
#endif
  std::exit(status);
}

int exit_status_of(const std::exception& error) {
  if (dynamic_cast<const UsageError*>(&error) || dynamic_cast<const InputError*>(&error) ||
      dynamic_cast<const boost::program_options::error*>(&error))
    return kExitBadInput;
  if (dynamic_cast<const SolverError*>(&error)) return kExitSolverFailed;
  return kExitInternal;
}

int Processes::agree(const std::string& command, const std::function<void()>& body) const {
  std::string message;
  int status = kExitOk;
  try {
    body();
  } catch (const std::exception& error) {
    // The message as run_guarded prints it.
    status = exit_status_of(error);
    if (dynamic_cast<const UsageError*>(&error))
      message = std::string(error.what()) + " (try 'ancfit " + command + " --help')";
    else if (dynamic_cast<const boost::program_options::error*>(&error))
      message = command + ": " + error.what() + " (try 'ancfit " + command + " --help')";
    else if (status == kExitInternal)
      message = std::string("internal error: ") + error.what();
    else
      message = error.what();
  }
  if (size_ == 1) {
    if (status != kExitOk) print_error(message);
    return status;
  }
  std::vector<int> statuses(static_cast<std::size_t>(size_), kExitOk);
#ifdef ANCFIT_WITH_MPI
  MPI_Allgather(&status, 1, MPI_INT, statuses.data(), 1, MPI_INT, MPI_COMM_WORLD);
#endif
  const int worst = *std::max_element(statuses.begin(), statuses.end());
  if (worst == kExitOk) return kExitOk;
  if (statuses[0] != kExitOk) {
    if (rank_ == 0) print_error(message);
    return statuses[0];
  }
  if (status != kExitOk) print_error("rank " + std::to_string(rank_) + ": " + message);
  return worst;
}

}  // namespace ancfit::cli

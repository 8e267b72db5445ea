#include "posterior_ranks.hpp"

#include <cstdint>
#include <cstring>
#include <exception>
#include <limits>
#include <string>
#include <vector>

#include "ancfit/general/file_hash.hpp"
#include "common.hpp"

#ifdef ANCFIT_WITH_MPI
#include <mpi.h>
#endif

namespace ancfit::cli {

#ifdef ANCFIT_WITH_MPI

namespace {

// FNV-1a over the points' bytes: equal on every rank exactly when the
// ranks propose the same points.
std::uint64_t points_hash(const Eigen::MatrixXd& points) {
  return fnv1a64(points.data(), sizeof(double) * static_cast<std::size_t>(points.size()));
}

}  // namespace

BatchEvaluator spread_walkers(const Processes& processes, const std::atomic<bool>& signalled, std::atomic<bool>& stop,
                              long& evaluated) {
  return [&processes, &signalled, &stop, &evaluated](const LogDensity& log_density, const Eigen::MatrixXd& points,
                                                     int threads) {
    const int size = processes.size(), rank = processes.rank();
    const int n = static_cast<int>(points.rows());
    std::vector<int> counts(size), offsets(size);
    for (int r = 0; r < size; ++r) {
      offsets[r] = static_cast<int>(static_cast<long>(r) * n / size);
      counts[r] = static_cast<int>(static_cast<long>(r + 1) * n / size) - offsets[r];
    }
    Eigen::VectorXd mine;
    try {
      mine = evaluate_log_density(log_density, points.middleRows(offsets[rank], counts[rank]), threads);
    } catch (const std::exception& error) {
      processes.abort(std::string("posterior: rank ") + std::to_string(rank) + ": " + error.what(),
                      exit_status_of(error));
    }
    evaluated += counts[rank];
    // One reduction for both agreements: max(flag) says whether any rank was
    // signalled; max(h) == h and max(~h) == ~h on every rank say h is the
    // same everywhere.
    const std::uint64_t hash = points_hash(points);
    unsigned long long local[3] = {signalled.load() ? 1ULL : 0ULL, hash, ~hash}, agreed[3];
    MPI_Allreduce(local, agreed, 3, MPI_UNSIGNED_LONG_LONG, MPI_MAX, MPI_COMM_WORLD);
    if (agreed[1] != hash || agreed[2] != ~hash)
      processes.abort("posterior: rank " + std::to_string(rank) +
                          " proposes other points than another rank (the ranks' chains differ); stopped",
                      kExitInternal);
    if (agreed[0] != 0) stop = true;
    Eigen::VectorXd values(n);
    MPI_Allgatherv(mine.data(), counts[rank], MPI_DOUBLE, values.data(), counts.data(), offsets.data(), MPI_DOUBLE,
                   MPI_COMM_WORLD);
    return values;
  };
}

void broadcast_text(const Processes& processes, std::string& text) {
  unsigned long long length = text.size();
  if (length > static_cast<unsigned long long>(std::numeric_limits<int>::max()))
    processes.abort(
        "posterior: the journal is too large to send to the other ranks (" + std::to_string(length) + " bytes)",
        kExitInternal);
  MPI_Bcast(&length, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
  text.resize(static_cast<std::size_t>(length));
  MPI_Bcast(text.data(), static_cast<int>(length), MPI_CHAR, 0, MPI_COMM_WORLD);
}

#else

BatchEvaluator spread_walkers(const Processes& processes, const std::atomic<bool>&, std::atomic<bool>&, long&) {
  processes.abort("posterior: built without MPI", kExitInternal);
}

void broadcast_text(const Processes& processes, std::string&) {
  processes.abort("posterior: built without MPI", kExitInternal);
}

#endif

}  // namespace ancfit::cli

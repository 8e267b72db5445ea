#include "posterior_ranks.hpp"

#include <cstdint>
#include <exception>
#include <string>
#include <vector>

#include "ancfit/general/file_hash.hpp"
#include "common.hpp"
#include "record_bytes.hpp"

namespace ancfit::cli {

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
    const Eigen::Index n = points.rows();
    const Eigen::Index begin = n * rank / size, count = n * (rank + 1) / size - begin;
    Eigen::VectorXd mine;
    try {
      mine = evaluate_log_density(log_density, points.middleRows(begin, count), threads);
    } catch (const std::exception& error) {
      processes.abort(std::string("posterior: rank ") + std::to_string(rank) + ": " + error.what(),
                      exit_status_of(error));
    }
    evaluated += static_cast<long>(count);
    // One reduction for both agreements: max(flag) says whether any rank was
    // signalled; max(h) == h and max(~h) == ~h on every rank say h is the
    // same everywhere.
    const std::uint64_t hash = points_hash(points);
    const std::vector<std::uint64_t> agreed = processes.all_max({signalled.load() ? 1U : 0U, hash, ~hash});
    if (agreed[1] != hash || agreed[2] != ~hash)
      processes.abort("posterior: rank " + std::to_string(rank) +
                          " proposes other points than another rank (the ranks' chains differ); stopped",
                      kExitInternal);
    if (agreed[0] != 0) stop = true;
    RecordWriter values;
    values.put_doubles(mine.data(), static_cast<std::size_t>(mine.size()));
    Eigen::VectorXd all(n);
    Eigen::Index at = 0;
    for (const std::string& record : processes.all_gather(values.bytes(), "posterior: the walkers' values")) {
      RecordReader in(record, "posterior: a rank's walker values");
      const std::vector<double> values = in.take_doubles();
      in.finish();
      if (at + static_cast<Eigen::Index>(values.size()) > n)
        processes.abort("posterior: the ranks returned more values than the " + std::to_string(n) + " walkers",
                        kExitInternal);
      for (double v : values) all(at++) = v;
    }
    if (at != n)
      processes.abort(
          "posterior: the ranks returned " + std::to_string(at) + " values for " + std::to_string(n) + " walkers",
          kExitInternal);
    return all;
  };
}

void broadcast_text(const Processes& processes, std::string& text) {
  processes.broadcast(text, "posterior: the journal");
}

}  // namespace ancfit::cli

// The affine-invariant ensemble sampler (ensemble_sampler.hpp).
#include "ancfit/fit/ensemble_sampler.hpp"

#include "ancfit/general/errors.hpp"
#include "ancfit/general/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
#include <string>

namespace ancfit {

SplitMix64 walker_stream(std::uint64_t seed, long iteration, long walker) {
  // Each coordinate through the mixer of its own generator, so that nearby
  // (iteration, walker) pairs give unrelated streams.
  SplitMix64 a(seed), b(static_cast<std::uint64_t>(iteration) ^ 0x5851f42d4c957f2dULL),
      c(static_cast<std::uint64_t>(walker) ^ 0x14057b7ef767814fULL);
  return SplitMix64(a.next() ^ (b.next() * 3) ^ (c.next() * 7));
}

Eigen::VectorXd evaluate_log_density(const LogDensity& log_density, const Eigen::MatrixXd& points, int threads) {
  Eigen::VectorXd values(points.rows());
  parallel_for(static_cast<int>(points.rows()), threads,
               [&](int worker, int i) { values(i) = log_density(worker, points.row(i).transpose()); });
  return values;
}

EnsembleState advance_ensemble(const LogDensity& log_density, EnsembleState state, const EnsembleOptions& options,
                               const IterationCallback& after_iteration) {
  const int walkers = static_cast<int>(state.positions.rows());
  const int dimension = static_cast<int>(state.positions.cols());
  if (walkers < 4 || walkers % 2 != 0)
    throw std::invalid_argument("ensemble sampler: expected an even number of walkers >= 4, got " +
                                std::to_string(walkers));
  if (state.log_density.size() != walkers)
    throw std::invalid_argument("ensemble sampler: log_density has " + std::to_string(state.log_density.size()) +
                                " entries for " + std::to_string(walkers) + " walkers");
  for (int k = 0; k < walkers; ++k)
    if (!std::isfinite(state.log_density(k)))
      throw std::invalid_argument("ensemble sampler: walker " + std::to_string(k) +
                                  " starts where the log density is not finite");
  if (!(options.stretch > 1.0)) throw std::invalid_argument("ensemble sampler: expected stretch a > 1");
  const int half = walkers / 2;
  const double a = options.stretch;
  state.accepted.assign(walkers, 0);
  Eigen::MatrixXd proposals(half, dimension);
  std::vector<double> log_z(half), log_u(half);
  const BatchEvaluator evaluate =
      options.evaluate_batch ? options.evaluate_batch : BatchEvaluator(evaluate_log_density);
  for (long iteration = state.iteration + 1; iteration < options.steps; ++iteration) {
    if (options.interrupt && options.interrupt->load()) break;
    for (int h = 0; h < 2; ++h) {
      const int first = h * half, partners = (1 - h) * half;
      // The draws first (serially, from each walker's own stream), then the
      // evaluations concurrently, then the decisions.
      for (int i = 0; i < half; ++i) {
        const int k = first + i;
        SplitMix64 stream = walker_stream(options.seed, iteration, k);
        const double root = (a - 1.0) * stream.uniform() + 1.0;
        const double z = root * root / a;
        const int j = partners + std::min(half - 1, static_cast<int>(stream.uniform() * half));
        log_u[i] = std::log(1.0 - stream.uniform());  // 1 - u in (0, 1]
        log_z[i] = std::log(z);
        proposals.row(i) = state.positions.row(j) + z * (state.positions.row(k) - state.positions.row(j));
      }
      const Eigen::VectorXd proposed = evaluate(log_density, proposals, options.threads);
      for (int i = 0; i < half; ++i) {
        const int k = first + i;
        const double log_ratio = (dimension - 1) * log_z[i] + proposed(i) - state.log_density(k);
        const bool accept = std::isfinite(proposed(i)) && log_u[i] < log_ratio;
        state.accepted[k] = accept ? 1 : 0;
        if (accept) {
          state.positions.row(k) = proposals.row(i);
          state.log_density(k) = proposed(i);
        }
      }
    }
    state.iteration = iteration;
    if (after_iteration) after_iteration(state);
  }
  return state;
}

nlohmann::json journal_record(const EnsembleState& s, long failed) {
  std::vector<double> positions;
  for (Eigen::Index k = 0; k < s.positions.rows(); ++k)
    for (Eigen::Index j = 0; j < s.positions.cols(); ++j) positions.push_back(s.positions(k, j));
  std::vector<int> accepted(s.accepted.begin(), s.accepted.end());
  return {{"iteration", s.iteration},
          {"positions", exact_doubles(positions)},
          {"log_density",
           exact_doubles(std::vector<double>(s.log_density.data(), s.log_density.data() + s.log_density.size()))},
          {"accepted", accepted},
          {"failed", failed}};
}

EnsembleState read_ensemble_state(JournalRecord& record, long expected_iteration, long steps, int walkers,
                                  int parameters, long& failed) {
  const int iteration = record.index("iteration", static_cast<int>(steps));
  const std::string& where = record.where();
  if (iteration != expected_iteration)
    throw InputError(where + ": expected iteration " + std::to_string(expected_iteration) +
                     " (the records follow one another); the journal is damaged, run with --force to start over");
  const std::vector<double> positions = record.exact_doubles("positions");
  const std::vector<double> log_density = record.exact_doubles("log_density");
  if (static_cast<long>(positions.size()) != long(walkers) * parameters ||
      static_cast<int>(log_density.size()) != walkers)
    throw InputError(where + ": expected " + std::to_string(walkers * parameters) + " positions and " +
                     std::to_string(walkers) + " log densities; the journal is damaged");
  EnsembleState s;
  s.iteration = iteration;
  s.positions.resize(walkers, parameters);
  for (int k = 0; k < walkers; ++k)
    for (int j = 0; j < parameters; ++j) s.positions(k, j) = positions[std::size_t(k) * parameters + j];
  s.log_density = Eigen::Map<const Eigen::VectorXd>(log_density.data(), walkers);
  try {
    // Checked before get<>(): a float out of the integer's range would be cast past it.
    const nlohmann::json& accepted = record.fields().at("accepted");
    if (!accepted.is_array() || static_cast<int>(accepted.size()) != walkers) throw InputError("size");
    for (const nlohmann::json& a : accepted)
      if (!is_integer_in(a, 0, 1)) throw InputError("accepted");
    s.accepted.clear();
    for (const nlohmann::json& a : accepted) s.accepted.push_back(a.get<int>());
    const nlohmann::json& failed_solves = record.fields().at("failed");
    if (!is_integer_in(failed_solves, 0, std::numeric_limits<long>::max())) throw InputError("failed");
    failed = failed_solves.get<long>();
  } catch (const std::exception&) {
    throw InputError(
        where + ": expected accepted (" + std::to_string(walkers) +
        " of 0 or 1) and failed (an integer >= 0): the journal is damaged; run with --force to start over");
  }
  return s;
}

}  // namespace ancfit

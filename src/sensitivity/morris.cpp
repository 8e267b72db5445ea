// Morris elementary effects: random trajectory design (optionally the most
// spread out of a larger set, Campolongo et al. 2007) and mu, mu*, sigma with
// a bootstrap interval for mu* over the trajectories.
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "ancfit/general/errors.hpp"
#include "ancfit/sensitivity/morris.hpp"
#include "sensitivity/gsa_detail.hpp"

namespace ancfit {

namespace {

using gsa_detail::uniform_index;

void check_options(const MorrisOptions& options) {
  if (options.trajectories < 2)
    throw InputError("morris: trajectories must be >= 2, got " + std::to_string(options.trajectories));
  if (options.levels < 2 || options.levels % 2 != 0)
    throw InputError("morris: levels must be an even number >= 2, got " + std::to_string(options.levels));
  if (options.candidates != 0 && options.candidates < options.trajectories)
    throw InputError("morris: candidates must be 0 or >= trajectories (" + std::to_string(options.trajectories) +
                     "), got " + std::to_string(options.candidates));
  if (options.bootstrap < 0)
    throw InputError("morris: bootstrap must be >= 0, got " + std::to_string(options.bootstrap));
}

// One trajectory as grid level indices, (k + 1) x k: a random base point in
// the lower half of the levels, then each parameter in random order moved by
// p / 2 levels (= Delta), up or down at random.
Eigen::MatrixXi random_trajectory(int k, int levels, std::mt19937& generator) {
  const int half = levels / 2;
  Eigen::MatrixXi t(k + 1, k);
  for (int i = 0; i < k; ++i) {
    const int base = static_cast<int>(uniform_index(generator(), static_cast<std::size_t>(half)));
    const bool up = (generator() >> 31) != 0;
    t(0, i) = up ? base : base + half;
  }
  std::vector<int> order(static_cast<std::size_t>(k));
  for (int i = 0; i < k; ++i) order[static_cast<std::size_t>(i)] = i;
  for (int i = k - 1; i > 0; --i)  // Fisher-Yates
    std::swap(order[static_cast<std::size_t>(i)], order[uniform_index(generator(), static_cast<std::size_t>(i + 1))]);
  for (int m = 0; m < k; ++m) {
    t.row(m + 1) = t.row(m);
    const int i = order[static_cast<std::size_t>(m)];
    t(m + 1, i) = t(m, i) < half ? t(m, i) + half : t(m, i) - half;
  }
  return t;
}

// Campolongo et al. (2007): sum over all pairs of points of the Euclidean
// distance, in the unit cube.
double trajectory_distance(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  double d = 0.0;
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index j = 0; j < b.rows(); ++j) d += (a.row(i) - b.row(j)).norm();
  return d;
}

// Greedy selection of r of the candidates maximizing the spread
// sqrt(sum of squared pairwise distances): the farthest pair first, then
// repeatedly the candidate with the largest sum of squared distances to those
// chosen.  Returns the chosen indices in increasing order.
std::vector<int> select_spread(const std::vector<Eigen::MatrixXd>& candidates, int r) {
  const int m = static_cast<int>(candidates.size());
  Eigen::MatrixXd d2 = Eigen::MatrixXd::Zero(m, m);
  for (int a = 0; a < m; ++a)
    for (int b = a + 1; b < m; ++b) {
      const double d =
          trajectory_distance(candidates[static_cast<std::size_t>(a)], candidates[static_cast<std::size_t>(b)]);
      d2(a, b) = d2(b, a) = d * d;
    }
  Eigen::Index first = 0, second = 0;
  d2.maxCoeff(&first, &second);
  std::vector<char> chosen(static_cast<std::size_t>(m), 0);
  chosen[static_cast<std::size_t>(first)] = chosen[static_cast<std::size_t>(second)] = 1;
  Eigen::VectorXd score = d2.col(first) + d2.col(second);
  for (int count = 2; count < r; ++count) {
    int best = -1;
    for (int c = 0; c < m; ++c)
      if (!chosen[static_cast<std::size_t>(c)] && (best < 0 || score(c) > score(best))) best = c;
    chosen[static_cast<std::size_t>(best)] = 1;
    score += d2.col(best);
  }
  std::vector<int> selected;
  for (int c = 0; c < m; ++c)
    if (chosen[static_cast<std::size_t>(c)]) selected.push_back(c);
  return selected;
}

}  // namespace

Eigen::MatrixXd morris_design(const std::vector<ParameterRange>& ranges, const MorrisOptions& options) {
  gsa_detail::check_ranges(ranges, "morris");
  check_options(options);
  const int k = static_cast<int>(ranges.size());
  const int r = options.trajectories;
  const int levels = options.levels;

  std::seed_seq seeds{options.seed, 0x4d6f7272u /* design stream */};
  std::mt19937 generator(seeds);
  const int n_candidates = options.candidates > 0 ? options.candidates : r;
  std::vector<Eigen::MatrixXi> trajectories;
  trajectories.reserve(static_cast<std::size_t>(n_candidates));
  for (int t = 0; t < n_candidates; ++t) trajectories.push_back(random_trajectory(k, levels, generator));

  const double scale = 1.0 / double(levels - 1);
  std::vector<int> selected;
  if (n_candidates > r) {
    std::vector<Eigen::MatrixXd> unit;
    unit.reserve(trajectories.size());
    for (const auto& t : trajectories) unit.push_back(t.cast<double>() * scale);
    selected = select_spread(unit, r);
  } else {
    for (int t = 0; t < r; ++t) selected.push_back(t);
  }

  Eigen::MatrixXd design(static_cast<Eigen::Index>(r) * (k + 1), k);
  for (int t = 0; t < r; ++t) {
    const Eigen::MatrixXi& levels_t = trajectories[static_cast<std::size_t>(selected[static_cast<std::size_t>(t)])];
    for (int m = 0; m <= k; ++m)
      for (int i = 0; i < k; ++i) {
        const double u = levels_t(m, i) * scale;
        const auto& range = ranges[static_cast<std::size_t>(i)];
        // Exact at both ends of the range.
        design(static_cast<Eigen::Index>(t) * (k + 1) + m, i) = range.lower * (1.0 - u) + range.upper * u;
      }
  }
  return design;
}

namespace {

// Which parameter each step of the r trajectories moves (`moved`), and by
// what fraction of its range (`step`); invalid_argument for a design that is
// not a Morris design.
void read_steps(const std::vector<ParameterRange>& ranges, const Eigen::MatrixXd& design, int r,
                std::vector<int>& moved, std::vector<double>& step) {
  const int k = static_cast<int>(ranges.size());
  moved.assign(static_cast<std::size_t>(r) * k, 0);
  step.assign(static_cast<std::size_t>(r) * k, 0.0);
  for (int t = 0; t < r; ++t) {
    std::vector<char> seen(static_cast<std::size_t>(k), 0);
    for (int m = 0; m < k; ++m) {
      const Eigen::Index row = static_cast<Eigen::Index>(t) * (k + 1) + m;
      int changed = -1, n_changed = 0;
      for (int i = 0; i < k; ++i)
        if (design(row + 1, i) != design(row, i)) {
          changed = i;
          ++n_changed;
        }
      if (n_changed != 1 || seen[static_cast<std::size_t>(changed)])
        throw std::invalid_argument("morris_analyse: not a Morris design: rows " + std::to_string(row) + " and " +
                                    std::to_string(row + 1) + " differ in " + std::to_string(n_changed) +
                                    " parameters" + (n_changed == 1 ? " (one already moved in this trajectory)" : ""));
      seen[static_cast<std::size_t>(changed)] = 1;
      const auto& range = ranges[static_cast<std::size_t>(changed)];
      moved[static_cast<std::size_t>(t) * k + m] = changed;
      step[static_cast<std::size_t>(t) * k + m] =
          (design(row + 1, changed) - design(row, changed)) / (range.upper - range.lower);
    }
  }
}

// mu, mu* and sigma of the elementary effects at(u, o, i) of the used trajectories.
template <typename Effect>
void estimate(const Effect& at, int n_used, int n_out, int k, MorrisResult& result) {
  result.mu = result.mu_star = result.sigma = Eigen::MatrixXd::Zero(n_out, k);
  for (int u = 0; u < n_used; ++u)
    for (int o = 0; o < n_out; ++o)
      for (int i = 0; i < k; ++i) {
        result.mu(o, i) += at(u, o, i);
        result.mu_star(o, i) += std::abs(at(u, o, i));
      }
  result.mu /= double(n_used);
  result.mu_star /= double(n_used);
  for (int u = 0; u < n_used; ++u)
    for (int o = 0; o < n_out; ++o)
      for (int i = 0; i < k; ++i) {
        const double d = at(u, o, i) - result.mu(o, i);
        result.sigma(o, i) += d * d;
      }
  result.sigma = (result.sigma / double(n_used - 1)).cwiseSqrt();
}

// Bootstrap half-width of mu* over the used trajectories.
template <typename Effect>
void bootstrap_interval(const MorrisOptions& options, const Effect& at, int n_used, int n_out, int k,
                        MorrisResult& result) {
  const double z = gsa_detail::two_sided_z(options.confidence);
  std::seed_seq seeds{options.seed, 0x426f6f74u /* bootstrap stream */};
  std::mt19937 generator(seeds);
  const int b_count = options.bootstrap;
  Eigen::MatrixXd replicates = Eigen::MatrixXd::Zero(b_count, static_cast<Eigen::Index>(n_out) * k);
  for (int b = 0; b < b_count; ++b)
    for (int draw = 0; draw < n_used; ++draw) {
      const int u = static_cast<int>(uniform_index(generator(), static_cast<std::size_t>(n_used)));
      for (int o = 0; o < n_out; ++o)
        for (int i = 0; i < k; ++i) replicates(b, static_cast<Eigen::Index>(o) * k + i) += std::abs(at(u, o, i));
    }
  replicates /= double(n_used);
  for (int o = 0; o < n_out; ++o)
    for (int i = 0; i < k; ++i) {
      const auto column = replicates.col(static_cast<Eigen::Index>(o) * k + i);
      result.mu_star_conf(o, i) = z * gsa_detail::sample_std(std::vector<double>(column.begin(), column.end()));
    }
}

}  // namespace

MorrisResult morris_analyse(const std::vector<ParameterRange>& ranges, const MorrisOptions& options,
                            const Eigen::MatrixXd& design, const std::vector<std::vector<double>>& outputs) {
  const int r = gsa_detail::check_analysis_input(ranges, options.bootstrap, design, outputs, "morris", 1);
  const int k = static_cast<int>(ranges.size());
  std::vector<int> moved;
  std::vector<double> step;
  read_steps(ranges, design, r, moved, step);

  MorrisResult result;
  std::vector<char> usable;
  const int n_out = gsa_detail::usable_runs(outputs, usable);
  for (char u : usable) result.failed += u ? 0 : 1;
  std::vector<int> used;
  for (int t = 0; t < r; ++t) {
    bool ok = true;
    for (int m = 0; m <= k; ++m) ok = ok && usable[static_cast<std::size_t>(t) * (k + 1) + m];
    if (ok) used.push_back(t);
  }
  result.used = static_cast<int>(used.size());
  result.excluded = r - result.used;
  if (result.used < 2)
    throw SolverError("morris: only " + std::to_string(result.used) + " of " + std::to_string(r) +
                      " trajectories without a failed run (" + std::to_string(result.failed) +
                      " failed runs); at least 2 are needed");

  // ee[(u * n_out + o) * k + i]: elementary effect of parameter i on output o
  // in used trajectory u.
  const int n_used = result.used;
  std::vector<double> ee(static_cast<std::size_t>(n_used) * n_out * k);
  for (int u = 0; u < n_used; ++u) {
    const int t = used[static_cast<std::size_t>(u)];
    for (int m = 0; m < k; ++m) {
      const std::size_t s = static_cast<std::size_t>(t) * k + m;
      const auto& before = outputs[static_cast<std::size_t>(t) * (k + 1) + m];
      const auto& after = outputs[static_cast<std::size_t>(t) * (k + 1) + m + 1];
      for (int o = 0; o < n_out; ++o)
        ee[(static_cast<std::size_t>(u) * n_out + o) * k + moved[s]] =
            (after[static_cast<std::size_t>(o)] - before[static_cast<std::size_t>(o)]) / step[s];
    }
  }
  auto at = [&](int u, int o, int i) { return ee[(static_cast<std::size_t>(u) * n_out + o) * k + i]; };

  estimate(at, n_used, n_out, k, result);
  result.mu_star_conf = Eigen::MatrixXd::Constant(n_out, k, std::numeric_limits<double>::quiet_NaN());
  if (options.bootstrap > 0) bootstrap_interval(options, at, n_used, n_out, k, result);
  return result;
}

}  // namespace ancfit

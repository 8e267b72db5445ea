// Sobol indices: Saltelli (2010) design from a digitally shifted Sobol
// sequence, first-order (Saltelli 2010) and total (Jansen 1999) estimators,
// bootstrap over the base rows.
#include <boost/random/sobol.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "ancfit/general/errors.hpp"
#include "ancfit/sensitivity/sobol.hpp"
#include "sensitivity/gsa_detail.hpp"

namespace ancfit {

namespace {

// boost::random::sobol's default direction table.
constexpr std::size_t kMaxSobolDimension = 3667;

void check_options(const SobolOptions& options) {
  if (options.base_samples < 2)
    throw InputError("sobol: base_samples must be >= 2, got " + std::to_string(options.base_samples));
  if (options.bootstrap < 0)
    throw InputError("sobol: bootstrap must be >= 0, got " + std::to_string(options.bootstrap));
}

// The model outputs arranged by block: f[block][j], block 0 = A, 1 = B,
// 2 + i = AB_i, for one output.
struct Blocks {
  int k = 0;
  std::vector<std::vector<double>> f;
};

// S1 and ST of one output from the base rows `rows` (repeats allowed).
// Outputs are centred by the mean of [f_A; f_B] of these rows first, which
// leaves V and ST unchanged and makes S1 invariant to a constant offset of
// the output (without it the S1 estimator's error grows with |mean / std|).
void estimate(const Blocks& blocks, const std::vector<std::size_t>& rows, double* s1, double* st) {
  const int k = blocks.k;
  const auto& a = blocks.f[0];
  const auto& b = blocks.f[1];
  const double n = double(rows.size());
  double mean = 0.0;
  bool constant = true;
  const double first = a[rows[0]];
  for (std::size_t j : rows) {
    mean += a[j] + b[j];
    constant = constant && a[j] == first && b[j] == first;
  }
  mean /= 2.0 * n;
  double variance = 0.0;
  for (std::size_t j : rows) variance += (a[j] - mean) * (a[j] - mean) + (b[j] - mean) * (b[j] - mean);
  variance /= 2.0 * n;
  if (constant || !(variance > 0.0)) {
    for (int i = 0; i < k; ++i) s1[i] = st[i] = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  for (int i = 0; i < k; ++i) {
    const auto& ab = blocks.f[static_cast<std::size_t>(2 + i)];
    double first_sum = 0.0, total_sum = 0.0;
    for (std::size_t j : rows) {
      first_sum += (b[j] - mean) * (ab[j] - a[j]);
      total_sum += (a[j] - ab[j]) * (a[j] - ab[j]);
    }
    s1[i] = first_sum / n / variance;
    st[i] = 0.5 * total_sum / n / variance;
  }
}

}  // namespace

Eigen::MatrixXd saltelli_design(const std::vector<ParameterRange>& ranges, const SobolOptions& options) {
  gsa_detail::check_ranges(ranges, "sobol");
  check_options(options);
  const std::size_t k = ranges.size();
  if (2 * k > kMaxSobolDimension)
    throw InputError("sobol: at most " + std::to_string(kMaxSobolDimension / 2) + " parameters, got " +
                     std::to_string(k));
  const Eigen::Index n = options.base_samples;

  std::vector<std::uint64_t> shift(2 * k, 0);
  if (options.seed != 0) {
    std::seed_seq seeds{options.seed, 0x53686674u /* digital shift stream */};
    std::mt19937_64 generator(seeds);
    for (auto& s : shift) s = generator();
  }

  // Points 0 .. N-1 of the sequence (shifted), or N .. 2N-1 (unshifted, to
  // keep clear of the origin): for N a power of 2 either is a (t, m, s)-net.
  // boost's sequence starts at point 1.
  boost::random::sobol sequence(2 * k);
  static_assert(sizeof(boost::random::sobol::result_type) == 8);
  if (options.seed == 0) sequence.discard(static_cast<std::uintmax_t>(n - 1) * 2 * k);
  Eigen::MatrixXd design(n * static_cast<Eigen::Index>(k + 2), static_cast<Eigen::Index>(k));
  std::vector<double> point(2 * k);
  for (Eigen::Index j = 0; j < n; ++j) {
    const bool origin = options.seed != 0 && j == 0;
    for (std::size_t d = 0; d < 2 * k; ++d) {
      const std::uint64_t raw = origin ? 0 : static_cast<std::uint64_t>(sequence());
      const std::uint64_t bits = raw ^ shift[d];
      point[d] = static_cast<double>(bits >> 11) * 0x1p-53;  // [0, 1)
    }
    for (std::size_t i = 0; i < k; ++i) {
      const auto& range = ranges[i];
      const double width = range.upper - range.lower;
      const Eigen::Index c = static_cast<Eigen::Index>(i);
      design(j, c) = range.lower + point[i] * width;          // A
      design(n + j, c) = range.lower + point[k + i] * width;  // B
    }
  }
  for (std::size_t i = 0; i < k; ++i) {
    auto block = design.middleRows(static_cast<Eigen::Index>(2 + i) * n, n);
    block = design.topRows(n);
    block.col(static_cast<Eigen::Index>(i)) = design.middleRows(n, n).col(static_cast<Eigen::Index>(i));
  }
  return design;
}

namespace {

// Bootstrap half-widths of S1 and ST over the used base rows.
void bootstrap_intervals(const SobolOptions& options, const std::vector<Blocks>& per_output,
                         const std::vector<std::size_t>& used, SobolResult& result) {
  const int n_out = static_cast<int>(per_output.size());
  const int k = static_cast<int>(result.S1.cols());
  std::vector<double> s1(static_cast<std::size_t>(k)), st(static_cast<std::size_t>(k));
  const double z = gsa_detail::two_sided_z(options.confidence);
  std::seed_seq seeds{options.seed, 0x426f6f74u /* bootstrap stream */};
  std::mt19937 generator(seeds);
  const int b_count = options.bootstrap;
  // replicates[(o * k + i)][b]
  std::vector<std::vector<double>> rep_s1(static_cast<std::size_t>(n_out) * k,
                                          std::vector<double>(static_cast<std::size_t>(b_count)));
  std::vector<std::vector<double>> rep_st = rep_s1;
  std::vector<std::size_t> sample(used.size());
  for (int b = 0; b < b_count; ++b) {
    for (auto& j : sample) j = used[gsa_detail::uniform_index(generator(), used.size())];
    for (int o = 0; o < n_out; ++o) {
      estimate(per_output[static_cast<std::size_t>(o)], sample, s1.data(), st.data());
      for (int i = 0; i < k; ++i) {
        const std::size_t c = static_cast<std::size_t>(o) * k + i;
        rep_s1[c][static_cast<std::size_t>(b)] = s1[static_cast<std::size_t>(i)];
        rep_st[c][static_cast<std::size_t>(b)] = st[static_cast<std::size_t>(i)];
      }
    }
  }
  for (int o = 0; o < n_out; ++o)
    for (int i = 0; i < k; ++i) {
      const std::size_t c = static_cast<std::size_t>(o) * k + i;
      result.S1_conf(o, i) = z * gsa_detail::sample_std(rep_s1[c]);
      result.ST_conf(o, i) = z * gsa_detail::sample_std(rep_st[c]);
    }
}

}  // namespace

SobolResult sobol_analyse(const std::vector<ParameterRange>& ranges, const SobolOptions& options,
                          const Eigen::MatrixXd& design, const std::vector<std::vector<double>>& outputs) {
  const std::size_t n = static_cast<std::size_t>(
      gsa_detail::check_analysis_input(ranges, options.bootstrap, design, outputs, "sobol", 2));
  const int k = static_cast<int>(ranges.size());

  SobolResult result;
  std::vector<char> usable;
  const int n_out = gsa_detail::usable_runs(outputs, usable);
  for (char u : usable) result.failed += u ? 0 : 1;
  std::vector<std::size_t> used;
  for (std::size_t j = 0; j < n; ++j) {
    bool ok = true;
    for (int block = 0; block < k + 2; ++block) ok = ok && usable[static_cast<std::size_t>(block) * n + j];
    if (ok) used.push_back(j);
  }
  result.used = static_cast<int>(used.size());
  result.excluded = static_cast<int>(n) - result.used;
  if (result.used < 2)
    throw SolverError("sobol: only " + std::to_string(result.used) + " of " + std::to_string(n) +
                      " base rows without a failed run (" + std::to_string(result.failed) +
                      " failed runs); at least 2 are needed");

  std::vector<Blocks> per_output(static_cast<std::size_t>(n_out));
  for (int o = 0; o < n_out; ++o) {
    Blocks& blocks = per_output[static_cast<std::size_t>(o)];
    blocks.k = k;
    blocks.f.assign(static_cast<std::size_t>(k + 2), std::vector<double>(n, 0.0));
    for (int block = 0; block < k + 2; ++block)
      for (std::size_t j : used)
        blocks.f[static_cast<std::size_t>(block)][j] =
            outputs[static_cast<std::size_t>(block) * n + j][static_cast<std::size_t>(o)];
  }

  result.S1.resize(n_out, k);
  result.ST.resize(n_out, k);
  std::vector<double> s1(static_cast<std::size_t>(k)), st(static_cast<std::size_t>(k));
  for (int o = 0; o < n_out; ++o) {
    estimate(per_output[static_cast<std::size_t>(o)], used, s1.data(), st.data());
    for (int i = 0; i < k; ++i) {
      result.S1(o, i) = s1[static_cast<std::size_t>(i)];
      result.ST(o, i) = st[static_cast<std::size_t>(i)];
    }
  }

  const double nan = std::numeric_limits<double>::quiet_NaN();
  result.S1_conf = Eigen::MatrixXd::Constant(n_out, k, nan);
  result.ST_conf = Eigen::MatrixXd::Constant(n_out, k, nan);
  if (options.bootstrap > 0) bootstrap_intervals(options, per_output, used, result);
  return result;
}

}  // namespace ancfit

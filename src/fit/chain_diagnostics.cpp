// Autocorrelation time, split R-hat and quantiles of chains (chain_diagnostics.hpp).
#include "ancfit/fit/chain_diagnostics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace ancfit {

AutocorrelationTime integrated_autocorrelation_time(const Eigen::MatrixXd& series, double c) {
  const Eigen::Index n = series.rows(), walkers = series.cols();
  AutocorrelationTime result;
  result.tau = 1.0;
  if (n < 2 || walkers < 1) return result;
  // Centred chains, and each walker's lag-0 autocovariance.
  Eigen::MatrixXd centred = series.rowwise() - series.colwise().mean();
  Eigen::VectorXd variance = centred.colwise().squaredNorm().transpose() / double(n);
  int informative = 0;
  for (Eigen::Index k = 0; k < walkers; ++k) informative += variance(k) > 0.0;
  if (informative == 0) return result;
  // Lag by lag, only as far as the window needs (O(N M K), no FFT).
  double tau = 1.0;
  for (Eigen::Index lag = 1; lag < n; ++lag) {
    double rho = 0.0;
    for (Eigen::Index k = 0; k < walkers; ++k) {
      if (!(variance(k) > 0.0)) continue;
      const double covariance = centred.col(k).head(n - lag).dot(centred.col(k).tail(n - lag)) / double(n);
      rho += covariance / variance(k);
    }
    tau += 2.0 * rho / informative;
    result.tau = tau;
    result.window = static_cast<int>(lag);
    if (double(lag) >= c * tau) {
      result.windowed = true;
      break;
    }
  }
  return result;
}

double split_rhat(const Eigen::MatrixXd& series, int groups) {
  const Eigen::Index half = series.rows() / 2, walkers = series.cols();
  if (groups < 1 || walkers % groups != 0)
    throw std::invalid_argument("split_rhat: expected groups dividing the " + std::to_string(walkers) +
                                " walkers, got " + std::to_string(groups));
  if (half < 2 || walkers < 1) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::Index sequences = 2 * groups, n = half * (walkers / groups);
  Eigen::VectorXd sums = Eigen::VectorXd::Zero(sequences), means(sequences), variances(sequences);
  // The first `half` and the last `half` draws of each walker (an odd N
  // leaves its middle one out), sequence 2 g + h for group g, half h.
  const auto part = [&](Eigen::Index k, int h) { return h == 0 ? series.col(k).head(half) : series.col(k).tail(half); };
  for (Eigen::Index k = 0; k < walkers; ++k)
    for (int h = 0; h < 2; ++h) sums(2 * (k % groups) + h) += part(k, h).sum();
  means = sums / double(n);
  variances.setZero();
  for (Eigen::Index k = 0; k < walkers; ++k)
    for (int h = 0; h < 2; ++h) {
      const Eigen::Index s = 2 * (k % groups) + h;
      variances(s) += (part(k, h).array() - means(s)).square().sum();
    }
  variances /= double(n - 1);
  const double within = variances.mean();
  const double between = double(n) * (means.array() - means.mean()).square().sum() / double(sequences - 1);
  if (!(within > 0.0)) return between > 0.0 ? std::numeric_limits<double>::infinity() : 1.0;
  const double pooled = (double(n - 1) / double(n)) * within + between / double(n);
  return std::sqrt(pooled / within);
}

int rhat_groups(int walkers) {
  for (int g = 4; g > 1; --g)
    if (walkers % g == 0) return g;
  return 1;
}

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  if (!(q >= 0.0 && q <= 1.0)) throw std::invalid_argument("quantile: expected 0 <= q <= 1");
  std::sort(values.begin(), values.end());
  const double position = q * double(values.size() - 1);
  const std::size_t below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, values.size() - 1);
  const double fraction = position - double(below);
  return values[below] + fraction * (values[above] - values[below]);
}

}  // namespace ancfit

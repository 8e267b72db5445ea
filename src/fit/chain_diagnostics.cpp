// Autocorrelation time, split R-hat and quantiles of chains (chain_diagnostics.hpp).
#include "ancfit/fit/chain_diagnostics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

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

double split_rhat(const Eigen::MatrixXd& series) {
  const Eigen::Index n = series.rows() / 2, walkers = series.cols();
  if (n < 2 || walkers < 1) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::Index sequences = 2 * walkers;
  Eigen::VectorXd means(sequences), variances(sequences);
  for (Eigen::Index k = 0; k < walkers; ++k) {
    // The first n and the last n draws (an odd N leaves its middle one out).
    const Eigen::VectorXd parts[2] = {series.col(k).head(n), series.col(k).tail(n)};
    for (int h = 0; h < 2; ++h) {
      const double mean = parts[h].mean();
      means(2 * k + h) = mean;
      variances(2 * k + h) = (parts[h].array() - mean).square().sum() / double(n - 1);
    }
  }
  const double within = variances.mean();
  const double between = double(n) * (means.array() - means.mean()).square().sum() / double(sequences - 1);
  if (!(within > 0.0)) return between > 0.0 ? std::numeric_limits<double>::infinity() : 1.0;
  const double pooled = (double(n - 1) / double(n)) * within + between / double(n);
  return std::sqrt(pooled / within);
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

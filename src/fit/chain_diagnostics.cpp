// Autocorrelation time, split R-hat, the trust decision and quantiles of
// chains (chain_diagnostics.hpp).
#include "ancfit/fit/chain_diagnostics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "ancfit/general/format.hpp"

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

ParameterChainDiagnostics diagnose_chain(std::string label, const Eigen::MatrixXd& series) {
  ParameterChainDiagnostics d;
  d.label = std::move(label);
  const AutocorrelationTime t = integrated_autocorrelation_time(series);
  d.tau = t.tau;
  d.tau_windowed = t.windowed;
  d.rhat = split_rhat(series, rhat_groups(static_cast<int>(series.cols())));
  return d;
}

ChainTrust decide_trust(const std::vector<ParameterChainDiagnostics>& parameters, long burn_in, long completed,
                        bool interrupted) {
  const long kept = completed - burn_in;
  // printf's %g, as the reports write their numbers.
  const auto g = [](double value, int digits = 3) { return format_significant(value, digits); };
  ChainTrust trust;
  std::vector<std::string>& reasons = trust.reasons;
  if (kept < 4) {
    reasons.push_back("only " + std::to_string(kept) + " iterations after burn-in");
  } else {
    for (const ParameterChainDiagnostics& s : parameters) {
      if (!s.tau_windowed)
        reasons.push_back(s.label + ": the autocorrelation window did not close (tau > " + g(s.tau) + " of " +
                          std::to_string(kept) + " iterations)");
      else if (double(kept) < 50.0 * s.tau)
        reasons.push_back(s.label + ": " + std::to_string(kept) +
                          " iterations after burn-in < 50 tau = " + g(50.0 * s.tau));
      if (!(s.rhat <= 1.01)) reasons.push_back(s.label + ": split R-hat " + g(s.rhat, 4) + " > 1.01");
      if (double(burn_in) < 3.0 * s.tau)
        reasons.push_back(s.label + ": burn-in " + std::to_string(burn_in) + " < 3 tau = " + g(3.0 * s.tau));
    }
  }
  if (interrupted) reasons.push_back("interrupted after " + std::to_string(completed) + " iterations");
  trust.trusted = reasons.empty();
  if (!trust.trusted && !interrupted && kept >= 4) {
    // How long would do: 50 tau after a burn-in of the same share, with half
    // again for tau's own growth (an unclosed window: tau is a lower bound).
    double tau = 0.0;
    bool open = false;
    for (const ParameterChainDiagnostics& s : parameters) tau = std::max(tau, s.tau), open |= !s.tau_windowed;
    const double kept_share = double(kept) / double(completed);
    double steps = 1.5 * 50.0 * tau / kept_share;
    if (open) steps = std::max(steps, 2.0 * double(completed));
    steps = std::max(steps, double(completed) + 100.0);
    trust.suggested_steps = static_cast<long>(std::ceil(steps / 100.0)) * 100;
    trust.suggested_burn_in = static_cast<long>(std::ceil(double(trust.suggested_steps) * (1.0 - kept_share)));
    trust.longest_tau = tau;
  }
  return trust;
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

// The optimal-design criteria (design_criteria.hpp).
#include "ancfit/fit/design_criteria.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace ancfit {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

PredictedUncertainty undetermined(Eigen::Index p) {
  PredictedUncertainty u;
  u.log_det = kInf;
  u.trace = kInf;
  u.std_error = Eigen::VectorXd::Constant(p, kInf);
  u.determined = false;
  return u;
}

// The covariance C = s2 F^-1 (parameter units) and log det C, or nothing
// when F is singular at the tolerance.
bool covariance_of(const Eigen::MatrixXd& information, double variance_factor, const Eigen::VectorXd& scale,
                   Eigen::MatrixXd& covariance, double& log_det) {
  const Eigen::Index p = information.rows();
  if (information.cols() != p || scale.size() != p)
    throw std::invalid_argument("design criteria: information is not p x p with p scales");
  for (Eigen::Index j = 0; j < p; ++j)
    if (!(scale(j) > 0.0) || !std::isfinite(scale(j)))
      throw std::invalid_argument("design criteria: scale must be positive and finite");
  if (!information.allFinite() || !std::isfinite(variance_factor) || !(variance_factor >= 0.0)) return false;
  // Symmetrize exactly: J^T J products are symmetric to round-off only.
  const Eigen::MatrixXd scaled =
      scale.asDiagonal() * (0.5 * (information + information.transpose())) * scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(scaled);
  if (eigen.info() != Eigen::Success) return false;
  const Eigen::VectorXd& lambda = eigen.eigenvalues();  // ascending
  if (p == 0) {
    covariance.resize(0, 0);
    log_det = 0.0;
    return true;
  }
  if (!(lambda(0) > kDesignEigenvalueTolerance * lambda(p - 1))) return false;
  const Eigen::MatrixXd& v = eigen.eigenvectors();
  const Eigen::MatrixXd scaled_inverse = v * lambda.cwiseInverse().asDiagonal() * v.transpose();
  covariance = variance_factor * (scale.asDiagonal() * scaled_inverse * scale.asDiagonal());
  double sum_log_lambda = 0.0, sum_log_scale = 0.0;
  for (Eigen::Index j = 0; j < p; ++j) sum_log_lambda += std::log(lambda(j)), sum_log_scale += std::log(scale(j));
  log_det = static_cast<double>(p) * std::log(variance_factor) - sum_log_lambda + 2.0 * sum_log_scale;
  return true;
}

}  // namespace

PredictedUncertainty predicted_uncertainty(const Eigen::MatrixXd& information, double variance_factor,
                                           const Eigen::VectorXd& scale) {
  Eigen::MatrixXd covariance;
  PredictedUncertainty u;
  if (!covariance_of(information, variance_factor, scale, covariance, u.log_det))
    return undetermined(information.rows());
  u.trace = covariance.trace();
  u.std_error = covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  return u;
}

PredictedUncertainty expected_uncertainty(const std::vector<Eigen::MatrixXd>& information, double variance_factor,
                                          const Eigen::VectorXd& scale) {
  if (information.empty()) throw std::invalid_argument("expected_uncertainty: no samples");
  const Eigen::Index p = information.front().rows();
  double log_det = 0.0, trace = 0.0;
  Eigen::VectorXd variance = Eigen::VectorXd::Zero(p);
  for (const Eigen::MatrixXd& f : information) {
    Eigen::MatrixXd covariance;
    double sample_log_det = 0.0;
    if (!covariance_of(f, variance_factor, scale, covariance, sample_log_det)) return undetermined(p);
    log_det += sample_log_det;
    trace += covariance.trace();
    variance += covariance.diagonal().cwiseMax(0.0);
  }
  const double n = static_cast<double>(information.size());
  PredictedUncertainty u;
  u.log_det = log_det / n;
  u.trace = trace / n;
  u.std_error = (variance / n).cwiseSqrt();
  return u;
}

std::vector<int> ascending_ranks(const std::vector<double>& values) {
  std::vector<int> order(values.size());
  std::iota(order.begin(), order.end(), 0);
  // NaN sorts after everything, +inf before NaN; equal values by index.
  const auto key = [&](int i) { return std::isnan(values[i]) ? 2 : (values[i] == kInf ? 1 : 0); };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (key(a) != key(b)) return key(a) < key(b);
    return key(a) == 0 && values[a] < values[b];
  });
  std::vector<int> rank(values.size());
  for (std::size_t r = 0; r < order.size(); ++r) rank[order[r]] = static_cast<int>(r) + 1;
  return rank;
}

std::vector<GreedyStep> greedy_design(const std::vector<Eigen::MatrixXd>& current,
                                      const std::vector<std::vector<Eigen::MatrixXd>>& candidates, int count,
                                      double variance_factor, const Eigen::VectorXd& scale) {
  const std::size_t samples = current.size();
  for (const auto& c : candidates)
    if (c.size() != samples) throw std::invalid_argument("greedy_design: a candidate without every sample");
  std::vector<Eigen::MatrixXd> design = current;
  std::vector<bool> chosen(candidates.size(), false);
  std::vector<GreedyStep> steps;
  for (int step = 0; step < count; ++step) {
    GreedyStep best;
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      if (chosen[c]) continue;
      bool finite = true;
      for (const Eigen::MatrixXd& f : candidates[c]) finite &= f.allFinite();
      if (!finite) continue;
      std::vector<Eigen::MatrixXd> with = design;
      for (std::size_t s = 0; s < samples; ++s) with[s] += candidates[c][s];
      PredictedUncertainty u = expected_uncertainty(with, variance_factor, scale);
      // A design that leaves a parameter undetermined (log det +inf) is never
      // chosen: among such designs the order would be the candidates' index.
      // Strictly better only: the lower index wins a tie.
      if (!std::isfinite(u.log_det)) continue;
      if (best.candidate < 0 || u.log_det < best.uncertainty.log_det) {
        best.candidate = static_cast<int>(c);
        best.uncertainty = std::move(u);
      }
    }
    if (best.candidate < 0) break;
    chosen[best.candidate] = true;
    for (std::size_t s = 0; s < samples; ++s) design[s] += candidates[best.candidate][s];
    steps.push_back(std::move(best));
  }
  return steps;
}

}  // namespace ancfit

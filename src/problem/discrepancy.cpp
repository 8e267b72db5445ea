// The discrepancy's kernels, whitening and estimate (include/ancfit/problem/discrepancy.hpp).
#include "ancfit/problem/discrepancy.hpp"

#include <Eigen/Cholesky>

#include <cmath>
#include <stdexcept>

namespace ancfit {
namespace {

Eigen::MatrixXd cholesky_lower(const Eigen::MatrixXd& c) {
  Eigen::LLT<Eigen::MatrixXd> llt(c);
  if (llt.info() != Eigen::Success) throw std::runtime_error("discrepancy: I + S K S is not positive definite");
  return llt.matrixL();
}

// C = I + S K S.
Eigen::MatrixXd correlation(const DiscrepancyLayout& layout, const DiscrepancyHyper& hyper, int c) {
  const Eigen::VectorXd& sigma = c == 0 ? layout.sigma_x : layout.sigma_y;
  Eigen::MatrixXd m = discrepancy_covariance(layout, hyper, c);
  m = sigma.cwiseInverse().asDiagonal() * m * sigma.cwiseInverse().asDiagonal();
  m.diagonal().array() += 1.0;
  return m;
}

}  // namespace

double kernel_correlation(DiscrepancyKernel kernel, double r) {
  if (kernel == DiscrepancyKernel::SquaredExponential) return std::exp(-0.5 * r * r);
  const double root5 = std::sqrt(5.0) * r;
  return (1.0 + root5 + root5 * root5 / 3.0) * std::exp(-root5);
}

Eigen::MatrixXd discrepancy_covariance(const DiscrepancyLayout& layout, const DiscrepancyHyper& hyper, int c) {
  const Eigen::Index n = static_cast<Eigen::Index>(layout.size());
  const double amplitude = hyper.amplitude * (c == 0 ? layout.scale_x : layout.scale_y);
  Eigen::MatrixXd k(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j <= i; ++j) {
      const double between = layout.case_of[i] == layout.case_of[j] ? 1.0 : hyper.case_correlation;
      k(i, j) = k(j, i) =
          amplitude * amplitude * between *
          kernel_correlation(layout.kernel, std::abs(layout.position(i) - layout.position(j)) / hyper.length_scale);
    }
  return k;
}

Whitening make_whitening(const DiscrepancyLayout& layout, const DiscrepancyHyper& hyper) {
  Whitening w;
  w.lower_x = cholesky_lower(correlation(layout, hyper, 0));
  w.lower_y = cholesky_lower(correlation(layout, hyper, 1));
  w.log_det = 2.0 * (w.lower_x.diagonal().array().log().sum() + w.lower_y.diagonal().array().log().sum());
  return w;
}

void apply_whitening(const DiscrepancyLayout& layout, const Whitening& w, Eigen::Ref<Eigen::MatrixXd> rows) {
  const Eigen::Index n = static_cast<Eigen::Index>(layout.size());
  Eigen::MatrixXd block(n, rows.cols());
  for (int c = 0; c < 2; ++c) {
    for (Eigen::Index i = 0; i < n; ++i) block.row(i) = rows.row(layout.row[i] + c);
    (c == 0 ? w.lower_x : w.lower_y).triangularView<Eigen::Lower>().solveInPlace(block);
    for (Eigen::Index i = 0; i < n; ++i) rows.row(layout.row[i] + c) = block.row(i);
  }
}

EstimatedDiscrepancy estimate_discrepancy(const DiscrepancyLayout& layout, const DiscrepancyHyper& hyper,
                                          const Eigen::VectorXd& residual_x, const Eigen::VectorXd& residual_y) {
  EstimatedDiscrepancy out;
  for (int c = 0; c < 2; ++c) {
    const Eigen::MatrixXd k = discrepancy_covariance(layout, hyper, c);
    Eigen::MatrixXd total = k;
    total.diagonal() += (c == 0 ? layout.sigma_x : layout.sigma_y).array().square().matrix();
    const Eigen::LLT<Eigen::MatrixXd> llt(total);
    const Eigen::VectorXd mean = k * llt.solve(c == 0 ? residual_x : residual_y);
    const Eigen::MatrixXd solved = llt.solve(k);
    // diag(K T^-1 K)_i = sum_j K_ji (T^-1 K)_ji, K symmetric.
    const Eigen::VectorXd sd =
        (k.diagonal() - k.cwiseProduct(solved).colwise().sum().transpose()).cwiseMax(0.0).cwiseSqrt();
    (c == 0 ? out.x : out.y) = mean;
    (c == 0 ? out.x_sd : out.y_sd) = sd;
  }
  return out;
}

}  // namespace ancfit

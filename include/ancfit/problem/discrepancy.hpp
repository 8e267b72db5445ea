// The discrepancy model of a fit ([discrepancy] model = "gp",
// docs/calibration.md "A discrepancy model"):
//
//   data_c(s, k) = model_c(theta; s, k) + delta_c(s, k) + noise,   c = x, y
//   cov(delta_c(s, k), delta_c(s', k')) = (alpha R_c)^2 rho(|s - s'| / l) (k == k' ? 1 : lambda)
//   noise ~ N(0, diag sigma^2)
//
// with s the marker's position along the pipe (its depth z, or its arc
// length with solver.match = "arc-length"; the two differ by the pipe's
// slope, under 0.1 % in the tank), k the case, R_c the RMS measured
// deflection of coordinate c over every run, alpha the amplitude as a
// fraction of it, l the length scale (m) and lambda the correlation of two
// cases' discrepancies (a load-model error is common to every rpm).
// Why one relative amplitude and a correlation between cases, not an
// amplitude per coordinate and independent cases: docs/calibration.md.
//
// The fit becomes generalized least squares.  With the weighted
// standardized residuals e = sqrt(w) (model - data) / sigma of every case
// (the rows of FitProblem::case_residuals) and, per coordinate,
//   C = I + S K S,  S = diag(1 / sigma),  C = L L^T,
// the residual vector is L^-1 e (markers ordered by case, then along the
// pipe) and its Jacobian L^-1 de/dtheta: still exact.  This file: the
// kernels, the whitening, the estimated discrepancy; the hyperparameters
// are estimated in fit_solve.cpp.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "ancfit/problem/fit_spec.hpp"

namespace ancfit {

// rho(r) for r = distance / length >= 0: Matern 5/2 (1 + sqrt5 r + 5 r^2/3)
// exp(-sqrt5 r), squared exponential exp(-r^2 / 2).
double kernel_correlation(DiscrepancyKernel kernel, double r);

struct DiscrepancyHyper {
  double amplitude = 0.0;         // alpha: a fraction of each coordinate's RMS deflection
  double length_scale = 1.0;      // l, m
  double case_correlation = 0.0;  // lambda in [0, 1)
};

// Every marker of every case in one list, ordered by case, then along the
// pipe; `marker` is its index in its case's run (file order), `row` its x
// row in the residual vector (its y row is row + 1).
struct DiscrepancyLayout {
  std::vector<int> case_of;
  std::vector<Eigen::Index> marker, row;
  Eigen::VectorXd position, sigma_x, sigma_y;
  double scale_x = 0.0, scale_y = 0.0;  // R_x, R_y (m)
  DiscrepancyKernel kernel = DiscrepancyKernel::Matern52;
  std::size_t size() const { return case_of.size(); }
};

// The covariance K of coordinate c (0: x, 1: y) over the layout's markers, m^2.
Eigen::MatrixXd discrepancy_covariance(const DiscrepancyLayout& layout, const DiscrepancyHyper& hyper, int c);

struct Whitening {
  Eigen::MatrixXd lower_x, lower_y;  // Cholesky factors of C, per coordinate
  double log_det = 0.0;              // log det C_x + log det C_y
};

// Throws std::runtime_error if C is not positive definite (cannot happen:
// its eigenvalues are >= 1).
Whitening make_whitening(const DiscrepancyLayout& layout, const DiscrepancyHyper& hyper);

// L^-1 applied per coordinate to the layout's rows of `rows` (other rows,
// the material tests', untouched).
void apply_whitening(const DiscrepancyLayout& layout, const Whitening& w, Eigen::Ref<Eigen::MatrixXd> rows);

// The discrepancy's posterior at every marker of the layout, in its order:
// mean K (Sigma + K)^-1 (data - model) and sd sqrt(diag(K - K (Sigma + K)^-1 K)),
// per coordinate; residual_x/y = data - model (m), in the layout's order.
struct EstimatedDiscrepancy {
  Eigen::VectorXd x, y, x_sd, y_sd;
};
EstimatedDiscrepancy estimate_discrepancy(const DiscrepancyLayout& layout, const DiscrepancyHyper& hyper,
                                          const Eigen::VectorXd& residual_x, const Eigen::VectorXd& residual_y);

}  // namespace ancfit

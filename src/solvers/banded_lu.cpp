#include "ancfit/solvers/banded_lu.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

extern "C" {
void dgbtrf_(const int* m, const int* n, const int* kl, const int* ku, double* ab, const int* ldab, int* ipiv,
             int* info);
void dgbtrs_(const char* trans, const int* n, const int* kl, const int* ku, const int* nrhs, const double* ab,
             const int* ldab, const int* ipiv, double* b, const int* ldb, int* info);
}

namespace ancfit {

BandedLU::BandedLU(const Eigen::SparseMatrix<double>& pattern) : n_(static_cast<int>(pattern.rows())) {
  if (pattern.rows() != pattern.cols()) throw std::invalid_argument("BandedLU: not square");
  for (int col = 0; col < pattern.outerSize(); ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(pattern, col); it; ++it) {
      kl_ = std::max(kl_, static_cast<int>(it.row()) - col);
      ku_ = std::max(ku_, col - static_cast<int>(it.row()));
    }
  // LAPACK band storage with kl extra rows for the fill-in of pivoting.
  ldab_ = 2 * kl_ + ku_ + 1;
  band_.assign(static_cast<std::size_t>(ldab_) * n_, 0.0);
  pivots_.assign(n_, 0);
}

bool BandedLU::factorize(const Eigen::SparseMatrix<double>& a) {
  std::fill(band_.begin(), band_.end(), 0.0);
  // Equilibrate (as LAPACK's dgbequ): rows by their largest entry, then
  // columns.  Positions (m) and gradients (1) of long elements differ in
  // stiffness by l^2; unscaled, the LU of a 25 m-element mesh loses half
  // its digits and Newton stalls at the solve's accuracy.
  row_scale_.assign(n_, 0.0);
  column_scale_.assign(n_, 0.0);
  for (int col = 0; col < a.outerSize(); ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(a, col); it; ++it)
      row_scale_[it.row()] = std::max(row_scale_[it.row()], std::abs(it.value()));
  for (double& r : row_scale_) r = r > 0.0 ? 1.0 / r : 1.0;
  for (int col = 0; col < a.outerSize(); ++col) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(a, col); it; ++it)
      column_scale_[col] = std::max(column_scale_[col], std::abs(it.value()) * row_scale_[it.row()]);
    column_scale_[col] = column_scale_[col] > 0.0 ? 1.0 / column_scale_[col] : 1.0;
  }
  // A(i, j) lives at AB(kl + ku + i - j, j) (0-based, column-major).
  for (int col = 0; col < a.outerSize(); ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(a, col); it; ++it)
      band_[static_cast<std::size_t>(col) * ldab_ + kl_ + ku_ + it.row() - col] =
          row_scale_[it.row()] * it.value() * column_scale_[col];
  int info = 0;
  dgbtrf_(&n_, &n_, &kl_, &ku_, band_.data(), &ldab_, pivots_.data(), &info);
  factorized_ = info == 0;
  return factorized_;
}

void BandedLU::solve_in_place(Eigen::MatrixXd& b, bool transpose) const {
  if (!factorized_) throw std::logic_error("BandedLU: solve before a successful factorize");
  const char trans = transpose ? 'T' : 'N';
  const int nrhs = static_cast<int>(b.cols()), ldb = std::max(1, static_cast<int>(b.rows()));
  // (R A C) y = R b, x = C y; transposed: (R A C)^T y = C b, x = R y.
  const std::vector<double>& before = transpose ? column_scale_ : row_scale_;
  const std::vector<double>& after = transpose ? row_scale_ : column_scale_;
  for (Eigen::Index j = 0; j < b.cols(); ++j)
    for (int i = 0; i < n_; ++i) b(i, j) *= before[i];
  int info = 0;
  dgbtrs_(&trans, &n_, &kl_, &ku_, &nrhs, band_.data(), &ldab_, pivots_.data(), b.data(), &ldb, &info);
  for (Eigen::Index j = 0; j < b.cols(); ++j)
    for (int i = 0; i < n_; ++i) b(i, j) *= after[i];
}

Eigen::VectorXd BandedLU::solve(const Eigen::VectorXd& b, bool transpose) const {
  Eigen::MatrixXd x = b;
  solve_in_place(x, transpose);
  return x;
}

}  // namespace ancfit

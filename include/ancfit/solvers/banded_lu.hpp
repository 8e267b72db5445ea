// LU factorization of a banded matrix with partial pivoting (LAPACK dgbtrf /
// dgbtrs), after row and column equilibration.  The steady Jacobian is banded (element coupling reaches 24
// coordinates) and non-symmetric; this is several times cheaper than a
// general sparse LU on it.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

namespace ancfit {

class BandedLU {
 public:
  BandedLU() = default;
  // Sizes the band from the pattern of `a` (square).
  explicit BandedLU(const Eigen::SparseMatrix<double>& pattern);

  // Copies `a` (same pattern as given at construction) and factorizes it.
  // Returns false when the matrix is singular to working precision.
  bool factorize(const Eigen::SparseMatrix<double>& a);
  bool factorized() const { return factorized_; }

  // Solves A X = B (transpose: A^T X = B) in place, B with any number of columns.
  void solve_in_place(Eigen::MatrixXd& b, bool transpose = false) const;
  Eigen::VectorXd solve(const Eigen::VectorXd& b, bool transpose = false) const;

  int size() const { return n_; }
  int lower_bandwidth() const { return kl_; }
  int upper_bandwidth() const { return ku_; }

 private:
  int n_ = 0, kl_ = 0, ku_ = 0, ldab_ = 1;
  std::vector<double> band_;
  std::vector<double> row_scale_, column_scale_;  // equilibration
  std::vector<int> pivots_;
  bool factorized_ = false;
};

}  // namespace ancfit

// Global residual and Jacobian of the steady (relative-equilibrium) problem
//
//   R(e) = omega^2 M G^2 e + Q_int(e, omega G e) - Q_ext(e)      (model.md §8)
//
// on all coordinates, and dR/de on the free ones as a sparse (banded) matrix
// whose pattern is fixed at construction, so assembly only adds into it.
// `factor` scales the external loads and the drive speed together: it is the
// continuation parameter of the steady solver (0 = unloaded and at rest).
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "ancfit/model.hpp"

namespace ancfit {

class SteadyAssembler {
 public:
  explicit SteadyAssembler(const Model& model);

  // residual: full length; jacobian: free x free (may be null).
  void evaluate(const Eigen::VectorXd& e, double factor, Eigen::VectorXd& residual,
                Eigen::SparseMatrix<double>* jacobian) const;

  // A matrix with the Jacobian's pattern (values zero).
  const Eigen::SparseMatrix<double>& pattern() const { return pattern_; }
  const Model& model() const { return model_; }

  // Adds an element matrix into a matrix with pattern(), free rows/cols only.
  void scatter(int element, const ElementMatrix& block, Eigen::SparseMatrix<double>& target) const;

 private:
  const Model& model_;
  Eigen::SparseMatrix<double> pattern_;
  std::vector<int> scatter_;  // per element, 24 x 24 (column-major): value index or -1
};

}  // namespace ancfit

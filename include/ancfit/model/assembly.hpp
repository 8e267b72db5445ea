// Global residuals and Jacobians, assembled element by element.
//
// With F(e, edot) = Q_int(e, edot) - factor Q_ext(e, edot) (internal elastic
// and viscous forces; loads and hydrodynamics scaled by `factor`):
//   steady (relative equilibrium, model.md §8)
//     R(e) = omega^2 M G^2 e + F(e, omega G e),   omega = spin * drive omega
//     dR/de = K + omega C G + omega^2 M G^2
//   transient (one Newton iteration of an implicit step)
//     R = M(e) eddot + F(e, edot),   S = M + c_velocity C + c_position K
// The steady problem takes four continuation factors (LoadLevel): `loads`
// for gravity, buoyancy, NR and user loads, `spin` for the drive speed,
// `flow` for the hydrodynamic force and `damping` for the internal viscous
// force, so that the solver can hang the pipe first (a slender pipe without
// tension has almost no lateral stiffness), then spin it up (a straight pipe
// spins in equilibrium at any speed), then turn on the current and last the
// internal damping (whose torque twists a long pipe by radians:
// docs/model-notes.md).
// K = dF/de and C = dF/dedot.  R is on all coordinates (at a prescribed one
// it is the support reaction); Jacobians on the free ones, as sparse banded
// matrices whose pattern is fixed at construction, so assembly only adds.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "ancfit/model/model.hpp"

namespace ancfit {

struct LoadLevel {
  double loads = 1.0;    // gravity, buoyancy, bottom reaction, user loads
  double flow = 1.0;     // hydrodynamic force
  double spin = 1.0;     // drive speed
  double damping = 1.0;  // internal (Kelvin-Voigt) viscous force of the spinning material
};

class Assembler {
 public:
  // `jacobians = false` skips the pattern: residuals only (cheaper to build).
  // `threads`: elements computed on that many threads; 0 = all cores for
  // meshes of 256 elements and more when called from the main thread (inside
  // a fit's or a study's worker pool: one), one thread below 256.  The
  // results do not depend on it (elements are summed in order).
  explicit Assembler(const Model& model, bool jacobians = true, int threads = 0);

  void steady(const Eigen::VectorXd& e, const LoadLevel& level, Eigen::VectorXd& residual,
              Eigen::SparseMatrix<double>* jacobian) const;

  void transient(const Eigen::VectorXd& e, const Eigen::VectorXd& edot, const Eigen::VectorXd& eddot, double factor,
                 double c_velocity, double c_position, Eigen::VectorXd& residual,
                 Eigen::SparseMatrix<double>* jacobian) const;

  // Mass matrix at e (structure, bore water, added mass), free x free.
  void mass(const Eigen::VectorXd& e, Eigen::SparseMatrix<double>& mass) const;

  // A matrix with the Jacobians' pattern (values zero).
  const Eigen::SparseMatrix<double>& pattern() const { return pattern_; }
  const Model& model() const { return model_; }

  // Adds an element matrix into a matrix with pattern(), free rows/cols only.
  void scatter(int element, const ElementMatrix& block, Eigen::SparseMatrix<double>& target) const;

 private:
  // F_e, dF_e/de, dF_e/dedot of one element (edot may be null).
  void element_force(int element, const ElementVector& e, const ElementVector* edot, double factor,
                     ElementVector& force, ElementMatrix* stiffness, ElementMatrix* damping) const;
  void prepare(Eigen::VectorXd& residual, Eigen::SparseMatrix<double>* jacobian, Eigen::Index size) const;
  void add_global_loads(const Eigen::VectorXd& e, double factor, double jacobian_scale, Eigen::VectorXd& residual,
                        Eigen::SparseMatrix<double>* jacobian) const;
  ElementMatrix element_mass(int element, const ElementVector& e) const;

  const Model& model_;
  int requested_threads_ = 0;  // as given to the constructor
  Eigen::SparseMatrix<double> pattern_;
  std::vector<int> scatter_;  // per element, 24 x 24 (column-major): value index or -1
};

}  // namespace ancfit

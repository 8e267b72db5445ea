// External loads other than hydrodynamics (model.md §5), as generalized forces.
//
// Gravity +g z on the pipe; on the submerged length (reference s beyond the
// waterline, the element quadrature split there): buoyancy -rho_w g A_o and,
// for a flooded pipe, the weight of the bore water rho_w g A_i; the bottom
// reaction NR% of the dry or submerged weight, upward at the bottom node; the
// user's distributed forces (per reference length) and point forces.  These
// do not depend on the configuration.  User point moments do: they act on the
// section gradients as Q_g = 1/2 M x g (g = r_x, r_y, r_z at the point), which
// is the moment M for an orthonormal triad.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "ancfit/case/case.hpp"
#include "ancfit/fem/element.hpp"
#include "ancfit/model/mesh.hpp"
#include "ancfit/fem/section.hpp"

namespace ancfit {

using ElementJacobianSink = std::function<void(int element, const ElementMatrix& block)>;

class ExternalLoads {
 public:
  ExternalLoads(const Case& c, const Mesh& mesh, const AnnulusSection& section);

  // Generalized force of the configuration-independent loads (full vector).
  const Eigen::VectorXd& constant_force() const { return constant_; }
  // Adds factor * the configuration-dependent loads at e to `force` and,
  // when `jacobian` is set, d(force)/de element by element.
  void add_configuration_dependent(const Eigen::VectorXd& e, double factor, Eigen::VectorXd& force,
                                   const ElementJacobianSink* jacobian) const;

  double dry_weight() const { return dry_weight_; }              // N, rho A g L
  double submerged_weight() const { return submerged_weight_; }  // N, net of buoyancy
  double bottom_reaction() const { return bottom_reaction_; }    // N, upward

 private:
  struct PointMoment {
    int element;
    double xi;
    Eigen::Vector3d moment;
  };
  void add_distributed(const Eigen::Vector3d& force_per_length, double s_from, double s_to);
  void add_point(const Eigen::Vector3d& force, double s);

  const Mesh& mesh_;
  Eigen::VectorXd constant_;
  std::vector<PointMoment> moments_;
  double dry_weight_ = 0.0, submerged_weight_ = 0.0, bottom_reaction_ = 0.0;
};

}  // namespace ancfit

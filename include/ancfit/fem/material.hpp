// Material laws: second Piola–Kirchhoff stress from the Green strain.
//
// Voigt order (xx, yy, zz, yz, xz, xy) in the material basis of the element;
// strains carry engineering shears (gamma = 2 E_ij), stresses the tensor
// components, so that the work is S . dE and the tangent is dS/dE.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

#include "ancfit/fem/material_model.hpp"

namespace ancfit {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

// Linearized (small-strain) constants of a law; every law has them.
struct SmallStrainModuli {
  double shear;    // mu
  double bulk;     // K
  double youngs;   // E = 9 K mu / (3 K + mu)
  double poisson;  // nu = (3 K - 2 mu) / (2 (3 K + mu))
  double lame() const { return bulk - 2.0 * shear / 3.0; }
};

SmallStrainModuli moduli_from_shear_bulk(double shear, double bulk);
SmallStrainModuli moduli_from_youngs_poisson(double youngs, double poisson);

// Isotropic linear law S = lambda tr(E) I + 2 mu E as a Voigt matrix.
Matrix6 isotropic_voigt_matrix(double lame, double shear);

class MaterialLaw {
 public:
  virtual ~MaterialLaw() = default;
  // Stress at `strain`; the tangent dS/dE when `tangent` is not null.
  virtual void stress(const Vector6& strain, Vector6& stress, Matrix6* tangent) const = 0;
  // Strain energy per unit reference volume (S is its gradient).
  virtual double energy(const Vector6& strain) const = 0;
  virtual SmallStrainModuli moduli() const = 0;
  virtual std::string name() const = 0;
};

// hookean: St. Venant–Kirchhoff.
std::unique_ptr<MaterialLaw> make_hookean(double youngs_modulus, double poisson_ratio);
// neo-hookean (c01 = 0) and mooney-rivlin, nearly incompressible:
// W = c10 (I1bar - 3) + c01 (I2bar - 3) + kappa/2 (J - 1)^2.
std::unique_ptr<MaterialLaw> make_mooney_rivlin(double c10, double c01, double bulk_modulus);

}  // namespace ancfit

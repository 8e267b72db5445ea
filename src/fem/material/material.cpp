#include "ancfit/fem/material.hpp"

#include <stdexcept>

namespace ancfit {

SmallStrainModuli moduli_from_shear_bulk(double shear, double bulk) {
  return {shear, bulk, 9.0 * bulk * shear / (3.0 * bulk + shear),
          (3.0 * bulk - 2.0 * shear) / (2.0 * (3.0 * bulk + shear))};
}

SmallStrainModuli moduli_from_youngs_poisson(double youngs, double poisson) {
  return {youngs / (2.0 * (1.0 + poisson)), youngs / (3.0 * (1.0 - 2.0 * poisson)), youngs,
          poisson};
}

Matrix6 isotropic_voigt_matrix(double lame, double shear) {
  Matrix6 d = Matrix6::Zero();
  d.topLeftCorner<3, 3>().setConstant(lame);
  d.topLeftCorner<3, 3>().diagonal().array() += 2.0 * shear;
  d.bottomRightCorner<3, 3>().diagonal().setConstant(shear);
  return d;
}

std::unique_ptr<MaterialLaw> make_material(const MaterialSpec& spec) {
  switch (spec.model) {
    case MaterialModel::Hookean:
      return make_hookean(spec.youngs_modulus, spec.poisson_ratio);
    case MaterialModel::NeoHookean:
      return make_mooney_rivlin(spec.c10, 0.0, spec.bulk_modulus);
    case MaterialModel::MooneyRivlin:
      return make_mooney_rivlin(spec.c10, spec.c01, spec.bulk_modulus);
  }
  throw std::logic_error("make_material: unknown model");
}

}  // namespace ancfit

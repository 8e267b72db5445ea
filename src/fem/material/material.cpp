#include "ancfit/fem/material.hpp"

#include <stdexcept>

namespace ancfit {

SmallStrainModuli moduli_from_shear_bulk(double shear, double bulk) {
  return {shear, bulk, 9.0 * bulk * shear / (3.0 * bulk + shear),
          (3.0 * bulk - 2.0 * shear) / (2.0 * (3.0 * bulk + shear))};
}

SmallStrainModuli moduli_from_youngs_poisson(double youngs, double poisson) {
  return {youngs / (2.0 * (1.0 + poisson)), youngs / (3.0 * (1.0 - 2.0 * poisson)), youngs, poisson};
}

Matrix6 isotropic_voigt_matrix(double lame, double shear) {
  Matrix6 d = Matrix6::Zero();
  d.topLeftCorner<3, 3>().setConstant(lame);
  d.topLeftCorner<3, 3>().diagonal().array() += 2.0 * shear;
  d.bottomRightCorner<3, 3>().diagonal().setConstant(shear);
  return d;
}

const char* law_name(MaterialModel model) {
  switch (model) {
    case MaterialModel::Hookean:
      return "hookean";
    case MaterialModel::NeoHookean:
      return "neo-hookean";
    case MaterialModel::MooneyRivlin:
      return "mooney-rivlin";
  }
  return "unknown";
}

}  // namespace ancfit

// Names of the case enums as they appear in case files (spelled once, in the
// schema), the small-strain moduli of a hyperelastic law, and rpm -> rad/s.
#include "ancfit/case/case.hpp"

#include <numbers>

#include "ancfit/case/schema.hpp"
#include "ancfit/fem/material.hpp"

namespace ancfit {

const char* to_string(MaterialModel model) { return choice_name("material", "model", static_cast<int>(model)).c_str(); }

const char* to_string(ElementFormulation element) {
  return choice_name("mesh", "element", static_cast<int>(element)).c_str();
}

const char* to_string(EndCondition end) { return choice_name("boundary", "top", static_cast<int>(end)).c_str(); }

void fill_small_strain_moduli(MaterialSpec& material) {
  if (material.model == MaterialModel::Hookean) return;
  const SmallStrainModuli moduli = moduli_from_shear_bulk(2.0 * (material.c10 + material.c01), material.bulk_modulus);
  material.youngs_modulus = moduli.youngs;
  material.poisson_ratio = moduli.poisson;
}

double DriveSpec::omega() const { return rpm * 2.0 * std::numbers::pi / 60.0; }

std::array<double, 3> law_constants(const MaterialSpec& material) {
  if (material.model == MaterialModel::Hookean) return {material.youngs_modulus, material.poisson_ratio, 0.0};
  return {material.c10, material.c01, material.bulk_modulus};
}

void set_law_constants(MaterialSpec& material, const std::array<double, 3>& constants) {
  if (material.model == MaterialModel::Hookean) {
    material.youngs_modulus = constants[0];
    material.poisson_ratio = constants[1];
    return;
  }
  material.c10 = constants[0];
  material.c01 = constants[1];
  material.bulk_modulus = constants[2];
  fill_small_strain_moduli(material);
}

}  // namespace ancfit

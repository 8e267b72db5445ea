#include "ancfit/model/material.hpp"

#include <stdexcept>

namespace ancfit {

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

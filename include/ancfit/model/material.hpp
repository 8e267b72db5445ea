// The material law a validated case names, built from its constants (the
// factories of fem/material.hpp take numbers only).
#pragma once

#include <memory>

#include "ancfit/case/case.hpp"
#include "ancfit/fem/material.hpp"

namespace ancfit {

std::unique_ptr<MaterialLaw> make_material(const MaterialSpec& spec);

}  // namespace ancfit

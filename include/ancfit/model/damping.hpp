// Internal (Kelvin–Voigt) damping: from the user's damping ratio xi to the
// dissipation factors of the viscous law (model.md §4, docs/model-notes.md, "Damping").
#pragma once

#include "ancfit/case/case.hpp"

namespace ancfit {

struct DampingParameters {
  double omega_b = 0.0;  // rad/s, reference bending frequency
  double omega_t = 0.0;  // rad/s, first torsional frequency (htun2020 only)
  double gamma_b = 0.0;  // s, effective bending dissipation factor, 2 xi / omega_b
  double gamma_d = 0.0;  // s, deviatoric
  double gamma_s = 0.0;  // s, volumetric
};

// Throws InputError when the split gives a negative gamma_s.
DampingParameters damping_parameters(const Case& c);

}  // namespace ancfit

// The nominal stress of a material law in the homogeneous tests of a
// materials lab: uniaxial tension/compression and equibiaxial tension
// (docs/calibration.md "Material-test data").
//
// Uniaxial: principal stretches (l, m, m); equibiaxial: (l, l, m).  The
// free stretch m is the one that makes the stress across it zero (the
// specimen's free faces): S_m(l, m; constants) = 0, solved by Newton's
// method in m.  Every law here is compressible (the bulk modulus of the
// hyperelastic laws is finite), so m is not the incompressible l^-1/2
// (uniaxial) or l^-2 (equibiaxial), only near it.  The nominal (first
// Piola-Kirchhoff) stress along l is P = l S_l(l, m).
//
// Its derivatives with respect to the law's constants are exact, by
// implicit differentiation of the lateral condition:
//   dm/dc = -(dS_m/dc) / (dS_m/dm),   dP/dc = dP/dc|_m + dP/dm dm/dc,
// with the partial derivatives by forward-mode automatic differentiation of
// the closed-form principal stresses (ceres::Jet), not finite differences.
#pragma once

#include <array>

#include "ancfit/fem/material_model.hpp"

namespace ancfit {

enum class HomogeneousTest { Uniaxial, Equibiaxial };
const char* to_string(HomogeneousTest);

struct HomogeneousStress {
  double nominal_stress = 0.0;                                // P along the imposed stretch, per reference area (Pa)
  double lateral_stretch = 0.0;                               // m, the free stretch
  std::array<double, 3> d_stress_d_constants{0.0, 0.0, 0.0};  // dP / d law_constants
  int newton_iterations = 0;
};

// Throws SolverError when no free stretch gives zero stress across it (the
// St. Venant-Kirchhoff law cannot stretch a bar beyond l^2 = 1 + 1/nu) or
// Newton's method does not converge; InputError for a stretch <= 0 or not
// finite.
// `constants` are the law's, in the order of law_constants (case.hpp):
// c10, c01, bulk_modulus; for hookean youngs_modulus, poisson_ratio, 0.
HomogeneousStress homogeneous_stress(MaterialModel model, const std::array<double, 3>& constants, HomogeneousTest test,
                                     double stretch);

}  // namespace ancfit

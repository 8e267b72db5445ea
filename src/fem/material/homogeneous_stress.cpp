// Nominal stress of the laws in uniaxial and equibiaxial tests
// (homogeneous_stress.hpp).  The principal second Piola-Kirchhoff stresses
// are written out for a diagonal C = diag(l1^2, l2^2, l3^2); they are the
// laws' own 3-D formulas (mooney_rivlin.cpp, hookean.cpp) restricted to
// principal axes, and the tests check them against those (test_material_test.cpp).
#include "ancfit/fem/homogeneous_stress.hpp"

#include <ceres/jet.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "ancfit/general/errors.hpp"

namespace ancfit {
namespace {

// Slot 0: the free stretch m; slots 1..3: the law's constants.
using Jet = ceres::Jet<double, 4>;

// Principal S of the laws at principal stretches `l`.
template <typename T>
std::array<T, 3> principal_pk2(MaterialModel model, const std::array<T, 3>& l, const std::array<T, 3>& constants) {
  using std::pow;
  const std::array<T, 3> c{l[0] * l[0], l[1] * l[1], l[2] * l[2]};
  std::array<T, 3> s;
  if (model == MaterialModel::Hookean) {
    // S = lambda tr(E) I + 2 mu E with E_i = (C_i - 1) / 2.
    const T& youngs = constants[0];
    const T& poisson = constants[1];
    const T shear = youngs / (T(2.0) * (T(1.0) + poisson));
    const T lame = youngs * poisson / ((T(1.0) + poisson) * (T(1.0) - T(2.0) * poisson));
    const std::array<T, 3> e{T(0.5) * (c[0] - T(1.0)), T(0.5) * (c[1] - T(1.0)), T(0.5) * (c[2] - T(1.0))};
    const T trace = e[0] + e[1] + e[2];
    for (int i = 0; i < 3; ++i) s[i] = lame * trace + T(2.0) * shear * e[i];
    return s;
  }
  // W = c10 (I1bar - 3) + c01 (I2bar - 3) + kappa/2 (J - 1)^2:
  // S_i = 2 c10 J^-2/3 (1 - I1 / (3 C_i)) + 2 c01 J^-4/3 (I1 - C_i - 2/3 I2 / C_i)
  //       + kappa (J - 1) J / C_i.
  const T& c10 = constants[0];
  const T c01 = model == MaterialModel::NeoHookean ? T(0.0) : constants[1];
  const T& kappa = constants[2];
  const T jacobian = l[0] * l[1] * l[2];
  const T i1 = c[0] + c[1] + c[2];
  const T i2 = c[0] * c[1] + c[1] * c[2] + c[2] * c[0];
  const T j23 = pow(jacobian, -2.0 / 3.0), j43 = pow(jacobian, -4.0 / 3.0);
  for (int i = 0; i < 3; ++i)
    s[i] = T(2.0) * c10 * j23 * (T(1.0) - i1 / (T(3.0) * c[i])) +
           T(2.0) * c01 * j43 * (i1 - c[i] - (T(2.0) / T(3.0)) * i2 / c[i]) +
           kappa * (jacobian - T(1.0)) * jacobian / c[i];
  return s;
}

struct Evaluation {
  Jet lateral_stress;  // S across the free stretch
  Jet nominal_stress;  // P along the imposed one
};

Evaluation evaluate(MaterialModel model, HomogeneousTest test, double stretch, double free_stretch,
                    const std::array<double, 3>& constants) {
  const Jet m(free_stretch, 0);
  const std::array<Jet, 3> k{Jet(constants[0], 1), Jet(constants[1], 2), Jet(constants[2], 3)};
  const Jet l(stretch);
  const std::array<Jet, 3> stretches =
      test == HomogeneousTest::Uniaxial ? std::array<Jet, 3>{l, m, m} : std::array<Jet, 3>{l, l, m};
  const std::array<Jet, 3> s = principal_pk2(model, stretches, k);
  return {s[2], l * s[0]};
}

}  // namespace

const char* to_string(HomogeneousTest test) { return test == HomogeneousTest::Uniaxial ? "uniaxial" : "equibiaxial"; }

HomogeneousStress homogeneous_stress(MaterialModel model, const std::array<double, 3>& constants, HomogeneousTest test,
                                     double stretch) {
  if (!(stretch > 0.0) || !std::isfinite(stretch)) {
    std::ostringstream m;
    m << "homogeneous_stress: stretch " << stretch << ": expected a finite number > 0";
    throw InputError(m.str());
  }
  // The incompressible free stretch as the start: the bulk modulus of the
  // laws is large against their shear modulus, so Newton starts close.
  double m = test == HomogeneousTest::Uniaxial ? 1.0 / std::sqrt(stretch) : 1.0 / (stretch * stretch);
  HomogeneousStress out;
  bool converged = false;
  for (int iteration = 1; iteration <= 100 && !converged; ++iteration) {
    const Evaluation e = evaluate(model, test, stretch, m, constants);
    const double g = e.lateral_stress.a, slope = e.lateral_stress.v[0];
    out.newton_iterations = iteration;
    if (!std::isfinite(g) || !std::isfinite(slope) || slope == 0.0) break;
    double step = -g / slope;
    // Stretches stay positive: halve a step that would cross zero.
    while (m + step <= 0.0) step *= 0.5;
    m += step;
    // Quadratic convergence: after a step of 1e-12 m the error of m is
    // ~1e-24 m, below round-off (a tighter test could stall on round-off).
    converged = std::abs(step) <= 1e-12 * m;
  }
  const Evaluation e = evaluate(model, test, stretch, m, constants);
  // The residual at the root is round-off of the terms of S_m: ~1e-16 of the
  // largest, the bulk term kappa |J - 1| J / m^2 or the deviatoric scale.
  const double scale = std::abs(constants[0]) + std::abs(constants[1]) + std::abs(constants[2]);
  if (!converged || !std::isfinite(e.nominal_stress.a) ||
      !(std::abs(e.lateral_stress.a) <= 1e-9 * std::max(scale, 1.0))) {
    std::ostringstream msg;
    msg << law_name(model) << " law: no " << (test == HomogeneousTest::Uniaxial ? "lateral" : "thickness")
        << " stretch gives zero stress across it at a " << to_string(test) << " stretch of " << stretch;
    // E_free = -nu E (uniaxial), -2 nu / (1 - nu) E (equibiaxial) must stay above -1/2.
    const double nu = constants[1];
    if (model == MaterialModel::Hookean)
      msg << " (St. Venant-Kirchhoff carries it only to stretch^2 < "
          << (test == HomogeneousTest::Uniaxial ? "1 + 1/nu = " : "1 + (1 - nu)/(2 nu) = ")
          << (test == HomogeneousTest::Uniaxial ? 1.0 + 1.0 / nu : 1.0 + (1.0 - nu) / (2.0 * nu)) << ")";
    throw SolverError(msg.str());
  }
  out.lateral_stretch = m;
  out.nominal_stress = e.nominal_stress.a;
  const double dg_dm = e.lateral_stress.v[0], dp_dm = e.nominal_stress.v[0];
  for (int i = 0; i < 3; ++i) {
    const double dm_dc = -e.lateral_stress.v[i + 1] / dg_dm;
    out.d_stress_d_constants[i] = e.nominal_stress.v[i + 1] + dp_dm * dm_dc;
  }
  return out;
}

}  // namespace ancfit

// Nearly incompressible Mooney–Rivlin (neo-Hookean when c01 = 0):
//   W = c10 (I1bar - 3) + c01 (I2bar - 3) + kappa/2 (J - 1)^2,
// I1bar = J^-2/3 I1, I2bar = J^-4/3 I2, invariants of C = I + 2E.
// S = 2 dW/dC = 2 c10 J^-2/3 (I - I1/3 C^-1)
//             + 2 c01 J^-4/3 (I1 I - C - 2/3 I2 C^-1) + kappa (J - 1) J C^-1.
// The tangent dS/dE is exact, by forward-mode automatic differentiation of
// this closed form (ceres::Jet), not by finite differences.
#include <ceres/jet.h>

#include <Eigen/Dense>
#include <cmath>

#include "ancfit/fem/material.hpp"

namespace ancfit {
namespace {

template <typename T>
Eigen::Matrix<T, 6, 1> mooney_rivlin_stress(const Eigen::Matrix<T, 6, 1>& strain, double c10, double c01,
                                            double kappa) {
  using std::pow;
  using std::sqrt;
  // Engineering shears: C_ij = 2 E_ij = gamma_ij off the diagonal.
  Eigen::Matrix<T, 3, 3> right_cauchy_green;
  right_cauchy_green << T(1.0) + T(2.0) * strain(0), strain(5), strain(4),  //
      strain(5), T(1.0) + T(2.0) * strain(1), strain(3),                    //
      strain(4), strain(3), T(1.0) + T(2.0) * strain(2);
  const Eigen::Matrix<T, 3, 3>& c = right_cauchy_green;
  const T det_c = c.determinant();
  const T jacobian = sqrt(det_c);
  const Eigen::Matrix<T, 3, 3> c_inv = c.inverse();
  const T i1 = c.trace();
  const T i2 = T(0.5) * (i1 * i1 - (c * c).trace());
  const Eigen::Matrix<T, 3, 3> identity = Eigen::Matrix<T, 3, 3>::Identity();
  const Eigen::Matrix<T, 3, 3> s =
      T(2.0 * c10) * pow(jacobian, -2.0 / 3.0) * (identity - (i1 / T(3.0)) * c_inv) +
      T(2.0 * c01) * pow(jacobian, -4.0 / 3.0) * (i1 * identity - c - (T(2.0) / T(3.0)) * i2 * c_inv) +
      T(kappa) * (jacobian - T(1.0)) * jacobian * c_inv;
  Eigen::Matrix<T, 6, 1> voigt;
  voigt << s(0, 0), s(1, 1), s(2, 2), s(1, 2), s(0, 2), s(0, 1);
  return voigt;
}

class MooneyRivlin final : public MaterialLaw {
 public:
  MooneyRivlin(double c10, double c01, double kappa) : c10_(c10), c01_(c01), kappa_(kappa) {}

  void stress(const Vector6& strain, Vector6& stress, Matrix6* tangent) const override {
    if (!tangent) {
      stress = mooney_rivlin_stress<double>(strain, c10_, c01_, kappa_);
      return;
    }
    using Jet = ceres::Jet<double, 6>;
    Eigen::Matrix<Jet, 6, 1> strain_jet;
    for (int i = 0; i < 6; ++i) strain_jet(i) = Jet(strain(i), i);
    const Eigen::Matrix<Jet, 6, 1> s = mooney_rivlin_stress<Jet>(strain_jet, c10_, c01_, kappa_);
    for (int i = 0; i < 6; ++i) {
      stress(i) = s(i).a;
      tangent->row(i) = s(i).v.transpose();
    }
  }

  double energy(const Vector6& strain) const override {
    Eigen::Matrix3d c;
    c << 1.0 + 2.0 * strain(0), strain(5), strain(4), strain(5), 1.0 + 2.0 * strain(1), strain(3), strain(4), strain(3),
        1.0 + 2.0 * strain(2);
    const double jacobian = std::sqrt(c.determinant());
    const double i1 = c.trace(), i2 = 0.5 * (i1 * i1 - (c * c).trace());
    return c10_ * (std::pow(jacobian, -2.0 / 3.0) * i1 - 3.0) + c01_ * (std::pow(jacobian, -4.0 / 3.0) * i2 - 3.0) +
           0.5 * kappa_ * (jacobian - 1.0) * (jacobian - 1.0);
  }

  SmallStrainModuli moduli() const override { return moduli_from_shear_bulk(2.0 * (c10_ + c01_), kappa_); }
  std::string name() const override { return c01_ == 0.0 ? "neo-hookean" : "mooney-rivlin"; }

 private:
  double c10_, c01_, kappa_;
};

}  // namespace

std::unique_ptr<MaterialLaw> make_mooney_rivlin(double c10, double c01, double bulk_modulus) {
  return std::make_unique<MooneyRivlin>(c10, c01, bulk_modulus);
}

}  // namespace ancfit

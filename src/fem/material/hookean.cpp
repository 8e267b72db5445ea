// St. Venant–Kirchhoff: S = lambda tr(E) I + 2 mu E, constant tangent.
#include "ancfit/fem/material.hpp"

namespace ancfit {
namespace {

class Hookean final : public MaterialLaw {
 public:
  Hookean(double youngs, double poisson)
      : moduli_(moduli_from_youngs_poisson(youngs, poisson)),
        voigt_(isotropic_voigt_matrix(moduli_.lame(), moduli_.shear)) {}

  void stress(const Vector6& strain, Vector6& stress, Matrix6* tangent) const override {
    stress.noalias() = voigt_ * strain;
    if (tangent) *tangent = voigt_;
  }
  double energy(const Vector6& strain) const override { return 0.5 * strain.dot(voigt_ * strain); }
  SmallStrainModuli moduli() const override { return moduli_; }
  std::string name() const override { return "hookean"; }

 private:
  SmallStrainModuli moduli_;
  Matrix6 voigt_;
};

}  // namespace

std::unique_ptr<MaterialLaw> make_hookean(double youngs_modulus, double poisson_ratio) {
  return std::make_unique<Hookean>(youngs_modulus, poisson_ratio);
}

}  // namespace ancfit

// xi -> (gamma_b, gamma_d, gamma_s), model.md §4 and docs/model-notes.md, "Damping".
#include "ancfit/model/damping.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

#include "ancfit/general/errors.hpp"
#include "ancfit/model/material.hpp"
#include "ancfit/fem/section.hpp"

namespace ancfit {

DampingParameters damping_parameters(const Case& c) {
  DampingParameters p;
  const auto material = make_material(c.material);
  const SmallStrainModuli moduli = material->moduli();
  const AnnulusSection section(c.pipe.outer_diameter, c.pipe.inner_diameter, 1, 8);
  const double length = c.pipe.length;
  // Euler–Bernoulli first-mode eigenvalues beta L.
  double beta_l = 4.730040744862704;  // clamped-clamped
  if (c.damping.reference == ReferenceFrequency::ClampedFree) beta_l = 1.875104068711961;
  if (c.damping.reference == ReferenceFrequency::PinnedPinned) beta_l = std::numbers::pi;
  p.omega_b = c.damping.reference == ReferenceFrequency::Given
                  ? c.damping.reference_frequency
                  : std::pow(beta_l / length, 2) *
                        std::sqrt(moduli.youngs * section.second_moment() / (c.pipe.density * section.area()));
  p.omega_t = std::numbers::pi / (2.0 * length) * std::sqrt(moduli.shear / c.pipe.density);
  const double xi = c.damping.ratio;
  p.gamma_b = 2.0 * xi / p.omega_b;
  if (c.damping.split == DampingSplit::Uniform) {
    p.gamma_d = p.gamma_s = p.gamma_b;
    return p;
  }
  // htun2020: gamma_d from the torsional mode; gamma_s such that the bending
  // mode keeps gamma_b = (3 K gamma_d + mu gamma_s) / (3 K + mu).
  const double k = moduli.bulk, mu = moduli.shear;
  p.gamma_d = 2.0 * xi / p.omega_t;
  p.gamma_s = (p.gamma_b * (3.0 * k + mu) - 3.0 * k * p.gamma_d) / mu;
  if (p.gamma_s < 0.0) {
    std::ostringstream message;
    message << c.source.string() << ": damping.split: \"htun2020\" gives a negative volumetric "
            << "dissipation factor gamma_s = " << p.gamma_s << " s (gamma_d = " << p.gamma_d
            << " s from omega_t = " << p.omega_t << " rad/s exceeds gamma_b = " << p.gamma_b
            << " s); use split = \"uniform\" or a lower reference frequency";
    throw InputError(message.str());
  }
  return p;
}

}  // namespace ancfit

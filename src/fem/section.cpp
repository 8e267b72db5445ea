#include "ancfit/fem/section.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "ancfit/fem/quadrature.hpp"

namespace ancfit {

namespace {
constexpr double kPi = std::numbers::pi;
}

AnnulusSection::AnnulusSection(double outer_diameter, double inner_diameter, int radial_points, int angular_points)
    : outer_diameter_(outer_diameter), inner_diameter_(inner_diameter) {
  if (!(outer_diameter > inner_diameter && inner_diameter >= 0.0))
    throw std::invalid_argument("AnnulusSection: need 0 <= inner < outer diameter");
  const double r_in = 0.5 * inner_diameter, r_out = 0.5 * outer_diameter;
  // Integral of f r dr: Gauss–Legendre on f(r) r over [r_in, r_out].
  for (const auto& radial : gauss_legendre(radial_points, r_in, r_out)) {
    const double ring_weight = radial.weight * radial.x * 2.0 * kPi / angular_points;
    for (int k = 0; k < angular_points; ++k) {
      const double angle = 2.0 * kPi * (k + 0.5) / angular_points;
      points_.push_back({radial.x * std::cos(angle), radial.x * std::sin(angle), ring_weight});
    }
  }
}

double AnnulusSection::area() const { return outer_area() - inner_area(); }
double AnnulusSection::outer_area() const { return 0.25 * kPi * outer_diameter_ * outer_diameter_; }
double AnnulusSection::inner_area() const { return 0.25 * kPi * inner_diameter_ * inner_diameter_; }
double AnnulusSection::second_moment() const {
  return kPi / 64.0 * (std::pow(outer_diameter_, 4) - std::pow(inner_diameter_, 4));
}
double AnnulusSection::polar_moment() const { return 2.0 * second_moment(); }

}  // namespace ancfit

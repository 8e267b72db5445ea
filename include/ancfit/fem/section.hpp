// The annular cross-section of the pipe and its quadrature.
//
// Points are Gauss–Legendre in the radius with weight r dr (exact for r^k,
// k <= 2 n_r - 2, times r) and evenly spaced angles (exact for harmonics of
// order < n_theta), so section integrals of the element's polynomial strain
// fields are exact and invariant to a rotation of the section.
#pragma once

#include <vector>

namespace ancfit {

struct SectionPoint {
  double y, z;    // material coordinates in the section, m
  double weight;  // m^2
};

class AnnulusSection {
 public:
  AnnulusSection(double outer_diameter, double inner_diameter, int radial_points, int angular_points);

  double outer_diameter() const { return outer_diameter_; }
  double inner_diameter() const { return inner_diameter_; }
  double area() const;           // A
  double outer_area() const;     // pi Do^2 / 4 (displaced water)
  double inner_area() const;     // pi Di^2 / 4 (bore)
  double second_moment() const;  // I = integral of y^2 dA (closed form)
  double polar_moment() const;   // J = 2 I
  const std::vector<SectionPoint>& points() const { return points_; }

 private:
  double outer_diameter_, inner_diameter_;
  std::vector<SectionPoint> points_;
};

}  // namespace ancfit

// Gauss–Legendre rules and the annular cross-section rule.
#pragma once

#include <vector>

namespace ancfit {

struct QuadraturePoint {
  double x;  // abscissa
  double weight;
};

// n-point Gauss–Legendre on [a, b]: exact for polynomials of degree 2n - 1.
std::vector<QuadraturePoint> gauss_legendre(int n, double a = -1.0, double b = 1.0);

}  // namespace ancfit

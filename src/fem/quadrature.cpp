#include "ancfit/fem/quadrature.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace ancfit {

std::vector<QuadraturePoint> gauss_legendre(int n, double a, double b) {
  if (n < 1) throw std::invalid_argument("gauss_legendre: n must be >= 1");
  std::vector<QuadraturePoint> rule(n);
  const double half = 0.5 * (b - a), mid = 0.5 * (a + b);
  for (int i = 0; i < n; ++i) {
    // Newton on P_n from the Chebyshev-like first guess; converges in a few steps.
    double x = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5));
    double derivative = 1.0;
    for (int iteration = 0; iteration < 100; ++iteration) {
      double p0 = 1.0, p1 = x;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      derivative = n * (x * p1 - p0) / (x * x - 1.0);
      const double step = p1 / derivative;
      x -= step;
      if (std::abs(step) < 1e-16) break;
    }
    rule[n - 1 - i] = {mid + half * x, half * 2.0 / ((1.0 - x * x) * derivative * derivative)};
  }
  return rule;
}

}  // namespace ancfit

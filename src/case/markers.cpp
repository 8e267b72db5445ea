#include "ancfit/case/markers.hpp"

#include <algorithm>

namespace ancfit {

std::vector<double> marker_depths(double deepest, double spacing) {
  std::vector<double> depths;
  for (int k = 1;; ++k) {
    const double z = spacing * k;
    if (z > deepest) break;
    depths.push_back(z);
  }
  return depths;
}

double deepest_marker_depth(const Case& c, double bottom_z) {
  return std::min(bottom_z - 1e-9, c.pipe.length - c.environment.length_in_air);
}

}  // namespace ancfit

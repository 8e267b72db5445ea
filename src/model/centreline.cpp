#include "ancfit/model/centreline.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "ancfit/model/mesh.hpp"
#include "ancfit/general/errors.hpp"

namespace ancfit {
namespace {

Eigen::Vector3d position(const Eigen::VectorXd& e, int element, double xi, double h) {
  return centreline_position(e.segment<kElementCoordinates>(Mesh::element_offset(element)), xi, h);
}

}  // namespace

DepthPoint locate_depth(const Eigen::VectorXd& e, const Mesh& mesh, double z) {
  // The first element whose end nodes bracket z, then Newton/bisection in xi.
  for (int element = 0; element < mesh.num_elements(); ++element) {
    const double h = mesh.element_length(element);
    const double z0 = position(e, element, 0.0, h).z(), z1 = position(e, element, 1.0, h).z();
    if ((z0 - z) * (z1 - z) > 0.0) continue;
    double lo = 0.0, hi = 1.0, xi = (z - z0) / (z1 - z0 == 0.0 ? 1.0 : z1 - z0);
    xi = std::clamp(xi, 0.0, 1.0);
    const bool increasing = z1 >= z0;
    for (int iteration = 0; iteration < 60; ++iteration) {
      const ElementVector ee = e.segment<kElementCoordinates>(Mesh::element_offset(element));
      const double f = centreline_position(ee, xi, h).z() - z;
      if (std::abs(f) < 1e-14) break;
      if ((f > 0.0) == increasing)
        hi = xi;
      else
        lo = xi;
      const double slope = centreline_tangent(ee, xi, h).z() * h;
      double next = slope != 0.0 ? xi - f / slope : 0.5 * (lo + hi);
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      xi = next;
    }
    const ElementVector ee = e.segment<kElementCoordinates>(Mesh::element_offset(element));
    return {element, xi, mesh.node_s(element) + xi * h, centreline_position(ee, xi, h), centreline_tangent(ee, xi, h)};
  }
  std::ostringstream message;
  message << "the deformed pipe does not reach the marker depth z = " << z << " m";
  throw SolverError(message.str());
}

}  // namespace ancfit

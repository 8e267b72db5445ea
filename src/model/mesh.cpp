#include "ancfit/model/mesh.hpp"

#include <algorithm>
#include <cmath>

namespace ancfit {

Mesh::Mesh(double length, int elements, double length_in_air)
    : length_(length), length_in_air_(length_in_air), elements_(elements) {
  reference_.setZero(num_coordinates());
  for (int node = 0; node < num_nodes(); ++node) {
    auto q = reference_.segment<kCoordinatesPerNode>(node_offset(node));
    q.segment<3>(0) << 0.0, 0.0, reference_z(node_s(node));  // r
    q.segment<3>(3) << 0.0, 0.0, 1.0;                          // r_x: along the pipe, +z
    q.segment<3>(6) << 1.0, 0.0, 0.0;                          // r_y: +x
    q.segment<3>(9) << 0.0, 1.0, 0.0;                          // r_z: +y
  }
}

std::pair<int, double> Mesh::locate(double s) const {
  const double h = element_length();
  const int element = std::clamp(static_cast<int>(std::floor(s / h)), 0, elements_ - 1);
  return {element, std::clamp(s / h - element, 0.0, 1.0)};
}

Eigen::Vector3d centreline_position(const ElementVector& e, double xi, double length) {
  return nodal_matrix(e) * shape_values(xi, 0.0, 0.0, length);
}

Eigen::Vector3d centreline_tangent(const ElementVector& e, double xi, double length) {
  return nodal_matrix(e) * shape_gradients(xi, 0.0, 0.0, length).col(0);
}

}  // namespace ancfit

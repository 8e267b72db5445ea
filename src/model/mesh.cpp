#include "ancfit/model/mesh.hpp"

#include <algorithm>
#include <cmath>

namespace ancfit {

Mesh::Mesh(double length, int elements, double length_in_air, double grading)
    : length_(length), length_in_air_(length_in_air), elements_(elements) {
  // Element k has length proportional to ratio^min(k, n - 1 - k), the ratio
  // chosen so that the middle one is `grading` times the end ones.  The
  // lengths are kept as computed (not as node differences), so that an equal
  // mesh has L/n exactly and the two halves of a graded one pair up bitwise.
  const int deepest = (elements - 1) / 2;
  const double ratio = deepest > 0 ? std::pow(grading, 1.0 / deepest) : 1.0;
  std::vector<double> size(elements);
  double total = 0.0;
  for (int k = 0; k < elements; ++k) total += size[k] = std::pow(ratio, std::min(k, elements - 1 - k));
  length_of_.resize(elements);
  node_s_.assign(elements + 1, 0.0);
  for (int k = 0; k < elements; ++k) {
    length_of_[k] = grading == 1.0 ? length / elements : length * (size[k] / total);
    node_s_[k + 1] = grading == 1.0 ? (k + 1) * (length / elements) : node_s_[k] + length_of_[k];
  }
  node_s_.back() = length;
  reference_.setZero(num_coordinates());
  for (int node = 0; node < num_nodes(); ++node) {
    auto q = reference_.segment<kCoordinatesPerNode>(node_offset(node));
    q.segment<3>(0) << 0.0, 0.0, reference_z(node_s(node));  // r
    q.segment<3>(3) << 0.0, 0.0, 1.0;                        // r_x: along the pipe, +z
    q.segment<3>(6) << 1.0, 0.0, 0.0;                        // r_y: +x
    q.segment<3>(9) << 0.0, 1.0, 0.0;                        // r_z: +y
  }
}

std::pair<int, double> Mesh::locate(double s) const {
  const auto after = std::upper_bound(node_s_.begin(), node_s_.end(), s);
  const int element = std::clamp(static_cast<int>(after - node_s_.begin()) - 1, 0, elements_ - 1);
  return {element, std::clamp((s - node_s_[element]) / element_length(element), 0.0, 1.0)};
}

double Mesh::shortest_element() const {
  double shortest = element_length(0);
  for (int k = 1; k < elements_; ++k) shortest = std::min(shortest, element_length(k));
  return shortest;
}

Eigen::Vector3d centreline_position(const ElementVector& e, double xi, double length) {
  return nodal_matrix(e) * shape_values(xi, 0.0, 0.0, length);
}

Eigen::Vector3d centreline_tangent(const ElementVector& e, double xi, double length) {
  return nodal_matrix(e) * shape_gradients(xi, 0.0, 0.0, length).col(0);
}

}  // namespace ancfit

// The straight reference mesh from the top (s = 0) down: equal elements, or
// graded toward both ends (the bending boundary layers at the top and at the
// bottom support).
//
// Global coordinates, 12 per node (r, r_x, r_y, r_z); element k owns nodes k
// and k + 1, so its 24 coordinates are the contiguous segment [12 k, 12 k + 24).
// Reference gradients: r_x = +z (along the pipe), r_y = +x, r_z = +y.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "ancfit/fem/element.hpp"

namespace ancfit {

class Mesh {
 public:
  // `grading` >= 1 is the ratio of the longest (middle) element to the two
  // end elements; the lengths grow geometrically from each end to the middle
  // (no effect below 3 elements).  1: equal elements.
  Mesh(double length, int elements, double length_in_air, double grading = 1.0);

  int num_elements() const { return elements_; }
  int num_nodes() const { return elements_ + 1; }
  int num_coordinates() const { return kCoordinatesPerNode * num_nodes(); }
  double length() const { return length_; }
  double element_length(int element) const { return length_of_[element]; }
  double shortest_element() const;
  double node_s(int node) const { return node_s_[node]; }
  // Reference z of arc length s (z down, 0 at the waterline).
  double reference_z(double s) const { return s - length_in_air_; }

  // The element containing s and the local coordinate xi in [0, 1].
  std::pair<int, double> locate(double s) const;

  const Eigen::VectorXd& reference_coordinates() const { return reference_; }

  static Eigen::Index element_offset(int element) { return kCoordinatesPerNode * element; }
  static Eigen::Index node_offset(int node) { return kCoordinatesPerNode * node; }

 private:
  double length_, length_in_air_;
  int elements_;
  std::vector<double> node_s_;     // arc length of each node, m
  std::vector<double> length_of_;  // length of each element, m
  Eigen::VectorXd reference_;
};

// Position of the centreline at local xi of an element, from its coordinates.
Eigen::Vector3d centreline_position(const ElementVector& e, double xi, double length);
// Unscaled tangent r_x of the centreline at xi.
Eigen::Vector3d centreline_tangent(const ElementVector& e, double xi, double length);

}  // namespace ancfit

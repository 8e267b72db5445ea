// Where the deformed centreline crosses a depth: the tank's markers and the
// synthetic runs sample the pipe by depth below the waterline, not by arc
// length.
#pragma once

#include <Eigen/Core>

#include "ancfit/model/mesh.hpp"

namespace ancfit {

// Centreline position at depth z (the first crossing from the top): s, x, y
// and the local derivatives; throws SolverError when z is not reached.
struct DepthPoint {
  int element;
  double xi, s;
  Eigen::Vector3d position, tangent;  // r and dr/ds (unnormalized r_x)
};
DepthPoint locate_depth(const Eigen::VectorXd& coordinates, const Mesh& mesh, double z);

}  // namespace ancfit

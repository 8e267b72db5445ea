#include "ancfit/fem/element.hpp"

#include "ancfit/fem/quadrature.hpp"

namespace ancfit {

ShapeValues shape_values(double xi, double y, double z, double length) {
  const double xi2 = xi * xi, xi3 = xi2 * xi;
  ShapeValues n;
  n << 1.0 - 3.0 * xi2 + 2.0 * xi3, length * (xi - 2.0 * xi2 + xi3), (1.0 - xi) * y, (1.0 - xi) * z,
      3.0 * xi2 - 2.0 * xi3, length * (xi3 - xi2), xi * y, xi * z;
  return n;
}

ShapeGradients shape_gradients(double xi, double y, double z, double length) {
  const double xi2 = xi * xi;
  ShapeGradients g;
  // d/dx = (1/l) d/dxi
  g.col(0) << (6.0 * xi2 - 6.0 * xi) / length, 1.0 - 4.0 * xi + 3.0 * xi2, -y / length, -z / length,
      (6.0 * xi - 6.0 * xi2) / length, 3.0 * xi2 - 2.0 * xi, y / length, z / length;
  g.col(1) << 0.0, 0.0, 1.0 - xi, 0.0, 0.0, 0.0, xi, 0.0;
  g.col(2) << 0.0, 0.0, 0.0, 1.0 - xi, 0.0, 0.0, 0.0, xi;
  return g;
}

Eigen::Matrix<double, kElementBlocks, kElementBlocks> element_mass_blocks(double length, double density, double area,
                                                                          double second_moment,
                                                                          double centreline_mass) {
  // N_k N_l is at most degree 6 in xi: 4 Gauss points are exact.  The section
  // integrals are closed form: int dA = A, int y dA = 0, int y^2 dA = I.
  Eigen::Matrix<double, kElementBlocks, kElementBlocks> m =
      Eigen::Matrix<double, kElementBlocks, kElementBlocks>::Zero();
  for (const auto& q : gauss_legendre(4, 0.0, 1.0)) {
    const ShapeValues centre = shape_values(q.x, 0.0, 0.0, length);
    const ShapeValues unit_y = shape_values(q.x, 1.0, 0.0, length) - centre;  // d N / dy
    const ShapeValues unit_z = shape_values(q.x, 0.0, 1.0, length) - centre;
    const double w = q.weight * length;
    m += w * (density * area + centreline_mass) * centre * centre.transpose();
    m += w * density * second_moment * (unit_y * unit_y.transpose() + unit_z * unit_z.transpose());
  }
  return m;
}

ElementMatrix expand_blocks(const Eigen::Matrix<double, kElementBlocks, kElementBlocks>& m) {
  ElementMatrix full = ElementMatrix::Zero();
  for (int k = 0; k < kElementBlocks; ++k)
    for (int l = 0; l < kElementBlocks; ++l) full.block<3, 3>(3 * k, 3 * l).diagonal().setConstant(m(k, l));
  return full;
}

}  // namespace ancfit

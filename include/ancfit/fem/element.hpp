// Kinematics of the 24-DOF fully parameterized ANCF beam element
// (Shabana & Yakoub 2001).
//
// Nodal coordinates, 12 per node: r, r_x, r_y, r_z (position and the three
// material gradients).  An element's 24 coordinates are 8 blocks of 3, in the
// order r1, r1_x, r1_y, r1_z, r2, r2_x, r2_y, r2_z; stored column-major they
// form the 3x8 matrix E whose column k is block k.  The position of material
// point (x, y, z), x in [0, l] along the element and (y, z) in the section, is
//   r = sum_k N_k(x, y, z) e_k,
// with N = [h1, l h2, (1-xi) y, (1-xi) z, h3, l h4, xi y, xi z], xi = x / l and
// h the cubic Hermite polynomials: the centreline is cubic, the cross-section
// gradients are linear in x.
#pragma once

#include <Eigen/Core>

namespace ancfit {

inline constexpr int kCoordinatesPerNode = 12;
inline constexpr int kElementCoordinates = 24;
inline constexpr int kElementBlocks = 8;

using ElementVector = Eigen::Matrix<double, kElementCoordinates, 1>;
using ElementMatrix = Eigen::Matrix<double, kElementCoordinates, kElementCoordinates>;
using NodalMatrix = Eigen::Matrix<double, 3, kElementBlocks>;  // E: column k = block k
using ShapeValues = Eigen::Matrix<double, kElementBlocks, 1>;
using ShapeGradients = Eigen::Matrix<double, kElementBlocks, 3>;  // dN_k / d(x, y, z)

// N_k at (xi, y, z) for an element of reference length `length`.
ShapeValues shape_values(double xi, double y, double z, double length);
// dN_k/dx, dN_k/dy, dN_k/dz at (xi, y, z).
ShapeGradients shape_gradients(double xi, double y, double z, double length);

// The 3x8 nodal matrix view of an element coordinate vector.
inline Eigen::Map<const NodalMatrix> nodal_matrix(const ElementVector& e) {
  return Eigen::Map<const NodalMatrix>(e.data());
}

// Consistent mass matrix of the element, M = integral rho S^T S dV, as the
// 8x8 scalar matrix m with M = m (x) I_3.  It carries the rotary inertia of the
// section through the integral of y^2 (= I).  `centreline_mass` (kg/m) adds
// mass on the centreline only (bore water), with no rotary inertia.
Eigen::Matrix<double, kElementBlocks, kElementBlocks> element_mass_blocks(double length, double density, double area,
                                                                          double second_moment, double centreline_mass);

// Expands an 8x8 block-scalar matrix m into the 24x24 matrix m (x) I_3.
ElementMatrix expand_blocks(const Eigen::Matrix<double, kElementBlocks, kElementBlocks>& m);

}  // namespace ancfit

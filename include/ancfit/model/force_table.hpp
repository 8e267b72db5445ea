// The thesis' hydrodynamic force tables (model.md §6, model = "table"):
// interpolating a table already read, and the table force.
//
// The file format and its reading are in data/force_table_reader.hpp.
//
// Interpolation in (theta, alpha), per rpm:
//  - polynomial: least-squares surface of total degree d (all theta^i alpha^j,
//    i + j <= d) per component, angles scaled to [-1, 1] over the grid, fitted
//    with column-pivoting QR.  Needs at least d + 1 values on each axis
//    (otherwise theta^d or alpha^d is undetermined on the grid).
//  - bilinear: on the grid cells.
// Both are evaluated at the angles clamped to the grid's range (no
// extrapolation; the derivative across a clamped edge is zero).
// Between rpm grids: linear in the signed rpm, clamped outside the range.
// The table is indexed by spin ratio a = (D/2) omega / U, on which the force
// coefficients depend: a case at rpm n and current U reads the table at
// n U_ref / U (the rpm with the same a at the table's speed), and the force
// is then scaled by (U/U_ref)^2 (no density scaling: the table is taken to
// be for the case's water).  So a table made at one U gives the force at
// another (the thesis' CFD was at 0.3 m/s only, its tank runs at 0.1-0.3); in transient use the drag
// damping -1/2 rho_w D C_D |v_n| rdot_n is added, C_D = hydro.drag at the
// spin ratio of the current (D/2)|omega|/U (C_D(0) when U = 0); then
// fx/fy/fz_scale.
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "ancfit/case/case.hpp"
#include "ancfit/data/force_table_reader.hpp"
#include "ancfit/model/hydrodynamics.hpp"

namespace ancfit {

// tilt = atan2(t_x, t_z), oblique = atan2(t_y, t_z) of a tangent (any positive
// multiple of t gives the same angles).
double tilt_angle(const Eigen::Vector3d& tangent);
double oblique_angle(const Eigen::Vector3d& tangent);

// One grid's interpolant.  The constructor fits the polynomial (InputError,
// naming the file and the rpm's first line, when the grid cannot determine it).
class GridInterpolant {
 public:
  GridInterpolant(const ForceGrid& grid, TableInterpolation method, int degree, const std::filesystem::path& file);

  // Force at (theta, alpha) in rad; `gradient` (optional) gets
  // d force / d (theta, alpha).
  Eigen::Vector3d evaluate(double theta, double alpha, Eigen::Matrix<double, 3, 2>* gradient) const;

  double rpm() const { return rpm_; }

 private:
  Eigen::Vector3d bilinear(double theta, double alpha, Eigen::Matrix<double, 3, 2>* gradient) const;
  Eigen::Vector3d polynomial(double theta, double alpha, Eigen::Matrix<double, 3, 2>* gradient) const;

  TableInterpolation method_;
  int degree_;
  double rpm_;
  std::vector<double> tilt_, oblique_;
  std::array<Eigen::MatrixXd, 3> force_;
  // Polynomial: xi = (theta - centre) / half_range, same for alpha;
  // coefficients_(m, k) multiplies xi^powers_[m][0] eta^powers_[m][1].
  double tilt_centre_ = 0, tilt_half_ = 1, oblique_centre_ = 0, oblique_half_ = 1;
  std::vector<std::array<int, 2>> powers_;
  Eigen::MatrixXd coefficients_;
};

// The table at one rpm: all grids are fitted (so a bad grid is an error
// whatever the case's rpm), the force is the linear blend of the two grids
// bracketing `rpm` (signed, as given), or the end grid when `rpm` is outside
// the table's range (clamped()).
class ForceTableInterpolator {
 public:
  ForceTableInterpolator(const ForceTable& table, double rpm, TableInterpolation method, int degree);

  // Force per unit length at the reference speed (N/m) at (theta, alpha) in
  // rad, with its gradient on request.
  Eigen::Vector3d evaluate(double theta, double alpha, Eigen::Matrix<double, 3, 2>* gradient) const;

  bool clamped() const { return clamped_; }
  // "rpm 250 between the 200 and 300 rpm tables (weight 0.5 on 300)",
  // "rpm 400 outside the table's 200..300 rpm: clamped to the 300 rpm table".
  std::string describe() const;

 private:
  std::vector<GridInterpolant> grids_;
  double rpm_;
  std::size_t lower_ = 0, upper_ = 0;
  double weight_ = 0.0;  // on upper_
  bool clamped_ = false;
};

// The table model for c with an already read table (a transient ramp can
// build one per step without re-reading the file; make_hydro_force calls
// this).  InputError if the current is negative (the table is for a current
// along +x).
std::unique_ptr<HydroForce> make_table_force(const Case& c, std::shared_ptr<const ForceTable> table);

}  // namespace ancfit

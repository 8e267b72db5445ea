// Hydrodynamic force per unit reference length on the submerged centreline
// (model.md §6).  The assembly integrates it over each element's submerged
// part; this file only knows the local force law.
//
// Inputs at a centreline point: r_x (the unscaled tangent; t = r_x / |r_x|)
// and the centreline velocity rdot (zero in the steady state).  Outputs the
// force in global components, already multiplied by fx/fy/fz_scale, and, on
// request, its exact Jacobians with respect to r_x and rdot.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

#include "ancfit/case/case.hpp"

namespace ancfit {

class HydroForce {
 public:
  virtual ~HydroForce() = default;
  virtual Eigen::Vector3d force(const Eigen::Vector3d& r_x, const Eigen::Vector3d& velocity, Eigen::Matrix3d* d_tangent,
                                Eigen::Matrix3d* d_velocity) const = 0;
  // One line for summaries, e.g. "crossflow, nominal C_D = 1, C_L rising to 3 at a = 3"
  // or "table forces.csv at 0.3 m/s, scaled by (U/U_ref)^2 = 1.78".
  virtual std::string describe() const = 0;
};

struct ForceTable;

// The model named by the case (hydro.model): crossflow, table; nullptr for
// none.  `table` is the case's table already read (read_case_force_table,
// data/force_table_reader.hpp); std::invalid_argument when it is null for
// model = "table".
std::unique_ptr<HydroForce> make_hydro_force(const Case& c, std::shared_ptr<const ForceTable> table);
// The same, reading the case's table first (InputError naming file, line and
// column on bad content): for callers that build one force.
std::unique_ptr<HydroForce> make_hydro_force(const Case& c);

// The crossflow model of c (whatever hydro.model says): drag and Magnus lift
// from the normal relative velocity, tangential friction from the tangential
// one.  U and omega are taken from c once; a ramp builds a new force from a
// modified Case (cheap).  The table model is in force_table.hpp.
std::unique_ptr<HydroForce> make_crossflow_force(const Case& c);

// C(a) from (a, C) pairs with a strictly increasing (hydro.drag, hydro.lift):
// piecewise linear, held constant beyond the first and last a.
double interpolate_coefficient(const std::vector<std::array<double, 2>>& pairs, double a);

}  // namespace ancfit

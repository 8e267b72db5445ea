// Shared by the hydrodynamic force laws: the force and its exact Jacobians
// with respect to r_x and rdot by forward-mode differentiation (ceres::Jet)
// of a law written once as a template `evaluate<T>(r_x, velocity)`.
#pragma once

#include <ceres/jet.h>

#include <Eigen/Core>
#include <string>

#include "ancfit/general/format.hpp"
#include "ancfit/model/hydrodynamics.hpp"

namespace ancfit::hydro_detail {

using Jet6 = ceres::Jet<double, 6>;

// Below this normal speed (m/s) a law's normal force is zero, and so is its
// derivative (the spin ratio is undefined there).
constexpr double kNormalSpeedFloor = 1e-12;

inline double value_of(double x) { return x; }
template <int N>
inline double value_of(const ceres::Jet<double, N>& x) {
  return x.a;
}

// The HydroForce of a law `Law` that derives from JetForce<Law> and befriends
// it: force() evaluates Law::evaluate in doubles, or in Jets (derivatives by
// the 3 components of r_x and the 3 of rdot) when a Jacobian is asked for.
template <typename Law>
class JetForce : public HydroForce {
 public:
  Eigen::Vector3d force(const Eigen::Vector3d& r_x, const Eigen::Vector3d& velocity, Eigen::Matrix3d* d_tangent,
                        Eigen::Matrix3d* d_velocity) const override {
    const Law& law = static_cast<const Law&>(*this);
    if (!d_tangent && !d_velocity) return law.template evaluate<double>(r_x, velocity);
    Eigen::Matrix<Jet6, 3, 1> r, v;
    for (int i = 0; i < 3; ++i) {
      r[i] = Jet6(r_x[i], i);
      v[i] = Jet6(velocity[i], 3 + i);
    }
    const Eigen::Matrix<Jet6, 3, 1> f = law.template evaluate<Jet6>(r, v);
    Eigen::Vector3d out;
    for (int i = 0; i < 3; ++i) {
      out[i] = f[i].a;
      if (d_tangent) d_tangent->row(i) = f[i].v.head<3>().transpose();
      if (d_velocity) d_velocity->row(i) = f[i].v.tail<3>().transpose();
    }
    return out;
  }
};

// ", scales fx .. fy .. fz .." of a law's describe() when its force is
// scaled (empty when not), 4 significant digits for every law.
inline std::string describe_scales(const Eigen::Vector3d& scale) {
  if (scale == Eigen::Vector3d::Ones()) return "";
  return ", scales fx " + format_significant(scale.x(), 4) + " fy " + format_significant(scale.y(), 4) + " fz " +
         format_significant(scale.z(), 4);
}

}  // namespace ancfit::hydro_detail

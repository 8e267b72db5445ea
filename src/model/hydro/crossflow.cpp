// Crossflow hydrodynamics (model.md §6, model = "crossflow").
//
// With t = r_x / |r_x|, the relative velocity v = U x - rdot splits into
// v_t = (v.t) t and v_n = v - v_t.  Per unit length:
//   drag        1/2 rho_w D C_D(a) |v_n| v_n
//   Magnus lift 1/2 rho_w D C_L(a) |v_n|^2 sign(omega) (v_n/|v_n| x t)
//   friction    1/2 rho_w pi D C_t |v.t| (v.t) t
// with the spin ratio a = (D/2)|omega| / |v_n|, then the global components
// are multiplied by fx/fy/fz_scale.  U x along +x, t = +z, omega > 0 gives
// (x x z) = -y: the lift points to -y.
//
// The Jacobians are exact: the force is written once as a template and
// evaluated with ceres::Jet<double, 6> (derivatives with respect to the three
// components of r_x and the three of rdot).  Below |v_n| = 1e-12 m/s the
// normal force is zero and so is its derivative (a is undefined there).
// |v.t| (v.t) is C1 with derivative 2 |v.t|, zero at v.t = 0, which the Jet
// product rule reproduces exactly.
#include <ceres/jet.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "jet_force.hpp"
#include "ancfit/general/format.hpp"
#include "ancfit/model/hydrodynamics.hpp"

namespace ancfit {
namespace {

using hydro_detail::kNormalSpeedFloor;
using hydro_detail::value_of;

// interpolate_coefficient() for doubles and Jets: the segment is chosen by
// the value; the derivative is the segment's slope (the right-hand one at a
// breakpoint, zero at and beyond the ends).
template <typename T>
T coefficient(const std::vector<std::array<double, 2>>& pairs, const T& a) {
  if (pairs.empty()) return T(0.0);
  const double x = value_of(a);
  if (pairs.size() == 1 || x <= pairs.front()[0]) return T(pairs.front()[1]);
  if (x >= pairs.back()[0]) return T(pairs.back()[1]);
  std::size_t i = 0;
  while (!(x < pairs[i + 1][0])) ++i;
  const double slope = (pairs[i + 1][1] - pairs[i][1]) / (pairs[i + 1][0] - pairs[i][0]);
  return T(pairs[i][1]) + slope * (a - T(pairs[i][0]));
}

bool same_pairs(const std::vector<std::array<double, 2>>& a, const std::vector<std::array<double, 2>>& b) {
  return a == b;
}

std::string describe_pairs(const std::vector<std::array<double, 2>>& pairs) {
  if (pairs.size() == 1 || std::all_of(pairs.begin(), pairs.end(), [&](const auto& p) { return p[1] == pairs[0][1]; }))
    return "= " + format_significant(pairs.front()[1], 3);
  std::string text = "(a, C) =";
  for (const auto& [a, value] : pairs)
    text += " (" + format_significant(a, 3) + ", " + format_significant(value, 3) + ")";
  return text;
}

class CrossflowForce final : public hydro_detail::JetForce<CrossflowForce> {
 public:
  explicit CrossflowForce(const Case& c)
      : half_rho_d_(0.5 * c.environment.water_density * c.pipe.outer_diameter),
        current_(c.environment.current_speed),
        omega_(c.drive.omega()),
        radius_(0.5 * c.pipe.outer_diameter),
        spin_sign_(omega_ > 0 ? 1.0 : (omega_ < 0 ? -1.0 : 0.0)),
        friction_(std::numbers::pi * c.hydro.tangential_drag),
        scale_(c.hydro.fx_scale, c.hydro.fy_scale, c.hydro.fz_scale),
        drag_(c.hydro.drag),
        lift_(c.hydro.lift) {}

  friend class hydro_detail::JetForce<CrossflowForce>;

  std::string describe() const override {
    const HydroSpec defaults;
    std::string text = "crossflow, U = " + format_significant(current_, 3) + " m/s, rpm " +
                       format_significant(omega_ * 30.0 / std::numbers::pi, 3);
    if (current_ != 0)
      text += " (spin ratio a = " + format_significant(radius_ * std::abs(omega_) / std::abs(current_), 3) +
              " at a vertical pipe)";
    text += ", C_D " + describe_pairs(drag_) + ", C_L " + describe_pairs(lift_);
    if (same_pairs(drag_, defaults.drag) && same_pairs(lift_, defaults.lift))
      text += " (nominal defaults, not calibrated)";
    if (friction_ != 0) text += ", C_t = " + format_significant(friction_ / std::numbers::pi, 3);
    return text + hydro_detail::describe_scales(scale_);
  }

 private:
  template <typename T>
  Eigen::Matrix<T, 3, 1> evaluate(const Eigen::Matrix<T, 3, 1>& r_x, const Eigen::Matrix<T, 3, 1>& rdot) const {
    using std::abs;
    using std::sqrt;
    using Vec = Eigen::Matrix<T, 3, 1>;
    Vec f = Vec::Zero();
    const T length = sqrt(r_x.squaredNorm());
    if (!(value_of(length) > 0)) return f;  // collapsed gradient: no direction, no force
    const Vec t = r_x / length;
    Vec v = -rdot;
    v[0] += T(current_);
    const T along = v.dot(t);
    const Vec v_n = v - along * t;

    // Tangential friction, |v.t| (v.t) t.
    if (friction_ != 0) f += (half_rho_d_ * friction_) * (abs(along) * along) * t;

    const double speed_value = std::hypot(value_of(v_n[0]), value_of(v_n[1]), value_of(v_n[2]));
    if (speed_value >= kNormalSpeedFloor) {
      const T speed = sqrt(v_n.squaredNorm());
      const T a = T(radius_ * std::abs(omega_)) / speed;
      f += (half_rho_d_ * coefficient(drag_, a) * speed) * v_n;
      if (spin_sign_ != 0) f += (half_rho_d_ * spin_sign_ * coefficient(lift_, a) * speed) * v_n.cross(t);
    }
    for (int i = 0; i < 3; ++i) f[i] *= scale_[i];
    return f;
  }

  double half_rho_d_, current_, omega_, radius_, spin_sign_, friction_;
  Eigen::Vector3d scale_;
  std::vector<std::array<double, 2>> drag_, lift_;
};

}  // namespace

double interpolate_coefficient(const std::vector<std::array<double, 2>>& pairs, double a) {
  return coefficient(pairs, a);
}

std::unique_ptr<HydroForce> make_crossflow_force(const Case& c) { return std::make_unique<CrossflowForce>(c); }

}  // namespace ancfit

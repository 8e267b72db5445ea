// Hydrodynamic force tables: interpolating a table already read
// (force_table.hpp) and the table force (model.md §6, model = "table").
#include "ancfit/general/format.hpp"
#include "ancfit/model/force_table.hpp"

#include <ceres/jet.h>

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <utility>

#include "ancfit/general/errors.hpp"
#include "jet_force.hpp"

namespace ancfit {
namespace {

namespace fs = std::filesystem;

// Column-major least squares helpers.
void monomials(double xi, double eta, int degree, const std::vector<std::array<int, 2>>& powers, double* out) {
  double xp[16], ep[16];
  xp[0] = ep[0] = 1.0;
  for (int i = 1; i <= degree; ++i) {
    xp[i] = xp[i - 1] * xi;
    ep[i] = ep[i - 1] * eta;
  }
  for (std::size_t m = 0; m < powers.size(); ++m) out[m] = xp[powers[m][0]] * ep[powers[m][1]];
}

// The cell [i, i+1] of `grid` holding x (already clamped into the range).
std::size_t cell_of(const std::vector<double>& grid, double x) {
  const auto it = std::upper_bound(grid.begin(), grid.end(), x);
  std::size_t i = it == grid.begin() ? 0 : static_cast<std::size_t>(it - grid.begin()) - 1;
  return std::min(i, grid.size() - 2);
}

}  // namespace

double tilt_angle(const Eigen::Vector3d& t) { return std::atan2(t.x(), t.z()); }
double oblique_angle(const Eigen::Vector3d& t) { return std::atan2(t.y(), t.z()); }

// ---------------------------------------------------------------------------
// GridInterpolant

GridInterpolant::GridInterpolant(const ForceGrid& grid, TableInterpolation method, int degree, const fs::path& file)
    : method_(method), degree_(degree), rpm_(grid.rpm), tilt_(grid.tilt), oblique_(grid.oblique), force_(grid.force) {
  if (method_ != TableInterpolation::Polynomial) return;
  const auto nt = static_cast<Eigen::Index>(tilt_.size());
  const auto na = static_cast<Eigen::Index>(oblique_.size());
  for (int total = 0; total <= degree_; ++total)
    for (int j = 0; j <= total; ++j) powers_.push_back({total - j, j});
  const auto m = static_cast<Eigen::Index>(powers_.size());
  if (degree_ < 0 || degree_ > 15 || nt < degree_ + 1 || na < degree_ + 1 || nt * na < m)
    throw InputError(file.string() + ":" + std::to_string(grid.first_line) + ": rpm " + format_significant(rpm_, 10) +
                     ": a polynomial surface of degree " + std::to_string(degree_) + " (hydro.table_degree) has " +
                     std::to_string(m) + " coefficients and needs at least " + std::to_string(degree_ + 1) +
                     " tilt_deg and " + std::to_string(degree_ + 1) + " oblique_deg values; this rpm has " +
                     std::to_string(nt) + " x " + std::to_string(na) + " (lower hydro.table_degree or use bilinear)");

  tilt_centre_ = 0.5 * (tilt_.front() + tilt_.back());
  tilt_half_ = 0.5 * (tilt_.back() - tilt_.front());
  oblique_centre_ = 0.5 * (oblique_.front() + oblique_.back());
  oblique_half_ = 0.5 * (oblique_.back() - oblique_.front());

  Eigen::MatrixXd design(nt * na, m);
  Eigen::MatrixXd values(nt * na, 3);
  for (Eigen::Index i = 0; i < nt; ++i)
    for (Eigen::Index j = 0; j < na; ++j) {
      const Eigen::Index row = i * na + j;
      Eigen::VectorXd basis(m);
      monomials((tilt_[i] - tilt_centre_) / tilt_half_, (oblique_[j] - oblique_centre_) / oblique_half_, degree_,
                powers_, basis.data());
      design.row(row) = basis.transpose();
      for (int k = 0; k < 3; ++k) values(row, k) = force_[k](i, j);
    }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design);
  if (qr.rank() < m)
    throw InputError(file.string() + ":" + std::to_string(grid.first_line) + ": rpm " + format_significant(rpm_, 10) +
                     ": the grid does not determine a polynomial of degree " + std::to_string(degree_) + " (rank " +
                     std::to_string(qr.rank()) + " < " + std::to_string(m) + ")");
  coefficients_ = qr.solve(values);
}

Eigen::Vector3d GridInterpolant::evaluate(double theta, double alpha, Eigen::Matrix<double, 3, 2>* gradient) const {
  return method_ == TableInterpolation::Polynomial ? polynomial(theta, alpha, gradient)
                                                   : bilinear(theta, alpha, gradient);
}

Eigen::Vector3d GridInterpolant::bilinear(double theta, double alpha, Eigen::Matrix<double, 3, 2>* gradient) const {
  const bool tilt_inside = theta >= tilt_.front() && theta <= tilt_.back();
  const bool oblique_inside = alpha >= oblique_.front() && alpha <= oblique_.back();
  const double x = std::clamp(theta, tilt_.front(), tilt_.back());
  const double y = std::clamp(alpha, oblique_.front(), oblique_.back());
  const std::size_t i = cell_of(tilt_, x), j = cell_of(oblique_, y);
  const double hx = tilt_[i + 1] - tilt_[i], hy = oblique_[j + 1] - oblique_[j];
  const double u = (x - tilt_[i]) / hx, w = (y - oblique_[j]) / hy;
  const auto ii = static_cast<Eigen::Index>(i), jj = static_cast<Eigen::Index>(j);
  Eigen::Vector3d f;
  for (int k = 0; k < 3; ++k) {
    const Eigen::MatrixXd& g = force_[k];
    const double f00 = g(ii, jj), f10 = g(ii + 1, jj), f01 = g(ii, jj + 1), f11 = g(ii + 1, jj + 1);
    f[k] = (1 - u) * (1 - w) * f00 + u * (1 - w) * f10 + (1 - u) * w * f01 + u * w * f11;
    if (gradient) {
      (*gradient)(k, 0) = tilt_inside ? ((1 - w) * (f10 - f00) + w * (f11 - f01)) / hx : 0.0;
      (*gradient)(k, 1) = oblique_inside ? ((1 - u) * (f01 - f00) + u * (f11 - f10)) / hy : 0.0;
    }
  }
  return f;
}

Eigen::Vector3d GridInterpolant::polynomial(double theta, double alpha, Eigen::Matrix<double, 3, 2>* gradient) const {
  const bool tilt_inside = theta >= tilt_.front() && theta <= tilt_.back();
  const bool oblique_inside = alpha >= oblique_.front() && alpha <= oblique_.back();
  const double xi = (std::clamp(theta, tilt_.front(), tilt_.back()) - tilt_centre_) / tilt_half_;
  const double eta = (std::clamp(alpha, oblique_.front(), oblique_.back()) - oblique_centre_) / oblique_half_;
  double xp[17], ep[17];
  xp[0] = ep[0] = 1.0;
  for (int i = 1; i <= degree_; ++i) {
    xp[i] = xp[i - 1] * xi;
    ep[i] = ep[i - 1] * eta;
  }
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  Eigen::Vector3d d_xi = Eigen::Vector3d::Zero(), d_eta = Eigen::Vector3d::Zero();
  for (std::size_t m = 0; m < powers_.size(); ++m) {
    const int p = powers_[m][0], q = powers_[m][1];
    const Eigen::Vector3d c = coefficients_.row(static_cast<Eigen::Index>(m)).transpose();
    f += c * (xp[p] * ep[q]);
    if (gradient) {
      if (p > 0) d_xi += c * (p * xp[p - 1] * ep[q]);
      if (q > 0) d_eta += c * (q * xp[p] * ep[q - 1]);
    }
  }
  if (gradient) {
    gradient->col(0) = tilt_inside ? Eigen::Vector3d(d_xi / tilt_half_) : Eigen::Vector3d::Zero();
    gradient->col(1) = oblique_inside ? Eigen::Vector3d(d_eta / oblique_half_) : Eigen::Vector3d::Zero();
  }
  return f;
}

// ---------------------------------------------------------------------------
// ForceTableInterpolator

ForceTableInterpolator::ForceTableInterpolator(const ForceTable& table, double rpm, TableInterpolation method,
                                               int degree)
    : rpm_(rpm) {
  if (table.grids.empty()) throw InputError(table.file.string() + ": no data rows");
  for (const ForceGrid& grid : table.grids) grids_.emplace_back(grid, method, degree, table.file);
  const std::size_t n = grids_.size();
  if (rpm <= grids_.front().rpm()) {
    lower_ = upper_ = 0;
    clamped_ = rpm < grids_.front().rpm();
  } else if (rpm >= grids_.back().rpm()) {
    lower_ = upper_ = n - 1;
    clamped_ = rpm > grids_.back().rpm();
  } else {
    upper_ = 1;
    while (grids_[upper_].rpm() <= rpm) ++upper_;
    lower_ = upper_ - 1;
    weight_ = (rpm - grids_[lower_].rpm()) / (grids_[upper_].rpm() - grids_[lower_].rpm());
    if (weight_ == 0.0) upper_ = lower_;  // exactly on a table
  }
}

Eigen::Vector3d ForceTableInterpolator::evaluate(double theta, double alpha,
                                                 Eigen::Matrix<double, 3, 2>* gradient) const {
  if (lower_ == upper_) return grids_[lower_].evaluate(theta, alpha, gradient);
  Eigen::Matrix<double, 3, 2> g_lower, g_upper;
  const Eigen::Vector3d f_lower = grids_[lower_].evaluate(theta, alpha, gradient ? &g_lower : nullptr);
  const Eigen::Vector3d f_upper = grids_[upper_].evaluate(theta, alpha, gradient ? &g_upper : nullptr);
  if (gradient) *gradient = (1 - weight_) * g_lower + weight_ * g_upper;
  return (1 - weight_) * f_lower + weight_ * f_upper;
}

std::string ForceTableInterpolator::describe() const {
  const std::string here = "rpm " + format_significant(rpm_, 6);
  const double lo = grids_.front().rpm(), hi = grids_.back().rpm();
  if (clamped_) {
    const double used = grids_[lower_].rpm();
    const std::string opposite = rpm_ * used < 0 ? " (spin opposite to the table's: its lift is not reversed)" : "";
    if (grids_.size() == 1)
      return here + " but the table has only " + format_significant(used, 6) + " rpm: clamped to it" + opposite;
    return here + " outside the table's " + format_significant(lo, 6) + ".." + format_significant(hi, 6) +
           " rpm: clamped to the " + format_significant(used, 6) + " rpm table" + opposite;
  }
  if (lower_ == upper_) return here + " (one of the file's tables)";
  return here + " between the " + format_significant(grids_[lower_].rpm(), 6) + " and " +
         format_significant(grids_[upper_].rpm(), 6) + " rpm tables (weight " + format_significant(weight_, 3) +
         " on " + format_significant(grids_[upper_].rpm(), 6) + ")";
}

// ---------------------------------------------------------------------------
// The table force

namespace {

using hydro_detail::kNormalSpeedFloor;
using hydro_detail::value_of;

// atan2 that stays finite (derivative zero) where y = x = 0.
template <typename T>
T safe_atan2(const T& y, const T& x) {
  using std::atan2;
  if (value_of(x) == 0.0 && value_of(y) == 0.0) return T(0.0);
  return atan2(y, x);
}

// The table's rpm at the reference speed with the case's spin ratio
// a = (D/2) omega / U: the force coefficients are functions of a (and the
// angles), so a table made at U_ref holds the case's coefficients at
// rpm U_ref / U.  Without current the force is zero anyway (U^2).
double equivalent_table_rpm(const Case& c) {
  const double current = c.environment.current_speed, reference = c.hydro.table_reference_speed;
  return current > 0.0 ? c.drive.rpm * reference / current : c.drive.rpm;
}

class TableForce final : public hydro_detail::JetForce<TableForce> {
 public:
  TableForce(const Case& c, std::shared_ptr<const ForceTable> table)
      : table_(std::move(table)),
        interpolator_(*table_, equivalent_table_rpm(c), c.hydro.table_interpolation, c.hydro.table_degree),
        rpm_(c.drive.rpm),
        table_rpm_(equivalent_table_rpm(c)),
        method_(c.hydro.table_interpolation),
        degree_(c.hydro.table_degree),
        current_(c.environment.current_speed),
        reference_(c.hydro.table_reference_speed),
        factor_(std::pow(c.environment.current_speed / c.hydro.table_reference_speed, 2)),
        scale_(c.hydro.fx_scale, c.hydro.fy_scale, c.hydro.fz_scale) {
    if (!(current_ >= 0))
      throw InputError(table_->file.string() +
                       ": environment.current_speed: expected a current >= 0 for hydro.model "
                       "\"table\" (the table is for a current along +x), got " +
                       format_significant(current_, 10));
    const double radius = 0.5 * c.pipe.outer_diameter;
    spin_ratio_ = current_ > 0 ? radius * std::abs(c.drive.omega()) / current_ : 0.0;
    drag_coefficient_ = interpolate_coefficient(c.hydro.drag, spin_ratio_);
    damping_ = 0.5 * c.environment.water_density * c.pipe.outer_diameter * drag_coefficient_;
  }

  friend class hydro_detail::JetForce<TableForce>;

  std::string describe() const override {
    std::string text = "table " + table_->file.filename().string() + " (";
    text += method_ == TableInterpolation::Polynomial ? "least-squares polynomial of degree " + std::to_string(degree_)
                                                      : std::string("bilinear");
    text += " in tilt and oblique), indexed by spin ratio: " + format_significant(rpm_, 6) +
            " rpm at U = " + format_significant(current_, 4) + " m/s is a = " + format_significant(spin_ratio_, 4) +
            ", the table's " + format_significant(table_rpm_, 6) +
            " rpm at U_ref = " + format_significant(reference_, 4) + " m/s; " + interpolator_.describe() +
            "; scaled by (U/U_ref)^2 = " + format_significant(factor_, 4) +
            ", transient drag damping C_D = " + format_significant(drag_coefficient_, 3) +
            " at a = " + format_significant(spin_ratio_, 3);
    return text + hydro_detail::describe_scales(scale_);
  }

 private:
  template <typename T>
  Eigen::Matrix<T, 3, 1> evaluate(const Eigen::Matrix<T, 3, 1>& r_x, const Eigen::Matrix<T, 3, 1>& rdot) const {
    using std::sqrt;
    using Vec = Eigen::Matrix<T, 3, 1>;
    Vec f = Vec::Zero();
    const T length = sqrt(r_x.squaredNorm());
    if (!(value_of(length) > 0)) return f;  // collapsed gradient: no direction, no force

    // Steady part: the table at the pipe's angles, chained through the Jets.
    const T theta = safe_atan2(r_x[0], r_x[2]);
    const T alpha = safe_atan2(r_x[1], r_x[2]);
    Eigen::Matrix<double, 3, 2> gradient;
    const double theta0 = value_of(theta), alpha0 = value_of(alpha);
    const Eigen::Vector3d f0 = interpolator_.evaluate(theta0, alpha0, &gradient);
    for (int k = 0; k < 3; ++k)
      f[k] = factor_ * (T(f0[k]) + gradient(k, 0) * (theta - T(theta0)) + gradient(k, 1) * (alpha - T(alpha0)));

    // Transient drag damping -1/2 rho_w D C_D |v_n| rdot_n (zero when rdot = 0).
    if (damping_ != 0) {
      const Vec t = r_x / length;
      Vec v = -rdot;
      v[0] += T(current_);
      const Vec v_n = v - v.dot(t) * t;
      const double speed_value = std::hypot(value_of(v_n[0]), value_of(v_n[1]), value_of(v_n[2]));
      if (speed_value >= kNormalSpeedFloor) {
        const Vec rdot_n = rdot - rdot.dot(t) * t;
        f -= (damping_ * sqrt(v_n.squaredNorm())) * rdot_n;
      }
    }
    for (int i = 0; i < 3; ++i) f[i] *= scale_[i];
    return f;
  }

  std::shared_ptr<const ForceTable> table_;
  ForceTableInterpolator interpolator_;
  double rpm_, table_rpm_;  // the case's, and the table's at the same spin ratio
  TableInterpolation method_;
  int degree_;
  double current_, reference_, factor_;
  double spin_ratio_ = 0, drag_coefficient_ = 0, damping_ = 0;
  Eigen::Vector3d scale_;
};

}  // namespace

std::unique_ptr<HydroForce> make_table_force(const Case& c, std::shared_ptr<const ForceTable> table) {
  return std::make_unique<TableForce>(c, std::move(table));
}

}  // namespace ancfit

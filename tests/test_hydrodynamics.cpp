// Hydrodynamic force laws (model.md §6): crossflow drag, Magnus lift and
// friction; the thesis' force tables (reading, checking, polynomial and
// bilinear interpolation, rpm blending, (U/U_ref)^2); exact Jacobians.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "ancfit/case/case.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/model/force_table.hpp"
#include "ancfit/model/hydrodynamics.hpp"
#include "temp_dir.hpp"

namespace {

using namespace ancfit;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using test::TempDir;

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

// The tank pipe in the tank current (Table 3.1): D = 19.05 mm, water, 0.3 m/s, 250 rpm.
Case hydro_tank_case(HydroModel model = HydroModel::Crossflow) {
  Case c;
  c.pipe.outer_diameter = 0.01905;
  c.environment.water_density = 1000.0;
  c.environment.current_speed = 0.3;
  c.drive.rpm = 250.0;
  c.hydro.model = model;
  return c;
}

double table_relative_error(const Matrix3d& exact, const Matrix3d& approx) {
  return (exact - approx).norm() / exact.norm();
}

// Central differences of force(r_x, velocity) with respect to r_x (wrt = 0) or velocity (1).
Matrix3d central_difference(const HydroForce& h, const Vector3d& r_x, const Vector3d& velocity, int wrt) {
  const Vector3d& x = wrt == 0 ? r_x : velocity;
  const double step = 1e-6 * std::max(1.0, x.norm());
  Matrix3d jacobian;
  for (int j = 0; j < 3; ++j) {
    Vector3d plus = x, minus = x;
    plus[j] += step;
    minus[j] -= step;
    const Vector3d fp = wrt == 0 ? h.force(plus, velocity, nullptr, nullptr) : h.force(r_x, plus, nullptr, nullptr);
    const Vector3d fm = wrt == 0 ? h.force(minus, velocity, nullptr, nullptr) : h.force(r_x, minus, nullptr, nullptr);
    jacobian.col(j) = (fp - fm) / (2 * step);
  }
  return jacobian;
}

void check_jacobians(const HydroForce& h, const Vector3d& r_x, const Vector3d& velocity) {
  Matrix3d d_tangent, d_velocity;
  const Vector3d f = h.force(r_x, velocity, &d_tangent, &d_velocity);
  // The Jacobian path returns the same force as the plain one.
  CHECK((f - h.force(r_x, velocity, nullptr, nullptr)).norm() <= 1e-14 * f.norm());
  REQUIRE(d_tangent.norm() > 0);
  REQUIRE(d_velocity.norm() > 0);
  // Measured 4.3e-10 and 4.8e-11 (each was 1e-6; the round-off of the differences).
  CHECK(table_relative_error(d_tangent, central_difference(h, r_x, velocity, 0)) < 5e-9);
  CHECK(table_relative_error(d_velocity, central_difference(h, r_x, velocity, 1)) < 5e-10);
}

// A tangent with the given tilt and oblique angles (rad), scaled by `stretch`.
Vector3d tangent_at(double tilt, double oblique, double stretch = 1.3) {
  return stretch * Vector3d(std::tan(tilt), std::tan(oblique), 1.0);
}

std::string format17(double x) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", x);
  return buffer;
}

using TableFunction = std::function<Vector3d(double rpm, double tilt, double oblique)>;

// Lines of a table file: one comment line, the header, then for each rpm
// every (tilt, oblique) in degrees, values from f at the angles in rad.
std::vector<std::string> table_lines(const std::vector<double>& rpms, const std::vector<double>& tilts_deg,
                                     const std::vector<double>& obliques_deg, const TableFunction& f) {
  std::vector<std::string> lines = {"# test table", "rpm, tilt_deg, oblique_deg, fx, fy, fz"};
  for (double rpm : rpms)
    for (double tilt : tilts_deg)
      for (double oblique : obliques_deg) {
        const Vector3d v = f(rpm, tilt * kDeg, oblique * kDeg);
        lines.push_back(format17(rpm) + ", " + format17(tilt) + ", " + format17(oblique) + ", " + format17(v.x()) +
                        ", " + format17(v.y()) + ", " + format17(v.z()));
      }
  return lines;
}

std::string join(const std::vector<std::string>& lines) {
  std::string text;
  for (const auto& line : lines) text += line + "\n";
  return text;
}

const std::vector<double> kTilts = {-20, -10, 0, 10, 20, 30};  // the thesis' grid
const std::vector<double> kObliques = {-10, 0, 10, 20, 30, 40};

// A cubic (total degree 3) in (tilt, oblique) per component, different per rpm.
Vector3d cubic(double rpm, double x, double y) {
  const double s = rpm / 250.0;
  return {
      0.8 * s - 0.3 * x + 0.5 * y + 0.2 * x * y - 0.4 * y * y + 0.1 * x * x * x - 0.25 * x * y * y + 0.05 * y * y * y,
      -0.6 * s + 0.1 * x - 0.7 * y + 0.3 * x * x - 0.15 * x * x * y + 0.2 * y * y * y,
      0.05 + 0.4 * x + 0.3 * y - 0.5 * x * y + 0.35 * x * x * y - 0.1 * x * x * x};
}

// Smooth and not a polynomial: bilinear interpolation is not exact on it.
Vector3d wavy(double rpm, double x, double y) {
  const double s = rpm / 250.0;
  return {s * (1.0 + 0.3 * std::sin(3 * x) * std::cos(2 * y)), -s * (0.5 + std::exp(y) * x), 0.2 * std::cos(x + 2 * y)};
}

// Builds the table case with a table written to `dir`.
Case table_case(const TempDir& dir, const std::vector<std::string>& lines, TableInterpolation method, int degree = 3) {
  Case c = hydro_tank_case(HydroModel::Table);
  c.hydro.table = dir.write("forces.csv", join(lines));
  c.hydro.table_interpolation = method;
  c.hydro.table_degree = degree;
  c.hydro.table_reference_speed = 0.3;
  return c;
}

}  // namespace

TEST_CASE("hydro model none gives no force object", "[hydro]") {
  Case c = hydro_tank_case(HydroModel::None);
  CHECK(make_hydro_force(c) == nullptr);
}

TEST_CASE("coefficient tables are piecewise linear and held beyond the ends", "[hydro]") {
  const std::vector<std::array<double, 2>> pairs = {{0.0, 0.0}, {1.0, 2.0}, {3.0, 3.0}};
  CHECK(interpolate_coefficient(pairs, -1.0) == 0.0);
  CHECK(interpolate_coefficient(pairs, 0.25) == Approx(0.5).epsilon(1e-15));
  CHECK(interpolate_coefficient(pairs, 2.0) == Approx(2.5).epsilon(1e-15));
  CHECK(interpolate_coefficient(pairs, 7.0) == 3.0);
  CHECK(interpolate_coefficient({{2.0, 1.3}}, 0.0) == 1.3);
}

TEST_CASE("crossflow: Magnus lift points to -y for omega > 0 and reverses with omega", "[hydro][crossflow]") {
  Case c = hydro_tank_case();
  c.hydro.drag = {{0.0, 1.1}, {10.0, 1.1}};
  c.hydro.lift = {{0.0, 0.0}, {3.0, 3.0}, {10.0, 3.0}};
  const double omega = c.drive.omega();
  const double D = c.pipe.outer_diameter, U = 0.3, rho = 1000.0;
  const double a = 0.5 * D * omega / U;  // 0.831
  REQUIRE(a == Approx(0.8312).epsilon(1e-3));
  const double lift = 0.5 * rho * D * a * U * U;  // C_L(a) = a on [0, 3]
  const double drag = 0.5 * rho * D * 1.1 * U * U;

  const Vector3d down(0, 0, 1), rest(0, 0, 0);
  const Vector3d f = make_hydro_force(c)->force(down, rest, nullptr, nullptr);
  CHECK(f.x() == Approx(drag).epsilon(1e-13));
  CHECK(f.y() == Approx(-lift).epsilon(1e-13));
  CHECK(f.y() < 0);
  CHECK(std::abs(f.z()) < 1e-15);

  c.drive.rpm = -250.0;
  const Vector3d g = make_hydro_force(c)->force(down, rest, nullptr, nullptr);
  CHECK(g.x() == Approx(drag).epsilon(1e-13));
  CHECK(g.y() == Approx(+lift).epsilon(1e-13));

  c.drive.rpm = 0.0;
  const Vector3d h = make_hydro_force(c)->force(down, rest, nullptr, nullptr);
  CHECK(h.y() == 0.0);
}

TEST_CASE("crossflow: drag is 1/2 rho D C_D U^2 along +x, scaled per component", "[hydro][crossflow]") {
  Case c = hydro_tank_case();
  c.drive.rpm = 0.0;
  c.environment.current_speed = 0.45;
  c.hydro.drag = {{0.0, 1.2}, {5.0, 1.2}};
  const double expected = 0.5 * 1000.0 * 0.01905 * 1.2 * 0.45 * 0.45;  // 2.3144 N/m
  // The axis length does not matter, only its direction.
  const Vector3d f = make_hydro_force(c)->force({0, 0, 2.5}, {0, 0, 0}, nullptr, nullptr);
  CHECK(f.x() == Approx(expected).epsilon(1e-13));
  CHECK(f.y() == 0.0);
  CHECK(f.z() == 0.0);

  c.drive.rpm = 250.0;
  c.hydro.fx_scale = 0.5;
  c.hydro.fy_scale = 1.75;
  Case unscaled = c;
  unscaled.hydro.fx_scale = unscaled.hydro.fy_scale = 1.0;
  const Vector3d r_x(0.2, -0.1, 1.0), v(0.01, 0.02, -0.03);
  const Vector3d s = make_hydro_force(c)->force(r_x, v, nullptr, nullptr);
  const Vector3d u = make_hydro_force(unscaled)->force(r_x, v, nullptr, nullptr);
  CHECK(s.x() == Approx(0.5 * u.x()).epsilon(1e-14));
  CHECK(s.y() == Approx(1.75 * u.y()).epsilon(1e-14));
  CHECK(s.z() == Approx(u.z()).epsilon(1e-14));
  CHECK(make_hydro_force(c)->describe().find("fy 1.75") != std::string::npos);
}

TEST_CASE("crossflow: drag opposes the pipe's own motion in still water", "[hydro][crossflow]") {
  Case c = hydro_tank_case();
  c.environment.current_speed = 0.0;
  c.drive.rpm = 0.0;
  c.hydro.drag = {{0.0, 1.0}};
  // The pipe moves at 0.2 m/s along +y: v = -rdot, drag along -y.
  const Vector3d f = make_hydro_force(c)->force({0, 0, 1}, {0, 0.2, 0}, nullptr, nullptr);
  CHECK(f.y() == Approx(-0.5 * 1000.0 * 0.01905 * 0.04).epsilon(1e-13));
  CHECK(f.x() == 0.0);
}

TEST_CASE("crossflow: tangential friction, and no normal force along the flow", "[hydro][crossflow]") {
  Case c = hydro_tank_case();
  c.hydro.tangential_drag = 0.02;
  // Pipe axis along the current: v_n = 0, so neither drag nor lift, and a zero
  // normal Jacobian; friction 1/2 rho pi D C_t U^2 along +x.
  Matrix3d d_tangent, d_velocity;
  const Vector3d f = make_hydro_force(c)->force({2.0, 0, 0}, {0, 0, 0}, &d_tangent, &d_velocity);
  const double friction = 0.5 * 1000.0 * kPi * 0.01905 * 0.02 * 0.09;
  CHECK(f.x() == Approx(friction).epsilon(1e-13));
  CHECK(f.y() == 0.0);
  CHECK(f.z() == 0.0);
  CHECK(d_velocity.allFinite());
  CHECK(d_tangent.allFinite());
  // d/d rdot of |v.t| (v.t) t = -2 |v.t| t t^T there (the normal part drops out).
  CHECK(d_velocity(0, 0) == Approx(-2 * friction / 0.3).epsilon(1e-12));
  CHECK(d_velocity(1, 1) == 0.0);

  // No current and no motion: zero force, zero (finite) Jacobians.
  c.environment.current_speed = 0.0;
  const Vector3d z = make_hydro_force(c)->force({0.1, 0, 1}, {0, 0, 0}, &d_tangent, &d_velocity);
  CHECK(z.norm() == 0.0);
  CHECK(d_tangent.norm() == 0.0);
  CHECK(d_velocity.norm() == 0.0);
}

TEST_CASE("crossflow: Jacobians match central differences", "[hydro][crossflow][jacobian]") {
  Case c = hydro_tank_case();
  // Coefficients that vary with a where a lands, so dC/da enters.
  c.hydro.drag = {{0.0, 1.2}, {0.5, 1.1}, {2.0, 0.8}, {10.0, 0.8}};
  c.hydro.lift = {{0.0, 0.0}, {3.0, 3.0}, {10.0, 3.0}};
  c.hydro.tangential_drag = 0.03;
  c.hydro.fy_scale = 1.75;
  const Vector3d r_x(0.31, -0.22, 1.07), velocity(0.05, -0.08, 0.02);
  for (double rpm : {250.0, -180.0, 0.0}) {
    c.drive.rpm = rpm;
    const auto h = make_hydro_force(c);
    check_jacobians(*h, r_x, velocity);
    check_jacobians(*h, r_x, Vector3d::Zero());  // the steady state
  }
}

TEST_CASE("table: polynomial surface reproduces a cubic at off-grid angles", "[hydro][table]") {
  TempDir dir;
  const Case c = table_case(dir, table_lines({250}, kTilts, kObliques, cubic), TableInterpolation::Polynomial, 3);
  const auto h = make_hydro_force(c);
  for (const auto& [tilt, oblique] :
       std::vector<std::pair<double, double>>{{0.0, 0.0}, {0.123, 0.271}, {-0.3, -0.15}, {0.47, 0.66}, {-0.05, 0.4}}) {
    const Vector3d f = h->force(tangent_at(tilt, oblique), Vector3d::Zero(), nullptr, nullptr);
    const Vector3d expected = cubic(250, tilt, oblique);
    CHECK((f - expected).norm() < 1e-13 * expected.norm());  // measured 5.8e-16 (was 1e-10)
  }
  // A quadratic fit of the same data is not exact (the fit is least squares).
  const Case quadratic =
      table_case(dir, table_lines({250}, kTilts, kObliques, cubic), TableInterpolation::Polynomial, 2);
  const Vector3d q = make_hydro_force(quadratic)->force(tangent_at(0.123, 0.271), Vector3d::Zero(), nullptr, nullptr);
  CHECK((q - cubic(250, 0.123, 0.271)).norm() > 1e-4);
}

TEST_CASE("table: bilinear reproduces grid values and is linear between them", "[hydro][table]") {
  TempDir dir;
  const Case c = table_case(dir, table_lines({250}, kTilts, kObliques, wavy), TableInterpolation::Bilinear);
  const ForceTable table = read_force_table(c.hydro.table);
  REQUIRE(table.grids.size() == 1);
  const ForceGrid& grid = table.grids[0];
  REQUIRE(grid.tilt.size() == 6);
  REQUIRE(grid.oblique.size() == 6);
  CHECK(grid.tilt[1] == Approx(-10 * kDeg).epsilon(1e-15));
  const ForceTableInterpolator interpolator(table, 250.0, TableInterpolation::Bilinear, 3);
  for (std::size_t i = 0; i < 6; ++i)
    for (std::size_t j = 0; j < 6; ++j) {
      const Vector3d f = interpolator.evaluate(grid.tilt[i], grid.oblique[j], nullptr);
      const Vector3d expected = wavy(250, grid.tilt[i], grid.oblique[j]);
      CHECK((f - expected).norm() <= 1e-15 * expected.norm());
    }
  // Inside the cell tilt [10, 20] deg x oblique [20, 30] deg, at u = 0.3, w = 0.6.
  const double t0 = 10 * kDeg, t1 = 20 * kDeg, a0 = 20 * kDeg, a1 = 30 * kDeg;
  const double u = 0.3, w = 0.6;
  const Vector3d expected = (1 - u) * (1 - w) * wavy(250, t0, a0) + u * (1 - w) * wavy(250, t1, a0) +
                            (1 - u) * w * wavy(250, t0, a1) + u * w * wavy(250, t1, a1);
  const double tilt = t0 + u * (t1 - t0), oblique = a0 + w * (a1 - a0);
  const Vector3d f = interpolator.evaluate(tilt, oblique, nullptr);
  CHECK((f - expected).norm() < 1e-14 * expected.norm());
  // The same through the force law (angles from the tangent).
  const Vector3d g = make_hydro_force(c)->force(tangent_at(tilt, oblique), Vector3d::Zero(), nullptr, nullptr);
  CHECK((g - expected).norm() < 1e-13 * expected.norm());  // measured 7.8e-17 (was 1e-12)
  // ... and the table is not itself bilinear (so the check above means something).
  CHECK((expected - wavy(250, tilt, oblique)).norm() > 1e-4);
  // Clamped beyond the edges: tilt 50 deg gives the tilt-30 edge value.
  const Vector3d edge = interpolator.evaluate(30 * kDeg, oblique, nullptr);
  const Vector3d beyond = interpolator.evaluate(50 * kDeg, oblique, nullptr);
  CHECK((beyond - edge).norm() == 0.0);
}

TEST_CASE("table: Jacobians match central differences", "[hydro][table][jacobian]") {
  TempDir dir;
  for (const auto method : {TableInterpolation::Polynomial, TableInterpolation::Bilinear}) {
    Case c = table_case(dir, table_lines({200, 300}, kTilts, kObliques, wavy), method, 3);
    c.hydro.drag = {{0.0, 1.2}, {2.0, 0.8}};
    c.hydro.fy_scale = 1.75;
    c.environment.current_speed = 0.4;
    const auto h = make_hydro_force(c);
    // Tilted (inside the cell 0..10 x 10..20 deg), moving.
    const Vector3d r_x = tangent_at(0.13, 0.27, 1.2);
    check_jacobians(*h, r_x, Vector3d(0.05, -0.08, 0.02));
    // Steady state: the damping Jacobian d/d rdot is still there.
    Matrix3d d_tangent, d_velocity;
    h->force(r_x, Vector3d::Zero(), &d_tangent, &d_velocity);
    // Measured 6.4e-11 and 1.1e-11 (each was 1e-6).
    CHECK(table_relative_error(d_tangent, central_difference(*h, r_x, Vector3d::Zero(), 0)) < 1e-9);
    CHECK(table_relative_error(d_velocity, central_difference(*h, r_x, Vector3d::Zero(), 1)) < 2e-10);
  }
}

TEST_CASE("table: linear in rpm between tables, clamped outside", "[hydro][table]") {
  TempDir dir;
  Case c = table_case(dir, table_lines({200, 300}, kTilts, kObliques, wavy), TableInterpolation::Bilinear);
  const Vector3d r_x = tangent_at(0.1, 0.2);

  c.drive.rpm = 200;
  const Vector3d f200 = make_hydro_force(c)->force(r_x, Vector3d::Zero(), nullptr, nullptr);
  c.drive.rpm = 300;
  const Vector3d f300 = make_hydro_force(c)->force(r_x, Vector3d::Zero(), nullptr, nullptr);
  c.drive.rpm = 250;
  const auto h250 = make_hydro_force(c);
  const Vector3d f250 = h250->force(r_x, Vector3d::Zero(), nullptr, nullptr);
  CHECK((f250 - 0.5 * (f200 + f300)).norm() < 1e-14 * f250.norm());
  // The two tables differ (wavy scales with rpm), so halfway is a real test.
  CHECK((f300 - f200).norm() > 0.1);
  CHECK(h250->describe().find("between the 200 and 300 rpm tables") != std::string::npos);

  c.drive.rpm = 400;
  const auto h400 = make_hydro_force(c);
  const Vector3d f400 = h400->force(r_x, Vector3d::Zero(), nullptr, nullptr);
  CHECK((f400 - f300).norm() == 0.0);
  CHECK(h400->describe().find("clamped to the 300 rpm table") != std::string::npos);
  c.drive.rpm = 100;
  CHECK((make_hydro_force(c)->force(r_x, Vector3d::Zero(), nullptr, nullptr) - f200).norm() == 0.0);

  // Rows in any order give the same table.
  auto lines = table_lines({200, 300}, kTilts, kObliques, wavy);
  std::reverse(lines.begin() + 2, lines.end());
  std::swap(lines[10], lines[50]);
  c.hydro.table = dir.write("shuffled.csv", join(lines));
  c.drive.rpm = 250;
  CHECK((make_hydro_force(c)->force(r_x, Vector3d::Zero(), nullptr, nullptr) - f250).norm() == 0.0);
}

TEST_CASE("table: force scales with (U/U_ref)^2 and says so", "[hydro][table]") {
  TempDir dir;
  Case c = table_case(dir, table_lines({250}, kTilts, kObliques, wavy), TableInterpolation::Polynomial, 3);
  const Vector3d r_x = tangent_at(0.05, 0.15);
  c.environment.current_speed = 0.3;
  const auto reference = make_hydro_force(c);
  const Vector3d f_ref = reference->force(r_x, Vector3d::Zero(), nullptr, nullptr);
  CHECK(reference->describe().find("(U/U_ref)^2 = 1") != std::string::npos);
  c.environment.current_speed = 0.45;
  const auto faster = make_hydro_force(c);
  const Vector3d f = faster->force(r_x, Vector3d::Zero(), nullptr, nullptr);
  CHECK((f - 2.25 * f_ref).norm() < 1e-14 * f.norm());
  CHECK(faster->describe().find("scaled by (U/U_ref)^2 = 2.25") != std::string::npos);
  CHECK(faster->describe().find("forces.csv") != std::string::npos);

  c.environment.current_speed = 0.0;
  CHECK(make_hydro_force(c)->force(r_x, Vector3d::Zero(), nullptr, nullptr).norm() == 0.0);
  c.environment.current_speed = -0.3;
  CHECK_THROWS_AS(make_hydro_force(c), InputError);
}

TEST_CASE("table: transient drag damping, zero in the steady state", "[hydro][table]") {
  TempDir dir;
  Case c = table_case(dir, table_lines({250}, kTilts, kObliques, wavy), TableInterpolation::Bilinear);
  c.hydro.drag = {{0.0, 1.2}, {2.0, 0.8}};
  c.hydro.fx_scale = 1.1;
  const auto h = make_hydro_force(c);
  const Vector3d down(0, 0, 1);
  const Vector3d steady = h->force(down, Vector3d::Zero(), nullptr, nullptr);
  const Vector3d table_value = wavy(250, 0.0, 0.0).cwiseProduct(Vector3d(1.1, 1, 1));
  CHECK((steady - table_value).norm() < 1e-14 * steady.norm());

  const Vector3d rdot(0.02, -0.03, 0.01);
  const double a = 0.5 * 0.01905 * c.drive.omega() / 0.3;
  const double drag_coefficient = 1.2 - 0.2 * a;  // on the first segment
  const Vector3d v_n(0.3 - 0.02, 0.03, 0.0), rdot_n(0.02, -0.03, 0.0);
  const Vector3d damping = -0.5 * 1000.0 * 0.01905 * drag_coefficient * v_n.norm() * rdot_n;
  const Vector3d moving = h->force(down, rdot, nullptr, nullptr);
  const Vector3d expected = table_value + damping.cwiseProduct(Vector3d(1.1, 1, 1));
  CHECK((moving - expected).norm() < 1e-14 * expected.norm());
  REQUIRE(drag_coefficient == Approx(1.034).epsilon(1e-3));
  CHECK(h->describe().find("transient drag damping C_D = 1.03 at a = 0.831") != std::string::npos);
}

namespace {

// The shipped nominal table (bilinear) against the crossflow law at current
// speed U and rpm, at grid and off-grid pipe angles.
void check_nominal_table_is_crossflow(double speed, double rpm) {
  Case c = hydro_tank_case(HydroModel::Table);
  c.hydro.table = std::filesystem::path(ANCFIT_SOURCE_DIR) / "experiments/tables/nominal_forces.csv";
  c.hydro.table_interpolation = TableInterpolation::Bilinear;
  REQUIRE(c.hydro.table_reference_speed == 0.3);
  Case crossflow = hydro_tank_case(HydroModel::Crossflow);
  c.environment.current_speed = crossflow.environment.current_speed = speed;
  c.drive.rpm = crossflow.drive.rpm = rpm;
  const auto table = make_hydro_force(c);
  const auto reference = make_hydro_force(crossflow);
  for (const auto& [tilt, oblique] : std::vector<std::pair<double, double>>{{0, 0}, {10, 20}, {-20, 40}, {30, -10}}) {
    const Vector3d r_x = tangent_at(tilt * kDeg, oblique * kDeg);
    const Vector3d f = table->force(r_x, Vector3d::Zero(), nullptr, nullptr);
    const Vector3d g = reference->force(r_x, Vector3d::Zero(), nullptr, nullptr);
    INFO("U = " << speed << ", " << rpm << " rpm, tilt " << tilt << ", oblique " << oblique << ": table "
                << f.transpose() << ", crossflow " << g.transpose());
    CHECK((f - g).norm() < 3e-9 * g.norm());  // measured 7.6e-10 (was 1e-6)
  }
}

}  // namespace

TEST_CASE("table: the shipped nominal table is the nominal crossflow model", "[hydro][table]") {
  const std::string first_line =
      test::read_text(std::filesystem::path(ANCFIT_SOURCE_DIR) / "experiments/tables/nominal_forces.csv")
          .substr(0, 200);
  CHECK(first_line.find("NOT CFD") != std::string::npos);
  for (double rpm : {200.0, 250.0, 300.0}) check_nominal_table_is_crossflow(0.3, rpm);
}

TEST_CASE("table: indexed by spin ratio, a table made at one U gives the crossflow force at another",
          "[hydro][table]") {
  // The nominal table is the crossflow law at U_ref = 0.3 m/s and 200 / 250 /
  // 300 rpm.  At U = 0.2 m/s and 200 rpm the spin ratio is that of 300 rpm
  // at 0.3 m/s; at 0.25 m/s and 225 rpm, of 270 rpm (between the tables: the
  // nominal lift is linear in a, so the blend is exact); at 0.4 and 300, of
  // 225 rpm.  Indexed by rpm, the first would read the 200 rpm table: its
  // lift is a third short.
  for (const auto& [speed, rpm] : std::vector<std::pair<double, double>>{{0.2, 200}, {0.25, 225}, {0.4, 300}})
    check_nominal_table_is_crossflow(speed, rpm);
  Case c = hydro_tank_case(HydroModel::Table);
  c.hydro.table = std::filesystem::path(ANCFIT_SOURCE_DIR) / "experiments/tables/nominal_forces.csv";
  c.environment.current_speed = 0.2;
  c.drive.rpm = 200;
  CHECK(make_hydro_force(c)->describe().find("the table's 300 rpm at U_ref = 0.3 m/s") != std::string::npos);
}

// ---------------------------------------------------------------------------
// Bad tables: InputError naming the file and the line.

namespace {

// 1 comment line, the header on line 2, rpm 200 on lines 3-11, rpm 300 on 12-20.
std::vector<std::string> small_table() { return table_lines({200, 300}, {-10, 0, 10}, {0, 10, 20}, wavy); }

std::string table_error_of(const std::vector<std::string>& lines,
                           TableInterpolation method = TableInterpolation::Bilinear, int degree = 1) {
  TempDir dir;
  const Case c = table_case(dir, lines, method, degree);
  try {
    make_hydro_force(c);
  } catch (const InputError& error) {
    const std::string message = error.what();
    CHECK(message.find(c.hydro.table.string()) != std::string::npos);
    CHECK(message.find('\n') == std::string::npos);
    return message;
  }
  FAIL("no InputError for a bad table");
  return "";
}

bool contains(const std::string& text, const std::string& part) {
  const bool found = text.find(part) != std::string::npos;
  if (!found) UNSCOPED_INFO("\"" << part << "\" not in: " << text);
  return found;
}

}  // namespace

TEST_CASE("table: the small good table reads", "[hydro][table][errors]") {
  TempDir dir;
  const Case c = table_case(dir, small_table(), TableInterpolation::Bilinear);
  const ForceTable table = read_force_table(c.hydro.table);
  REQUIRE(table.grids.size() == 2);
  CHECK(table.grids[0].rpm == 200);
  CHECK(table.grids[1].rpm == 300);
  CHECK(table.grids[1].first_line == 12);
  CHECK(table.grids[0].force[1](2, 1) == wavy(200, 10 * kDeg, 10 * kDeg).y());

  // A byte-order mark, CRLF line ends, blank lines and comments between rows
  // read the same; line numbers count every physical line.
  auto lines = small_table();
  lines.insert(lines.begin() + 7, "# a comment on line 8");
  lines.insert(lines.begin() + 8, "");
  std::string text;
  for (const auto& line : lines) text += line + "\r\n";
  const auto crlf = dir.write("crlf.csv", "\xEF\xBB\xBF" + text);
  const ForceTable same = read_force_table(crlf);
  REQUIRE(same.grids.size() == 2);
  CHECK(same.grids[1].first_line == 14);
  CHECK((same.grids[0].force[2] - table.grids[0].force[2]).norm() == 0.0);
  lines[10] = "200, 10, 0, 1, x, 3";  // line 11
  try {
    read_force_table(dir.write("crlf-bad.csv", join(lines)));
    FAIL("no error");
  } catch (const InputError& error) {
    CHECK(contains(error.what(), "crlf-bad.csv:11: column 5 (fy)"));
  }
}

TEST_CASE("table errors: missing angle combination", "[hydro][table][errors]") {
  auto lines = small_table();
  lines.erase(lines.begin() + 15);  // rpm 300, tilt 0, oblique 10 (line 16)
  const std::string message = table_error_of(lines);
  CHECK(contains(message, ":12: rpm 300: no row for tilt_deg 0, oblique_deg 10"));
}

TEST_CASE("table errors: a perturbed angle breaks the grid", "[hydro][table][errors]") {
  auto lines = small_table();
  lines[5] = "200, 0.5, 0, 1, 2, 3";  // line 6: tilt 0.5 instead of 0
  const std::string message = table_error_of(lines);
  CHECK(contains(message, ":3: rpm 200: no row for tilt_deg 0, oblique_deg 0"));
}

TEST_CASE("table errors: duplicate point", "[hydro][table][errors]") {
  auto lines = small_table();
  // Line 15 is rpm 300, tilt 0, oblique 0; line 16 (oblique 10) becomes a second copy.
  lines[15] = "300, 0, 0, 4, 5, 6";
  const std::string message = table_error_of(lines);
  CHECK(contains(message, ":16: duplicate point rpm 300, tilt_deg 0, oblique_deg 0 (also at line 15)"));
}

TEST_CASE("table errors: NaN and infinite values", "[hydro][table][errors]") {
  auto lines = small_table();
  lines[6] = "200, 0, 10, 0.5, nan, 0.1";  // line 7
  CHECK(contains(table_error_of(lines), ":7: column 5 (fy): expected a finite number, got \"nan\""));
  lines = small_table();
  lines[8] = "200, 10, 0, 0.5, 0.2, -inf";  // line 9
  CHECK(contains(table_error_of(lines), ":9: column 6 (fz): expected a finite number, got \"-inf\""));
  lines = small_table();
  lines[8] = "200, 10, 0, 1e999, 0.2, 1";
  CHECK(contains(table_error_of(lines), ":9: column 4 (fx): expected a finite number"));
}

TEST_CASE("table errors: non-numeric and empty cells", "[hydro][table][errors]") {
  auto lines = small_table();
  lines[8] = "200, ten, 0, 0.5, 0.2, 0.1";  // line 9
  CHECK(contains(table_error_of(lines), ":9: column 2 (tilt_deg): expected a number, got \"ten\""));
  lines = small_table();
  lines[9] = "200, 10, 10, 0.5.1, 0.2, 0.1";  // line 10
  CHECK(contains(table_error_of(lines), ":10: column 4 (fx): expected a number, got \"0.5.1\""));
  lines = small_table();
  lines[10] = "200, 10, 20, , 0.2, 0.1";  // line 11
  CHECK(contains(table_error_of(lines), ":11: column 4 (fx): expected a number, got an empty cell"));
}

TEST_CASE("table errors: header and column count", "[hydro][table][errors]") {
  auto lines = small_table();
  lines[1] = "rpm, tilt_deg, oblique_deg, fx, fy";  // fz missing
  for (std::size_t i = 2; i < lines.size(); ++i) lines[i] = lines[i].substr(0, lines[i].rfind(','));
  CHECK(contains(table_error_of(lines), ":2: missing column \"fz\""));

  lines = small_table();
  lines[1] = "rpm, tilt, oblique_deg, fx, fy, fz";
  CHECK(contains(table_error_of(lines), ":2: column 2: unexpected column \"tilt\""));

  lines = small_table();
  lines[1] = "rpm, tilt_deg, oblique_deg, fx, fy, fx";
  CHECK(contains(table_error_of(lines), ":2: column 6: column \"fx\" appears twice"));

  lines = small_table();
  lines[7] = "200, 0, 20, 0.5, 0.2";  // line 8
  CHECK(contains(table_error_of(lines), ":8: expected 6 columns"));
  lines = small_table();
  lines[7] += ", 7";
  CHECK(contains(table_error_of(lines), ":8: expected 6 columns"));

  CHECK(contains(table_error_of({"# nothing", "rpm, tilt_deg, oblique_deg, fx, fy, fz"}), "no data rows"));
  CHECK(contains(table_error_of({"# only comments"}), "no header line"));
}

TEST_CASE("table errors: too few values on an axis, polynomial degree too high, angle range",
          "[hydro][table][errors]") {
  // rpm 300 has a single oblique angle.
  auto lines = table_lines({200}, {-10, 0, 10}, {0, 10, 20}, wavy);
  for (double tilt : {-10, 0, 10}) lines.push_back("300, " + format17(tilt) + ", 5, 1, 2, 3");
  CHECK(contains(table_error_of(lines), ":12: rpm 300: only 1 oblique_deg value (5)"));

  // Degree 3 needs 4 values per axis; the grid has 3 x 3.
  CHECK(contains(table_error_of(small_table(), TableInterpolation::Polynomial, 3),
                 ":3: rpm 200: a polynomial surface of degree 3"));
  // Degree 2 on 3 x 3 is fine.
  {
    TempDir dir;
    CHECK_NOTHROW(make_hydro_force(table_case(dir, small_table(), TableInterpolation::Polynomial, 2)));
  }

  lines = small_table();
  lines[4] = "200, -10, 200, 1, 2, 3";  // line 5
  CHECK(contains(table_error_of(lines), ":5: column 3 (oblique_deg): expected an angle in degrees within [-180, 180]"));
}

TEST_CASE("table errors: a missing file", "[hydro][table][errors]") {
  Case c = hydro_tank_case(HydroModel::Table);
  c.hydro.table = std::filesystem::temp_directory_path() / "ancfit-no-such-table.csv";
  try {
    make_hydro_force(c);
    FAIL("no error");
  } catch (const InputError& error) {
    CHECK(contains(error.what(), "ancfit-no-such-table.csv"));
  }
}

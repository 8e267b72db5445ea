// Static verification against beam theory and the elastica (model.md §9).
#include <catch2/catch.hpp>

#include <tuple>

#include "ancfit/case/case_io.hpp"
#include "ancfit/model/model.hpp"
#include "ancfit/solvers/steady_solver.hpp"
#include "support.hpp"

using namespace ancfit;
using namespace ancfit::test;

namespace {

double tip_deflection(const Case& c) {
  const Eigen::VectorXd e = solve(c);
  return node_coordinates(e, c.mesh.elements)(0);
}

}  // namespace

TEST_CASE("cantilever tip load matches P L^3 / (3 E I) for every law and nu", "[statics]") {
  const double youngs = 0.640e9;
  for (MaterialModel law : {MaterialModel::Hookean, MaterialModel::NeoHookean, MaterialModel::MooneyRivlin}) {
    // nu = 0.4995 is a bulk modulus of 1000 x the shear modulus.
    for (double nu : {0.0, 0.3, 0.46, 0.49, 0.4995}) {
      Case c = bare_pipe(16);
      set_material(c, law, youngs, nu);
      const double length = c.pipe.length, ei = youngs * second_moment(c);
      const double force = 1e-4 * ei / (length * length);  // linear range
      c.loads = {point_load(length, {force, 0.0, 0.0})};
      const double expected = force * std::pow(length, 3) / (3.0 * ei);
      const double computed = tip_deflection(c);
      INFO(law_name(law) << " nu = " << nu << ": tip " << computed << " m, beam theory " << expected << " m, error "
                         << (computed / expected - 1.0));
      CHECK(computed == Approx(expected).epsilon(5e-9));  // measured 1.2e-9 (was 0.01)
    }
  }
}

TEST_CASE("locked element (cure off) is too stiff by (lambda + 2 mu) / E", "[statics][locking]") {
  for (MaterialModel law : {MaterialModel::Hookean, MaterialModel::MooneyRivlin}) {
    for (double nu : {0.3, 0.46}) {
      Case c = bare_pipe(16);
      set_material(c, law, 0.640e9, nu);
      const double length = c.pipe.length, ei = 0.640e9 * second_moment(c);
      c.loads = {point_load(length, {1e-4 * ei / (length * length), 0.0, 0.0})};
      const double cured = tip_deflection(c);
      c.material.locking_cure = false;
      const double locked = tip_deflection(c);
      // Constrained (uniaxial-strain) modulus over Young's modulus.
      const double expected_factor = (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu));
      INFO(law_name(law) << " nu = " << nu << ": stiffening " << cured / locked << ", expected " << expected_factor);
      CHECK(cured / locked == Approx(expected_factor).epsilon(5e-9));  // measured 1.1e-9 (was 0.01)
    }
  }
}

TEST_CASE("clamped-guided pipe under uniform load: q L^4 / (384 E I) at mid-length", "[statics]") {
  // The elastic-line element is nodally exact here (test_element_accuracy.cpp);
  // these meshes keep the three laws' finite-strain paths in the check.
  for (auto [law, elements, tolerance] :
       {std::tuple{MaterialModel::Hookean, 32, 1e-8}, std::tuple{MaterialModel::NeoHookean, 32, 1e-8},
        std::tuple{MaterialModel::MooneyRivlin, 64, 1e-8}}) {
    // Measured 2.9e-11 for all three (was 0.01, 0.01, 0.002): 2.4e-16 m, the
    // round-off of the 3 m coordinates; 1e-8 of the 8.2 um is 100 eps of them.
    Case c = bare_pipe(elements);
    set_material(c, law, 0.640e9, 0.46);
    c.boundary = {EndCondition::Clamped, EndCondition::Guided};
    const double length = c.pipe.length, ei = 0.640e9 * second_moment(c);
    const double q = 1e-3 * ei / std::pow(length, 3);
    c.loads = {distributed_load(0.0, length, {q, 0.0, 0.0})};
    const Eigen::VectorXd e = solve(c);
    const double mid = node_coordinates(e, elements / 2)(0);
    const double expected = q * std::pow(length, 4) / (384.0 * ei);
    INFO(law_name(law) << " " << elements << " elements: mid " << mid << ", expected " << expected);
    CHECK(mid == Approx(expected).epsilon(tolerance));
  }
}

TEST_CASE("large deflection of a cantilever matches Mattiasson (1981)", "[statics][large]") {
  // P L^2 / EI -> tip transverse w / L and axial shortening u / L.
  const double load[] = {1.0, 2.0, 5.0, 10.0};
  const double w_ref[] = {0.30172, 0.49346, 0.71379, 0.81061};
  const double u_ref[] = {0.05643, 0.16064, 0.38763, 0.55500};
  for (int i = 0; i < 4; ++i) {
    Case c = bare_pipe(40);  // 10 elements: test_element_accuracy.cpp
    const double length = c.pipe.length, ei = c.material.youngs_modulus * second_moment(c);
    c.loads = {point_load(length, {load[i] * ei / (length * length), 0.0, 0.0})};
    const Eigen::VectorXd e = solve(c);
    const auto tip = node_coordinates(e, c.mesh.elements);
    const double w = tip(0) / length;
    const double u = (length - tip(2)) / length;  // no length in air: reference tip z = L
    INFO("P L^2/EI = " << load[i] << ": w/L " << w << " (" << w_ref[i] << "), u/L " << u << " (" << u_ref[i] << ")");
    // Measured w 9.7e-5, u 1.5e-4 (was 0.005); the references' last digit is up to 9e-5.
    CHECK(w == Approx(w_ref[i]).epsilon(5e-4));
    CHECK(u == Approx(u_ref[i]).epsilon(5e-4));
  }
}

TEST_CASE("torsion under an end torque: T L / (G J)", "[statics]") {
  for (MaterialModel law : {MaterialModel::Hookean, MaterialModel::MooneyRivlin}) {
    Case c = bare_pipe(16);
    set_material(c, law, 0.640e9, 0.46);
    const double length = c.pipe.length;
    const double shear = moduli_from_youngs_poisson(0.640e9, 0.46).shear;
    const double gj = shear * 2.0 * second_moment(c);
    const double torque = 1e-3 * gj / length;  // 1 mrad
    c.loads = {point_load(length, {0, 0, 0}, {0.0, 0.0, torque})};
    const Eigen::VectorXd e = solve(c);
    const auto tip = node_coordinates(e, c.mesh.elements);
    const double twist = std::atan2(tip(7), tip(6));  // r_y turned about +z
    const double expected = torque * length / gj;
    INFO(law_name(law) << ": twist " << twist << " rad, expected " << expected);
    CHECK(twist == Approx(expected).epsilon(1e-8));  // measured 2.6e-9 (was 0.01)
  }
}

TEST_CASE("uniaxial stretch to 1.3 carries the analytic hyperelastic force", "[statics][finite]") {
  // Incompressible uniaxial response: P / A = 2 (l - l^-2)(c10 + c01 / l),
  // approached with bulk modulus 1000 x the shear modulus.
  for (MaterialModel law : {MaterialModel::NeoHookean, MaterialModel::MooneyRivlin}) {
    Case c = bare_pipe(8);
    const double shear = 0.640e9 / 3.0;
    c.material.model = law;
    c.material.c01 = law == MaterialModel::MooneyRivlin ? 0.3 * shear / 2.0 : 0.0;
    c.material.c10 = shear / 2.0 - c.material.c01;
    c.material.bulk_modulus = 1000.0 * shear;
    c.boundary = {EndCondition::Pinned, EndCondition::Guided};
    auto nominal_stress = [&](double stretch) {
      return 2.0 * (stretch - 1.0 / (stretch * stretch)) * (c.material.c10 + c.material.c01 / stretch);
    };
    const double length = c.pipe.length;
    const double force = nominal_stress(1.3) * area(c);
    c.loads = {point_load(length, {0.0, 0.0, force})};
    const Eigen::VectorXd e = solve(c);
    const double stretch = node_coordinates(e, c.mesh.elements)(2) / length;
    INFO(law_name(law) << ": stretch " << stretch << " under the force of stretch 1.3; force "
                       << "ratio " << force / (nominal_stress(stretch) * area(c)));
    // Measured 1.3e-4 and 4.6e-4 (was 0.01 each): the bulk modulus of 1000 mu.
    CHECK(stretch == Approx(1.3).epsilon(5e-4));
    CHECK(force == Approx(nominal_stress(stretch) * area(c)).epsilon(2e-3));
  }
}

TEST_CASE("pipe hanging under its own weight stretches by w L^2 / (2 E A)", "[statics]") {
  // Pinned at the top, guided at the bottom (the tank's supports): both ends
  // are free to contract.  A clamped top holds r_y, r_z and so the Poisson
  // contraction over the first element (docs/verification.md).
  Case c = bare_pipe(16, 0.3);
  c.boundary = {EndCondition::Pinned, EndCondition::Guided};
  c.environment.gravity = 9.81;
  c.pipe.density = 2160.0;
  const double length = c.pipe.length;
  const Eigen::VectorXd e = solve(c);
  const double elongation = node_coordinates(e, c.mesh.elements)(2) - length;
  const double weight_per_length = c.pipe.density * area(c) * 9.81;
  const double expected = weight_per_length * length * length / (2.0 * c.material.youngs_modulus * area(c));
  INFO("elongation " << elongation << " m, expected " << expected);
  CHECK(elongation == Approx(expected).epsilon(5e-4));  // measured 1.0e-4 (was 0.01)
}

TEST_CASE("a pipe entirely in air is a dry bench test: the same as in vacuum", "[statics][dry]") {
  // length_in_air >= pipe.length: no buoyancy, no bore water, no hydro.  The
  // same as the pipe with no water at all (a second route), for a waterline
  // at the bottom and far below it.
  ancfit::Case vacuum = ancfit::test::bare_pipe(12);
  vacuum.environment.gravity = 9.81;
  vacuum.pipe.flooded = true;
  vacuum.boundary = {ancfit::EndCondition::Clamped, ancfit::EndCondition::Free};
  vacuum.loads = {ancfit::test::point_load(vacuum.pipe.length, {0.05, 0.0, 0.0})};
  const Eigen::VectorXd reference = ancfit::test::solve(vacuum);
  for (double in_air : {vacuum.pipe.length, 2.0 * vacuum.pipe.length}) {
    ancfit::Case dry = vacuum;
    dry.environment.water_density = 1000.0;
    dry.environment.length_in_air = in_air;
    REQUIRE_NOTHROW(ancfit::validate(dry, "dry"));
    const Eigen::VectorXd e = ancfit::test::solve(dry);
    // Positions relative to the waterline move with it: compare displacements.
    const ancfit::Model model_dry(dry), model_vacuum(vacuum);
    const Eigen::VectorXd u_dry = e - model_dry.prescribed_state(0.0);
    const Eigen::VectorXd u_vacuum = reference - model_vacuum.prescribed_state(0.0);
    INFO("length_in_air " << in_air << ": |u_dry - u_vacuum| " << (u_dry - u_vacuum).norm());
    CHECK((u_dry - u_vacuum).norm() < 1e-12 * u_vacuum.norm());
    CHECK(u_vacuum.norm() > 1e-3);
  }
}

TEST_CASE("the elastica P L^2/EI = 5 at 24 elements in one load step of a few Newton iterations",
          "[statics][large][steady]") {
  // The turning Newton update (docs/model-notes.md): measured 9 iterations
  // in one load step; the linear update needs 103 in 6 load steps and lands
  // on the same tip to 4e-14 L.
  Case c = bare_pipe(24);
  const double length = c.pipe.length, ei = c.material.youngs_modulus * second_moment(c);
  c.loads = {point_load(length, {5.0 * ei / (length * length), 0.0, 0.0})};
  const Model model(c);
  SteadyOptions options = SteadyOptions::from_case(c);
  const SteadySolution turning = solve_steady(model, options);
  options.newton_update = NewtonUpdate::Linear;
  const SteadySolution linear = solve_steady(model, options);
  const double w_turning = node_coordinates(turning.coordinates, 24)(0) / length;
  const double w_linear = node_coordinates(linear.coordinates, 24)(0) / length;
  INFO("turning: " << turning.iterations << " iterations in " << turning.load_steps << " load steps; linear: "
                   << linear.iterations << " in " << linear.load_steps << "; w/L " << w_turning << " vs " << w_linear);
  CHECK(turning.load_steps == 1);
  CHECK(turning.iterations <= 12);
  CHECK(linear.iterations >= 5 * turning.iterations);
  CHECK(std::abs(w_turning - w_linear) < 1e-11);
  CHECK(w_turning == Approx(0.71379).epsilon(2e-4));  // Mattiasson; measured +6.6e-5
}

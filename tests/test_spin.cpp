// The spinning pipe: internal damping turns a static deflection toward the
// spin (model.md §4, §9), and the steady solution does not depend on the
// material phase it starts from.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <string>
#include <utility>
#include <vector>

#include "ancfit/case/case_io.hpp"
#include "ancfit/solvers/simulate.hpp"
#include "support.hpp"

using namespace ancfit;
using namespace ancfit::test;

namespace {

// Clamped top, guided bottom (no axial force), uniform side load along +x,
// no gravity, no water.
Case side_loaded_spinning_pipe(double rpm, double damping_ratio) {
  Case c = bare_pipe(16, 0.46);
  set_material(c, MaterialModel::MooneyRivlin, 0.640e9, 0.46);
  c.boundary = {EndCondition::Clamped, EndCondition::Guided};
  const double ei = 0.640e9 * second_moment(c), length = c.pipe.length;
  c.loads = {distributed_load(0.0, length, {1e-3 * ei / std::pow(length, 3), 0.0, 0.0})};
  c.drive.rpm = rpm;
  c.damping.ratio = damping_ratio;
  return c;
}

}  // namespace

TEST_CASE("internal damping turns the deflection toward the spin by atan(omega gamma_b)", "[spin][damping]") {
  const double xi = 0.05;
  const Case at_rest = side_loaded_spinning_pipe(0.0, xi);
  const Eigen::VectorXd static_state = solve(at_rest);
  for (double rpm : {200.0, 300.0, -200.0, -300.0}) {
    const Case c = side_loaded_spinning_pipe(rpm, xi);
    const Model model(c);
    const double omega = c.drive.omega();
    const double tan_phi = omega * model.damping().gamma_b;
    const double phi = std::atan(tan_phi);
    const Eigen::VectorXd spinning = solve(c);
    // Every node: (x, y) = cos(phi) R_z(phi) (x0, y0).
    const Eigen::Rotation2Dd turn(phi);
    double worst = 0.0, peak = 0.0;
    for (int node = 0; node <= c.mesh.elements; ++node) {
      const Eigen::Vector2d reference = static_state.segment<2>(12 * node);
      const Eigen::Vector2d expected = std::cos(phi) * (turn * reference);
      const Eigen::Vector2d computed = spinning.segment<2>(12 * node);
      worst = std::max(worst, (computed - expected).norm());
      peak = std::max(peak, reference.norm());
    }
    const Eigen::Vector2d mid = spinning.segment<2>(12 * 8);
    const double turned = std::atan2(mid.y(), mid.x());
    INFO("rpm " << rpm << ": omega gamma_b = " << tan_phi << ", turned by " << turned << " rad, expected " << phi
                << "; shrink " << mid.norm() / static_state.segment<2>(12 * 8).norm() << " expected " << std::cos(phi)
                << "; worst node error / peak " << worst / peak);
    // Measured 1.9e-5, 1.8e-5 and 1.8e-5 (each was 0.01): the side load's
    // small nonlinearity.
    CHECK(turned == Approx(phi).epsilon(1e-4));
    CHECK(mid.norm() / static_state.segment<2>(12 * 8).norm() == Approx(std::cos(phi)).epsilon(1e-4));
    CHECK(worst / peak < 1e-4);
  }
}

TEST_CASE("steady solution does not depend on the material phase of the start", "[spin]") {
  const Case c = side_loaded_spinning_pipe(250.0, 0.03);
  const Model model(c);
  const Eigen::VectorXd reference = solve_steady(model, SteadyOptions{}).coordinates;
  for (double phase : {0.7, 2.9, -1.3}) {
    SteadyOptions options;
    options.phase = phase;  // top and starting sections turned by `phase`
    const Eigen::VectorXd turned = solve_steady(model, options).coordinates;
    double centreline = 0.0, gradients = 0.0, peak = 0.0;
    for (int node = 0; node <= c.mesh.elements; ++node) {
      const Eigen::Index o = 12 * node;
      centreline = std::max(centreline, (turned.segment<3>(o) - reference.segment<3>(o)).norm());
      peak = std::max(peak, reference.segment<2>(o).norm());
      // r_y, r_z at phase p are the phase-0 ones turned about the local axis;
      // undoing the turn, cos p r_y - sin p r_z must give the phase-0 r_y.
      const Eigen::Vector3d undone =
          std::cos(phase) * turned.segment<3>(o + 6) - std::sin(phase) * turned.segment<3>(o + 9);
      gradients = std::max(gradients, (undone - reference.segment<3>(o + 6)).norm());
    }
    INFO("phase " << phase << ": centreline difference " << centreline << " m of peak " << peak
                  << " m; section gradient difference " << gradients);
    CHECK(centreline < 1e-8 * peak);
    CHECK(gradients < 1e-13);  // measured 2.6e-16 of unit gradients (was 1e-8)
  }
}

TEST_CASE("drive power equals the internal dissipation of the relative equilibrium", "[spin][damping]") {
  // In the relative equilibrium the centreline is at rest, so gravity, the
  // current and the elastic energy do no work: the power the top support
  // puts in, torque_z omega, must all be dissipated by the Kelvin-Voigt
  // stress, D = sum_e edot_e . Q_int(e_e, edot_e) with edot = omega G e.
  // A second, independent route to the reported top torque.
  // The tank case, and the 142.3 m pipe of Tab. 6.1 at 20 elements, whose
  // solve needs the continuation (the damping comes in as its last stage).
  const std::string source = ANCFIT_SOURCE_DIR;
  const std::string tank = source + "/experiments/osaka/table52_250rpm.toml";
  const std::string tenth = source + "/experiments/fullscale/tenth_142m.toml";
  for (const auto& [file, settings] :
       {std::pair{tank, std::vector<std::string>{"mesh.elements=12", "damping.ratio=0.02"}},
        std::pair{tank, std::vector<std::string>{"mesh.elements=12", "damping.ratio=0.08"}},
        std::pair{tenth, std::vector<std::string>{"mesh.elements=20"}}}) {
    const Case c = read_case(file, settings);
    const double xi = c.damping.ratio;
    const SimulationResult result = simulate(c);
    const Model model(c);
    const double omega = c.drive.omega();
    const Eigen::VectorXd rate = omega * spin_operator(result.coordinates);
    double dissipation = 0.0;
    for (int element = 0; element < model.mesh().num_elements(); ++element) {
      const Eigen::Index o = Mesh::element_offset(element);
      const ElementVector e = result.coordinates.segment<kElementCoordinates>(o);
      const ElementVector edot = rate.segment<kElementCoordinates>(o);
      ElementVector force = ElementVector::Zero();
      model.internal_forces(element).add(e, &edot, force, nullptr, nullptr);
      dissipation += edot.dot(force);
    }
    const double drive_power = result.reactions.top_torque[2] * omega;
    INFO("xi " << xi << ": drive power " << drive_power << " W, dissipation " << dissipation << " W");
    CHECK(dissipation > 0.0);
    // Measured 2.4e-10 (9.6e-13 with the linear Newton update; the balance
    // holds at the solution, to its round-off floor); was 1e-6.
    CHECK(drive_power == Approx(dissipation).epsilon(1e-9));
  }
}

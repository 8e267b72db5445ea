// The transient solver: free vibration against the Euler–Bernoulli frequency,
// energy conservation and dissipation, and the transient run to steady state
// against the steady solver.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <functional>
#include <map>
#include <vector>

#include "ancfit/case/case_io.hpp"
#include "ancfit/solvers/transient_solver.hpp"
#include "support.hpp"

using namespace ancfit;
using namespace ancfit::test;

namespace {

// A clamped-clamped pipe released from its static deflection under a uniform
// side load 1e-3 E I / L^3, and its Euler-Bernoulli first frequency.
struct Released {
  Case c;
  Eigen::VectorXd deflected;
  double omega = 0.0;
};

Released released_clamped_clamped(Case loaded) {
  loaded.boundary = {EndCondition::Clamped, EndCondition::Clamped};
  const double length = loaded.pipe.length, ei = loaded.material.youngs_modulus * second_moment(loaded);
  loaded.loads = {distributed_load(0.0, length, {1e-3 * ei / std::pow(length, 3), 0.0, 0.0})};
  Released out{loaded, solve(loaded), 0.0};
  out.c.loads.clear();
  out.omega = std::pow(4.730040744862704 / length, 2) * std::sqrt(ei / (loaded.pipe.density * area(loaded)));
  return out;
}

}  // namespace

TEST_CASE("first bending frequency of a clamped-clamped pipe in vacuum", "[transient]") {
  // Released from the static deflection under a uniform load; the period of
  // the mid-length motion from its zero crossings.
  for (int elements : {24}) {  // 16 elements: +0.87 %
    const Released released = released_clamped_clamped(bare_pipe(elements, 0.3));
    const Eigen::VectorXd& deflected = released.deflected;
    const Model model(released.c);
    const double expected = released.omega;
    const double period = 2.0 * std::numbers::pi / expected;
    TransientOptions options;
    options.time_step = period / 200.0;
    TransientSolver solver(model, options);
    solver.start_from(deflected, Eigen::VectorXd::Zero(deflected.size()));
    const Eigen::Index mid = 12 * (elements / 2);
    std::vector<double> crossings;
    double previous = solver.coordinates()(mid), previous_time = 0.0;
    while (solver.time() < 3.3 * period) {
      solver.step();
      const double x = solver.coordinates()(mid);
      if ((previous > 0.0) != (x > 0.0))  // linear interpolation of the crossing
        crossings.push_back(previous_time + (solver.time() - previous_time) * previous / (previous - x));
      previous = x;
      previous_time = solver.time();
    }
    REQUIRE(crossings.size() >= 5);
    const double measured_period = 2.0 * (crossings.back() - crossings.front()) / (crossings.size() - 1);
    const double measured = 2.0 * std::numbers::pi / measured_period;
    INFO(elements << " elements: omega " << measured << " rad/s, Euler-Bernoulli " << expected << ", error "
                  << measured / expected - 1.0);
    CHECK(measured == Approx(expected).epsilon(2e-3));  // measured 4.0e-4 (was 0.01)
  }
}

TEST_CASE("transient run settles on the steady relative equilibrium (subcritical spin)",
          "[transient][steady][unsanitized]") {
  // Side-loaded, internally damped pipe spinning below its first critical
  // speed (no water: internal damping alone damps the transient).
  Case c = bare_pipe(8, 0.46);
  set_material(c, MaterialModel::MooneyRivlin, 0.640e9, 0.46);
  c.boundary = {EndCondition::Clamped, EndCondition::Guided};
  const double ei = 0.640e9 * second_moment(c), length = c.pipe.length;
  c.loads = {distributed_load(0.0, length, {1e-3 * ei / std::pow(length, 3), 0.0, 0.0})};
  c.drive.rpm = 30.0;  // 3.1 rad/s, omega_b = 7.6 rad/s
  c.damping.ratio = 0.5;
  const Model model(c);
  const Eigen::VectorXd steady = solve_steady(model, SteadyOptions{}).coordinates;
  TransientOptions options;
  options.time_step = 1e-2;
  options.ramp_time = 1.0;
  options.end_time = 60.0;
  options.steady_tolerance = 1e-4;
  const TransientResult transient = run_transient(model, options);
  double worst = 0.0, peak = 0.0;
  for (int node = 0; node <= c.mesh.elements; ++node) {
    worst =
        std::max(worst, (transient.averaged_coordinates.segment<3>(12 * node) - steady.segment<3>(12 * node)).norm());
    peak = std::max(peak, steady.segment<2>(12 * node).norm());
  }
  INFO("settled " << transient.settled << " at t = " << transient.time << " s after " << transient.steps
                  << " steps; difference " << worst / peak << " of peak " << peak);
  CHECK(transient.settled);
  CHECK(worst < 1.5e-4 * peak);  // measured 2.8e-5 (was 0.01); settled at 1e-4 per revolution
}

TEST_CASE("steady solver agrees with the transient run to steady state on the 250 rpm tank case",
          "[transient][steady][tank][unsanitized]") {
  // Table 5.2 geometry, crossflow hydrodynamics, internal damping; a small
  // mesh to keep the suite fast.  model.md §8: within 1 % of the peak.
  const std::string file = std::string(ANCFIT_SOURCE_DIR) + "/experiments/osaka/table52_250rpm.toml";
  const Case c = read_case(file, {"mesh.elements=8", "transient.ramp_time=1.0", "transient.time_step=4e-3"});
  const Model model(c);
  const Eigen::VectorXd steady = solve_steady(model, SteadyOptions{}).coordinates;
  const TransientResult transient = run_transient(model, TransientOptions::from_case(c));
  double worst = 0.0, peak = 0.0;
  for (int node = 0; node <= c.mesh.elements; ++node) {
    worst =
        std::max(worst, (transient.averaged_coordinates.segment<3>(12 * node) - steady.segment<3>(12 * node)).norm());
    peak = std::max(peak, steady.segment<2>(12 * node).norm());
  }
  INFO("settled " << transient.settled << " at t = " << transient.time << " s; difference " << worst
                  << " m = " << worst / peak << " of the peak " << peak << " m");
  CHECK(transient.settled);
  CHECK(worst < 5e-4 * peak);  // measured 1.1e-4 (was 0.01); settled at 1e-4 per revolution
}

namespace {

// Strain energy of e relative to the undeformed e0: the work of the internal
// forces along the straight path, 6-point Gauss-Legendre (the forces are
// smooth; the closed path integral of a hyperelastic force field is zero).
double strain_energy(const Assembler& assembler, const Model& model, const Eigen::VectorXd& e0,
                     const Eigen::VectorXd& e) {
  static const double x[] = {0.2386191860831969, 0.6612093864662645, 0.9324695142031521};
  static const double w[] = {0.4679139345726910, 0.3607615730654786, 0.1713244923791704};
  const auto& free = model.constraints().free_to_full();
  const Eigen::VectorXd step = e - e0;
  Eigen::VectorXd residual;
  double energy = 0.0;
  for (int i = 0; i < 3; ++i)
    for (double sign : {-1.0, 1.0}) {
      const double t = 0.5 * (1.0 + sign * x[i]);
      assembler.steady(e0 + t * step, LoadLevel{1.0, 1.0, 1.0, 1.0}, residual, nullptr);
      for (int full : free) energy += 0.5 * w[i] * residual(full) * step(full);
    }
  return energy;
}

}  // namespace

namespace {

// E_n / E_0 of the undamped oscillator x'' + omega^2 x = 0 stepped n times by
// generalized-alpha in the Arnold & Bruls (2007) form (equilibrium at
// t_{n+1}; alpha_m, alpha_f, beta, gamma from rho_inf as Chung & Hulbert),
// from x = 1, v = 0, a = x'' = -omega^2: the exact discrete map, in units of
// the step (h = 1).  Written here from the algorithm's equations, not from
// src/solvers/transient_solver.cpp.
double generalized_alpha_energy_ratio(double omega_h, double rho, int steps) {
  const double am = (2.0 * rho - 1.0) / (rho + 1.0), af = rho / (rho + 1.0);
  const double gamma = 0.5 + af - am, beta = 0.25 * (gamma + 0.5) * (gamma + 0.5);
  const double w2 = omega_h * omega_h;
  // Unknowns (x, v, a, x'') at n + 1: L y_{n+1} = R y_n.
  Eigen::Matrix4d left, right;
  left << 1, 0, -beta, 0, 0, 1, -gamma, 0, 0, 0, 1 - am, -(1 - af), w2, 0, 0, 1;
  right << 1, 1, 0.5 - beta, 0, 0, 1, 1 - gamma, 0, 0, 0, -am, af, 0, 0, 0, 0;
  const Eigen::Matrix4d step = left.partialPivLu().solve(right);
  Eigen::Vector4d y(1.0, 0.0, -w2, -w2);
  for (int n = 0; n < steps; ++n) y = step * y;
  return (y(1) * y(1) + w2 * y(0) * y(0)) / w2;
}

}  // namespace

TEST_CASE("generalized-alpha conserves energy at rho_infinity = 1 and dissipates it below",
          "[transient][unsanitized]") {
  // Free vibration of a cantilever from a static tip deflection of 5 % of L
  // (nonlinear internal forces), no damping, no loads: T + U is constant for
  // the exact motion.  Step T1 / 200: at T1 / 100 and rho_inf = 1 Newton
  // fails after about 16 periods (no dissipation of the stiff modes).
  Case loaded = bare_pipe(8, 0.3);
  const double length = loaded.pipe.length, ei = loaded.material.youngs_modulus * second_moment(loaded);
  loaded.loads = {point_load(length, {0.15 * ei / (length * length), 0.0, 0.0})};
  const Eigen::VectorXd deflected = solve(loaded);
  Case released = loaded;
  released.loads.clear();
  const Model model(released);
  const Assembler assembler(model);
  Eigen::SparseMatrix<double> mass = assembler.pattern();
  assembler.mass(deflected, mass);
  const Eigen::VectorXd e0 = model.prescribed_state(0.0);
  const double omega1 = std::pow(1.875104 / length, 2) * std::sqrt(ei / (loaded.pipe.density * area(loaded)));
  const double period = 2.0 * std::numbers::pi / omega1;
  const double initial = strain_energy(assembler, model, e0, deflected);
  const auto& free = model.constraints().free_to_full();
  REQUIRE(initial > 0.0);

  std::map<double, double> drift;  // rho_inf -> max |E(t) / E(0) - 1|
  std::map<double, double> final_ratio;
  int final_step = 0;
  for (double rho : {1.0, 0.6}) {
    TransientOptions options;
    options.time_step = period / 200.0;
    options.spectral_radius = rho;
    options.tolerance = 1e-10;
    TransientSolver solver(model, options);
    solver.start_from(deflected, Eigen::VectorXd::Zero(deflected.size()));
    double worst = 0.0, ratio = 1.0;
    for (int step = 1; solver.time() < 4.0 * period; ++step) {
      solver.step();
      if (step % 5 != 0) continue;  // sampled: the energy costs 6 residuals
      final_step = step;
      // The mass matrix is over the free coordinates.
      Eigen::VectorXd v(free.size());
      for (std::size_t i = 0; i < free.size(); ++i) v(Eigen::Index(i)) = solver.velocities()(free[i]);
      const double kinetic = 0.5 * v.dot(mass * v);
      ratio = (kinetic + strain_energy(assembler, model, e0, solver.coordinates())) / initial;
      worst = std::max(worst, std::abs(ratio - 1.0));
    }
    drift[rho] = worst;
    final_ratio[rho] = ratio;
  }
  INFO("drift at rho 1: " << drift[1.0] << "; E/E0 after 4 T1 at rho 0.6: " << final_ratio[0.6]);
  // Measured: drift 7.5e-6 at rho 1 (sampled every 5 steps; the
  // nonlinearity of a 5 % tip deflection).
  CHECK(drift[1.0] < 3e-5);
  // The second method: the linear modes of the straight pipe (K, M on the
  // free coordinates), the energy of the linear deflection under the same tip
  // load shared among them ((phi_k . F)^2 / omega_k^2; the nonlinear
  // deflection's u^T K u would count its second-order stretch as stiff-mode
  // energy), each mode's share carried through the same steps by the exact
  // generalized-alpha map of its omega h.
  Eigen::VectorXd residual;
  Eigen::SparseMatrix<double> stiffness = assembler.pattern();
  assembler.steady(e0, LoadLevel{}, residual, &stiffness);
  const Eigen::MatrixXd k_dense(stiffness), m_dense(mass);
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> modes(k_dense, m_dense);
  const Model loaded_model(loaded);
  const Eigen::VectorXd& tip_load = loaded_model.loads().constant_force();
  Eigen::VectorXd load(free.size());
  for (std::size_t i = 0; i < free.size(); ++i) load(Eigen::Index(i)) = tip_load(free[i]);
  const Eigen::VectorXd modal_load = modes.eigenvectors().transpose() * load;
  double energy = 0.0, remaining = 0.0;
  for (Eigen::Index k = 0; k < modal_load.size(); ++k) {
    const double omega2 = modes.eigenvalues()(k), share = modal_load(k) * modal_load(k) / omega2;
    energy += share;
    remaining += share * generalized_alpha_energy_ratio(std::sqrt(omega2) * period / 200.0, 0.6, final_step);
  }
  const double predicted_loss = 1.0 - remaining / energy;
  INFO("loss after " << final_step << " steps at rho 0.6: " << 1.0 - final_ratio[0.6] << ", linear modal prediction "
                     << predicted_loss);
  // Measured 3.8964e-3 against 3.8952e-3 predicted (3.2e-4 relative: the
  // 5 % deflection's nonlinearity).
  CHECK(1.0 - final_ratio[0.6] == Approx(predicted_loss).epsilon(1.5e-3));
}

namespace {

// |signal| at the first `count` extrema of a free vibration stepped by `solver`.
std::vector<double> extrema(TransientSolver& solver, const std::function<double()>& signal, std::size_t count,
                            double time_step) {
  std::vector<double> peaks;
  double before = signal(), current = before;
  while (peaks.size() < count) {
    solver.step();
    const double next = signal();
    if (std::abs(current) > std::abs(before) && std::abs(current) >= std::abs(next) && solver.time() > time_step * 2)
      peaks.push_back(std::abs(current));
    before = current;
    current = next;
  }
  return peaks;
}

// The damping ratio from extrema `first` and `first + 4` (two periods apart).
double damping_ratio(const std::vector<double>& peaks, std::size_t first) {
  const double decrement = std::log(peaks[first] / peaks[first + 4]) / 2.0;
  return decrement / std::sqrt(4.0 * std::numbers::pi * std::numbers::pi + decrement * decrement);
}

}  // namespace

TEST_CASE("free vibration decays at the damping ratio with the uniform and the htun2020 split",
          "[transient][damping][unsanitized]") {
  // xi is defined at the reference frequency: released from a static
  // deflection, the first clamped-clamped bending mode (the reference) must
  // decay with logarithmic decrement 2 pi xi / sqrt(1 - xi^2), whichever way
  // the split shares the dissipation (htun2020: gamma_d from the first
  // torsional mode pi/(2L) sqrt(mu/rho), gamma_s keeping gamma_b).
  for (DampingSplit split : {DampingSplit::Uniform, DampingSplit::Htun2020}) {
    Case pipe = bare_pipe(16, 0.3);
    pipe.damping.ratio = 0.02;
    pipe.damping.split = split;
    const Released released = released_clamped_clamped(pipe);
    const Eigen::VectorXd& deflected = released.deflected;
    const Model model(released.c);
    const double omega = released.omega;
    TransientOptions options;
    options.time_step = 2.0 * std::numbers::pi / omega / 200.0;
    options.spectral_radius = 1.0;  // no numerical dissipation
    TransientSolver solver(model, options);
    solver.start_from(deflected, Eigen::VectorXd::Zero(deflected.size()));
    const Eigen::Index mid = 12 * 8;  // the mid-length node's x
    const auto peaks = extrema(
        solver, [&] { return solver.coordinates()(mid); }, 5, options.time_step);
    const double xi = damping_ratio(peaks, 0);
    // Measured 0.019902 with either split (-0.5 %: higher modes of the
    // released static shape).
    INFO((split == DampingSplit::Uniform ? "uniform" : "htun2020") << ": xi from the decay " << xi);
    CHECK(xi == Approx(0.02).epsilon(0.015));
  }
}

TEST_CASE("torsional free vibration decays at xi with the htun2020 split", "[transient][damping][unsanitized]") {
  // The split's purpose: the first torsional mode of a clamped-free pipe,
  // omega_t = pi/(2L) sqrt(mu/rho), decays at xi too (the uniform split gives
  // it xi omega_t / omega_b, 22 x more here).  Released from a static twist.
  Case twisted = bare_pipe(16, 0.3);
  twisted.damping.ratio = 0.02;
  twisted.damping.split = DampingSplit::Htun2020;
  const double length = twisted.pipe.length;
  const double shear = twisted.material.youngs_modulus / (2.0 * (1.0 + 0.3));
  const double polar = 2.0 * second_moment(twisted);
  twisted.loads = {point_load(length, {0.0, 0.0, 0.0}, {0.0, 0.0, 1e-3 * shear * polar / length})};
  const Eigen::VectorXd start = solve(twisted);
  Case released = twisted;
  released.loads.clear();
  const Model model(released);
  const double omega_t = std::numbers::pi / (2.0 * length) * std::sqrt(shear / twisted.pipe.density);
  TransientOptions options;
  options.time_step = 2.0 * std::numbers::pi / omega_t / 200.0;
  options.spectral_radius = 1.0;
  TransientSolver solver(model, options);
  solver.start_from(start, Eigen::VectorXd::Zero(start.size()));
  // The end section's turn: the x-y components of its r_y.
  const auto angle = [&] {
    const auto tip = node_coordinates(solver.coordinates(), 16);
    return std::atan2(tip(7), tip(6));
  };
  // The static twist holds higher torsional modes (19 % of the tip angle),
  // which htun2020 damps in proportion to their frequency: the decrement
  // falls from 0.176 over the first period to 0.1265 over the fifth.  Measured
  // after five periods, over two.
  const double xi = damping_ratio(extrema(solver, angle, 15, options.time_step), 10);
  INFO("torsion, htun2020: xi from the decay " << xi);
  CHECK(xi == Approx(0.02).epsilon(0.01));
}

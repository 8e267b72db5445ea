// Stability of a relative equilibrium by its eigenvalues
// (solvers/modal_stability.hpp, docs/model-notes.md "Stability by
// eigenvalues"): the linearized operators against central differences of the
// transient residual in the turning frame, the rightmost root against the
// closed-form whirl of an internally damped shaft, and an undamped spinning
// pipe, whose roots lie on the imaginary axis.
#include <catch2/catch.hpp>

#include <algorithm>
#include <complex>
#include <limits>
#include <vector>
#include <string>

#include "fixtures.hpp"
#include "ancfit/case/case_io.hpp"
#include "ancfit/model/assembly.hpp"
#include "ancfit/model/model.hpp"
#include "ancfit/solvers/modal_stability.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/solvers/steady_solver.hpp"
#include "support.hpp"

using namespace ancfit;
using namespace ancfit::test;

namespace {

using ancfit::test::kSource;

// The dry clamped-guided pipe of the CLI whirl test: no gravity, no water,
// internal damping only (xi at the clamped-clamped frequency omega_1).
Case whirling_pipe(int elements, double rpm, double xi) {
  Case c = bare_pipe(elements, 0.3);
  c.boundary = {EndCondition::Clamped, EndCondition::Guided};
  c.damping.ratio = xi;
  c.damping.reference = ReferenceFrequency::ClampedClamped;
  c.drive.rpm = rpm;
  return c;
}

Eigen::VectorXd steady_state(const Model& model) {
  SteadyOptions options = SteadyOptions::from_case(model.spec());
  return SteadySolver(model, options).solve().coordinates;
}

}  // namespace

TEST_CASE(
    "the linearized motion about a relative equilibrium agrees with differences of the "
    "transient residual in the turning frame",
    "[stability]") {
  // In the turning frame, e = q, edot = v + omega G q, eddot = a + 2 omega G
  // v + omega^2 G^2 q at t = 0; the transient residual R(q, v, a) there is
  // zero at (q*, 0, 0), and its derivatives by v, q, a are D, J, M.  The
  // tank case at 250 rpm in water: internal damping, drag and lift.
  const Case c = read_case(kSource + "/experiments/osaka/table52_250rpm.toml", {"mesh.elements=6"});
  const Model model(c);
  const Eigen::VectorXd steady = steady_state(model);
  const LinearizedMotion motion = linearize_relative_equilibrium(model, steady);
  const Constraints& constraints = model.constraints();
  const int n = constraints.num_free();
  REQUIRE(motion.mass.rows() == n);
  const double omega = model.omega();
  const Assembler assembler(model, false);
  const auto turning_frame_residual = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                          const Eigen::VectorXd& a) {
    const Eigen::VectorXd gq = spin_operator(q), gv = spin_operator(v);
    const Eigen::VectorXd edot = v + omega * gq;
    const Eigen::VectorXd eddot = a + 2.0 * omega * gv + omega * omega * spin_operator(gq);
    Eigen::VectorXd residual;
    assembler.transient(q, edot, eddot, 1.0, 0.0, 0.0, residual, nullptr);
    Eigen::VectorXd free(n);
    for (int i = 0; i < n; ++i) free(i) = residual(constraints.free_to_full()[i]);
    return free;
  };
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(steady.size());
  const Eigen::VectorXd at_rest = turning_frame_residual(steady, zero, zero);
  Eigen::MatrixXd by_velocity(n, n), by_position(n, n), by_acceleration(n, n);
  for (int i = 0; i < n; ++i) {
    const int full = constraints.free_to_full()[i];
    const bool position = full % kCoordinatesPerNode < 3;
    const double h_position = position ? 1e-6 * c.pipe.length : 1e-6;
    Eigen::VectorXd step = zero;
    step(full) = h_position;
    by_position.col(i) =
        (turning_frame_residual(steady + step, zero, zero) - turning_frame_residual(steady - step, zero, zero)) /
        (2.0 * h_position);
    step(full) = 1e-6;
    by_velocity.col(i) =
        (turning_frame_residual(steady, step, zero) - turning_frame_residual(steady, -step, zero)) / 2e-6;
    by_acceleration.col(i) =
        (turning_frame_residual(steady, zero, step) - turning_frame_residual(steady, zero, -step)) / 2e-6;
  }
  const auto relative = [](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / b.norm(); };
  const double scale = motion.stiffness.cwiseAbs().maxCoeff();
  INFO("residual at the relative equilibrium " << at_rest.lpNorm<Eigen::Infinity>() << " N");
  INFO("J " << relative(motion.stiffness, by_position) << ", D " << relative(motion.damping, by_velocity) << ", M "
            << relative(motion.mass, by_acceleration));
  CHECK(at_rest.lpNorm<Eigen::Infinity>() < 1e-9 * scale);
  // Measured 5.9e-11, 2.3e-11, 1.2e-9 (central differences, h = 1e-6).
  CHECK(relative(motion.stiffness, by_position) < 1e-9);
  CHECK(relative(motion.damping, by_velocity) < 1e-9);
  CHECK(relative(motion.mass, by_acceleration) < 1e-8);
}

TEST_CASE("the rightmost root of an internally damped shaft is its forward whirl", "[stability]") {
  // One bending mode with Kelvin-Voigt damping gamma in the fixed frame,
  // q = x + i y:  l^2 + gamma omega_1^2 l + omega_1^2 (1 - i gamma Omega) = 0;
  // the forward root crosses into Re l > 0 at Omega = omega_1.
  // Every mode k whose frequency omega_k lies below the spin whirls forward
  // (the same gamma: c = gamma k_k); clamped-clamped beta_k L below.
  const double xi = 0.1;
  const double beta_l[] = {4.730040745, 7.853204624, 10.995607838};
  for (double rpm : {200.0, 60.0}) {
    const Case c = whirling_pipe(16, rpm, xi);
    const Model model(c);
    const double omega_1 = model.damping().omega_b, gamma = 2.0 * xi / omega_1, spin = c.drive.omega();
    using Complex = std::complex<double>;
    // Both roots of each mode and their conjugates, by real part, largest first.
    std::vector<Complex> expected;
    int whirling = 0;
    for (double beta : beta_l) {
      const double omega_k = omega_1 * std::pow(beta / beta_l[0], 2);
      const Complex b = gamma * omega_k * omega_k, c0 = omega_k * omega_k * Complex(1.0, -gamma * spin);
      const Complex root = std::sqrt(b * b - 4.0 * c0);
      for (const Complex l : {(-b + root) / 2.0, (-b - root) / 2.0}) {
        expected.push_back(l);
        expected.push_back(std::conj(l));
        if (l.real() > 0.0) whirling += 2;
      }
    }
    std::sort(expected.begin(), expected.end(), [](const Complex& a, const Complex& b) { return a.real() > b.real(); });
    const ModalStability modes = relative_equilibrium_stability(model, steady_state(model));
    REQUIRE(modes.computed);
    REQUIRE(modes.rightmost.size() >= 4);
    // Mode 2's real part at 200 rpm (0.0086 1/s) is a small difference,
    // proportional to Omega - omega_2 (0.25 % of omega_2), so the element's
    // 1e-4 error in omega_2 moves it by 8 % (0.00789): the tolerance is on
    // |l|, the sign is pinned by the count of unstable roots below.
    for (std::size_t k = 0; k < 4; ++k) {
      const Complex computed = modes.rightmost[k];
      INFO(rpm << " rpm, root " << k << ": " << computed << ", closed form " << expected[k]
               << " (or conjugate); backward error " << modes.backward_error);
      CHECK(std::abs(computed.real() - expected[k].real()) < 2e-4 * std::abs(expected[k]));
      CHECK(std::abs(std::abs(computed.imag()) - std::abs(expected[k].imag())) < 2e-4 * std::abs(expected[k]));
    }
    CHECK(modes.backward_error < 1e-16);  // measured 2.7e-19
    CHECK(modes.unstable_eigenvalues == whirling);
    CHECK(modes.verdict == (whirling == 0 ? "stable" : "unstable"));
  }
  // 200 rpm lies above omega_1 and, by 0.25 %, above omega_2: four roots
  // with Re > 0 (measured 1.27386 and 0.00789 against 1.27396 and 0.00859);
  // 60 rpm lies below omega_1: none.
}

TEST_CASE("an undamped spinning pipe has its roots on the imaginary axis", "[stability]") {
  // No internal damping, no water: the linearized motion is gyroscopic and
  // conservative (D skew, J symmetric positive definite).
  const Case c = whirling_pipe(12, 200.0, 0.0);
  const Model model(c);
  const Eigen::VectorXd steady = steady_state(model);
  const LinearizedMotion motion = linearize_relative_equilibrium(model, steady);
  CHECK((motion.damping + motion.damping.transpose()).norm() < 1e-12 * motion.damping.norm());
  const ModalStabilityOptions options{.reported = 100000};
  const ModalStability modes = relative_equilibrium_stability(model, steady, options);
  REQUIRE(modes.computed);
  double worst = 0.0;
  for (const auto& l : modes.rightmost) worst = std::max(worst, std::abs(l.real()) / std::abs(l));
  INFO("largest |Re l| / |l| " << worst << " over " << modes.rightmost.size() << " roots");
  CHECK(modes.rightmost.size() == static_cast<std::size_t>(2 * modes.free_coordinates));
  CHECK(worst < 1e-11);  // measured 1.7e-12; the verdict allows 1e-9
  CHECK(modes.verdict == "marginal");
  CHECK(modes.unstable_eigenvalues == 0);
}

TEST_CASE("stability changes at each fold of the damping path", "[stability][damping_path][unsanitized]") {
  // The 1423 m pipe at 60 elements: the arclength damping path folds at
  // lambda = 0.0691 (point 3) and 0.0082 (point 12).  At a fold the
  // Jacobian J, the pencil at lambda = 0, is singular: one real root passes
  // through zero, so the middle leg has one real root with Re > 0 more than
  // the legs on either side.  Each point is a steady state of the case with
  // damping.ratio scaled by its damping factor (the residual is linear in it).
  const std::string file = kSource + "/experiments/fullscale/fullscale_1423m.toml";
  const Case c = read_case(file, {"mesh.elements=60"});
  std::vector<int> unstable;
  for (int points : {2, 7, 15}) {
    const Case stopped = read_case(file, {"mesh.elements=60", "solver.max_path_points=" + std::to_string(points)});
    const Model model(stopped);
    SteadySolver solver(model, SteadyOptions::from_case(stopped));
    CHECK_THROWS_WITH(solver.solve(), Catch::Matchers::Contains("solver.max_path_points"));
    const SteadySolver::PathPoint& point = solver.last_path_point();
    REQUIRE(point.coordinates.size() == model.mesh().num_coordinates());
    Case at_point = c;
    at_point.damping.ratio *= point.damping_factor;
    const Model point_model(at_point);
    Eigen::VectorXd residual;
    Assembler(point_model, false).steady(point.coordinates, LoadLevel{}, residual, nullptr);
    double free_residual = 0.0;
    for (int f : point_model.constraints().free_to_full())
      free_residual = std::max(free_residual, std::abs(residual(f)));
    const ModalStability modes = relative_equilibrium_stability(point_model, point.coordinates);
    REQUIRE(modes.computed);
    INFO(points << " points: lambda " << point.damping_factor << ", " << point.turning_points << " folds, |R| "
                << free_residual << " N, " << modes.unstable_eigenvalues << " unstable, rightmost "
                << modes.rightmost.front());
    CHECK(free_residual < 5e-4);  // measured 4.9e-5 to 5.5e-5 N
    unstable.push_back(modes.unstable_eigenvalues);
    if (modes.unstable_eigenvalues > 0) CHECK(modes.rightmost.front().imag() == 0.0);  // a divergence
  }
  // Measured: 0, 1 (lambda = 4.79 /s, real), 0; the legs on either side
  // have the same slowest pair, -0.00509 +- 0.00682i /s.
  CHECK(unstable == std::vector<int>{0, 1, 0});
}

TEST_CASE("the slowest roots by shift-invert Arnoldi are the dense solve's roots of smallest modulus",
          "[stability][unsanitized]") {
  // The shipped 1423 m case at 30 elements (708 roots; 40 slowest) and the
  // whirling shaft at 200 rpm (8 slowest: beyond them lies the cluster of
  // equal real roots at -1/gamma that Arnoldi cannot split), both ways.
  const auto compare = [](const Model& model, const Eigen::VectorXd& steady, int count) {
    const ModalStability dense = relative_equilibrium_stability(model, steady, {.reported = 100000});
    const ModalStability arnoldi = relative_equilibrium_stability(
        model, steady, {.max_dense_coordinates = 0, .slowest_roots = count, .reported = 100000});
    REQUIRE(dense.all_roots);
    REQUIRE(arnoldi.computed);
    REQUIRE_FALSE(arnoldi.all_roots);
    if (count > 0) REQUIRE(arnoldi.roots == count);
    REQUIRE(arnoldi.roots > 0);
    const int k = arnoldi.roots;
    std::vector<std::complex<double>> reference = dense.rightmost;
    std::sort(reference.begin(), reference.end(),
              [](const auto& a, const auto& b) { return std::abs(a) < std::abs(b); });
    // With count = 0 the disc passes the spin and may reach the cluster of
    // equal real roots at -1/gamma, which neither solve resolves: compared up
    // to 2 |omega|.
    const double limit = count > 0 ? std::numeric_limits<double>::infinity() : 2.0 * std::abs(model.omega());
    double worst = 0.0;
    for (const auto& l : arnoldi.rightmost) {
      if (std::abs(l) > limit) continue;
      double nearest = std::numeric_limits<double>::infinity();
      for (const auto& r : reference) nearest = std::min(nearest, std::abs(l - r) / std::abs(r));
      worst = std::max(worst, nearest);
    }
    INFO("worst relative distance to a dense root "
         << worst << "; coverage " << arnoldi.coverage << " 1/s against the dense |root| number " << k << ", "
         << std::abs(reference[k - 1]) << "; backward error " << arnoldi.backward_error);
    CHECK(worst < 1e-9);  // measured 2.2e-10, 1.3e-12 and 1.2e-11 (74 roots to 2.10 1/s)
    if (count > 0) CHECK(arnoldi.coverage == Approx(std::abs(reference[k - 1])).epsilon(1e-9));
    CHECK(arnoldi.backward_error < 2e-13);  // measured 5.2e-16 and 2.7e-17 (Ritz tolerance 1e-10)
    CHECK(std::min(std::abs(arnoldi.slowest - dense.slowest), std::abs(arnoldi.slowest - std::conj(dense.slowest))) <
          1e-9 * std::abs(dense.slowest));  // either of a conjugate pair
    return std::make_pair(dense, arnoldi);
  };
  {
    const Case c = read_case(kSource + "/experiments/fullscale/fullscale_1423m.toml");
    const Model model(c);
    const Eigen::VectorXd steady = steady_state(model);
    const auto [dense, arnoldi] = compare(model, steady, 40);
    CHECK(dense.verdict == "stable");
    // 40 roots reach 1.45 1/s, short of the spin (15.7 rad/s): not a verdict.
    CHECK_FALSE(arnoldi.covers_spin);
    CHECK(arnoldi.verdict == "undetermined");
  }
  {
    // slowest_roots = 0: as many as reach 1.1 |omega|.  The 1423 m pipe at
    // 60 elements turned at 15 rpm: 40 roots reach 1.43 1/s, short of 1.73.
    const Case c =
        read_case(kSource + "/experiments/fullscale/fullscale_1423m.toml", {"mesh.elements=60", "drive.rpm=15"});
    const Model model(c);
    const auto [dense, reaching] = compare(model, steady_state(model), 0);
    INFO(reaching.roots << " roots reach " << reaching.coverage << " 1/s");
    CHECK(reaching.roots > 40);
    CHECK(reaching.covers_spin);
    CHECK(reaching.coverage >= 1.1 * std::abs(model.omega()));
    CHECK(reaching.verdict == dense.verdict);
  }
  {
    const Model model(whirling_pipe(16, 200.0, 0.1));
    const auto [dense, arnoldi] = compare(model, steady_state(model), 8);
    CHECK(arnoldi.verdict == "unstable");
    CHECK(arnoldi.unstable_eigenvalues == dense.unstable_eigenvalues);
  }
}

TEST_CASE("a pinned top is left to the transient: its constraint turns with the frame", "[stability]") {
  // A pinned top holds r_y's y component and not r_z's: in the turning frame
  // that constraint is periodic, so there is no constant linearized motion.
  Case c = whirling_pipe(8, 200.0, 0.1);
  c.boundary.top = EndCondition::Pinned;
  const Model model(c);
  const ModalStability modes = relative_equilibrium_stability(model, steady_state(model));
  CHECK_FALSE(modes.computed);
  CHECK_THAT(modes.reason, Catch::Matchers::Contains("a pinned top"));
  // A pinned bottom holds the position only: the check runs.
  Case bottom = whirling_pipe(8, 200.0, 0.1);
  bottom.boundary.bottom = EndCondition::Pinned;
  const Model bottom_model(bottom);
  CHECK(relative_equilibrium_stability(bottom_model, steady_state(bottom_model)).computed);
}

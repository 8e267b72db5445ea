// The internal-damping stage of a steady solve followed by pseudo-arclength
// continuation (Keller) instead of natural-parameter steps: the path of the
// relative equilibrium from no damping (lambda = 0) towards the case's
// damping (lambda = 1), through turning points, with the Jacobian's smallest
// eigenvalues along it.  An experiment for issue 12 (item 2): prints one row
// per converged point and says where the path turns.
//   build/damping_path CASE.toml [--set KEY=VALUE ...] [--steps N]
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "ancfit/case/case_io.hpp"
#include "ancfit/fem/element.hpp"
#include "ancfit/model/assembly.hpp"
#include "ancfit/model/model.hpp"
#include "ancfit/solvers/banded_lu.hpp"
#include "ancfit/solvers/steady_solver.hpp"

using namespace ancfit;

namespace {

struct Path {
  const Model& model;
  Assembler assembler;
  Eigen::SparseMatrix<double> jacobian;
  BandedLU lu;
  std::vector<double> scale;  // positions / L, gradients as they are
  explicit Path(const Model& m) : model(m), assembler(m) {
    jacobian = assembler.pattern();
    lu = BandedLU(jacobian);
    const auto& free = m.constraints().free_to_full();
    for (int f : free) scale.push_back(f % kCoordinatesPerNode < 3 ? m.mesh().length() : 1.0);
  }
  int n() const { return model.constraints().num_free(); }
  LoadLevel level(double lambda) const { return LoadLevel{1.0, 1.0, 1.0, lambda}; }
  Eigen::VectorXd full(const Eigen::VectorXd& base, const Eigen::VectorXd& x) const {
    Eigen::VectorXd e = base;
    const auto& free = model.constraints().free_to_full();
    for (int i = 0; i < n(); ++i) e(free[i]) = x(i);
    return e;
  }
  Eigen::VectorXd free_part(const Eigen::VectorXd& r) const {
    Eigen::VectorXd out(n());
    const auto& free = model.constraints().free_to_full();
    for (int i = 0; i < n(); ++i) out(i) = r(free[i]);
    return out;
  }
  // R_free at (x, lambda); with the Jacobian when asked.
  Eigen::VectorXd residual(const Eigen::VectorXd& base, const Eigen::VectorXd& x, double lambda, bool with_jacobian) {
    Eigen::VectorXd r;
    assembler.steady(full(base, x), level(lambda), r, with_jacobian ? &jacobian : nullptr);
    return free_part(r);
  }
  Eigen::VectorXd d_lambda(const Eigen::VectorXd& base, const Eigen::VectorXd& x, double lambda) {
    const double h = 1e-4;
    return (residual(base, x, lambda + h, false) - residual(base, x, lambda - h, false)) / (2.0 * h);
  }
  double dot(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
    double s = 0.0;
    for (int i = 0; i < n(); ++i) s += a(i) * b(i) / (scale[i] * scale[i]);
    return s;
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: damping_path CASE.toml [--set KEY=VALUE ...] [--steps N]\n");
    return 2;
  }
  std::vector<std::string> overrides;
  int max_steps = 200;
  for (int i = 2; i < argc; ++i) {
    if (std::strcmp(argv[i], "--set") == 0 && i + 1 < argc)
      overrides.push_back(argv[++i]);
    else if (std::strcmp(argv[i], "--steps") == 0 && i + 1 < argc)
      max_steps = std::atoi(argv[++i]);
  }
  const Case c = read_case(argv[1], overrides);
  Case undamped = c;
  undamped.damping.ratio = 0.0;
  const Model model(c), start_model(undamped);
  const SteadySolution start = solve_steady(start_model, SteadyOptions::from_case(undamped));
  Path path(model);
  const Eigen::VectorXd base = start.coordinates;
  Eigen::VectorXd x = path.free_part(base);
  double lambda = 0.0;
  // The steady solver's target with its round-off band (100 x 100 eps E A).
  const double axial = model.material().moduli().youngs * model.section().area();
  const double target_norm =
      std::max(c.solver.tolerance * model.loads().constant_force().lpNorm<Eigen::Infinity>(), 1e4 * 2.2e-16 * axial);
  const double omega_gamma = std::abs(model.omega()) * model.damping().gamma_b;
  std::printf("# %s: omega gamma_b = %.4g at lambda = 1; undamped start %d iterations\n", c.name.c_str(), omega_gamma,
              start.iterations);
  std::printf("# %6s %12s %12s %10s %10s %6s %12s\n", "point", "lambda", "omega_gb", "max|x|", "max|y|", "iters",
              "dlambda/ds");
  // Tangent at the start: J z = -R_lambda, t = (z, 1) normalized.
  path.residual(base, x, lambda, true);
  path.lu.factorize(path.jacobian);
  Eigen::VectorXd tx = path.lu.solve(-path.d_lambda(base, x, lambda));
  double tl = 1.0;
  double norm = std::sqrt(path.dot(tx, tx) + tl * tl);
  tx /= norm, tl /= norm;
  double ds = 0.05, previous_tl = tl;
  int turning_points = 0, total_iterations = 0;
  const auto begin = std::chrono::steady_clock::now();
  for (int point = 1; point <= max_steps && lambda < 1.0; ++point) {
    bool converged = false;
    Eigen::VectorXd xn;
    double ln = 0.0;
    int iterations = 0;
    for (int attempt = 0; attempt < 12 && !converged; ++attempt) {
      xn = x + ds * tx;
      ln = lambda + ds * tl;
      const Eigen::VectorXd xp = xn;
      const double lp = ln;
      iterations = 0;
      for (int it = 0; it < 15; ++it) {
        const Eigen::VectorXd r = path.residual(base, xn, ln, true);
        const double g = path.dot(tx, xn - xp) + tl * (ln - lp);
        if (!r.allFinite()) break;
        if (r.lpNorm<Eigen::Infinity>() <= target_norm && std::abs(g) < 1e-9) {
          converged = true;
          break;
        }
        if (!path.lu.factorize(path.jacobian)) break;
        const Eigen::VectorXd a = path.lu.solve(-r);
        const Eigen::VectorXd b = path.lu.solve(-path.d_lambda(base, xn, ln));
        const double dl = (-g - path.dot(tx, a)) / (path.dot(tx, b) + tl);
        xn += a + dl * b;
        ln += dl;
        ++iterations;
        total_iterations += 1;
      }
      if (!converged) ds *= 0.5;
    }
    if (!converged) {
      std::printf("# no convergence at lambda %.6g (ds %.3g)\n", lambda, ds);
      break;
    }
    // Secant tangent, oriented along the path.
    Eigen::VectorXd sx = xn - x;
    double sl = ln - lambda;
    norm = std::sqrt(path.dot(sx, sx) + sl * sl);
    tx = sx / norm, tl = sl / norm;
    if ((tl > 0) != (previous_tl > 0)) {
      ++turning_points;
      std::printf("# turning point %d between lambda %.6g and %.6g (omega gamma_b %.4g)\n", turning_points, lambda, ln,
                  omega_gamma * 0.5 * (lambda + ln));
    }
    previous_tl = tl;
    if (ln > 1.0 && lambda < 1.0) {
      // Crossed the case's damping: Newton at lambda = 1 from the chord's point there.
      Eigen::VectorXd xe = x + (xn - x) * ((1.0 - lambda) / (ln - lambda));
      bool landed = false;
      for (int it = 0; it < 20 && !landed; ++it) {
        const Eigen::VectorXd r = path.residual(base, xe, 1.0, true);
        if (r.lpNorm<Eigen::Infinity>() <= target_norm)
          landed = true;
        else if (path.lu.factorize(path.jacobian))
          xe += path.lu.solve(-r);
      }
      if (landed) xn = xe, ln = 1.0;
    }
    x = xn, lambda = ln;
    double max_x = 0.0, max_y = 0.0;
    const Eigen::VectorXd e = path.full(base, x);
    for (int node = 0; node < model.mesh().num_nodes(); ++node) {
      max_x = std::max(max_x, std::abs(e(kCoordinatesPerNode * node)));
      max_y = std::max(max_y, std::abs(e(kCoordinatesPerNode * node + 1)));
    }
    std::printf("  %6d %12.6g %12.4g %10.4f %10.4f %6d %12.4g\n", point, lambda, omega_gamma * lambda, max_x, max_y,
                iterations, tl);
    std::fflush(stdout);
    if (iterations <= 4) ds *= 1.5;
    if (iterations >= 10) ds *= 0.5;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  // The Jacobian's smallest eigenvalues (by modulus) at the last point.
  path.residual(base, x, lambda, true);
  const Eigen::MatrixXd dense(path.jacobian);
  const Eigen::EigenSolver<Eigen::MatrixXd> eigen(dense, false);
  std::vector<std::complex<double>> values(eigen.eigenvalues().data(),
                                           eigen.eigenvalues().data() + eigen.eigenvalues().size());
  std::sort(values.begin(), values.end(), [](auto a, auto b) { return std::abs(a) < std::abs(b); });
  std::printf("# last point lambda %.6g (omega gamma_b %.4g), %d turning points, %d corrector iterations, %.2f s\n",
              lambda, omega_gamma * lambda, turning_points, total_iterations, seconds);
  std::printf("# smallest Jacobian eigenvalues:");
  for (std::size_t i = 0; i < std::min<std::size_t>(6, values.size()); ++i)
    std::printf(" (%.4g, %.4g)", values[i].real(), values[i].imag());
  std::printf("\n");
  return lambda >= 1.0 ? 0 : 1;
}

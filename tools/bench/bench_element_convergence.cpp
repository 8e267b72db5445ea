// Accuracy per element of the two element formulations (docs/element.md):
// the relative error against closed forms or published values at several
// meshes, and the wall time of each solve, measured in this one run.
//   build/bench_element_convergence [--tank]   (--tank adds the 250 rpm case vs 240 elements)
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <string>

#include "ancfit/case/case.hpp"
#include "ancfit/case/case_io.hpp"
#include "ancfit/model/assembly.hpp"
#include "ancfit/model/model.hpp"
#include "ancfit/solvers/simulate.hpp"
#include "ancfit/solvers/summary.hpp"
#include "ancfit/solvers/steady_solver.hpp"
#include "../../tests/support.hpp"

using namespace ancfit;

namespace {

constexpr double kYoungs = 0.640e9;

// The tank pipe (Table 3.1) as a bare Hookean structure, nu = 0.3 (the
// tests' builder, tests/support.hpp).
Case bare_pipe(int elements, ElementFormulation element) {
  Case c = test::bare_pipe(elements, 0.3);
  c.mesh.element = element;
  return c;
}

using test::area;
using test::second_moment;

LoadSpec load(LoadKind kind, double s_from, double s_to, Vec3 force) {
  LoadSpec l;
  l.kind = kind;
  l.s = s_to;
  l.s_from = s_from;
  l.s_to = s_to;
  l.force = force;
  return l;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

struct Solved {
  Eigen::VectorXd e;
  double seconds;
  int iterations;
};
Solved solve(const Case& c) {
  const auto start = std::chrono::steady_clock::now();
  const Model model(c);
  const SteadySolution s = solve_steady(model, SteadyOptions{});
  return {s.coordinates, seconds_since(start), s.iterations};
}

// Deflection (global x) of node `node`.
double node_x(const Eigen::VectorXd& e, int node) { return e(12 * node); }

const char* name(ElementFormulation f) { return to_string(f); }

void clamped_guided() {
  std::printf("\nclamped-guided, uniform load: mid-length vs q L^4 / (384 E I)\n");
  std::printf("%14s %9s %12s %10s\n", "element", "elements", "error", "time [ms]");
  for (ElementFormulation f : {ElementFormulation::Continuum, ElementFormulation::ElasticLine})
    for (int n : {4, 6, 8, 12, 16, 24, 48}) {
      Case c = bare_pipe(n, f);
      c.boundary = {EndCondition::Clamped, EndCondition::Guided};
      const double length = c.pipe.length, ei = kYoungs * second_moment(c);
      const double q = 1e-3 * ei / std::pow(length, 3);
      c.loads = {load(LoadKind::Distributed, 0.0, length, {q, 0.0, 0.0})};
      const Solved s = solve(c);
      const double expected = q * std::pow(length, 4) / (384.0 * ei);
      std::printf("%14s %9d %+12.3e %10.2f\n", name(f), n, node_x(s.e, n / 2) / expected - 1.0, 1e3 * s.seconds);
    }
}

// Clamped at the top, pinned at the bottom, uniform load: w(L/2) = q L^4 / (192 E I).
void clamped_pinned() {
  std::printf("\nclamped-pinned, uniform load: mid-length vs q L^4 / (192 E I)\n");
  std::printf("%14s %9s %12s\n", "element", "elements", "error");
  for (ElementFormulation f : {ElementFormulation::Continuum, ElementFormulation::ElasticLine})
    for (int n : {4, 8, 12, 16, 32}) {
      Case c = bare_pipe(n, f);
      c.boundary = {EndCondition::Clamped, EndCondition::Pinned};
      const double length = c.pipe.length, ei = kYoungs * second_moment(c);
      for (double level : {1e-3, 0.1, 1.0, 7.0}) {
        const double q = level * ei / std::pow(length, 3);
        c.loads = {load(LoadKind::Distributed, 0.0, length, {q, 0.0, 0.0})};
        const Solved s = solve(c);
        Case fine = c;
        fine.mesh.elements = 96;
        const Solved sf = solve(fine);
        std::printf("%14s %9d %6.3f %+12.3e vs 96: %+12.3e\n", name(f), n, level,
                    node_x(s.e, n / 2) / (q * std::pow(length, 4) / (192.0 * ei)) - 1.0,
                    node_x(s.e, n / 2) / node_x(sf.e, 48) - 1.0);
      }
    }
}

// Clamped-guided beam-column (guided: lateral position and slope held, the
// end slides axially), uniform load q and an axial end force N (tension > 0):
// w(L/2) of E I w'''' - N w'' = q, w = w' = 0 at both ends.  General
// solution C1 + C2 x + C3 c(kx) + C4 s(kx) + particular, a 4x4 system.
double beam_column_mid(double q, double axial, double ei, double length) {
  const double k = std::sqrt(std::abs(axial) / ei);
  const bool tension = axial > 0.0;
  auto c = [&](double x) { return tension ? std::cosh(k * x) : std::cos(k * x); };
  auto s = [&](double x) { return tension ? std::sinh(k * x) : std::sin(k * x); };
  auto c_x = [&](double x) { return tension ? k * std::sinh(k * x) : -k * std::sin(k * x); };
  auto s_x = [&](double x) { return k * (tension ? std::cosh(k * x) : std::cos(k * x)); };
  // Particular: -q x^2 / (2 N) (N w'' = -q with w'''' = 0).
  auto particular = [&](double x) { return -q * x * x / (2.0 * axial); };
  auto particular_x = [&](double x) { return -q * x / axial; };
  Eigen::Matrix4d m;
  Eigen::Vector4d rhs;
  m << 1, 0, c(0), s(0), 0, 1, c_x(0), s_x(0), 1, length, c(length), s(length), 0, 1, c_x(length), s_x(length);
  rhs << -particular(0), -particular_x(0), -particular(length), -particular_x(length);
  const Eigen::Vector4d coef = m.fullPivLu().solve(rhs);
  const double x = 0.5 * length;
  return coef(0) + coef(1) * x + coef(2) * c(x) + coef(3) * s(x) + particular(x);
}

void beam_column() {
  std::printf("\nclamped-guided beam-column, uniform load + axial end force: mid-length vs closed form\n");
  std::printf("%14s %22s %9s %12s\n", "element", "axial force", "elements", "error");
  for (ElementFormulation f : {ElementFormulation::Continuum, ElementFormulation::ElasticLine})
    for (double factor : {-0.6, 10.0, 100.0})
      for (int n : {8, 12, 24, 48}) {
        Case c = bare_pipe(n, f);
        c.boundary = {EndCondition::Clamped, EndCondition::Guided};
        const double length = c.pipe.length, ei = kYoungs * second_moment(c);
        // factor < 0: compression, a share of P_cr = 4 pi^2 E I / L^2 (clamped-clamped); > 0: tension (k L)^2 = factor.
        const double axial = factor < 0.0 ? factor * 4.0 * std::pow(std::numbers::pi, 2) * ei / (length * length)
                                          : factor * ei / (length * length);
        const double q = 1e-5 * ei / std::pow(length, 3);
        c.loads = {load(LoadKind::Distributed, 0.0, length, {q, 0.0, 0.0}),
                   load(LoadKind::Point, length, length, {0.0, 0.0, axial})};
        const Solved s = solve(c);
        char label[64];
        std::snprintf(label, sizeof label, factor < 0 ? "%.1f P_cr compression" : "(kL)^2 = %.0f tension",
                      std::abs(factor));
        std::printf("%14s %22s %9d %+12.3e\n", name(f), label, n,
                    node_x(s.e, n / 2) / beam_column_mid(q, axial, ei, length) - 1.0);
      }
}

void cantilever() {
  std::printf("\ncantilever, tip load: tip vs P L^3 / (3 E I)\n");
  std::printf("%14s %9s %12s\n", "element", "elements", "error");
  for (ElementFormulation f : {ElementFormulation::Continuum, ElementFormulation::ElasticLine})
    for (int n : {1, 2, 4, 8}) {
      Case c = bare_pipe(n, f);
      const double length = c.pipe.length, ei = kYoungs * second_moment(c);
      const double force = 1e-4 * ei / (length * length);
      c.loads = {load(LoadKind::Point, length, length, {force, 0.0, 0.0})};
      const Solved s = solve(c);
      std::printf("%14s %9d %+12.3e\n", name(f), n, node_x(s.e, n) / (force * std::pow(length, 3) / (3.0 * ei)) - 1.0);
    }
}

void elastica() {
  std::printf("\nMattiasson (1981) cantilever: tip w/L and u/L\n");
  std::printf("%14s %7s %9s %12s %12s %10s %7s\n", "element", "PL2/EI", "elements", "w error", "u error", "time [ms]",
              "iters");
  const double loads[] = {5.0, 10.0};
  const double w_ref[] = {0.71379, 0.81061}, u_ref[] = {0.38763, 0.55500};
  for (int i = 0; i < 2; ++i)
    for (ElementFormulation f : {ElementFormulation::Continuum, ElementFormulation::ElasticLine})
      for (int n : {4, 8, 10, 12, 16, 32}) {
        Case c = bare_pipe(n, f);
        const double length = c.pipe.length, ei = kYoungs * second_moment(c);
        c.loads = {load(LoadKind::Point, length, length, {loads[i] * ei / (length * length), 0, 0})};
        Solved s;
        try {
          s = solve(c);
        } catch (const std::exception& error) {
          std::printf("%14s %7.0f %9d   failed: %s\n", name(f), loads[i], n, error.what());
          continue;
        }
        const double w = node_x(s.e, n) / length, u = (length - s.e(12 * n + 2)) / length;
        std::printf("%14s %7.0f %9d %+12.3e %+12.3e %10.2f %7d\n", name(f), loads[i], n, w / w_ref[i] - 1.0,
                    u / u_ref[i] - 1.0, 1e3 * s.seconds, s.iterations);
      }
}

// First bending frequency of the clamped-clamped pipe against Euler-Bernoulli,
// (4.730040745)^2 sqrt(E I / (rho A L^4)): K and M on the free coordinates
// of the straight pipe, the generalized symmetric eigenproblem.
void frequency() {
  std::printf("\nclamped-clamped, first bending frequency vs Euler-Bernoulli\n");
  std::printf("%14s %9s %12s\n", "element", "elements", "error");
  for (ElementFormulation f : {ElementFormulation::Continuum, ElementFormulation::ElasticLine})
    for (int n : {4, 8, 16}) {
      Case c = bare_pipe(n, f);
      c.boundary = {EndCondition::Clamped, EndCondition::Clamped};
      const Model model(c);
      const Assembler assembler(model);
      Eigen::VectorXd residual;
      Eigen::SparseMatrix<double> stiffness = assembler.pattern(), mass = assembler.pattern();
      const Eigen::VectorXd e = model.prescribed_state(0.0);
      assembler.steady(e, LoadLevel{1.0, 1.0, 0.0, 1.0}, residual, &stiffness);
      assembler.mass(e, mass);
      const Eigen::MatrixXd k_dense(stiffness), m_dense(mass);
      const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eigen(k_dense, m_dense);
      const double lowest = std::sqrt(eigen.eigenvalues()(0));
      const double length = c.pipe.length;
      const double expected = std::pow(4.730040745, 2) *
                              std::sqrt(kYoungs * second_moment(c) / (c.pipe.density * area(c) * std::pow(length, 4)));
      std::printf("%14s %9d %+12.3e\n", name(f), n, lowest / expected - 1.0);
    }
}

// The 250 rpm tank case: max |x|, max |y| against the 240-element values.
void tank(const std::string& source_dir) {
  std::printf("\n250 rpm tank case (table52_250rpm.toml): max |x|, max |y| vs 240 elements\n");
  std::printf("%14s %9s %12s %12s %10s\n", "element", "elements", "x error", "y error", "time [ms]");
  const Case base = read_case(source_dir + "/experiments/osaka/table52_250rpm.toml");
  for (ElementFormulation f : {ElementFormulation::Continuum, ElementFormulation::ElasticLine})
    for (double grading : {1.0, 2.0}) {
      if (grading != 1.0 && f == ElementFormulation::Continuum) continue;
      if (grading != 1.0) std::printf("  (elastic line, mesh.grading = %.1f)\n", grading);
      auto peaks = [&](int n, double& seconds) {
        Case c = base;
        c.mesh.elements = n;
        c.mesh.element = f;
        c.mesh.grading = n == 240 ? 1.0 : grading;
        const auto start = std::chrono::steady_clock::now();
        const SimulationResult r = simulate(c);
        seconds = seconds_since(start);
        const nlohmann::json j = summary_json(r);
        return std::pair{j["max_abs_x"].get<double>(), j["max_abs_y"].get<double>()};
      };
      double seconds = 0.0;
      const auto reference = peaks(240, seconds);
      for (int n : {6, 8, 12, 16, 20, 30, 60}) {
        const auto p = peaks(n, seconds);
        std::printf("%14s %9d %+12.3e %+12.3e %10.2f\n", name(f), n, p.first / reference.first - 1.0,
                    p.second / reference.second - 1.0, 1e3 * seconds);
      }
    }
}

}  // namespace

int main(int argc, char** argv) {
  clamped_guided();
  clamped_pinned();
  beam_column();
  cantilever();
  elastica();
  frequency();
  if (argc > 1 && std::strcmp(argv[1], "--tank") == 0) tank(ANCFIT_SOURCE_DIR);
  return 0;
}

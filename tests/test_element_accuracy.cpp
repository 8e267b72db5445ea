// Accuracy per element (docs/element.md): the elastic-line element against
// closed forms and published values on coarse meshes, the thesis' continuum
// element's h^2 convergence for comparison.  Tolerances are a few times the
// errors measured by tools/bench/bench_element_convergence.cpp.
#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <map>

#include "ancfit/case/case_io.hpp"
#include "ancfit/model/assembly.hpp"
#include "ancfit/model/mesh.hpp"
#include "ancfit/solvers/simulate.hpp"
#include "ancfit/solvers/summary.hpp"
#include "support.hpp"

using namespace ancfit;
using namespace ancfit::test;

namespace {

double clamped_guided_error(int elements, ElementFormulation element, MaterialModel law, double poisson) {
  Case c = bare_pipe(elements);
  set_material(c, law, 0.640e9, poisson);
  c.mesh.element = element;
  c.boundary = {EndCondition::Clamped, EndCondition::Guided};
  const double length = c.pipe.length, ei = 0.640e9 * second_moment(c);
  const double q = 1e-3 * ei / std::pow(length, 3);
  c.loads = {distributed_load(0.0, length, {q, 0.0, 0.0})};
  const Eigen::VectorXd e = solve(c);
  return node_coordinates(e, elements / 2)(0) / (q * std::pow(length, 4) / (384.0 * ei)) - 1.0;
}

}  // namespace

TEST_CASE("elastic-line element: clamped-guided uniform load exact at 8 elements", "[element][accuracy]") {
  // A cubic Hermite beam with a consistent load is exact at the nodes;
  // measured -5e-11 (Hookean, nu = 0.3).  The continuum element: -6.2 %.
  for (MaterialModel law : {MaterialModel::Hookean, MaterialModel::MooneyRivlin})
    for (double nu : {0.3, 0.46}) {
      const double error = clamped_guided_error(8, ElementFormulation::ElasticLine, law, nu);
      INFO(to_string(law) << " nu = " << nu << ": error " << error);
      CHECK(std::abs(error) < 1e-8);
    }
}

TEST_CASE("continuum (thesis) element stays available and converges as h^2", "[element][accuracy]") {
  const double e12 = clamped_guided_error(12, ElementFormulation::Continuum, MaterialModel::Hookean, 0.3);
  const double e24 = clamped_guided_error(24, ElementFormulation::Continuum, MaterialModel::Hookean, 0.3);
  const double order = std::log2(e12 / e24);
  INFO("continuum: " << e12 << " at 12, " << e24 << " at 24 elements, order " << order);
  CHECK(e12 < -0.02);                        // too stiff: -2.73 %
  CHECK(order == Approx(2.0).margin(0.15));  // h^2: measured 2.08
}

TEST_CASE("elastic-line element: cantilever tip load P L^3 / (3 E I) at 4 elements", "[element][accuracy]") {
  for (MaterialModel law : {MaterialModel::Hookean, MaterialModel::NeoHookean, MaterialModel::MooneyRivlin})
    for (double nu : {0.0, 0.3, 0.4995}) {
      Case c = bare_pipe(4);
      set_material(c, law, 0.640e9, nu);
      const double length = c.pipe.length, ei = 0.640e9 * second_moment(c);
      const double force = 1e-4 * ei / (length * length);
      c.loads = {point_load(length, {force, 0.0, 0.0})};
      const double error = node_coordinates(solve(c), 4)(0) / (force * std::pow(length, 3) / (3.0 * ei)) - 1.0;
      // Measured -1.5e-9; at nu = 0.4995 -1.2e-7 (the near-incompressible
      // centreline law couples the pointwise E_xx with the node-tied E_yy).
      INFO(to_string(law) << " nu = " << nu << ": error " << error);
      CHECK(std::abs(error) < (nu > 0.49 ? 5e-7 : 1e-8));
    }
}

TEST_CASE("elastic-line element: Mattiasson elastica at 10 elements, no locking at 4", "[element][accuracy][large]") {
  // P L^2 / EI -> tip w / L, u / L (Mattiasson 1981).  Measured at 10
  // elements: P = 10: -0.10 % / -0.087 %; P = 5: -0.057 % / -0.059 %.  At 4
  // elements (up to 35 degrees per element) -1.4 %; the continuum element
  // locks there (-46 % / -75 %).
  const double load[] = {5.0, 10.0};
  const double w_ref[] = {0.71379, 0.81061};
  const double u_ref[] = {0.38763, 0.55500};
  for (int i = 0; i < 2; ++i)
    for (auto [elements, tolerance] : {std::pair{10, 0.002}, std::pair{4, 0.02}}) {
      Case c = bare_pipe(elements);
      const double length = c.pipe.length, ei = c.material.youngs_modulus * second_moment(c);
      c.loads = {point_load(length, {load[i] * ei / (length * length), 0.0, 0.0})};
      const auto tip = node_coordinates(solve(c), elements);
      const double w = tip(0) / length, u = (length - tip(2)) / length;
      INFO("P L^2/EI = " << load[i] << ", " << elements << " elements: w/L " << w << " (" << w_ref[i] << "), u/L " << u
                         << " (" << u_ref[i] << ")");
      CHECK(w == Approx(w_ref[i]).epsilon(tolerance));
      CHECK(u == Approx(u_ref[i]).epsilon(tolerance));
    }
}

TEST_CASE("elastic-line element: first clamped-clamped bending frequency at 8 elements", "[element][accuracy]") {
  // Euler-Bernoulli: (4.730040745)^2 sqrt(E I / (rho A L^4)); measured +6.3e-5
  // (the rotary inertia of the section adds -1e-5).
  Case c = bare_pipe(8);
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
  const double expected = std::pow(4.730040745, 2) * std::sqrt(c.material.youngs_modulus * second_moment(c) /
                                                               (c.pipe.density * area(c) * std::pow(c.pipe.length, 4)));
  INFO("lowest " << lowest << " rad/s, Euler-Bernoulli " << expected);
  CHECK(lowest == Approx(expected).epsilon(2e-4));
}

TEST_CASE("graded mesh: node positions, and a linear beam still nodally exact", "[element][accuracy][mesh]") {
  const Mesh mesh(3.0, 8, 0.0, 4.0);
  CHECK(mesh.node_s(8) == 3.0);
  CHECK(mesh.element_length(3) / mesh.element_length(0) == Approx(4.0).epsilon(1e-12));
  CHECK(mesh.element_length(4) / mesh.element_length(7) == Approx(4.0).epsilon(1e-12));
  CHECK(mesh.node_s(4) == Approx(1.5).epsilon(1e-14));  // symmetric
  for (int k = 0; k < 8; ++k) CHECK(mesh.element_length(k) == Approx(mesh.element_length(7 - k)));
  const auto [element, xi] = mesh.locate(mesh.node_s(5) + 0.25 * mesh.element_length(5));
  CHECK(element == 5);
  CHECK(xi == Approx(0.25));
  const Mesh equal(3.0, 8, 0.0, 1.0);
  for (int node = 0; node <= 8; ++node) CHECK(equal.node_s(node) == node * (3.0 / 8));

  // Clamped-guided uniform load on 8 graded elements (mid node at L/2): the
  // Hermite beam is nodally exact on any mesh.
  Case c = bare_pipe(8);
  c.mesh.grading = 4.0;
  c.boundary = {EndCondition::Clamped, EndCondition::Guided};
  const double length = c.pipe.length, ei = c.material.youngs_modulus * second_moment(c);
  const double q = 1e-3 * ei / std::pow(length, 3);
  c.loads = {distributed_load(0.0, length, {q, 0.0, 0.0})};
  const double error = node_coordinates(solve(c), 4)(0) / (q * std::pow(length, 4) / (384.0 * ei)) - 1.0;
  INFO("graded clamped-guided: error " << error);
  CHECK(std::abs(error) < 1e-8);
}

TEST_CASE("elastic-line element: 250 rpm tank case at 16 elements and at 12 graded, vs 120",
          "[element][accuracy][tank]") {
  // max |x|, max |y| of the damped spinning pipe in the current: measured
  // -4.1e-4 / -3.8e-4 at 16 elements against 240 (12: -1.75e-3 / -1.42e-3;
  // the continuum element -2.3 % at 16).
  const Case base = read_case(std::string(ANCFIT_SOURCE_DIR) + "/experiments/osaka/table52_250rpm.toml");
  auto peaks = [&](int elements, double grading = 1.0) {
    Case c = base;
    c.mesh.elements = elements;
    c.mesh.grading = grading;
    const nlohmann::json j = summary_json(simulate(c));
    return std::pair{j["max_abs_x"].get<double>(), j["max_abs_y"].get<double>()};
  };
  const auto fine = peaks(120), coarse = peaks(16);
  INFO("16 elements: x " << coarse.first << " m, y " << coarse.second << " m; 120: " << fine.first << ", "
                         << fine.second);
  CHECK(coarse.first == Approx(fine.first).epsilon(1e-3));
  CHECK(coarse.second == Approx(fine.second).epsilon(1e-3));
  // 12 elements graded 2 (middle / end element) toward the two supports:
  // measured -7.0e-4 / -6.3e-4 against 240 (uniform: -1.75e-3 / -1.42e-3).
  const auto graded = peaks(12, 2.0);
  INFO("12 elements graded 2: x " << graded.first << " m, y " << graded.second << " m");
  CHECK(graded.first == Approx(fine.first).epsilon(1e-3));
  CHECK(graded.second == Approx(fine.second).epsilon(1e-3));
}

TEST_CASE("Mooney-Rivlin and neo-Hookean laws at large bending: the elastica at P L^2/EI = 10",
          "[element][accuracy][large]") {
  // Bending strains reach D/2 * M/EI = 3 % at the root here.  The hyperelastic
  // laws (small-strain E and nu equal to the Hookean ones) stay on
  // Mattiasson's elastica: measured -0.157 % in w, -0.134 % in u at nu = 0.46
  // and 10 elements, as the Hookean law.
  const double w_ref = 0.81061, u_ref = 0.55500;
  std::map<MaterialModel, std::pair<double, double>> tip;
  for (MaterialModel law : {MaterialModel::Hookean, MaterialModel::NeoHookean, MaterialModel::MooneyRivlin}) {
    Case c = bare_pipe(10);
    set_material(c, law, 0.640e9, 0.46);
    const double length = c.pipe.length, ei = 0.640e9 * second_moment(c);
    c.loads = {point_load(length, {10.0 * ei / (length * length), 0.0, 0.0})};
    const auto end = node_coordinates(solve(c), 10);
    tip[law] = {end(0) / length, (length - end(2)) / length};
    INFO(to_string(law) << ": w/L " << tip[law].first << ", u/L " << tip[law].second);
    CHECK(tip[law].first == Approx(w_ref).epsilon(2.5e-3));
    CHECK(tip[law].second == Approx(u_ref).epsilon(2.0e-3));
  }
  // The laws against each other.  Measured: 3e-9 in w, 2e-8 in u: the beam
  // part of the strain energy is the same for every law (docs/locking.md);
  // the laws differ in the section part, which bending hardly strains.
  const auto& hookean = tip[MaterialModel::Hookean];
  for (MaterialModel law : {MaterialModel::NeoHookean, MaterialModel::MooneyRivlin}) {
    INFO(to_string(law) << " - hookean: w " << tip[law].first - hookean.first << ", u "
                        << tip[law].second - hookean.second);
    CHECK(std::abs(tip[law].first - hookean.first) < 2e-8);
    CHECK(std::abs(tip[law].second - hookean.second) < 1e-7);
  }
}

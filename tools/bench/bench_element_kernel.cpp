// Residual + Jacobian of one element per call (Mooney-Rivlin, 5 axial x 16
// section points, with and without internal damping), the beam part's
// section sums in closed form against point by point, measured in this one
// run:  build/bench_element_kernel [calls]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "ancfit/case/case.hpp"
#include "ancfit/fem/internal_forces.hpp"
#include "ancfit/model/mesh.hpp"

using namespace ancfit;

namespace {

ElementVector deformed_element(double length) {
  std::mt19937 generator(7);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  ElementVector e = Mesh(length, 1, 0.0).reference_coordinates();
  for (int i = 0; i < kElementCoordinates; ++i) e(i) += 0.01 * uniform(generator) * (i % 12 < 3 ? length : 1.0);
  return e;
}

// Best of 5 rounds of `calls` calls, microseconds per call.
double time_per_call(const ElementInternalForces& forces, const ElementVector& e, const ElementVector* rate,
                     int calls) {
  double best = 1e300;
  ElementVector q;
  ElementMatrix stiffness, damping;
  for (int round = 0; round < 5; ++round) {
    const auto start = std::chrono::steady_clock::now();
    for (int call = 0; call < calls; ++call) {
      q.setZero();
      stiffness.setZero();
      damping.setZero();
      forces.add(e, rate, q, &stiffness, rate ? &damping : nullptr);
    }
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  return 1e6 * best / calls;
}

}  // namespace

int main(int argc, char** argv) {
  const int calls = argc > 1 ? std::atoi(argv[1]) : 2000;
  const double length = 3.155 / 30;
  const AnnulusSection section(0.01905, 0.01588, 2, 8);
  const SmallStrainModuli m = moduli_from_youngs_poisson(0.640e9, 0.46);
  const auto law = make_mooney_rivlin(0.4 * m.shear, 0.1 * m.shear, m.bulk);
  const ViscousLaw viscous = make_viscous_law(law->moduli(), 0.0053, 0.0053, 0.0053);
  const ElementVector e = deformed_element(length);
  const ElementVector rate = ElementVector::Constant(1e-3);
  std::printf("%-14s %-10s %14s %14s %8s\n", "element", "damping", "points [us]", "closed [us]", "ratio");
  for (ElementFormulation element : {ElementFormulation::ElasticLine, ElementFormulation::Continuum}) {
    ElementQuadratureOptions closed{5, true, element};
    ElementQuadratureOptions points = closed;
    points.closed_form_section = false;
    const ElementInternalForces by_points(length, section, *law, viscous, points);
    const ElementInternalForces in_closed_form(length, section, *law, viscous, closed);
    for (const ElementVector* r : {static_cast<const ElementVector*>(nullptr), &rate}) {
      const double old_time = time_per_call(by_points, e, r, calls);
      const double new_time = time_per_call(in_closed_form, e, r, calls);
      std::printf("%-14s %-10s %14.2f %14.2f %8.2f\n", to_string(element), r ? "on" : "off", old_time, new_time,
                  new_time / old_time);
    }
  }
  return 0;
}

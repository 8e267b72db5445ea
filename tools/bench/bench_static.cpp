// Static solve of the tank pipe (gravity, buoyancy, a uniform side load) at
// 30, 300 and 3000 elements, for the elastic-line and the continuum element:
// time per element per Newton iteration and the ratios between the meshes
// and the elements, measured in this one run.
//   build/bench_static [repeats]
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "ancfit/model/assembly.hpp"
#include "ancfit/case/case.hpp"
#include "ancfit/model/model.hpp"
#include "ancfit/solvers/steady_solver.hpp"

using namespace ancfit;

namespace {

Case tank_case(int elements, ElementFormulation element) {
  Case c;
  c.name = "bench-static";
  c.pipe = PipeSpec{3.155, 0.01905, 0.01588, 2160.0, true};
  c.material.model = MaterialModel::MooneyRivlin;
  const SmallStrainModuli m = moduli_from_youngs_poisson(0.640e9, 0.46);
  c.material.c10 = 0.35 * m.shear;
  c.material.c01 = 0.15 * m.shear;
  c.material.bulk_modulus = m.bulk;
  c.environment = EnvironmentSpec{9.81, 1000.0, 0.0, 0.26};
  c.boundary = {EndCondition::Clamped, EndCondition::Guided};
  LoadSpec side;
  side.kind = LoadKind::Distributed;
  side.force = {0.5, 0.0, 0.0};  // N/m, of the order of the tank's drag
  side.s_from = 0.26;
  side.s_to = 3.155;
  c.loads = {side};
  c.mesh.elements = elements;
  c.mesh.element = element;
  return c;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::atoi(argv[1]) : 5;
  double continuum_assembly[3] = {0.0, 0.0, 0.0};
  for (ElementFormulation element : {ElementFormulation::Continuum, ElementFormulation::ElasticLine}) {
    std::printf("\n%s element\n", to_string(element));
    std::printf("%8s %6s %12s %14s %16s %16s\n", "elements", "iters", "solve [ms]", "assembly [ms]",
                "per elem-iter [us]", "assembly/elem [us]");
    double base_per_element = 0.0, base_assembly = 0.0;
    int row = 0;
    for (int elements : {30, 300, 3000}) {
      const Case c = tank_case(elements, element);
      const Model model(c);
      double best_solve = 1e300;
      int iterations = 0;
      for (int r = 0; r < repeats; ++r) {
        const auto start = std::chrono::steady_clock::now();
        const SteadySolution s = solve_steady(model, SteadyOptions{});
        best_solve = std::min(best_solve, seconds_since(start));
        iterations = s.iterations;
      }
      // One residual + Jacobian assembly alone.
      Assembler assembler(model);
      Eigen::VectorXd e = model.prescribed_state(0.0), residual;
      Eigen::SparseMatrix<double> jacobian = assembler.pattern();
      double best_assembly = 1e300;
      for (int r = 0; r < repeats; ++r) {
        const auto start = std::chrono::steady_clock::now();
        assembler.steady(e, LoadLevel{}, residual, &jacobian);
        best_assembly = std::min(best_assembly, seconds_since(start));
      }
      const double per_element_iteration = best_solve / (elements * std::max(iterations, 1));
      const double assembly_per_element = best_assembly / elements;
      if (elements == 30) base_per_element = per_element_iteration, base_assembly = assembly_per_element;
      if (element == ElementFormulation::Continuum) continuum_assembly[row] = assembly_per_element;
      std::printf(
          "%8d %6d %12.3f %14.3f %16.3f %16.3f   ratio to 30: %.2f (solve), %.2f (assembly)"
          "; assembly vs continuum %.2f\n",
          elements, iterations, 1e3 * best_solve, 1e3 * best_assembly, 1e6 * per_element_iteration,
          1e6 * assembly_per_element, per_element_iteration / base_per_element, assembly_per_element / base_assembly,
          assembly_per_element / continuum_assembly[row]);
      ++row;
    }
  }
  return 0;
}

// Issue 3 benchmarks, measured in one run:
//  1. steady solve vs transient run to steady state on the same tank mesh
//     (the 250 rpm case of Table 5.2), their ratio and profile difference;
//  2. steady solves of the full-scale 1423 m pipe at 30 and 2846 elements.
//   build/bench_dynamics [tank_elements]
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "ancfit/case/case_io.hpp"
#include "ancfit/model/model.hpp"
#include "ancfit/solvers/steady_solver.hpp"
#include "ancfit/solvers/transient_solver.hpp"

using namespace ancfit;

namespace {
double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}
}  // namespace

int main(int argc, char** argv) {
  const std::string source = ANCFIT_SOURCE_DIR;
  const int tank_elements = argc > 1 ? std::atoi(argv[1]) : 10;
  const Case tank = read_case(source + "/experiments/osaka/table52_250rpm.toml",
                              {"mesh.elements=" + std::to_string(tank_elements), "transient.ramp_time=1.0"});
  const Model tank_model(tank);
  auto start = std::chrono::steady_clock::now();
  SteadySolution steady;
  const int repeats = 5;
  for (int r = 0; r < repeats; ++r) steady = solve_steady(tank_model, SteadyOptions{});
  const double steady_time = seconds_since(start) / repeats;
  start = std::chrono::steady_clock::now();
  const TransientResult transient = run_transient(tank_model, TransientOptions::from_case(tank));
  const double transient_time = seconds_since(start);
  double worst = 0.0, peak = 0.0;
  for (int node = 0; node <= tank_elements; ++node) {
    worst = std::max(
        worst,
        (transient.averaged_coordinates.segment<3>(12 * node) - steady.coordinates.segment<3>(12 * node)).norm());
    peak = std::max(peak, steady.coordinates.segment<2>(12 * node).norm());
  }
  std::printf("tank 250 rpm, %d elements\n", tank_elements);
  std::printf("  steady:    %8.4f s  (%d Newton iterations)\n", steady_time, steady.iterations);
  std::printf("  transient: %8.4f s  (%d steps, %.3f s simulated, settled %s, %d Newton iterations)\n", transient_time,
              transient.steps, transient.time, transient.settled ? "yes" : "no", transient.newton_iterations);
  std::printf("  ratio transient / steady: %.0f x;  profile difference %.3g %% of the peak %.4g m\n",
              transient_time / steady_time, 100.0 * worst / peak, peak);

  std::fflush(stdout);
  // Full scale: as shipped (xi = 0.05) and without internal damping, whose
  // twist makes the damped path long (docs/model-notes.md).
  for (const char* damping : {"damping.ratio=0.05", "damping.ratio=0"})
    for (int elements : {30, 2846}) {  // 30: the shipped mesh (experiments/README.md)
      const Case full = read_case(source + "/experiments/fullscale/fullscale_1423m.toml",
                                  {"mesh.elements=" + std::to_string(elements), damping});
      const Model model(full);
      start = std::chrono::steady_clock::now();
      SteadySolution s;
      try {
        s = solve_steady(model, SteadyOptions{});
      } catch (const std::exception& error) {
        std::printf("full scale 1423 m, %4d elements, %s: FAILED after %.3f s: %s\n", elements, damping,
                    seconds_since(start), error.what());
        std::fflush(stdout);
        continue;
      }
      const double t = seconds_since(start);
      double max_x = 0.0, max_y = 0.0;
      for (int node = 0; node <= elements; ++node) {
        max_x = std::max(max_x, std::abs(s.coordinates(12 * node)));
        max_y = std::max(max_y, std::abs(s.coordinates(12 * node + 1)));
      }
      std::printf(
          "full scale 1423 m, %4d elements, %s: %8.3f s, %d Newton iterations, %d load steps; "
          "max |x| %.4g m, max |y| %.4g m\n",
          elements, damping, t, s.iterations, s.load_steps, max_x, max_y);
      std::fflush(stdout);
    }
  return 0;
}

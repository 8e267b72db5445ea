// The steady solver's Newton update on Mattiasson's elastica (a cantilever
// under a tip load P L^2 / EI = 5 and 10, the elastic-line element): Newton
// iterations, load steps and wall time of the linear update (the earlier
// solver, the baseline) beside the turning one, in this one run.
//   build/bench_newton_update [repeats] [--verbose]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "ancfit/case/case.hpp"
#include "ancfit/model/model.hpp"
#include "ancfit/solvers/steady_solver.hpp"
#include "../../tests/support.hpp"

using namespace ancfit;

namespace {

constexpr double kYoungs = 0.640e9;

Case elastica(int elements, double load) {
  Case c = test::bare_pipe(elements, 0.3);
  c.mesh.element = ElementFormulation::ElasticLine;
  const double length = c.pipe.length, ei = kYoungs * test::second_moment(c);
  LoadSpec tip;
  tip.kind = LoadKind::Point;
  tip.s = length;
  tip.force = {load * ei / (length * length), 0.0, 0.0};
  c.loads = {tip};
  return c;
}

struct Run {
  double seconds = 1e300;
  int iterations = 0, load_steps = 0;
  double tip_w = 0.0;
};

Run run(const Case& c, NewtonUpdate update, int repeats, bool verbose) {
  const Model model(c);
  SteadyOptions options;
  options.newton_update = update;
  options.verbose = verbose;
  Run best;
  for (int r = 0; r < repeats; ++r) {
    const auto start = std::chrono::steady_clock::now();
    const SteadySolution s = solve_steady(model, options);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (seconds < best.seconds) best.seconds = seconds;
    best.iterations = s.iterations;
    best.load_steps = s.load_steps;
    best.tip_w = s.coordinates(12 * c.mesh.elements) / c.pipe.length;
    options.verbose = false;
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 5;
  bool verbose = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--verbose") == 0)
      verbose = true;
    else
      repeats = std::atoi(argv[i]);
  }
  std::printf("Mattiasson elastica, elastic-line element, best of %d: linear vs turning Newton updates\n", repeats);
  std::printf("%7s %9s | %6s %6s %9s | %6s %6s %9s | %7s %7s %12s\n", "PL2/EI", "elements", "iters", "steps", "ms",
              "iters", "steps", "ms", "iters/", "time/", "|dw|/L");
  for (double load : {5.0, 10.0})
    for (int elements : {12, 24}) {
      const Case c = elastica(elements, load);
      const Run linear = run(c, NewtonUpdate::Linear, repeats, verbose);
      const Run turning = run(c, NewtonUpdate::Turning, repeats, verbose);
      std::printf("%7.0f %9d | %6d %6d %9.2f | %6d %6d %9.2f | %7.2f %7.2f %12.2e\n", load, elements, linear.iterations,
                  linear.load_steps, 1e3 * linear.seconds, turning.iterations, turning.load_steps,
                  1e3 * turning.seconds, double(turning.iterations) / linear.iterations,
                  turning.seconds / linear.seconds, std::abs(turning.tip_w - linear.tip_w));
    }
  return 0;
}

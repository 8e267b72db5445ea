// The 30-element tank steady solve (experiments/osaka/table52_250rpm.toml),
// the issue-12 targets: warm (as in a fit: a new point near the last, warm
// started; ForwardModel) and cold (a new Model, from the straight pipe), for
// the linear and the turning Newton update, measured in this one run (best
// and median of the repeats).  The whole process: tools/bench/time_simulate.sh.
//   build/bench_tank_solve [repeats]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "ancfit/case/case_io.hpp"
#include "ancfit/problem/forward_model.hpp"
#include "ancfit/model/model.hpp"
#include "ancfit/solvers/steady_solver.hpp"

using namespace ancfit;

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

struct Stats {
  double best, median;
};
Stats stats(std::vector<double> t) {
  std::sort(t.begin(), t.end());
  return {t.front(), t[t.size() / 2]};
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::atoi(argv[1]) : 15;
  Case base = read_case(std::string(ANCFIT_SOURCE_DIR) + "/experiments/osaka/table52_250rpm.toml");
  std::printf("30-element tank case, %d repeats: milliseconds (best / median), Newton iterations\n", repeats);
  std::printf("%8s | %15s %6s | %15s %6s\n", "update", "cold ms", "iters", "warm ms", "iters");
  for (NewtonUpdate update : {NewtonUpdate::Linear, NewtonUpdate::Turning}) {
    Case c = base;
    c.solver.newton_update = update;
    std::vector<double> cold, warm;
    int cold_iterations = 0;
    for (int r = 0; r < repeats; ++r) {
      const auto start = std::chrono::steady_clock::now();
      const Model model(c);
      const SteadySolution s = solve_steady(model, SteadyOptions::from_case(c));
      cold.push_back(seconds_since(start));
      cold_iterations = s.iterations;
    }
    std::vector<MarkerLocation> markers;
    for (int k = 1; k <= 28; ++k) markers.push_back({0.1 * k, {}});
    const ForwardModel forward(c, {"hydro.fy_scale"}, markers);
    std::vector<double> values = {1.7};
    forward.evaluate(values, false);
    int warm_iterations = 0;
    for (int r = 0; r < repeats; ++r) {
      values[0] += 1e-3;  // a new point near the last, as in a fit
      const auto start = std::chrono::steady_clock::now();
      const ForwardEvaluation e = forward.evaluate(values, false);
      warm.push_back(seconds_since(start));
      warm_iterations = e.newton_iterations;
    }
    const Stats a = stats(cold), b = stats(warm);
    std::printf("%8s | %6.2f / %6.2f %6d | %6.2f / %6.2f %6d\n", update == NewtonUpdate::Linear ? "linear" : "turning",
                1e3 * a.best, 1e3 * a.median, cold_iterations, 1e3 * b.best, 1e3 * b.median, warm_iterations);
  }
  return 0;
}

// Issue 4 benchmarks, measured in one run:
//  1. cost of the exact Jacobian of all parameters in forward solves
//     (evaluate with derivatives minus without, over a warm-started solve);
//  2. wall time of the demo fit (fits/demo.toml, 3 parameters, 3 runs);
//  3. coverage: over R seeded twin experiments, how often the 95 % interval
//     of each parameter contains the truth.
//   build/bench_fit [replicates]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "ancfit/case/case_io.hpp"
#include "ancfit/fit/fit.hpp"
#include "ancfit/problem/fit_spec.hpp"
#include "ancfit/problem/synthetic.hpp"

using namespace ancfit;
namespace fs = std::filesystem;

namespace {
double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}
}  // namespace

int main(int argc, char** argv) {
  const std::string source = ANCFIT_SOURCE_DIR;
  const int replicates = argc > 1 ? std::atoi(argv[1]) : 20;

  // 1. Jacobian cost on the 250 rpm demo case (30 elements).
  const Case c = read_case(source + "/experiments/osaka/table52_250rpm.toml");
  std::vector<MarkerLocation> markers;
  for (int k = 1; k <= 28; ++k) markers.push_back({0.1 * k, {}});
  const std::vector<std::string> names = {"hydro.fy_scale", "damping.ratio", "bottom_reaction.nr_percent"};
  const ForwardModel model(c, names, markers);
  std::vector<double> values = {1.7, 0.021, 21.0};
  model.evaluate(values, false);  // warm up
  const int repeats = 10;
  double plain = 0.0, with_jacobian = 0.0;
  for (int r = 0; r < repeats; ++r) {
    values[0] += 1e-3;  // a new point each time, as in a fit (warm start from the last)
    auto start = std::chrono::steady_clock::now();
    model.evaluate(values, false);
    plain += seconds_since(start);
    values[0] += 1e-3;
    start = std::chrono::steady_clock::now();
    model.evaluate(values, true);
    with_jacobian += seconds_since(start);
  }
  plain /= repeats;
  with_jacobian /= repeats;
  const double cold_start = [&] {
    const ForwardModel fresh(c, names, markers);
    const auto start = std::chrono::steady_clock::now();
    fresh.evaluate(values, false);
    return seconds_since(start);
  }();
  std::printf(
      "forward solve (warm start) %.4f s, cold %.4f s; with the exact Jacobian of %zu "
      "parameters %.4f s: the Jacobian costs %.2f warm forward solves (%.2f cold)\n",
      plain, cold_start, names.size(), with_jacobian, (with_jacobian - plain) / plain,
      (with_jacobian - plain) / cold_start);

  // 2. The demo fit.
  {
    const FitProblem problem(read_fit_spec(source + "/fits/demo.toml"));
    FitOptions options;
    options.quiet = true;
    const auto start = std::chrono::steady_clock::now();
    const FitResult result = run_fit(problem, options);
    std::printf("demo fit: %.2f s, %d iterations, objective %.4g, estimates", seconds_since(start),
                result.best.iterations, result.best.objective);
    for (int j = 0; j < problem.num_parameters(); ++j)
      std::printf(" %s = %.5g +- %.2g", problem.parameters()[j].name.c_str(), result.best.values[j],
                  result.uncertainty.std_error(j));
    std::printf("\n");
    std::fflush(stdout);
  }

  // 3. Coverage of the 95 % intervals over seeded twin experiments.
  const fs::path dir = fs::temp_directory_path() / "ancfit-bench-coverage";
  fs::create_directories(dir);
  const std::vector<std::string> truth = {"hydro.fy_scale=1.75", "damping.ratio=0.02",
                                          "bottom_reaction.nr_percent=22.5", "mesh.elements=10"};
  const double true_values[] = {1.75, 0.02, 22.5};
  int covered[3] = {0, 0, 0};
  const auto start = std::chrono::steady_clock::now();
  for (int r = 0; r < replicates; ++r) {
    std::string fit = "name = \"coverage\"\n";
    for (int rpm : {200, 250, 300}) {
      const std::string file = source + "/experiments/osaka/table52_" + std::to_string(rpm) + "rpm.toml";
      const TankRun run = synthesize_run(read_case(file, truth), 0.0015, 1000u * r + rpm, truth);
      const fs::path data = dir / ("run_" + std::to_string(rpm) + ".csv");
      write_tank_run(run, data);
      fit += "[[case]]\nfile = \"" + file + "\"\ndata = \"" + data.string() +
             "\"\nset = [\"mesh.elements=10\", \"damping.ratio=0.02\", \"bottom_reaction.nr_percent=22.5\"]\n";
    }
    fit +=
        "[[parameter]]\nname = \"hydro.fy_scale\"\ninitial = 1.0\nlower = 0.5\nupper = 3.0\n"
        "[[parameter]]\nname = \"damping.ratio\"\ninitial = 0.05\nlower = 0.001\nupper = 0.2\ntransform = \"log\"\n"
        "[[parameter]]\nname = \"bottom_reaction.nr_percent\"\ninitial = 10.0\nlower = 0.0\nupper = 60.0\n";
    std::FILE* f = std::fopen((dir / "fit.toml").c_str(), "w");
    std::fputs(fit.c_str(), f);
    std::fclose(f);
    const FitProblem problem(read_fit_spec(dir / "fit.toml"));
    FitOptions options;
    options.quiet = true;
    const FitResult result = run_fit(problem, options);
    for (int j = 0; j < 3; ++j)
      if (result.uncertainty.ci95[j][0] <= true_values[j] && true_values[j] <= result.uncertainty.ci95[j][1])
        ++covered[j];
  }
  std::printf("coverage of the 95 %% intervals over %d replicates (%.1f s): fy_scale %d/%d, xi %d/%d, NR %d/%d\n",
              replicates, seconds_since(start), covered[0], replicates, covered[1], replicates, covered[2], replicates);
  fs::remove_all(dir);
  return 0;
}

// The demo fit (fits/demo.toml) at equal accuracy with the two elements: the
// mesh each needs for 0.1 % of the converged tank peaks (docs/element.md:
// continuum 60 elements, -0.095 %; elastic line 16, -0.041 %), and the fit's
// wall time and estimates on it, measured in this one run.  Also the fit on
// the shipped default (30 elastic-line elements).
//   build/bench_demo_accuracy
#include <chrono>
#include <cstdio>

#include "ancfit/fit/fit.hpp"
#include "ancfit/problem/fit_spec.hpp"

using namespace ancfit;

int main() {
  struct Variant {
    const char* label;
    std::vector<std::string> overrides;
  };
  const std::vector<Variant> variants = {
      {"continuum, 60 elements", {"mesh.element=continuum", "mesh.elements=60"}},
      {"elastic line, 16 elements", {"mesh.elements=16"}},
      {"elastic line, 30 elements (default)", {}},
  };
  double reference_time = 0.0;
  for (const Variant& v : variants) {
    FitSpec spec = read_fit_spec(std::string(ANCFIT_SOURCE_DIR) + "/fits/demo.toml");
    for (auto& c : spec.cases) c.overrides.insert(c.overrides.end(), v.overrides.begin(), v.overrides.end());
    const FitProblem problem(spec);
    FitOptions options;
    options.quiet = true;
    const auto start = std::chrono::steady_clock::now();
    const FitResult result = run_fit(problem, options);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (reference_time == 0.0) reference_time = seconds;
    double worst_mesh = 0.0;
    for (const auto& m : result.mesh_error) worst_mesh = std::max(worst_mesh, m.max_sigma);
    std::printf(
        "%-38s %7.3f s (%.2f x the first)  fy %.4f +- %.4f  xi %.5f +- %.5f  NR %.2f +- %.2f"
        "  mesh error <= %.3g sigma\n",
        v.label, seconds, seconds / reference_time, result.best.values[0], result.uncertainty.std_error(0),
        result.best.values[1], result.uncertainty.std_error(1), result.best.values[2], result.uncertainty.std_error(2),
        worst_mesh);
  }
  return 0;
}

// The steady solver's internal-damping stage by natural-parameter steps
// (solver.damping_path = "natural") beside pseudo-arclength ("arclength",
// the default), one case and mesh after the other in one run: Newton
// iterations, continuation steps, arclength points and turning points, wall
// time and the end point (max |x|, max |y| of the centreline), or why a path
// stopped.  Issue 12 items 2 and 6.
//   build/bench_damping_path [CASE.toml] [--elements N ...] [--set KEY=VALUE ...]
// Defaults: experiments/fullscale/fullscale_1423m.toml at 30, 60, 120 and
// 2846 elements.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "ancfit/case/case_io.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/solvers/simulate.hpp"
#include "ancfit/solvers/summary.hpp"

using namespace ancfit;

int main(int argc, char** argv) {
  std::string file = std::string(ANCFIT_SOURCE_DIR) + "/experiments/fullscale/fullscale_1423m.toml";
  std::vector<int> meshes;
  std::vector<std::string> overrides;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--elements") == 0 && i + 1 < argc)
      meshes.push_back(std::atoi(argv[++i]));
    else if (std::strcmp(argv[i], "--set") == 0 && i + 1 < argc)
      overrides.push_back(argv[++i]);
    else
      file = argv[i];
  }
  if (meshes.empty()) meshes = {30, 60, 120, 2846};
  std::printf("# %s\n", file.c_str());
  std::printf("%8s %10s | %6s %6s %6s %5s %9s | %10s %10s | %s\n", "elements", "path", "iters", "steps", "points",
              "folds", "wall s", "max|x| m", "max|y| m", "");
  for (int elements : meshes) {
    for (const char* path : {"natural", "arclength"}) {
      std::vector<std::string> settings = overrides;
      settings.push_back("mesh.elements=" + std::to_string(elements));
      settings.push_back(std::string("solver.damping_path=") + path);
      const Case c = read_case(file, settings);
      const auto begin = std::chrono::steady_clock::now();
      try {
        const SimulationSummary s = summarize(simulate(c));
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
        std::printf("%8d %10s | %6d %6d %6d %5d %9.3f | %10.4f %10.4f |\n", elements, path, s.iterations, s.load_steps,
                    s.path_points, s.turning_points, seconds, s.max_abs_x, s.max_abs_y);
      } catch (const SolverError& error) {
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
        std::printf("%8d %10s | failed after %.3f s: %s\n", elements, path, seconds, error.what());
      }
      std::fflush(stdout);
    }
  }
  return 0;
}

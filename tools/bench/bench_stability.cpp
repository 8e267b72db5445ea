// The eigenvalue stability check (solvers/modal_stability.hpp) on one case at
// several meshes, in one run: the steady solve, then every root densely
// (LAPACK dgeev, where the mesh allows) beside the slowest roots by
// shift-invert Arnoldi (Spectra), with their wall times, ratio, verdicts,
// rightmost root and coverage.
//   build/bench_stability [CASE.toml] [--elements N ...] [--roots K] [--set KEY=VALUE ...]
// Defaults: experiments/fullscale/fullscale_1423m.toml at 30, 60, 300 and
// 2846 elements, 40 slowest roots; dense up to 1424 free coordinates.
#include <chrono>
#include <complex>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "ancfit/case/case_io.hpp"
#include "ancfit/model/model.hpp"
#include "ancfit/solvers/modal_stability.hpp"
#include "ancfit/solvers/steady_solver.hpp"

using namespace ancfit;

namespace {

double seconds_since(std::chrono::steady_clock::time_point begin) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
}

void print(const char* how, const ModalStability& m, double seconds) {
  if (!m.computed) {
    std::printf("  %-8s not computed: %s\n", how, m.reason.c_str());
    return;
  }
  const std::complex<double> r = m.rightmost.empty() ? 0.0 : m.rightmost.front();
  std::printf(
      "  %-8s %5d roots in %8.3f s: %-8s (%d with Re > 0), rightmost %.6g %+.6gi, coverage %.4g 1/s, "
      "backward error %.2g\n",
      how, m.roots, seconds, m.verdict.c_str(), m.unstable_eigenvalues, r.real(), r.imag(), m.coverage,
      m.backward_error);
}

}  // namespace

int main(int argc, char** argv) {
  std::string file = std::string(ANCFIT_SOURCE_DIR) + "/experiments/fullscale/fullscale_1423m.toml";
  std::vector<int> meshes;
  std::vector<std::string> overrides;
  int roots = 40;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--elements") == 0 && i + 1 < argc)
      meshes.push_back(std::atoi(argv[++i]));
    else if (std::strcmp(argv[i], "--roots") == 0 && i + 1 < argc)
      roots = std::atoi(argv[++i]);
    else if (std::strcmp(argv[i], "--set") == 0 && i + 1 < argc)
      overrides.push_back(argv[++i]);
    else
      file = argv[i];
  }
  if (meshes.empty()) meshes = {30, 60, 300, 2846};
  std::printf("# %s, %d slowest roots by Arnoldi\n", file.c_str(), roots);
  for (int elements : meshes) {
    std::vector<std::string> settings = overrides;
    settings.push_back("mesh.elements=" + std::to_string(elements));
    const Case c = read_case(file, settings);
    const Model model(c);
    auto begin = std::chrono::steady_clock::now();
    const Eigen::VectorXd steady = SteadySolver(model, SteadyOptions::from_case(c)).solve().coordinates;
    std::printf("%d elements (%d free coordinates): steady solve %.3f s\n", elements, model.constraints().num_free(),
                seconds_since(begin));
    double dense_seconds = 0.0;
    if (model.constraints().num_free() <= 1424) {
      begin = std::chrono::steady_clock::now();
      const ModalStability dense = relative_equilibrium_stability(model, steady, {.max_dense_coordinates = 1424});
      dense_seconds = seconds_since(begin);
      print("dense", dense, dense_seconds);
    }
    begin = std::chrono::steady_clock::now();
    const ModalStability arnoldi =
        relative_equilibrium_stability(model, steady, {.max_dense_coordinates = 0, .slowest_roots = roots});
    const double arnoldi_seconds = seconds_since(begin);
    print("arnoldi", arnoldi, arnoldi_seconds);
    if (dense_seconds > 0.0) std::printf("  dense / arnoldi time: %.1f\n", dense_seconds / arnoldi_seconds);
    std::fflush(stdout);
  }
  return 0;
}

// Element assembly on one thread vs all cores, measured in one run: one
// residual + Jacobian of the steady problem of the 1423 m pipe (xi = 0.05,
// spin, current), and one residual alone (the force-only assembly of the
// arclength stage's R_lambda), interleaved repeats, median times and ratios.
//   build/bench_assembly [elements]   (default 2846)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

#include "ancfit/model/assembly.hpp"
#include "ancfit/case/case_io.hpp"
#include "ancfit/model/model.hpp"

using namespace ancfit;

int main(int argc, char** argv) {
  const int elements = argc > 1 ? std::atoi(argv[1]) : 2846;
  const Case c = read_case(std::string(ANCFIT_SOURCE_DIR) + "/experiments/fullscale/fullscale_1423m.toml",
                           {"mesh.elements=" + std::to_string(elements)});
  const Model model(c);
  Eigen::VectorXd e = model.state_at_phase(0.3);
  for (Eigen::Index node = 0; node < e.size() / 12; ++node)  // a bent state
    e(12 * node) += 10.0 * std::sin(3.0 * static_cast<double>(node) / static_cast<double>(elements));
  const Assembler one(model, true, 1), all(model, true, 0);
  Eigen::VectorXd residual;
  Eigen::SparseMatrix<double> jacobian = one.pattern();
  for (const bool with_jacobian : {true, false}) {
    std::vector<double> t_one, t_all;
    for (int repeat = 0; repeat < 7; ++repeat) {
      for (const Assembler* assembler : {&one, &all}) {
        const auto start = std::chrono::steady_clock::now();
        assembler->steady(e, LoadLevel{}, residual, with_jacobian ? &jacobian : nullptr);
        const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        (assembler == &one ? t_one : t_all).push_back(t);
      }
    }
    std::sort(t_one.begin(), t_one.end());
    std::sort(t_all.begin(), t_all.end());
    const double median_one = t_one[t_one.size() / 2], median_all = t_all[t_all.size() / 2];
    std::printf(
        "1423 m pipe, %d elements, damped steady residual%s: one thread %.1f ms, "
        "%u threads %.1f ms: %.2f x\n",
        elements, with_jacobian ? " + Jacobian" : " alone", 1e3 * median_one,
        std::max(1u, std::thread::hardware_concurrency()), 1e3 * median_all, median_one / median_all);
  }
  return 0;
}

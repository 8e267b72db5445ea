// Issue 12 item 4, measured in one run: the Sobol example of
// fits/sensitivity_250rpm.toml (5 parameters, 30 elements) with every run
// from a cold start, then warm-started (warm_samples.hpp), and how far the
// indices moved.  Then the warm study on one thread, which must give
// bitwise the same indices.
//   build/bench_study [samples = 128] [threads = 2] [--no-single]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "ancfit/sensitivity/sensitivity_study.hpp"

using namespace ancfit;

namespace {

// Largest |a - b| over the index tables, less the s_at_max_* rows (grid
// values that jump) and NaN where both are NaN.
double largest_difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, bool grid_rows) {
  double d = 0.0;
  for (Eigen::Index o = 0; o < a.rows(); ++o) {
    if ((o == 2 || o == 3) != grid_rows) continue;
    for (Eigen::Index p = 0; p < a.cols(); ++p) {
      const double x = a(o, p), y = b(o, p);
      if (std::isnan(x) && std::isnan(y)) continue;
      d = std::max(d, std::isfinite(x - y) ? std::abs(x - y) : INFINITY);
    }
  }
  return d;
}

bool bitwise_equal(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string source = ANCFIT_SOURCE_DIR;
  const int samples = argc > 1 ? std::atoi(argv[1]) : 128;
  const int threads = argc > 2 ? std::atoi(argv[2]) : 2;
  const bool single = !(argc > 3 && std::strcmp(argv[3], "--no-single") == 0);
  const SensitivityStudy study = make_study(source + "/fits/sensitivity_250rpm.toml", {}, {}, "");
  SobolOptions options;
  options.base_samples = samples;
  options.seed = 1;
  options.bootstrap = 500;
  auto run = [&](int t, bool warm) {
    StudyRunOptions o;
    o.threads = t;
    o.progress = false;
    o.warm_start = warm;
    return run_sobol(study, options, o);
  };
  std::printf("sobol, N = %d, %d parameters, %d elements\n", samples, static_cast<int>(study.parameters().size()),
              study.base().mesh.elements);
  const SobolStudy cold = run(threads, false);
  std::printf("cold: %d runs, %zu failed, %.2f s on %d thread(s) (%.1f ms a run)\n", cold.runs, cold.failures.size(),
              cold.wall_time_s, threads, 1e3 * cold.wall_time_s * threads / cold.runs);
  const SobolStudy warm = run(threads, true);
  std::printf("warm: %d runs, %zu failed, %.2f s on %d thread(s) (%.1f ms a run); warm / cold = %.3f\n", warm.runs,
              warm.failures.size(), warm.wall_time_s, threads, 1e3 * warm.wall_time_s * threads / warm.runs,
              warm.wall_time_s / cold.wall_time_s);

  double outputs = 0.0;
  for (std::size_t r = 0; r < warm.outputs.size(); ++r)
    for (std::size_t o = 0; o < warm.outputs[r].size() && r < cold.outputs.size(); ++o) {
      if (o == 2 || o == 3 || cold.outputs[r].empty()) continue;
      const double scale = std::max(std::abs(cold.outputs[r][o]), 1e-3);
      outputs = std::max(outputs, std::abs(warm.outputs[r][o] - cold.outputs[r][o]) / scale);
    }
  std::printf(
      "warm vs cold: outputs %.3g relative (max(|y|, 1e-3)), S1 %.3g, ST %.3g, S1_conf %.3g, ST_conf %.3g;"
      " the s_at_max_* rows: S1 %.3g, ST %.3g\n",
      outputs, largest_difference(warm.indices.S1, cold.indices.S1, false),
      largest_difference(warm.indices.ST, cold.indices.ST, false),
      largest_difference(warm.indices.S1_conf, cold.indices.S1_conf, false),
      largest_difference(warm.indices.ST_conf, cold.indices.ST_conf, false),
      largest_difference(warm.indices.S1, cold.indices.S1, true),
      largest_difference(warm.indices.ST, cold.indices.ST, true));
  if (!single) return 0;
  const SobolStudy one = run(1, true);
  const bool same = one.outputs == warm.outputs && bitwise_equal(one.indices.S1, warm.indices.S1) &&
                    bitwise_equal(one.indices.ST, warm.indices.ST) &&
                    bitwise_equal(one.indices.S1_conf, warm.indices.S1_conf) &&
                    bitwise_equal(one.indices.ST_conf, warm.indices.ST_conf);
  std::printf("warm on 1 thread: %.2f s; outputs and indices bitwise those on %d: %s\n", one.wall_time_s, threads,
              same ? "yes" : "NO");
  return same ? 0 : 1;
}

// Issue 11 part 1 benchmark: the posterior of the demo fit (fits/demo.toml,
// fy_scale, xi and NR over three tank runs) by the ensemble sampler.
//   build/bench_posterior [steps] [walkers] [threads] [out_dir]
// Prints the wall time of the fit and of the sampling, the cost per log
// posterior evaluation (three forward solves warm-started from the
// optimum), acceptance, tau, ESS and R-hat per parameter, the posterior
// against the linearized intervals, and the steps ESS >= 1000 would need.
// With out_dir, writes the posterior files there (plots included).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "ancfit/problem/fit_problem.hpp"
#include "ancfit/problem/fit_spec.hpp"
#include "ancfit/fit/posterior.hpp"

using namespace ancfit;

int main(int argc, char** argv) {
  const std::string source = ANCFIT_SOURCE_DIR;
  PosteriorOptions options;
  options.steps = argc > 1 ? std::atol(argv[1]) : 3000;
  options.walkers = argc > 2 ? std::atoi(argv[2]) : 12;
  options.threads = argc > 3 ? std::atoi(argv[3]) : 2;
  options.burn_in = options.steps / 10;
  options.predictive_samples = argc > 4 ? 100 : 0;
  const FitSpec spec = read_fit_spec(source + "/fits/demo.toml");
  const FitProblem problem(spec);
  const auto start = std::chrono::steady_clock::now();
  const PosteriorResult r = run_posterior(problem, options);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double fit_s = r.fit.wall_time_s;
  const long evaluations = r.completed * r.walkers;
  const double sampling_s = total - fit_s;
  std::printf(
      "demo posterior: %d walkers x %ld iterations (burn-in %ld) on %d threads: %.1f s (fit %.2f s, "
      "sampling and bands %.1f s)\n",
      r.walkers, r.completed, r.burn_in, options.threads, total, fit_s, sampling_s);
  std::printf("  %ld log-posterior evaluations: %.2f ms each of wall time on %d threads (%.2f ms of one thread)\n",
              evaluations, 1e3 * sampling_s / double(evaluations), options.threads,
              1e3 * sampling_s * options.threads / double(evaluations));
  std::printf("  acceptance %.3f, failed solves %ld, %s\n", r.acceptance, r.failed_evaluations,
              r.trusted ? "trusted" : "too short to trust");
  double worst_tau = 0.0, least_ess = 1e300;
  for (const PosteriorParameter& p : r.parameters) {
    std::printf(
        "  %-28s mean %.6g sd %.4g 95%% [%.6g, %.6g] | linearized %.6g SE %.4g [%.6g, %.6g] | "
        "tau %.1f ESS %.0f R-hat %.4f\n",
        p.label.c_str(), p.mean, p.sd, p.credible95[0], p.credible95[1], p.estimate, p.std_error, p.ci95[0], p.ci95[1],
        p.tau, p.ess, p.rhat);
    worst_tau = std::max(worst_tau, p.tau);
    least_ess = std::min(least_ess, p.ess);
  }
  const double kept_needed = 1000.0 * worst_tau / r.walkers;
  const double steps_needed = kept_needed / 0.9;  // burn-in steps/10
  std::printf(
      "  ESS >= 1000 for every parameter needs ~%.0f iterations of %d walkers (tau %.1f): ~%.0f s on "
      "%d threads at the measured cost\n",
      steps_needed, r.walkers, worst_tau, steps_needed * r.walkers * sampling_s / double(evaluations), options.threads);
  for (const std::string& w : r.warnings) std::printf("  - %s\n", w.c_str());
  if (argc > 4) write_posterior_outputs(problem, r, argv[4], true);
  return least_ess >= 1000.0 ? 0 : 1;
}

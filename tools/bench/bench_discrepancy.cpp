// The cost of honesty (issue 21): a plain fit of the misspecified twin
// (three runs, 30 elements, tests/twin_runs.hpp), the same fit with
// [discrepancy] model = "gp", and `validate` of each, measured in this one
// run, interleaved, median of the repeats; the ratios to the plain fit.
//   build/bench_discrepancy [repeats]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <vector>

#include "../../tests/twin_runs.hpp"
#include "ancfit/fit/fit.hpp"
#include "ancfit/fit/validation.hpp"

using namespace ancfit;

namespace {

double median(std::vector<double> t) {
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  const bool verbose = argc > 2;  // any second argument: the discrepancy fit's progress on stderr
  const test::TwinRuns twins(test::misspecified_truth());
  test::TempDir dir;
  const auto data = twins.write(dir, 1);
  const FitSpec plain =
      read_fit_spec(test::write_twin_fit(dir, "plain.toml", twins.truth(), data, test::demo_parameters()));
  const FitSpec gp = read_fit_spec(test::write_twin_fit(dir, "gp.toml", twins.truth(), data, test::demo_parameters(),
                                                        "[discrepancy]\nmodel = \"gp\"\n"));
  FitOptions fit_options;
  fit_options.quiet = true;
  ValidationOptions validation_options;
  validation_options.quiet = true;
  int rounds = 0;
  const std::vector<std::pair<const char*, std::function<void()>>> jobs = {
      {"fit", [&] { run_fit(FitProblem(plain), fit_options); }},
      {"fit, discrepancy",
       [&] {
         FitOptions o = fit_options;
         o.quiet = !verbose;
         rounds = run_fit(FitProblem(gp), o).discrepancy.rounds;
       }},
      {"validate", [&] { validate_fit(plain, validation_options); }},
      {"validate, discrepancy", [&] { validate_fit(gp, validation_options); }}};
  std::vector<std::vector<double>> times(jobs.size());
  for (int r = 0; r < repeats; ++r)
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      const auto start = std::chrono::steady_clock::now();
      jobs[j].second();
      times[j].push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
  std::printf(
      "misspecified twin, 3 runs x 29 markers, 30 elements, %d repeats (median; each includes building the "
      "problem)\n",
      repeats);
  const double base = median(times[0]);
  for (std::size_t j = 0; j < jobs.size(); ++j)
    std::printf("  %-24s %8.3f s   %5.2f x the plain fit\n", jobs[j].first, median(times[j]), median(times[j]) / base);
  std::printf("  (the discrepancy fit refits the parameters %d times after the first fit)\n", rounds);
  return 0;
}

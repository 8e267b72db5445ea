// A fit file carried through FitProblem construction: the checks across
// files (the cases and tank runs it names, the material tests, the
// parameters against the cases, the discrepancy against the data).  Placed
// in fits/ as in fuzz_fit_reader, so that the shipped files it names resolve.
#include "ancfit/case/case_io.hpp"
#include "ancfit/problem/fit_problem.hpp"
#include "ancfit/problem/fit_spec.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = ancfit::fuzz::as_file(data, size, "fits/fit.toml");
  return ancfit::fuzz::run_reader([&] {
    const ancfit::FitSpec spec = ancfit::read_fit_spec(path);
    // mesh.elements = "auto" solves the model many times (seconds): not a reader's work.
    for (const ancfit::FitCaseSpec& c : spec.cases)
      if (ancfit::read_case(c.file, c.overrides).mesh.auto_elements) return;
    const ancfit::FitProblem problem(spec);
  });
}

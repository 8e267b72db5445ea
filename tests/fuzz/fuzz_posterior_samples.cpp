// The posterior samples `design --posterior DIR` reads (fit/posterior_samples.hpp):
// DIR/chains.csv and, after a line "==> posterior.json <==" in the input,
// DIR/posterior.json (absent without that line).
#include "ancfit/fit/posterior_samples.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto directory = ancfit::fuzz::as_files(ancfit::fuzz::as_text(data, size), "posterior", "chains.csv",
                                                "\n==> posterior.json <==\n", "posterior.json");
  // The labels of fits/demo.toml's parameters; the second log-transformed.
  return ancfit::fuzz::run_reader([&] {
    ancfit::read_posterior_samples(directory, {"hydro.fy_scale", "damping.ratio"}, {false, true}, 20);
  });
}

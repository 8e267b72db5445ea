// The fit-specification reader on arbitrary text, placed in fits/ so that the
// shipped cases and tank runs it names resolve.
#include "ancfit/problem/fit_spec.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = ancfit::fuzz::as_file(data, size, "fits/fit.toml");
  return ancfit::fuzz::run_reader([&] { ancfit::read_fit_spec(path); });
}

// The CFD force-table reader on arbitrary bytes.
#include "ancfit/data/force_table_reader.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = ancfit::fuzz::as_file(data, size, "forces.csv");
  return ancfit::fuzz::run_reader([&] { ancfit::read_force_table(path); });
}

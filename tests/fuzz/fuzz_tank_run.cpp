// The tank-run CSV reader on arbitrary bytes.
#include <limits>

#include "ancfit/data/tank_data.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = ancfit::fuzz::as_file(data, size, "run.csv");
  return ancfit::fuzz::run_reader([&] {
    const ancfit::TankRun run = ancfit::read_tank_run(path);
    ancfit::check_tank_run_geometry(run, 0.0, std::numeric_limits<double>::infinity(), 0);
  });
}

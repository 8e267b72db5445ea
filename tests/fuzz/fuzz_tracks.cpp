// The raw marker tracks `ancfit average` reads (average_tracks, data/tank_data.hpp)
// on arbitrary bytes, averaged over the whole record and over a window.
#include <limits>

#include "ancfit/data/tank_data.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = ancfit::fuzz::as_file(data, size, "tracks.csv");
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  ancfit::fuzz::run_reader([&] { ancfit::average_tracks(path, -kInfinity, kInfinity); });
  return ancfit::fuzz::run_reader([&] { ancfit::average_tracks(path, 1.0, 2.0); });
}

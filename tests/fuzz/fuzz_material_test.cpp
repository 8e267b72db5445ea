// The material-test CSV reader (problem/material_test.hpp) on arbitrary
// bytes, with the kind left to the file and with a kind the file may contradict.
#include "ancfit/problem/material_test.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = ancfit::fuzz::as_file(data, size, "material.csv");
  ancfit::fuzz::run_reader([&] { ancfit::read_material_test(path, std::nullopt); });
  return ancfit::fuzz::run_reader([&] { ancfit::read_material_test(path, ancfit::HomogeneousTest::Equibiaxial); });
}

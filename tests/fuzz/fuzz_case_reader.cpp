// The case reader (TOML -> validated Case) on arbitrary text.
#include "ancfit/case/case_io.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = ancfit::fuzz::as_text(data, size);
  return ancfit::fuzz::run_reader([&] {
    const ancfit::Case c = ancfit::parse_case(text, ancfit::fuzz::work_directory() / "case.toml");
    // What was read must write back to a file that reads back.
    ancfit::parse_case(ancfit::case_to_toml(c), ancfit::fuzz::work_directory() / "copy.toml");
  });
}

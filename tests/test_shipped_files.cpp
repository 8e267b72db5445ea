// The shipped case and fit files: each reads, and none names a path on the
// machine it was written on (a clone elsewhere would cite nothing).
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "ancfit/case/case_io.hpp"

namespace fs = std::filesystem;

TEST_CASE("shipped case files read and cite no absolute machine path", "[shipped]") {
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(std::string(ANCFIT_SOURCE_DIR) + "/experiments")) {
    const auto& path = entry.path();
    if (path.extension() != ".toml" && path.extension() != ".md") continue;
    INFO(path.string());
    std::ifstream in(path);
    std::ostringstream text;
    text << in.rdbuf();
    CHECK(text.str().find("/work/") == std::string::npos);
    CHECK(text.str().find("/home/") == std::string::npos);
    if (path.extension() == ".toml") {
      CHECK_NOTHROW(ancfit::read_case(path));
      ++files;
    }
  }
  CHECK(files >= 8);
}

// Shared by the fuzz targets: the input as a file in a private directory,
// and the one exception a reader may throw on bad input.
//
// A reader passes when it returns or throws InputError; any other exception,
// a crash, a sanitizer report or an input over the time limit is a finding.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "ancfit/general/errors.hpp"

namespace ancfit::fuzz {

// A directory per process, with the shipped experiments/ beside it so that a
// fit file's "../experiments/..." names resolve as they do in fits/.
inline const std::filesystem::path& work_directory() {
  static const std::filesystem::path directory = [] {
    const auto path = std::filesystem::temp_directory_path() / ("ancfit-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(path / "fits");
    std::error_code ignored;
    std::filesystem::create_directory_symlink(std::string(ANCFIT_SOURCE_DIR) + "/experiments", path / "experiments",
                                              ignored);
    return path;
  }();
  return directory;
}

inline std::string as_text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// Writes the input to `name` under the work directory and returns its path.
inline std::filesystem::path as_file(const std::uint8_t* data, std::size_t size, const std::string& name) {
  const auto path = work_directory() / name;
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

template <class Read>
int run_reader(Read read) {
  try {
    read();
  } catch (const InputError&) {
    // The expected answer to bad input.
  }
  return 0;
}

}  // namespace ancfit::fuzz

// Shared by the fuzz targets: the input as a file in a private directory,
// and the one exception a reader may throw on bad input.
//
// A reader passes when it returns or throws InputError; any other exception,
// a crash, a sanitizer report or an input over the time limit is a finding.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "ancfit/general/errors.hpp"

namespace ancfit::fuzz {

// A directory per process, with the shipped experiments/ beside it so that a
// fit file's "../experiments/..." names resolve as they do in fits/; removed
// when the process exits normally.  In memory (/dev/shm) unless TMPDIR says
// otherwise: the journal's reader fsyncs when it cuts a torn last line, a
// disk flush an input on ext4.
class WorkDirectory {
 public:
  WorkDirectory() {
    std::error_code error;
    const bool in_memory = !std::getenv("TMPDIR") && std::filesystem::is_directory("/dev/shm", error);
    const auto base = in_memory ? std::filesystem::path("/dev/shm") : std::filesystem::temp_directory_path();
    path_ = base / ("ancfit-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(path_ / "fits");
    std::filesystem::create_directory_symlink(std::string(ANCFIT_SOURCE_DIR) + "/experiments", path_ / "experiments",
                                              error);
  }
  ~WorkDirectory() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline const std::filesystem::path& work_directory() {
  static const WorkDirectory directory;
  return directory.path();
}

inline std::string as_text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// A new file `name` holding `bytes`.  The old one is removed first, not
// truncated: ext4 writes a file truncated and written again out to disk when
// it is closed (auto_da_alloc), 4 ms an input (docs/performance.md, "Fuzzing").
inline void write_new_file(const std::filesystem::path& path, std::string_view bytes) {
  std::error_code ignored;
  std::filesystem::remove(path, ignored);
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Writes the input to `name` under the work directory and returns its path.
inline std::filesystem::path as_file(const std::uint8_t* data, std::size_t size, const std::string& name) {
  const auto path = work_directory() / name;
  write_new_file(path, std::string_view(reinterpret_cast<const char*>(data), size));
  return path;
}

// Two files from one input, for a reader of a directory: the text before
// `separator` to `first`, the text after it to `second` (removed when the
// input has no separator), both in the directory `name` under the work
// directory, whose path is returned.
inline std::filesystem::path as_files(const std::string& text, const std::string& name, const std::string& first,
                                      const std::string& separator, const std::string& second) {
  const auto directory = work_directory() / name;
  std::filesystem::create_directories(directory);
  const auto cut = text.find(separator);
  write_new_file(directory / first, std::string_view(text).substr(0, cut));
  std::error_code ignored;
  std::filesystem::remove(directory / second, ignored);
  if (cut != std::string::npos)
    write_new_file(directory / second, std::string_view(text).substr(cut + separator.size()));
  return directory;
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

// Writing output files so that a reader never sees a half-written one.
#pragma once

#include <filesystem>
#include <string>

namespace ancfit {

// Writes `content` to a temporary file in the directory of `path`, flushes it
// to disk and renames it over `path`.  Throws InputError naming `path` (and
// leaves no temporary file behind) when any step fails.
void write_file_atomically(const std::filesystem::path& path, const std::string& content);

}  // namespace ancfit

// Writing output files so that a reader never sees a half-written one.
#pragma once

#include <filesystem>
#include <string>

namespace ancfit {

// Writes `content` to a temporary file in the directory of `path`, flushes it
// to disk and renames it over `path`.  Throws InputError naming `path` (and
// leaves no temporary file behind) when any step fails.  Once `path` is
// written, the temporaries of earlier writes of it that a kill left (SIGKILL
// between the create and the rename: ".<name>.XXXXXXXX.tmp" beside it) are
// removed, so that a resumed run leaves none.
void write_file_atomically(const std::filesystem::path& path, const std::string& content);

}  // namespace ancfit

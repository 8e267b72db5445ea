// Reading a whole input file into memory (case files, tank runs, tracks).
#pragma once

#include <filesystem>
#include <string>

namespace ancfit {

// The bytes of the file, unchanged.  InputError "<path>: cannot open" when it
// is missing, unreadable or a directory, "<path>: cannot read" when reading
// fails midway.
std::string read_text_file(const std::filesystem::path& path);

}  // namespace ancfit

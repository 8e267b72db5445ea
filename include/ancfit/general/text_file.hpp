// Reading a whole text file, with the error every reader reports.
#pragma once

#include <filesystem>
#include <string>

namespace ancfit {

// The bytes of `path`.  Throws InputError "<path>: cannot open" (a missing
// file or a directory) or "<path>: cannot read".
std::string read_text_file(const std::filesystem::path& path);

}  // namespace ancfit

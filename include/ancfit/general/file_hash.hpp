// A short fingerprint of a file's bytes: provenance of the data files in the
// fit outputs, and the inputs a run journal (journal.hpp) must match.
#pragma once

#include <filesystem>
#include <string>

namespace ancfit {

// 64-bit FNV-1a of a file's bytes, as "fnv1a64:<16 hex digits>" (that of no
// bytes when the file cannot be read).  Not cryptographic: it tells edits
// apart, not forgeries.
std::string file_hash(const std::filesystem::path& path);
// The same of a string's bytes.
std::string text_hash(const std::string& text);

}  // namespace ancfit

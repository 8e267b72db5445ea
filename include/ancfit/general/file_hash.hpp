// A short fingerprint of a file's bytes: provenance of the data files in the
// fit outputs, and the inputs a run journal (journal.hpp) must match.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

namespace ancfit {

// 64-bit FNV-1a of `size` bytes, continued from `hash` (FNV's offset basis
// starts it): the one hash of the project.
constexpr std::uint64_t kFnv1aOffset = 14695981039346656037ull;
std::uint64_t fnv1a64(const void* data, std::size_t size, std::uint64_t hash = kFnv1aOffset);
// The basis file_hash and text_hash start from: FNV's with its last digit
// lost (1469598103934665603).  Every result.json and run journal records
// hashes made from it, and a journal must keep matching its inputs, so it
// stays; the hash is as good a fingerprint from either start.
constexpr std::uint64_t kFileHashBasis = 1469598103934665603ull;

// 64-bit FNV-1a of a file's bytes, as "fnv1a64:<16 hex digits>" (that of no
// bytes when the file cannot be read).  Not cryptographic: it tells edits
// apart, not forgeries.
std::string file_hash(const std::filesystem::path& path);
// The same of a string's bytes.
std::string text_hash(const std::string& text);

}  // namespace ancfit

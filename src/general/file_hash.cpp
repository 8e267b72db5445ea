// FNV-1a over a file's or a string's bytes.
#include "ancfit/general/file_hash.hpp"

#include <cstdio>
#include <fstream>

namespace ancfit {
namespace {

std::string hex(std::uint64_t hash) {
  char text[32];
  std::snprintf(text, sizeof text, "fnv1a64:%016llx", static_cast<unsigned long long>(hash));
  return text;
}

}  // namespace

std::uint64_t fnv1a64(const void* data, std::size_t size, std::uint64_t hash) {
  constexpr std::uint64_t kPrime = 1099511628211ull;
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) hash = (hash ^ bytes[i]) * kPrime;
  return hash;
}

std::string file_hash(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::uint64_t hash = kFileHashBasis;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0)
    hash = fnv1a64(buffer, static_cast<std::size_t>(in.gcount()), hash);
  return hex(hash);
}

std::string text_hash(const std::string& text) { return hex(fnv1a64(text.data(), text.size(), kFileHashBasis)); }

}  // namespace ancfit

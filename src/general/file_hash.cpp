// FNV-1a over a file's or a string's bytes.
#include "ancfit/general/file_hash.hpp"

#include <cstdint>
#include <cstdio>
#include <fstream>

namespace ancfit {
namespace {

constexpr std::uint64_t kOffset = 1469598103934665603ull, kPrime = 1099511628211ull;

std::string hex(std::uint64_t hash) {
  char text[32];
  std::snprintf(text, sizeof text, "fnv1a64:%016llx", static_cast<unsigned long long>(hash));
  return text;
}

}  // namespace

std::string file_hash(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::uint64_t hash = kOffset;
  char c;
  while (in.get(c)) hash = (hash ^ static_cast<unsigned char>(c)) * kPrime;
  return hex(hash);
}

std::string text_hash(const std::string& text) {
  std::uint64_t hash = kOffset;
  for (char c : text) hash = (hash ^ static_cast<unsigned char>(c)) * kPrime;
  return hex(hash);
}

}  // namespace ancfit

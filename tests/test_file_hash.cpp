// The one FNV-1a of the project against the published test vectors, and the
// file fingerprint of the journals and results against an independent
// computation (Python's integers: h = (h ^ byte) * 1099511628211 mod 2^64).
#include <catch2/catch.hpp>

#include <fstream>
#include <string>

#include "ancfit/general/file_hash.hpp"
#include "temp_dir.hpp"

TEST_CASE("fnv1a64 gives the published FNV-1a 64-bit test vectors", "[hash]") {
  // From the FNV reference (Fowler, Noll, Vo; draft-eastlake-fnv, test vectors).
  const std::string empty, a = "a", foobar = "foobar";
  CHECK(ancfit::fnv1a64(empty.data(), 0) == 0xcbf29ce484222325ull);
  CHECK(ancfit::fnv1a64(a.data(), a.size()) == 0xaf63dc4c8601ec8cull);
  CHECK(ancfit::fnv1a64(foobar.data(), foobar.size()) == 0x85944171f73967e8ull);
  // Continued in two pieces, the same as in one.
  CHECK(ancfit::fnv1a64(foobar.data() + 3, 3, ancfit::fnv1a64(foobar.data(), 3)) == 0x85944171f73967e8ull);
}

TEST_CASE("file_hash and text_hash keep the recorded basis and agree on a file read in pieces", "[hash]") {
  // The basis every recorded hash was made from (file_hash.hpp says why).
  CHECK(ancfit::text_hash("") == "fnv1a64:14650fb0739d0383");
  CHECK(ancfit::text_hash("a") == "fnv1a64:44bd8ad473cd9906");
  // Longer than the reader's 64 KiB buffer, so it is hashed in pieces.
  std::string text;
  for (int i = 0; i < 20000; ++i) text += "line " + std::to_string(i) + "\n";
  REQUIRE(text.size() > 65536);
  const ancfit::test::TempDir dir;
  const auto path = dir.path() / "data.txt";
  std::ofstream(path, std::ios::binary) << text;
  CHECK(ancfit::file_hash(path) == ancfit::text_hash(text));
  CHECK(ancfit::file_hash(dir.path() / "missing.txt") == ancfit::text_hash(""));
}

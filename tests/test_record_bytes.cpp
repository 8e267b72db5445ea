// The records the MPI ranks exchange (src/cli/record_bytes.hpp): every
// double's bits arrive as they left, and a record cut short or too long is
// refused with its name.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "cli/record_bytes.hpp"

using ancfit::cli::RecordReader;
using ancfit::cli::RecordWriter;

namespace {

std::uint64_t bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

}  // namespace

TEST_CASE("a record carries values, texts and doubles bit for bit", "[mpi-record]") {
  const std::vector<double> values = {-0.0, std::numeric_limits<double>::denorm_min(), 0.1 + 0.2,
                                      -std::numeric_limits<double>::quiet_NaN(),
                                      std::numeric_limits<double>::infinity()};
  const std::string text("a reason\twith a tab,\na newline and a \0 byte", 42);
  RecordWriter w;
  w.put<std::int32_t>(-7).put_doubles(values).put_text(text).put_doubles(std::vector<double>{}).put<double>(1.9);
  const std::string bytes = w.bytes();
  // 4 + (8 + 40) + (8 + 42) + 8 + 8 bytes.
  CHECK(bytes.size() == 118);

  RecordReader in(bytes, "the test's record");
  CHECK(in.take<std::int32_t>() == -7);
  const std::vector<double> back = in.take_doubles();
  REQUIRE(back.size() == values.size());
  for (std::size_t i = 0; i < values.size(); ++i) CHECK(bits(back[i]) == bits(values[i]));
  CHECK(in.take_text() == text);
  CHECK(in.take_doubles().empty());
  CHECK(bits(in.take<double>()) == bits(1.9));
  CHECK(in.done());
  CHECK_NOTHROW(in.finish());
}

TEST_CASE("a record cut short or with bytes left over is refused by name", "[mpi-record]") {
  RecordWriter w;
  w.put_doubles(std::vector<double>{1.0, 2.0}).put_text("abc");
  const std::string bytes = w.bytes();
  for (std::size_t cut = 0; cut < bytes.size(); ++cut) {
    INFO("cut at " << cut);
    const std::string part = bytes.substr(0, cut);
    RecordReader in(part, "rank 1's runs");
    CHECK_THROWS_WITH(
        [&] {
          in.take_doubles();
          in.take_text();
        }(),
        "rank 1's runs is cut short");
  }
  // A count larger than the bytes left (a corrupted length) is cut short, not an allocation of it.
  RecordWriter huge;
  huge.put<std::uint64_t>(std::numeric_limits<std::uint64_t>::max() / 4);
  RecordReader counted(huge.bytes(), "a record");
  CHECK_THROWS_WITH(counted.take_doubles(), "a record is cut short");
  const std::string longer = bytes + "xy";
  RecordReader in(longer, "rank 1's runs");
  in.take_doubles();
  in.take_text();
  CHECK_FALSE(in.done());
  CHECK_THROWS_WITH(in.finish(), "rank 1's runs is malformed (2 bytes left over)");
}

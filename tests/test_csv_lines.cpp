// The CSV readers' line splitter (src/general/csv_reader.hpp) against the one
// it replaces, fast-cpp-csv-parser's io::LineReader, on the texts where
// splitting has choices: byte-order marks, "\r\n", a missing last newline,
// blank lines, NUL bytes.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "general/csv_reader.hpp"

namespace {

struct Lines {
  std::vector<std::string> text;  // each line up to its first '\0'
  std::vector<unsigned> number;   // the reader's line count after each
};

template <class Reader>
Lines csv_lines_of(Reader& reader) {
  Lines lines;
  while (char* line = reader.next_line()) {
    lines.text.emplace_back(line);
    lines.number.push_back(reader.get_file_line());
  }
  return lines;
}

}  // namespace

TEST_CASE("CsvLines cuts a text into the lines io::LineReader does", "[data][csv]") {
  using namespace std::string_literals;
  const std::vector<std::string> texts = {
      "",
      "\xEF\xBB\xBF",
      "\xEF\xBB\xBF"
      "a,b\n1,2\n",
      "a,b\r\n1,2\r\n",
      "a,b\n1,2",
      "\n\n\n",
      "\r\n\r",
      "a\rb\n\r\r\n",
      "x\0y\nz\0\n"s,
      "# comment\n\na,b\n",
      "\xEF\xBB"
      "a\n",
  };
  for (const std::string& text : texts) {
    CAPTURE(text);
    ancfit::CsvLines ours("file.csv", text.data(), text.data() + text.size());
    io::LineReader fccp("file.csv", text.data(), text.data() + text.size());
    const Lines expected = csv_lines_of(fccp), got = csv_lines_of(ours);
    CHECK(got.text == expected.text);
    CHECK(got.number == expected.number);
    // Past the end both stay there.
    CHECK(ours.next_line() == nullptr);
    CHECK(ours.get_file_line() == fccp.get_file_line());
  }
  // Four lines, the third empty, counted from 1.
  const std::string text = "a\nb\r\n\nc";
  ancfit::CsvLines lines("f.csv", text.data(), text.data() + text.size());
  const Lines got = csv_lines_of(lines);
  CHECK(got.text == std::vector<std::string>{"a", "b", "", "c"});
  CHECK(got.number == std::vector<unsigned>{1, 2, 3, 4});
}

TEST_CASE("CsvLines: a line over 2^24 bytes is fccp's error, with the file and line", "[data][csv]") {
  const std::string text = "a,b\n" + std::string((std::size_t{1} << 24) + 1, 'x') + "\n";
  ancfit::CsvLines lines("long.csv", text.data(), text.data() + text.size());
  CHECK(std::string(lines.next_line()) == "a,b");
  try {
    lines.next_line();
    FAIL("no error");
  } catch (const io::error::line_length_limit_exceeded& error) {
    CHECK(error.file_line == 2);
    CHECK(std::string(error.file_name) == "long.csv");
  }
}

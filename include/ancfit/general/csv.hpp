// The conventions of the project's CSV inputs (tank runs, marker tracks,
// force tables): cells, numbers, '#' metadata, and how a message names the
// place.  fast-cpp-csv-parser splits the rows (src/general/csv_reader.hpp).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "ancfit/general/format.hpp"  // format_number, for the messages of CSV readers

namespace ancfit {

// `text` without spaces, tabs and '\r' at either end.
std::string_view trim_cell(std::string_view text);

// The cells of a header line: split at every comma (no quoting), trimmed.
std::vector<std::string> split_cells(std::string_view line);

// A header cell as a name: "\"rpm\"" -> "rpm" (a quoted cell, "" for a quote
// inside, as fast-cpp-csv-parser's double_quote_escape reads tank runs).
std::string unquote_cell(std::string_view cell);

// What a cell holds as a number.  std::from_chars with a leading '+'
// allowed, not fccp's parse<double> (it sums digits in floating point, so
// "%.17g" does not read back, and reads an empty cell as 0).
enum class CellNumber {
  Finite,      // `value` is set
  Empty,       // nothing in the cell
  NotANumber,  // not all of the cell is one number
  OutOfRange,  // a number too large for a double
  NotFinite,   // nan or inf
};
CellNumber read_cell_number(std::string_view cell, double& value);

// "<path>:<line>: " (or "<path>: " for line 0), as the case reader writes.
std::string where(const std::filesystem::path& path, unsigned line);

// A cell as it goes into a message: in single quotes, cut short when long.
std::string shown_cell(std::string_view cell);

// A finite number from a cell (nullptr: empty); InputError "<where>column
// <column>: expected a number, got '<cell>'" (or "a finite number") otherwise.
double parse_number(const char* cell, const std::filesystem::path& path, unsigned line, const char* column);

// A metadata key: letters, digits, '_', '-', '.'.
bool is_metadata_key(std::string_view key);

// The "# key = value" lines of `text` (keys trimmed, values trimmed, in file
// order); other '#' lines are comments.  InputError on a repeated key.
std::vector<std::pair<std::string, std::string>> parse_metadata(const std::string& text,
                                                                const std::filesystem::path& path);

}  // namespace ancfit

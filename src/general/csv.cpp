// CSV conventions shared by the readers (csv.hpp) and the mapping of
// fast-cpp-csv-parser's errors to messages (csv_reader.hpp).
#include "ancfit/general/csv.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <system_error>
#include <unordered_map>

#include "ancfit/general/errors.hpp"
#include "general/csv_reader.hpp"

namespace ancfit {

namespace fs = std::filesystem;

std::string_view trim_cell(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t\r");
  return text.substr(first, last - first + 1);
}

std::string unquote_cell(std::string_view cell) {
  if (cell.size() < 2 || cell.front() != '"' || cell.back() != '"') return std::string(cell);
  std::string name;
  for (std::size_t k = 1; k + 1 < cell.size(); ++k) {
    name += cell[k];
    if (cell[k] == '"' && k + 2 < cell.size() && cell[k + 1] == '"') ++k;
  }
  return name;
}

std::vector<std::string> split_cells(std::string_view line) {
  std::vector<std::string> cells;
  for (std::size_t start = 0;;) {
    const std::size_t comma = line.find(',', start);
    cells.emplace_back(trim_cell(line.substr(start, comma == std::string_view::npos ? line.npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

CellNumber read_cell_number(std::string_view cell, double& value) {
  if (cell.empty()) return CellNumber::Empty;
  if (cell.front() == '+') {
    cell.remove_prefix(1);
    if (cell.empty() || cell.front() == '-' || cell.front() == '+') return CellNumber::NotANumber;
  }
  double x = 0.0;
  const auto [end, error] = std::from_chars(cell.data(), cell.data() + cell.size(), x);
  if (end != cell.data() + cell.size()) return CellNumber::NotANumber;
  if (error == std::errc::result_out_of_range) return CellNumber::OutOfRange;
  if (error != std::errc{}) return CellNumber::NotANumber;
  value = x;
  return std::isfinite(x) ? CellNumber::Finite : CellNumber::NotFinite;
}

std::string where(const fs::path& path, unsigned line) {
  return line == 0 ? path.string() + ": " : path.string() + ":" + std::to_string(line) + ": ";
}

std::string shown_cell(std::string_view cell) {
  constexpr std::size_t kMax = 40;
  if (cell.size() > kMax) return "'" + std::string(cell.substr(0, kMax)) + "...'";
  return "'" + std::string(cell) + "'";
}

double parse_number(const char* cell, const fs::path& path, unsigned line, const char* column) {
  const std::string_view text = cell ? std::string_view(cell) : std::string_view{};
  const std::string at = where(path, line) + "column " + column + ": ";
  double value = 0.0;
  switch (read_cell_number(text, value)) {
    case CellNumber::Finite:
      return value;
    case CellNumber::Empty:
      throw InputError(at + "expected a number, got an empty cell");
    case CellNumber::OutOfRange:
      throw InputError(at + "expected a finite number, got " + shown_cell(text) + " (out of the range of a double)");
    case CellNumber::NotFinite:
      throw InputError(at + "expected a finite number, got " + shown_cell(text));
    case CellNumber::NotANumber:
      break;
  }
  throw InputError(at + "expected a number, got " + shown_cell(text));
}

bool is_metadata_key(std::string_view key) {
  if (key.empty()) return false;
  return std::all_of(key.begin(), key.end(), [](char ch) {
    return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '_' || ch == '-' ||
           ch == '.';
  });
}

std::vector<std::pair<std::string, std::string>> parse_metadata(const std::string& text, const fs::path& path) {
  std::vector<std::pair<std::string, std::string>> metadata;
  std::unordered_map<std::string, unsigned> first_line;
  std::string_view rest(text);
  if (rest.substr(0, 3) == "\xEF\xBB\xBF") rest.remove_prefix(3);  // as fccp does
  for (unsigned line = 1; !rest.empty(); ++line) {
    const auto end = rest.find('\n');
    const std::string_view row = rest.substr(0, end);
    rest = end == std::string_view::npos ? std::string_view{} : rest.substr(end + 1);
    if (row.empty() || row.front() != '#') continue;
    const std::string_view body = row.substr(1);
    const auto equals = body.find('=');
    if (equals == std::string_view::npos) continue;  // a comment
    const std::string key(trim_cell(body.substr(0, equals)));
    if (!is_metadata_key(key)) continue;  // a comment with an '=' in it
    const std::string value(trim_cell(body.substr(equals + 1)));
    if (const auto seen = first_line.find(key); seen != first_line.end())
      throw InputError(where(path, line) + "metadata key '" + key + "' given twice (first on line " +
                       std::to_string(seen->second) + ")");
    first_line.emplace(key, line);
    metadata.emplace_back(key, value);
  }
  return metadata;
}

// ------------------------------------------------------------- CsvLines --

CsvLines::CsvLines(const std::string& file_name, const char* begin, const char* end)
    : bytes_(begin, end), end_(bytes_.size()) {
  bytes_.push_back('\0');
  const std::size_t kept = std::min<std::size_t>(file_name.size(), io::error::max_file_name_length);
  std::memcpy(file_name_, file_name.data(), kept);
  file_name_[kept] = '\0';
  if (end_ >= 3 && bytes_[0] == '\xEF' && bytes_[1] == '\xBB' && bytes_[2] == '\xBF') next_ = 3;
}

char* CsvLines::next_line() {
  if (next_ >= end_) return nullptr;
  ++file_line_;
  const char* newline = static_cast<const char*>(std::memchr(bytes_.data() + next_, '\n', end_ - next_));
  const std::size_t line_end = newline ? static_cast<std::size_t>(newline - bytes_.data()) : end_;
  if (line_end - next_ + 1 > kMaxLineBytes) {
    io::error::line_length_limit_exceeded error;
    error.set_file_name(file_name_);
    error.set_file_line(file_line_);
    throw error;
  }
  bytes_[line_end] = '\0';
  if (line_end != next_ && bytes_[line_end - 1] == '\r') bytes_[line_end - 1] = '\0';
  char* line = bytes_.data() + next_;
  next_ = line_end + 1;
  return line;
}

void rethrow_csv_error(const fs::path& path, unsigned line, const std::string& columns, UnknownColumnHint hint) {
  // The file line of a row error, when the parser knows it.
  const auto row_line = [&](const auto& error) {
    return where(path, error.file_line > 0 ? static_cast<unsigned>(error.file_line) : line);
  };
  try {
    throw;
  } catch (const io::error::extra_column_in_header& error) {
    const std::string name = error.column_name;
    if (name.empty())
      throw InputError(where(path, line) + "empty column name in the header (expected " + columns + ")");
    throw InputError(where(path, line) + "unknown column '" + name + "' (expected " + columns +
                     (hint ? hint(name) : std::string()) + ")");
  } catch (const io::error::duplicated_column_in_header& error) {
    throw InputError(where(path, line) + "column '" + error.column_name + "' appears twice in the header");
  } catch (const io::error::missing_column_in_header& error) {
    throw InputError(where(path, line) + "missing column '" + error.column_name + "' (expected " + columns + ")");
  } catch (const io::error::header_missing&) {
    throw InputError(where(path, 0) +
                     "no header line, the file is empty or all '#' lines "
                     "(expected " +
                     columns + ")");
  } catch (const io::error::too_few_columns& error) {
    throw InputError(row_line(error) + "fewer cells than the header has columns");
  } catch (const io::error::too_many_columns& error) {
    throw InputError(row_line(error) + "more cells than the header has columns");
  } catch (const io::error::escaped_string_not_closed& error) {
    throw InputError(row_line(error) + "a quoted cell is not closed");
  } catch (const io::error::line_length_limit_exceeded& error) {
    throw InputError(row_line(error) + "line longer than 16 MiB");
  } catch (const io::error::base& error) {
    throw InputError(where(path, line) + error.what());
  }
}

}  // namespace ancfit

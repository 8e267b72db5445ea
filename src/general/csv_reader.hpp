// fast-cpp-csv-parser as the CSV readers use it, and its errors as
// InputErrors (private to the library: the parser's types stay out of the
// public headers).
#pragma once

// fccp copies file names with strncpy into fixed buffers, on purpose (a
// warning of GCC's that clang does not have).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstringop-truncation"
#endif
#include <libfccp/csv.h>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace ancfit {

// The lines of a text in memory, cut as fccp's io::LineReader cuts them: a
// UTF-8 byte-order mark skipped, '\n' ends a line, a '\r' before it dropped,
// a last line without '\n' kept, the same error past 2^24 bytes per line.
// Not io::LineReader itself: that allocates 48 MiB (three 16 MiB blocks) per
// file whatever its size, which AddressSanitizer poisons and unpoisons on
// every read (75 ms a file; docs/performance.md, "Fuzzing").
class CsvLines {
 public:
  CsvLines(const std::string& file_name, const char* begin, const char* end);
  // The next line, '\0'-terminated and writable in place; nullptr at the end.
  char* next_line();
  unsigned get_file_line() const { return file_line_; }
  // The name as fccp's errors carry it (cut to their 255 characters).
  const char* get_truncated_file_name() const { return file_name_; }

 private:
  static constexpr std::size_t kMaxLineBytes = std::size_t{1} << 24;  // io::LineReader's block_len
  std::vector<char> bytes_;                                           // the text and a '\0' after it
  std::size_t next_ = 0;                                              // where the next line begins
  std::size_t end_ = 0;                                               // the text's size
  unsigned file_line_ = 0;
  char file_name_[io::error::max_file_name_length + 1];
};

// io::CSVReader on CsvLines, with the policies below: the same header and
// row parsing (fccp's own detail::parse_header_line and parse_line), the
// same errors with the same file name and line.  Cells are read as char*.
// Cells trimmed of spaces and tabs, double-quote escapes, '#' lines and
// blank lines skipped.
template <unsigned Columns>
class QuotedCsvReader {
  using Trim = io::trim_chars<' ', '\t'>;
  using Quote = io::double_quote_escape<',', '"'>;
  using Comment = io::single_and_empty_line_comment<'#'>;

 public:
  QuotedCsvReader(const std::string& file_name, const char* begin, const char* end) : lines_(file_name, begin, end) {
    std::fill(row_, row_ + Columns, nullptr);
    for (unsigned i = 0; i < Columns; ++i) {
      column_order_.push_back(static_cast<int>(i));
      column_names_[i] = "col" + std::to_string(i + 1);
    }
  }
  QuotedCsvReader(const QuotedCsvReader&) = delete;
  QuotedCsvReader& operator=(const QuotedCsvReader&) = delete;

  char* next_line() { return lines_.next_line(); }
  unsigned get_file_line() const { return lines_.get_file_line(); }

  template <class... Names>
  void read_header(io::ignore_column ignore_policy, Names... names) {
    static_assert(sizeof...(Names) == Columns, "one name per column");
    try {
      set_column_names(names...);
      char* line = nullptr;
      do {
        line = lines_.next_line();
        if (!line) throw io::error::header_missing();
      } while (Comment::is_comment(line));
      io::detail::parse_header_line<Columns, Trim, Quote>(line, column_order_, column_names_, ignore_policy);
    } catch (io::error::with_file_name& error) {
      error.set_file_name(lines_.get_truncated_file_name());
      throw;
    }
  }

  // The columns in file order, without reading a header line.
  template <class... Names>
  void set_header(Names... names) {
    static_assert(sizeof...(Names) == Columns, "one name per column");
    set_column_names(names...);
    std::fill(row_, row_ + Columns, nullptr);
    column_order_.resize(Columns);
    for (unsigned i = 0; i < Columns; ++i) column_order_[i] = static_cast<int>(i);
  }

  bool has_column(const std::string& name) const {
    const auto named = std::find(std::begin(column_names_), std::end(column_names_), name) - std::begin(column_names_);
    return std::find(column_order_.begin(), column_order_.end(), named) != column_order_.end();
  }

  // The next row's cells (a cell of a column absent from the file is left
  // as it was); false at the end of the file.
  template <class... Cells>
  bool read_row(Cells&... cells) {
    static_assert(sizeof...(Cells) == Columns, "one cell per column");
    try {
      try {
        char* line = nullptr;
        do {
          line = lines_.next_line();
          if (!line) return false;
        } while (Comment::is_comment(line));
        io::detail::parse_line<Trim, Quote>(line, row_, column_order_);
        std::size_t r = 0;
        (take_cell(row_[r++], cells), ...);
      } catch (io::error::with_file_name& error) {
        error.set_file_name(lines_.get_truncated_file_name());
        throw;
      }
    } catch (io::error::with_file_line& error) {
      error.set_file_line(lines_.get_file_line());
      throw;
    }
    return true;
  }

 private:
  template <class... Names>
  void set_column_names(Names... names) {
    std::size_t i = 0;
    ((column_names_[i++] = std::string(names)), ...);
  }

  static void take_cell(char* cell, char*& into) {
    if (cell) into = cell;
  }

  CsvLines lines_;
  char* row_[Columns];
  std::string column_names_[Columns];
  std::vector<int> column_order_;
};

// Text added to the message of an unknown header column (empty: none).
using UnknownColumnHint = std::string (*)(const std::string& column);

// Call inside a catch block: rethrows the current fast-cpp-csv-parser error
// as an InputError naming the file and line; `columns` describes the expected
// header for column errors.  Other exceptions are rethrown unchanged.
[[noreturn]] void rethrow_csv_error(const std::filesystem::path& path, unsigned line, const std::string& columns,
                                    UnknownColumnHint hint = nullptr);

}  // namespace ancfit

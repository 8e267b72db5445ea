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

#include <filesystem>
#include <string>

namespace ancfit {

// Cells trimmed of spaces and tabs, double-quote escapes, '#' lines and
// blank lines skipped, an error on a number too large for the target.
template <unsigned Columns>
using QuotedCsvReader = io::CSVReader<Columns, io::trim_chars<' ', '\t'>, io::double_quote_escape<',', '"'>,
                                      io::throw_on_overflow, io::single_and_empty_line_comment<'#'>>;

// Text added to the message of an unknown header column (empty: none).
using UnknownColumnHint = std::string (*)(const std::string& column);

// Call inside a catch block: rethrows the current fast-cpp-csv-parser error
// as an InputError naming the file and line; `columns` describes the expected
// header for column errors.  Other exceptions are rethrown unchanged.
[[noreturn]] void rethrow_csv_error(const std::filesystem::path& path, unsigned line, const std::string& columns,
                                    UnknownColumnHint hint = nullptr);

}  // namespace ancfit

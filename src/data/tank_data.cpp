// Tank runs (marker profiles): reading, writing, checking against a pipe.
//
// The file is read whole into memory; the '#' metadata lines are picked out
// here, and fast-cpp-csv-parser does the rest on the same bytes (so the line
// numbers agree): the header (unknown, duplicate and missing columns), the
// splitting of rows into cells, quoting, trimming.  Numbers are converted
// with std::from_chars instead of fccp's own parse<double>: that one sums
// digits in floating point and does not read back what "%.17g" wrote (about
// two values in three come back a few ulps off), and it reads an empty cell
// as 0.
#include "ancfit/data/tank_data.hpp"

// fccp copies file names with strncpy into fixed buffers, on purpose.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstringop-truncation"
#include <libfccp/csv.h>
#pragma GCC diagnostic pop

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <unordered_map>

#include "ancfit/general/atomic_file.hpp"
#include "ancfit/general/errors.hpp"

namespace ancfit {
namespace {

namespace fs = std::filesystem;

constexpr const char* kTankColumns = "columns z, x, y and optionally s, sigma_x, sigma_y, marker";

std::string_view trimmed(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t\r");
  return text.substr(first, last - first + 1);
}

bool is_metadata_key(std::string_view key) {
  if (key.empty()) return false;
  return std::all_of(key.begin(), key.end(), [](char ch) {
    return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
           ch == '_' || ch == '-' || ch == '.';
  });
}

// A cell as it goes into a message: quoted, cut short when long.
std::string shown(std::string_view cell) {
  constexpr std::size_t kMax = 40;
  if (cell.size() > kMax) return "'" + std::string(cell.substr(0, kMax)) + "...'";
  return "'" + std::string(cell) + "'";
}

// std::from_chars with a leading '+' allowed; nullopt unless all of `text` is a number.
// `out_of_range` is set when the text is a number too large for a double.
std::optional<double> to_double(std::string_view text, bool& out_of_range) {
  out_of_range = false;
  if (!text.empty() && text.front() == '+') {
    text.remove_prefix(1);
    if (!text.empty() && (text.front() == '-' || text.front() == '+')) return std::nullopt;
  }
  if (text.empty()) return std::nullopt;
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (end != text.data() + text.size()) return std::nullopt;
  if (error == std::errc::result_out_of_range) {
    out_of_range = true;
    return std::nullopt;
  }
  if (error != std::errc{}) return std::nullopt;
  return value;
}

std::string label(const TankMarker& marker) {
  return marker.id.empty() ? std::string("marker") : "marker '" + marker.id + "'";
}

// A marker id as a CSV cell: quoted when it would not read back as itself.
std::string id_cell(const std::string& id) {
  const bool plain = id.find_first_of(",\"") == std::string::npos && trimmed(id) == id;
  if (plain) return id;
  std::string quoted = "\"";
  for (char ch : id) quoted += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return quoted + "\"";
}

}  // namespace

// ---------------------------------------------------------------- detail --

namespace detail {

std::string where(const fs::path& path, unsigned line) {
  return line == 0 ? path.string() + ": " : path.string() + ":" + std::to_string(line) + ": ";
}

std::string read_whole_file(const fs::path& path) {
  std::error_code error;
  std::ifstream in;
  if (!fs::is_directory(path, error)) in.open(path, std::ios::binary);
  if (!in.is_open() || !in) throw InputError(path.string() + ": cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path.string() + ": cannot read");
  return text.str();
}

std::vector<std::pair<std::string, std::string>> parse_metadata(const std::string& text,
                                                                const fs::path& path) {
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
    if (equals == std::string_view::npos) continue;            // a comment
    const std::string key(trimmed(body.substr(0, equals)));
    if (!is_metadata_key(key)) continue;                       // a comment with an '=' in it
    const std::string value(trimmed(body.substr(equals + 1)));
    if (const auto seen = first_line.find(key); seen != first_line.end())
      throw InputError(where(path, line) + "metadata key '" + key +
                       "' given twice (first on line " + std::to_string(seen->second) + ")");
    first_line.emplace(key, line);
    metadata.emplace_back(key, value);
  }
  return metadata;
}

double parse_number(const char* cell, const fs::path& path, unsigned line, const char* column) {
  const std::string_view text = cell ? std::string_view(cell) : std::string_view{};
  const std::string at = where(path, line) + "column " + column + ": ";
  if (text.empty()) throw InputError(at + "expected a number, got an empty cell");
  bool out_of_range = false;
  const auto value = to_double(text, out_of_range);
  if (out_of_range)
    throw InputError(at + "expected a finite number, got " + shown(text) +
                     " (out of the range of a double)");
  if (!value) throw InputError(at + "expected a number, got " + shown(text));
  if (!std::isfinite(*value))
    throw InputError(at + "expected a finite number, got " + shown(text));
  return *value;
}

void rethrow_csv_error(const fs::path& path, unsigned line, const std::string& columns) {
  try {
    throw;
  } catch (const io::error::extra_column_in_header& error) {
    const std::string name = error.column_name;
    if (name.empty())
      throw InputError(where(path, line) + "empty column name in the header (expected " +
                       columns + ")");
    std::string hint;
    if (name == "t" && columns == kTankColumns)
      hint = "; a file of raw marker tracks? average it with 'ancfit average'";
    throw InputError(where(path, line) + "unknown column '" + name + "' (expected " + columns +
                     hint + ")");
  } catch (const io::error::duplicated_column_in_header& error) {
    throw InputError(where(path, line) + "column '" + error.column_name +
                     "' appears twice in the header");
  } catch (const io::error::missing_column_in_header& error) {
    throw InputError(where(path, line) + "missing column '" + error.column_name +
                     "' (expected " + columns + ")");
  } catch (const io::error::header_missing&) {
    throw InputError(where(path, 0) + "no header line, the file is empty or all '#' lines "
                     "(expected " + columns + ")");
  } catch (const io::error::too_few_columns& error) {
    throw InputError(where(path, error.file_line > 0 ? error.file_line : line) +
                     "fewer cells than the header has columns");
  } catch (const io::error::too_many_columns& error) {
    throw InputError(where(path, error.file_line > 0 ? error.file_line : line) +
                     "more cells than the header has columns");
  } catch (const io::error::escaped_string_not_closed& error) {
    throw InputError(where(path, error.file_line > 0 ? error.file_line : line) +
                     "a quoted cell is not closed");
  } catch (const io::error::line_length_limit_exceeded& error) {
    throw InputError(where(path, error.file_line > 0 ? error.file_line : line) +
                     "line longer than 16 MiB");
  } catch (const io::error::base& error) {
    throw InputError(where(path, line) + error.what());
  }
}

std::string format_number(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

}  // namespace detail

// --------------------------------------------------------------- TankRun --

bool TankRun::has_sigma() const {
  return !markers.empty() && std::all_of(markers.begin(), markers.end(), [](const TankMarker& m) {
    return m.sigma_x.has_value() && m.sigma_y.has_value();
  });
}

std::optional<std::string> TankRun::text(const std::string& key) const {
  for (const auto& [k, v] : metadata)
    if (k == key) {
      if (v.size() >= 2 && v.front() == '"' && v.back() == '"') return v.substr(1, v.size() - 2);
      return v;
    }
  return std::nullopt;
}

std::optional<double> TankRun::number(const std::string& key) const {
  const auto value = text(key);
  if (!value) return std::nullopt;
  bool out_of_range = false;
  const auto parsed = to_double(trimmed(*value), out_of_range);
  if (!parsed || !std::isfinite(*parsed))
    throw InputError(source.string() + ": metadata '" + key + "': expected a number, got " +
                     shown(*value));
  return parsed;
}

void TankRun::set(const std::string& key, const std::string& value) {
  for (auto& [k, v] : metadata)
    if (k == key) {
      v = value;
      return;
    }
  metadata.emplace_back(key, value);
}

// ------------------------------------------------------------------ read --

TankRun read_tank_run(const fs::path& path) {
  const std::string text = detail::read_whole_file(path);
  TankRun run;
  run.source = path;
  run.metadata = detail::parse_metadata(text, path);

  io::CSVReader<7, io::trim_chars<' ', '\t'>, io::double_quote_escape<',', '"'>,
                io::throw_on_overflow, io::single_and_empty_line_comment<'#'>>
      reader(path.string(), text.data(), text.data() + text.size());
  try {
    reader.read_header(io::ignore_missing_column, "z", "x", "y", "s", "sigma_x", "sigma_y",
                       "marker");
  } catch (...) {
    detail::rethrow_csv_error(path, reader.get_file_line(), kTankColumns);
  }
  const unsigned header_line = reader.get_file_line();
  for (const char* required : {"z", "x", "y"})
    if (!reader.has_column(required))
      throw InputError(detail::where(path, header_line) + "missing column '" + required +
                       "' (expected " + kTankColumns + ")");
  const bool has_s = reader.has_column("s"), has_marker = reader.has_column("marker");
  const bool has_sigma_x = reader.has_column("sigma_x"), has_sigma_y = reader.has_column("sigma_y");
  if (has_sigma_x != has_sigma_y)
    throw InputError(detail::where(path, header_line) + "column " +
                     (has_sigma_x ? "sigma_x given without sigma_y" : "sigma_y given without sigma_x") +
                     " (expected both or neither)");

  std::unordered_map<std::string, unsigned> id_line;
  for (;;) {
    char *z = nullptr, *x = nullptr, *y = nullptr, *s = nullptr, *sigma_x = nullptr,
         *sigma_y = nullptr, *id = nullptr;
    bool got = false;
    try {
      got = reader.read_row(z, x, y, s, sigma_x, sigma_y, id);
    } catch (...) {
      detail::rethrow_csv_error(path, reader.get_file_line(), kTankColumns);
    }
    if (!got) break;
    const unsigned line = reader.get_file_line();
    TankMarker marker;
    marker.line = static_cast<int>(line);
    marker.z = detail::parse_number(z, path, line, "z");
    marker.x = detail::parse_number(x, path, line, "x");
    marker.y = detail::parse_number(y, path, line, "y");
    if (has_s) marker.s = detail::parse_number(s, path, line, "s");
    if (has_sigma_x) {
      marker.sigma_x = detail::parse_number(sigma_x, path, line, "sigma_x");
      marker.sigma_y = detail::parse_number(sigma_y, path, line, "sigma_y");
      for (const auto& [name, value] : {std::pair{"sigma_x", *marker.sigma_x},
                                        std::pair{"sigma_y", *marker.sigma_y}})
        if (!(value > 0.0))
          throw InputError(detail::where(path, line) + "column " + name +
                           ": expected a standard uncertainty > 0 m, got " +
                           detail::format_number(value));
    }
    if (has_marker) {
      marker.id = id ? id : "";
      if (marker.id.empty())
        throw InputError(detail::where(path, line) +
                         "column marker: expected a marker id, got an empty cell");
      const auto [seen, inserted] = id_line.emplace(marker.id, line);
      if (!inserted)
        throw InputError(detail::where(path, line) + "column marker: duplicate marker id '" +
                         marker.id + "' (first on line " + std::to_string(seen->second) + ")");
    }
    run.markers.push_back(std::move(marker));
  }
  if (run.markers.empty())
    throw InputError(detail::where(path, header_line) +
                     "no data rows after the header (expected at least one marker)");
  return run;
}

// ----------------------------------------------------------------- write --

void write_tank_run(const TankRun& run, const fs::path& path) {
  const auto all_or_none = [&](auto has, const char* what) {
    const auto count = std::count_if(run.markers.begin(), run.markers.end(), has);
    if (count != 0 && count != static_cast<std::ptrdiff_t>(run.markers.size()))
      throw std::invalid_argument(std::string("write_tank_run: ") + what +
                                  " given for some markers only");
    return count != 0;
  };
  const bool has_s = all_or_none([](const TankMarker& m) { return m.s.has_value(); }, "s");
  const bool has_sigma = all_or_none(
      [](const TankMarker& m) { return m.sigma_x.has_value() || m.sigma_y.has_value(); }, "sigma");
  const bool has_id = all_or_none([](const TankMarker& m) { return !m.id.empty(); }, "marker id");

  std::string out;
  for (const auto& [key, value] : run.metadata) {
    if (!is_metadata_key(key))
      throw std::invalid_argument("write_tank_run: metadata key '" + key +
                                  "' is not letters, digits, '_', '-', '.'");
    if (value.find_first_of("\r\n") != std::string::npos)
      throw std::invalid_argument("write_tank_run: metadata '" + key + "' spans lines");
    out.append("# ").append(key).append(" = ").append(value).append("\n");
  }
  out += "z,x,y";
  if (has_s) out += ",s";
  if (has_sigma) out += ",sigma_x,sigma_y";
  if (has_id) out += ",marker";
  out += "\n";
  char cell[40];
  const auto add = [&](double value, const char* what) {
    if (!std::isfinite(value))
      throw std::invalid_argument(std::string("write_tank_run: ") + what + " is not finite");
    std::snprintf(cell, sizeof cell, "%.17g", value);
    out += cell;
  };
  for (const TankMarker& m : run.markers) {
    add(m.z, "z");
    out += ',';
    add(m.x, "x");
    out += ',';
    add(m.y, "y");
    if (has_s) {
      out += ',';
      add(*m.s, "s");
    }
    if (has_sigma) {
      if (!m.sigma_x || !m.sigma_y)
        throw std::invalid_argument("write_tank_run: sigma_x without sigma_y or vice versa");
      out += ',';
      add(*m.sigma_x, "sigma_x");
      out += ',';
      add(*m.sigma_y, "sigma_y");
    }
    if (has_id) out.append(",").append(id_cell(m.id));
    out += '\n';
  }
  write_file_atomically(path, out);
}

// ----------------------------------------------------------------- check --

void check_tank_run_geometry(const TankRun& run, double length_in_air, double pipe_length,
                             int free_parameters) {
  constexpr double kTolerance = 1e-9;  // m
  const double bottom = pipe_length - length_in_air;
  for (const TankMarker& m : run.markers) {
    const std::string at = detail::where(run.source, static_cast<unsigned>(m.line));
    if (!(m.z > 0.0))
      throw InputError(at + "column z: " + label(m) + " at z = " + detail::format_number(m.z) +
                       " m is above the waterline (expected a depth z > 0 m below it)");
    if (m.z > bottom + kTolerance)
      throw InputError(at + "column z: " + label(m) + " at z = " + detail::format_number(m.z) +
                       " m is below the bottom of the pipe (expected z <= " +
                       detail::format_number(bottom) + " m: pipe length " +
                       detail::format_number(pipe_length) + " m less " +
                       detail::format_number(length_in_air) + " m in air)");
    if (m.s && (*m.s < -kTolerance || *m.s > pipe_length + kTolerance))
      throw InputError(at + "column s: " + label(m) + " at s = " + detail::format_number(*m.s) +
                       " m is off the pipe (expected 0 <= s <= " +
                       detail::format_number(pipe_length) + " m)");
  }
  const std::size_t points = 2 * run.markers.size();
  if (free_parameters > 0 && points < static_cast<std::size_t>(free_parameters))
    throw InputError(detail::where(run.source, 0) + std::to_string(run.markers.size()) +
                     " markers give " + std::to_string(points) +
                     " points (x and y), fewer than the " + std::to_string(free_parameters) +
                     " free parameters (expected at least one point per parameter)");
}

}  // namespace ancfit

// Tank runs (marker profiles): reading, writing, checking against a pipe.
//
// The file is read whole into memory; the '#' metadata lines are picked out
// here, and fast-cpp-csv-parser does the rest on the same bytes (so the line
// numbers agree): the header (unknown, duplicate and missing columns), the
// splitting of rows into cells, quoting, trimming.  Numbers are converted
// by parse_number (general/csv.hpp), not by fccp's own parse<double>: that
// one does not read back what "%.17g" wrote (about two values in three come
// back a few ulps off), and it reads an empty cell as 0.
#include "ancfit/data/tank_data.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string_view>
#include <unordered_map>

#include "ancfit/general/atomic_file.hpp"
#include "ancfit/general/csv.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/format.hpp"
#include "ancfit/general/text_file.hpp"
#include "general/csv_reader.hpp"

namespace ancfit {
namespace {

namespace fs = std::filesystem;

constexpr const char* kTankColumns = "columns z, x, y and optionally s, sigma_x, sigma_y, marker";

// A raw-tracks file given where a tank run is expected.
std::string tracks_hint(const std::string& column) {
  return column == "t" ? "; a file of raw marker tracks? average it with 'ancfit average'" : std::string();
}

std::string label(const TankMarker& marker) {
  return marker.id.empty() ? std::string("marker") : "marker '" + marker.id + "'";
}

// A marker id as a CSV cell: quoted when it would not read back as itself.
std::string id_cell(const std::string& id) {
  const bool plain = id.find_first_of(",\"") == std::string::npos && trim_cell(id) == id;
  if (plain) return id;
  std::string quoted = "\"";
  for (char ch : id) quoted += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return quoted + "\"";
}

}  // namespace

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
  double parsed = 0.0;
  if (read_cell_number(trim_cell(*value), parsed) != CellNumber::Finite)
    throw InputError(source.string() + ": metadata '" + key + "': expected a number, got " + shown_cell(*value));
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
  const std::string text = read_text_file(path);
  TankRun run;
  run.source = path;
  run.metadata = parse_metadata(text, path);

  QuotedCsvReader<7> reader(path.string(), text.data(), text.data() + text.size());
  try {
    reader.read_header(io::ignore_missing_column, "z", "x", "y", "s", "sigma_x", "sigma_y", "marker");
  } catch (...) {
    rethrow_csv_error(path, reader.get_file_line(), kTankColumns, tracks_hint);
  }
  const unsigned header_line = reader.get_file_line();
  for (const char* required : {"z", "x", "y"})
    if (!reader.has_column(required))
      throw InputError(where(path, header_line) + "missing column '" + required + "' (expected " + kTankColumns + ")");
  const bool has_s = reader.has_column("s"), has_marker = reader.has_column("marker");
  const bool has_sigma_x = reader.has_column("sigma_x"), has_sigma_y = reader.has_column("sigma_y");
  if (has_sigma_x != has_sigma_y)
    throw InputError(where(path, header_line) + "column " +
                     (has_sigma_x ? "sigma_x given without sigma_y" : "sigma_y given without sigma_x") +
                     " (expected both or neither)");

  std::unordered_map<std::string, unsigned> id_line;
  for (;;) {
    char *z = nullptr, *x = nullptr, *y = nullptr, *s = nullptr, *sigma_x = nullptr, *sigma_y = nullptr, *id = nullptr;
    bool got = false;
    try {
      got = reader.read_row(z, x, y, s, sigma_x, sigma_y, id);
    } catch (...) {
      rethrow_csv_error(path, reader.get_file_line(), kTankColumns, tracks_hint);
    }
    if (!got) break;
    const unsigned line = reader.get_file_line();
    TankMarker marker;
    marker.line = static_cast<int>(line);
    marker.z = parse_number(z, path, line, "z");
    marker.x = parse_number(x, path, line, "x");
    marker.y = parse_number(y, path, line, "y");
    if (has_s) marker.s = parse_number(s, path, line, "s");
    if (has_sigma_x) {
      marker.sigma_x = parse_number(sigma_x, path, line, "sigma_x");
      marker.sigma_y = parse_number(sigma_y, path, line, "sigma_y");
      for (const auto& [name, value] : {std::pair{"sigma_x", *marker.sigma_x}, std::pair{"sigma_y", *marker.sigma_y}})
        if (!(value > 0.0))
          throw InputError(where(path, line) + "column " + name + ": expected a standard uncertainty > 0 m, got " +
                           format_number(value));
    }
    if (has_marker) {
      marker.id = id ? id : "";
      if (marker.id.empty())
        throw InputError(where(path, line) + "column marker: expected a marker id, got an empty cell");
      const auto [seen, inserted] = id_line.emplace(marker.id, line);
      if (!inserted)
        throw InputError(where(path, line) + "column marker: duplicate marker id '" + marker.id + "' (first on line " +
                         std::to_string(seen->second) + ")");
    }
    run.markers.push_back(std::move(marker));
  }
  if (run.markers.empty())
    throw InputError(where(path, header_line) + "no data rows after the header (expected at least one marker)");
  return run;
}

// ----------------------------------------------------------------- write --

void write_tank_run(const TankRun& run, const fs::path& path) {
  const auto all_or_none = [&](auto has, const char* what) {
    const auto count = std::count_if(run.markers.begin(), run.markers.end(), has);
    if (count != 0 && count != static_cast<std::ptrdiff_t>(run.markers.size()))
      throw std::invalid_argument(std::string("write_tank_run: ") + what + " given for some markers only");
    return count != 0;
  };
  const bool has_s = all_or_none([](const TankMarker& m) { return m.s.has_value(); }, "s");
  const bool has_sigma =
      all_or_none([](const TankMarker& m) { return m.sigma_x.has_value() || m.sigma_y.has_value(); }, "sigma");
  const bool has_id = all_or_none([](const TankMarker& m) { return !m.id.empty(); }, "marker id");

  std::string out;
  for (const auto& [key, value] : run.metadata) {
    if (!is_metadata_key(key))
      throw std::invalid_argument("write_tank_run: metadata key '" + key + "' is not letters, digits, '_', '-', '.'");
    if (value.find_first_of("\r\n") != std::string::npos)
      throw std::invalid_argument("write_tank_run: metadata '" + key + "' spans lines");
    out.append("# ").append(key).append(" = ").append(value).append("\n");
  }
  out += "z,x,y";
  if (has_s) out += ",s";
  if (has_sigma) out += ",sigma_x,sigma_y";
  if (has_id) out += ",marker";
  out += "\n";
  const auto add = [&](double value, const char* what) {
    if (!std::isfinite(value)) throw std::invalid_argument(std::string("write_tank_run: ") + what + " is not finite");
    out += format_exact(value);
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

void check_tank_run_geometry(const TankRun& run, double length_in_air, double pipe_length, int free_parameters) {
  constexpr double kTolerance = 1e-9;  // m
  const double bottom = pipe_length - length_in_air;
  for (const TankMarker& m : run.markers) {
    const std::string at = where(run.source, static_cast<unsigned>(m.line));
    if (!(m.z > 0.0))
      throw InputError(at + "column z: " + label(m) + " at z = " + format_number(m.z) +
                       " m is above the waterline (expected a depth z > 0 m below it)");
    if (m.z > bottom + kTolerance)
      throw InputError(at + "column z: " + label(m) + " at z = " + format_number(m.z) +
                       " m is below the bottom of the pipe (expected z <= " + format_number(bottom) +
                       " m: pipe length " + format_number(pipe_length) + " m less " + format_number(length_in_air) +
                       " m in air)" + (m.z > 10.0 * bottom ? "; are the data in millimetres? (expected metres)" : ""));
    // Millimetres for metres put the markers metres off the axis.
    const double off_axis = std::max(std::abs(m.x), std::abs(m.y));
    if (off_axis > pipe_length)
      throw InputError(at + "columns x, y: " + label(m) + " at (x, y) = (" + format_number(m.x) + ", " +
                       format_number(m.y) + ") m is farther off the axis than the pipe is long (" +
                       format_number(pipe_length) + " m): are the data in millimetres? (expected metres)");
    if (m.s && (*m.s < -kTolerance || *m.s > pipe_length + kTolerance))
      throw InputError(at + "column s: " + label(m) + " at s = " + format_number(*m.s) +
                       " m is off the pipe (expected 0 <= s <= " + format_number(pipe_length) + " m)");
  }
  const std::size_t points = 2 * run.markers.size();
  if (free_parameters > 0 && points < static_cast<std::size_t>(free_parameters))
    throw InputError(where(run.source, 0) + std::to_string(run.markers.size()) + " markers give " +
                     std::to_string(points) + " points (x and y), fewer than the " + std::to_string(free_parameters) +
                     " free parameters (expected at least one point per parameter)");
}

void check_tank_run_metadata(const TankRun& run, const Case& c, const std::filesystem::path& case_file,
                             const std::vector<std::string>& free_keys) {
  const auto is_free = [&](const std::string& key) {
    return std::find(free_keys.begin(), free_keys.end(), key) != free_keys.end();
  };
  const auto mismatch = [&](const std::string& meta, const std::string& found, const std::string& key,
                            const std::string& expected) {
    throw InputError(run.source.string() + ": metadata " + meta + " = " + found + " does not match the case " +
                     case_file.string() + " (" + key + " = " + expected +
                     "): the run may belong to another case; give the run its own case, or set "
                     "check_metadata = false in the fit file's [[case]] if the difference is intended");
  };
  const struct {
    const char* meta;
    const char* key;
    double value;
  } numbers[] = {{"rpm", "drive.rpm", c.drive.rpm},
                 {"current_speed", "environment.current_speed", c.environment.current_speed},
                 {"length_in_air", "environment.length_in_air", c.environment.length_in_air}};
  for (const auto& n : numbers) {
    const std::optional<double> found = run.number(n.meta);
    if (!found || is_free(n.key)) continue;
    if (std::abs(*found - n.value) > 1e-3 * std::max(std::abs(*found), std::abs(n.value)) + 1e-12)
      mismatch(n.meta, format_number(*found), n.key, format_number(n.value));
  }
  if (const std::optional<std::string> name = run.text("name"); name && *name != c.name)
    mismatch("name", "\"" + *name + "\"", "name", "\"" + c.name + "\"");
}

}  // namespace ancfit

// Reading and checking a force-table file (force_table_reader.hpp).  The
// header is read by hand, to name file columns in messages; the rows are
// split by fast-cpp-csv-parser and grouped into one grid per rpm.
#include "ancfit/data/force_table_reader.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

#include "ancfit/general/csv.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/format.hpp"
#include "ancfit/general/text_file.hpp"
#include "general/csv_reader.hpp"

namespace ancfit {
namespace {

namespace fs = std::filesystem;

constexpr int kColumns = 6;
constexpr std::array<const char*, kColumns> kColumnNames = {"rpm", "tilt_deg", "oblique_deg", "fx", "fy", "fz"};
constexpr double kDegree = std::numbers::pi / 180.0;

using CommentPolicy = io::single_and_empty_line_comment<'#'>;
// Quoted cells as in tank runs.
using Reader = QuotedCsvReader<kColumns>;
// For each file column, the logical column (index into kColumnNames).
using ColumnOrder = std::array<int, kColumns>;

std::string expected_columns() { return "rpm, tilt_deg, oblique_deg, fx, fy, fz"; }

[[noreturn]] void fail(const std::string& file, unsigned line, const std::string& what) {
  throw InputError(file + ":" + std::to_string(line) + ": " + what);
}

struct Row {
  double value[kColumns];  // rpm, tilt_deg, oblique_deg, fx, fy, fz (by logical column)
  unsigned line;
};

// Parses one cell (already trimmed by the reader).
double parse_cell(const char* text, const std::string& file, unsigned line, int column, const char* name) {
  const std::string where = "column " + std::to_string(column) + " (" + name + "): ";
  const std::string_view cell = trim_cell(text ? std::string_view(text) : std::string_view());
  double x = 0.0;
  switch (read_cell_number(cell, x)) {
    case CellNumber::Finite:
      return x;
    case CellNumber::Empty:
      fail(file, line, where + "expected a number, got an empty cell");
    case CellNumber::OutOfRange:
    case CellNumber::NotFinite:
      fail(file, line, where + "expected a finite number, got \"" + std::string(cell) + "\"");
    case CellNumber::NotANumber:
      break;
  }
  fail(file, line, where + "expected a number, got \"" + std::string(cell) + "\"");
}

// The file column (1-based) of each logical column in the header `cells`;
// InputError on an unknown, repeated or missing column.
ColumnOrder column_order(const std::vector<std::string>& cells, const std::string& file, unsigned line_number) {
  ColumnOrder logical{};
  std::array<int, kColumns> position;  // file column (1-based) of each logical column, 0 = absent
  position.fill(0);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const int column = static_cast<int>(i) + 1;
    const auto it =
        std::find_if(kColumnNames.begin(), kColumnNames.end(), [&](const char* name) { return cells[i] == name; });
    if (it == kColumnNames.end())
      fail(file, line_number,
           "column " + std::to_string(column) + ": unexpected column \"" + cells[i] +
               "\" in the header (expected exactly the columns " + expected_columns() + ")");
    const int k = static_cast<int>(it - kColumnNames.begin());
    if (position[k] != 0)
      fail(file, line_number,
           "column " + std::to_string(column) + ": column \"" + cells[i] +
               "\" appears twice in the header (first in column " + std::to_string(position[k]) + ")");
    position[k] = column;
    logical[i] = k;
  }
  for (int k = 0; k < kColumns; ++k)
    if (position[k] == 0)
      fail(file, line_number,
           std::string("missing column \"") + kColumnNames[k] + "\" in the header (expected the columns " +
               expected_columns() + ")");
  return logical;
}

// Reads the header by hand (to name positions in messages).
ColumnOrder read_header(Reader& reader, const std::string& file) {
  char* line = nullptr;
  do {
    line = reader.next_line();
    if (!line) throw InputError(file + ": no header line (expected the columns " + expected_columns() + ")");
  } while (CommentPolicy::is_comment(line));
  const unsigned line_number = reader.get_file_line();
  std::string_view text(line);
  if (line_number == 1 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // BOM
  std::vector<std::string> cells = split_cells(text);
  for (std::string& cell : cells) cell = unquote_cell(cell);
  const ColumnOrder logical = column_order(cells, file, line_number);
  reader.set_header(cells[0], cells[1], cells[2], cells[3], cells[4], cells[5]);
  return logical;
}

// One data row's cells, in file order, as a Row; the angles within [-180, 180].
Row parse_row(char* const (&cell)[kColumns], const ColumnOrder& logical, const std::string& file, unsigned line) {
  Row row{};
  row.line = line;
  for (int i = 0; i < kColumns; ++i)
    row.value[logical[i]] = parse_cell(cell[i], file, row.line, i + 1, kColumnNames[logical[i]]);
  for (int k : {1, 2}) {
    if (std::abs(row.value[k]) > 180.0) {
      const int column = static_cast<int>(std::find(logical.begin(), logical.end(), k) - logical.begin()) + 1;
      fail(file, row.line,
           "column " + std::to_string(column) + " (" + kColumnNames[k] +
               "): expected an angle in degrees within [-180, 180], got " + format_significant(row.value[k], 10));
    }
  }
  return row;
}

std::vector<Row> read_rows(Reader& reader, const std::string& file) {
  std::vector<Row> rows;
  try {
    const ColumnOrder logical = read_header(reader, file);
    char* cell[kColumns];
    for (;;) {
      bool more = false;
      try {
        more = reader.read_row(cell[0], cell[1], cell[2], cell[3], cell[4], cell[5]);
      } catch (const io::error::too_few_columns&) {
        fail(file, reader.get_file_line(), "expected 6 columns (" + expected_columns() + "), found fewer");
      } catch (const io::error::too_many_columns&) {
        fail(file, reader.get_file_line(), "expected 6 columns (" + expected_columns() + "), found more");
      }
      if (!more) break;
      rows.push_back(parse_row(cell, logical, file, reader.get_file_line()));
    }
  } catch (const io::error::base& e) {
    // Anything else the parser objects to (e.g. a line longer than 2^24).
    fail(file, reader.get_file_line(), e.what());
  }
  if (rows.empty())
    throw InputError(file + ": no data rows after the header (expected rows of " + expected_columns() + ")");
  return rows;
}

std::string point_text(double rpm, double tilt, double oblique) {
  return "rpm " + format_significant(rpm, 10) + ", tilt_deg " + format_significant(tilt, 10) + ", oblique_deg " +
         format_significant(oblique, 10);
}

// Duplicates, in file order.
void check_no_duplicates(const std::vector<Row>& rows, const std::string& file) {
  std::map<std::array<double, 3>, unsigned> seen;
  for (const Row& row : rows) {
    const std::array<double, 3> key = {row.value[0], row.value[1], row.value[2]};
    const auto [it, inserted] = seen.emplace(key, row.line);
    if (!inserted)
      fail(file, row.line,
           "duplicate point " + point_text(key[0], key[1], key[2]) + " (also at line " + std::to_string(it->second) +
               ")");
  }
}

// The grid of one rpm from its rows: every tilt with every oblique angle.
ForceGrid make_grid(double rpm, const std::vector<const Row*>& group, const std::string& file) {
  const unsigned first = group.front()->line;
  std::set<double> tilt_set, oblique_set;
  for (const Row* row : group) {
    tilt_set.insert(row->value[1]);
    oblique_set.insert(row->value[2]);
  }
  const std::vector<double> tilts(tilt_set.begin(), tilt_set.end());
  const std::vector<double> obliques(oblique_set.begin(), oblique_set.end());
  const auto too_few = [&](const char* axis, const std::vector<double>& values) {
    if (values.size() >= 2) return;
    fail(file, first,
         "rpm " + format_significant(rpm, 10) + ": only 1 " + axis + " value (" +
             format_significant(values.front(), 10) +
             "); each rpm needs at least 2 tilt_deg and 2 oblique_deg values (the rows of rpm " +
             format_significant(rpm, 10) + " start here)");
  };
  too_few("tilt_deg", tilts);
  too_few("oblique_deg", obliques);

  ForceGrid grid;
  grid.rpm = rpm;
  grid.first_line = static_cast<int>(first);
  const auto nt = static_cast<Eigen::Index>(tilts.size());
  const auto na = static_cast<Eigen::Index>(obliques.size());
  Eigen::MatrixXi filled = Eigen::MatrixXi::Zero(nt, na);
  for (auto& f : grid.force) f.setZero(nt, na);
  for (const Row* row : group) {
    const auto i = std::lower_bound(tilts.begin(), tilts.end(), row->value[1]) - tilts.begin();
    const auto j = std::lower_bound(obliques.begin(), obliques.end(), row->value[2]) - obliques.begin();
    filled(i, j) = 1;
    for (int k = 0; k < 3; ++k) grid.force[k](i, j) = row->value[3 + k];
  }
  for (Eigen::Index i = 0; i < nt; ++i)
    for (Eigen::Index j = 0; j < na; ++j)
      if (!filled(i, j))
        fail(file, first,
             "rpm " + format_significant(rpm, 10) + ": no row for tilt_deg " + format_significant(tilts[i], 10) +
                 ", oblique_deg " + format_significant(obliques[j], 10) +
                 " (each rpm needs every tilt_deg with every oblique_deg: " + std::to_string(nt) + " x " +
                 std::to_string(na) + " = " + std::to_string(nt * na) + " rows, found " + std::to_string(group.size()) +
                 "; the rows of rpm " + format_significant(rpm, 10) + " start here)");
  for (double t : tilts) grid.tilt.push_back(t * kDegree);
  for (double a : obliques) grid.oblique.push_back(a * kDegree);
  return grid;
}

}  // namespace

ForceTable read_force_table(const fs::path& path) {
  const std::string file = path.string();
  std::error_code error;
  if (!fs::is_regular_file(path, error)) throw InputError(file + ": cannot open the force table (no such file)");
  std::string text;
  try {
    text = read_text_file(path);
  } catch (const InputError&) {
    throw InputError(file + ": cannot open the force table");
  }
  Reader reader(file, text.data(), text.data() + text.size());
  const std::vector<Row> rows = read_rows(reader, file);
  check_no_duplicates(rows, file);

  // Group by rpm (exact values as read), in increasing rpm.
  std::map<double, std::vector<const Row*>> by_rpm;
  for (const Row& row : rows) by_rpm[row.value[0]].push_back(&row);
  ForceTable table;
  table.file = path;
  for (const auto& [rpm, group] : by_rpm) table.grids.push_back(make_grid(rpm, group, file));
  return table;
}

std::shared_ptr<const ForceTable> read_case_force_table(const Case& c) {
  if (c.hydro.model != HydroModel::Table) return nullptr;
  if (c.hydro.table.empty())
    throw InputError((c.source.empty() ? std::string("case") : c.source.string()) +
                     ": hydro.table: expected a force table file for model \"table\", got "
                     "nothing");
  return std::make_shared<const ForceTable>(read_force_table(c.hydro.table));
}

}  // namespace ancfit

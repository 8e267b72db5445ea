// Hydrodynamic force tables: reading, checking, interpolating (force_table.hpp)
// and the table force model (model.md §6, model = "table").
#include "jet_force.hpp"
#include "ancfit/model/force_table.hpp"

#include <ceres/jet.h>

// fast-cpp-csv-parser copies file names with strncpy into fixed buffers
// (always terminated); GCC's truncation warning about it is noise.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstringop-truncation"
#include <libfccp/csv.h>
#pragma GCC diagnostic pop

#include <Eigen/QR>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <string_view>
#include <system_error>
#include <utility>

#include "ancfit/general/errors.hpp"

namespace ancfit {
namespace {

namespace fs = std::filesystem;

constexpr int kColumns = 6;
constexpr std::array<const char*, kColumns> kColumnNames = {"rpm", "tilt_deg", "oblique_deg",
                                                            "fx",  "fy",       "fz"};
constexpr double kDegree = std::numbers::pi / 180.0;

using CommentPolicy = io::single_and_empty_line_comment<'#'>;
using Reader = io::CSVReader<kColumns, io::trim_chars<' ', '\t'>, io::no_quote_escape<','>,
                             io::throw_on_overflow, CommentPolicy>;

std::string number(double x, int precision = 10) {
  std::ostringstream out;
  out.precision(precision);
  out << x;
  return out.str();
}

std::string expected_columns() { return "rpm, tilt_deg, oblique_deg, fx, fy, fz"; }

[[noreturn]] void fail(const std::string& file, unsigned line, const std::string& what) {
  throw InputError(file + ":" + std::to_string(line) + ": " + what);
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

struct Row {
  double value[kColumns];  // rpm, tilt_deg, oblique_deg, fx, fy, fz (by logical column)
  unsigned line;
};

// Parses one cell (already trimmed by the reader).
double parse_cell(const char* text, const std::string& file, unsigned line, int column,
                  const char* name) {
  const std::string where = "column " + std::to_string(column) + " (" + name + "): ";
  std::string_view cell = trim(text ? std::string_view(text) : std::string_view());
  if (cell.empty()) fail(file, line, where + "expected a number, got an empty cell");
  std::string_view digits = cell;
  if (digits.front() == '+') {
    digits.remove_prefix(1);
    if (digits.empty() || digits.front() == '-' || digits.front() == '+')
      fail(file, line, where + "expected a number, got \"" + std::string(cell) + "\"");
  }
  double x = 0.0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), x);
  if (error == std::errc::result_out_of_range)
    fail(file, line, where + "expected a finite number, got \"" + std::string(cell) + "\"");
  if (error != std::errc() || end != digits.data() + digits.size())
    fail(file, line, where + "expected a number, got \"" + std::string(cell) + "\"");
  if (!std::isfinite(x))
    fail(file, line, where + "expected a finite number, got \"" + std::string(cell) + "\"");
  return x;
}

// Reads the header by hand (to name positions in messages), returns, for each
// file column, the logical column (index into kColumnNames).
std::array<int, kColumns> read_header(Reader& reader, const std::string& file) {
  char* line = nullptr;
  do {
    line = reader.next_line();
    if (!line)
      throw InputError(file + ": no header line (expected the columns " + expected_columns() + ")");
  } while (CommentPolicy::is_comment(line));
  const unsigned line_number = reader.get_file_line();
  std::string_view text(line);
  if (line_number == 1 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // BOM

  std::vector<std::string> cells;
  for (std::size_t start = 0;;) {
    const std::size_t comma = text.find(',', start);
    cells.emplace_back(
        trim(text.substr(start, comma == std::string_view::npos ? text.npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }

  std::array<int, kColumns> logical{};
  std::array<int, kColumns> position;  // file column (1-based) of each logical column, 0 = absent
  position.fill(0);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const int column = static_cast<int>(i) + 1;
    const auto it = std::find_if(kColumnNames.begin(), kColumnNames.end(),
                                 [&](const char* name) { return cells[i] == name; });
    if (it == kColumnNames.end())
      fail(file, line_number,
           "column " + std::to_string(column) + ": unexpected column \"" + cells[i] +
               "\" in the header (expected exactly the columns " + expected_columns() + ")");
    const int k = static_cast<int>(it - kColumnNames.begin());
    if (position[k] != 0)
      fail(file, line_number,
           "column " + std::to_string(column) + ": column \"" + cells[i] +
               "\" appears twice in the header (first in column " + std::to_string(position[k]) +
               ")");
    position[k] = column;
    logical[i] = k;
  }
  for (int k = 0; k < kColumns; ++k)
    if (position[k] == 0)
      fail(file, line_number,
           std::string("missing column \"") + kColumnNames[k] +
               "\" in the header (expected the columns " + expected_columns() + ")");
  reader.set_header(cells[0], cells[1], cells[2], cells[3], cells[4], cells[5]);
  return logical;
}

std::string point_text(double rpm, double tilt, double oblique) {
  return "rpm " + number(rpm) + ", tilt_deg " + number(tilt) + ", oblique_deg " + number(oblique);
}

// Column-major least squares helpers.
void monomials(double xi, double eta, int degree, const std::vector<std::array<int, 2>>& powers,
               double* out) {
  double xp[16], ep[16];
  xp[0] = ep[0] = 1.0;
  for (int i = 1; i <= degree; ++i) {
    xp[i] = xp[i - 1] * xi;
    ep[i] = ep[i - 1] * eta;
  }
  for (std::size_t m = 0; m < powers.size(); ++m) out[m] = xp[powers[m][0]] * ep[powers[m][1]];
}

// The cell [i, i+1] of `grid` holding x (already clamped into the range).
std::size_t cell_of(const std::vector<double>& grid, double x) {
  const auto it = std::upper_bound(grid.begin(), grid.end(), x);
  std::size_t i = it == grid.begin() ? 0 : static_cast<std::size_t>(it - grid.begin()) - 1;
  return std::min(i, grid.size() - 2);
}

}  // namespace

ForceTable read_force_table(const fs::path& path) {
  const std::string file = path.string();
  std::error_code error;
  if (!fs::is_regular_file(path, error))
    throw InputError(file + ": cannot open the force table (no such file)");
  std::unique_ptr<Reader> reader;
  try {
    reader = std::make_unique<Reader>(file);
  } catch (const io::error::base&) {
    throw InputError(file + ": cannot open the force table");
  }

  std::vector<Row> rows;
  try {
    const std::array<int, kColumns> logical = read_header(*reader, file);
    char* cell[kColumns];
    for (;;) {
      bool more = false;
      try {
        more = reader->read_row(cell[0], cell[1], cell[2], cell[3], cell[4], cell[5]);
      } catch (const io::error::too_few_columns&) {
        fail(file, reader->get_file_line(),
             "expected 6 columns (" + expected_columns() + "), found fewer");
      } catch (const io::error::too_many_columns&) {
        fail(file, reader->get_file_line(),
             "expected 6 columns (" + expected_columns() + "), found more");
      }
      if (!more) break;
      Row row{};
      row.line = reader->get_file_line();
      for (int i = 0; i < kColumns; ++i)
        row.value[logical[i]] =
            parse_cell(cell[i], file, row.line, i + 1, kColumnNames[logical[i]]);
      for (int k : {1, 2}) {
        if (std::abs(row.value[k]) > 180.0) {
          const int column =
              static_cast<int>(std::find(logical.begin(), logical.end(), k) - logical.begin()) + 1;
          fail(file, row.line,
               "column " + std::to_string(column) + " (" + kColumnNames[k] +
                   "): expected an angle in degrees within [-180, 180], got " +
                   number(row.value[k]));
        }
      }
      rows.push_back(row);
    }
  } catch (const io::error::base& e) {
    // Anything else the parser objects to (e.g. a line longer than 2^24).
    fail(file, reader->get_file_line(), e.what());
  }
  if (rows.empty())
    throw InputError(file + ": no data rows after the header (expected rows of " +
                     expected_columns() + ")");

  // Duplicates, in file order.
  {
    std::map<std::array<double, 3>, unsigned> seen;
    for (const Row& row : rows) {
      const std::array<double, 3> key = {row.value[0], row.value[1], row.value[2]};
      const auto [it, inserted] = seen.emplace(key, row.line);
      if (!inserted)
        fail(file, row.line,
             "duplicate point " + point_text(key[0], key[1], key[2]) + " (also at line " +
                 std::to_string(it->second) + ")");
    }
  }

  // Group by rpm (exact values as read), in increasing rpm.
  std::map<double, std::vector<const Row*>> by_rpm;
  for (const Row& row : rows) by_rpm[row.value[0]].push_back(&row);

  ForceTable table;
  table.file = path;
  for (const auto& [rpm, group] : by_rpm) {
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
           "rpm " + number(rpm) + ": only 1 " + axis + " value (" + number(values.front()) +
               "); each rpm needs at least 2 tilt_deg and 2 oblique_deg values (the rows of rpm " +
               number(rpm) + " start here)");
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
      const auto j =
          std::lower_bound(obliques.begin(), obliques.end(), row->value[2]) - obliques.begin();
      filled(i, j) = 1;
      for (int k = 0; k < 3; ++k) grid.force[k](i, j) = row->value[3 + k];
    }
    for (Eigen::Index i = 0; i < nt; ++i)
      for (Eigen::Index j = 0; j < na; ++j)
        if (!filled(i, j))
          fail(file, first,
               "rpm " + number(rpm) + ": no row for tilt_deg " + number(tilts[i]) +
                   ", oblique_deg " + number(obliques[j]) +
                   " (each rpm needs every tilt_deg with every oblique_deg: " + std::to_string(nt) +
                   " x " + std::to_string(na) + " = " + std::to_string(nt * na) + " rows, found " +
                   std::to_string(group.size()) + "; the rows of rpm " + number(rpm) +
                   " start here)");
    for (double t : tilts) grid.tilt.push_back(t * kDegree);
    for (double a : obliques) grid.oblique.push_back(a * kDegree);
    table.grids.push_back(std::move(grid));
  }
  return table;
}

double tilt_angle(const Eigen::Vector3d& t) { return std::atan2(t.x(), t.z()); }
double oblique_angle(const Eigen::Vector3d& t) { return std::atan2(t.y(), t.z()); }

// ---------------------------------------------------------------------------
// GridInterpolant

GridInterpolant::GridInterpolant(const ForceGrid& grid, TableInterpolation method, int degree,
                                 const fs::path& file)
    : method_(method),
      degree_(degree),
      rpm_(grid.rpm),
      tilt_(grid.tilt),
      oblique_(grid.oblique),
      force_(grid.force) {
  if (method_ != TableInterpolation::Polynomial) return;
  const auto nt = static_cast<Eigen::Index>(tilt_.size());
  const auto na = static_cast<Eigen::Index>(oblique_.size());
  for (int total = 0; total <= degree_; ++total)
    for (int j = 0; j <= total; ++j) powers_.push_back({total - j, j});
  const auto m = static_cast<Eigen::Index>(powers_.size());
  if (degree_ < 0 || degree_ > 15 || nt < degree_ + 1 || na < degree_ + 1 || nt * na < m)
    throw InputError(file.string() + ":" + std::to_string(grid.first_line) + ": rpm " +
                     number(rpm_) + ": a polynomial surface of degree " + std::to_string(degree_) +
                     " (hydro.table_degree) has " + std::to_string(m) +
                     " coefficients and needs at least " + std::to_string(degree_ + 1) +
                     " tilt_deg and " + std::to_string(degree_ + 1) +
                     " oblique_deg values; this rpm has " + std::to_string(nt) + " x " +
                     std::to_string(na) + " (lower hydro.table_degree or use bilinear)");

  tilt_centre_ = 0.5 * (tilt_.front() + tilt_.back());
  tilt_half_ = 0.5 * (tilt_.back() - tilt_.front());
  oblique_centre_ = 0.5 * (oblique_.front() + oblique_.back());
  oblique_half_ = 0.5 * (oblique_.back() - oblique_.front());

  Eigen::MatrixXd design(nt * na, m);
  Eigen::MatrixXd values(nt * na, 3);
  for (Eigen::Index i = 0; i < nt; ++i)
    for (Eigen::Index j = 0; j < na; ++j) {
      const Eigen::Index row = i * na + j;
      Eigen::VectorXd basis(m);
      monomials((tilt_[i] - tilt_centre_) / tilt_half_,
                (oblique_[j] - oblique_centre_) / oblique_half_, degree_, powers_, basis.data());
      design.row(row) = basis.transpose();
      for (int k = 0; k < 3; ++k) values(row, k) = force_[k](i, j);
    }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design);
  if (qr.rank() < m)
    throw InputError(file.string() + ":" + std::to_string(grid.first_line) + ": rpm " +
                     number(rpm_) + ": the grid does not determine a polynomial of degree " +
                     std::to_string(degree_) + " (rank " + std::to_string(qr.rank()) + " < " +
                     std::to_string(m) + ")");
  coefficients_ = qr.solve(values);
}

Eigen::Vector3d GridInterpolant::evaluate(double theta, double alpha,
                                          Eigen::Matrix<double, 3, 2>* gradient) const {
  return method_ == TableInterpolation::Polynomial ? polynomial(theta, alpha, gradient)
                                                   : bilinear(theta, alpha, gradient);
}

Eigen::Vector3d GridInterpolant::bilinear(double theta, double alpha,
                                          Eigen::Matrix<double, 3, 2>* gradient) const {
  const bool tilt_inside = theta >= tilt_.front() && theta <= tilt_.back();
  const bool oblique_inside = alpha >= oblique_.front() && alpha <= oblique_.back();
  const double x = std::clamp(theta, tilt_.front(), tilt_.back());
  const double y = std::clamp(alpha, oblique_.front(), oblique_.back());
  const std::size_t i = cell_of(tilt_, x), j = cell_of(oblique_, y);
  const double hx = tilt_[i + 1] - tilt_[i], hy = oblique_[j + 1] - oblique_[j];
  const double u = (x - tilt_[i]) / hx, w = (y - oblique_[j]) / hy;
  const auto ii = static_cast<Eigen::Index>(i), jj = static_cast<Eigen::Index>(j);
  Eigen::Vector3d f;
  for (int k = 0; k < 3; ++k) {
    const Eigen::MatrixXd& g = force_[k];
    const double f00 = g(ii, jj), f10 = g(ii + 1, jj), f01 = g(ii, jj + 1), f11 = g(ii + 1, jj + 1);
    f[k] = (1 - u) * (1 - w) * f00 + u * (1 - w) * f10 + (1 - u) * w * f01 + u * w * f11;
    if (gradient) {
      (*gradient)(k, 0) = tilt_inside ? ((1 - w) * (f10 - f00) + w * (f11 - f01)) / hx : 0.0;
      (*gradient)(k, 1) = oblique_inside ? ((1 - u) * (f01 - f00) + u * (f11 - f10)) / hy : 0.0;
    }
  }
  return f;
}

Eigen::Vector3d GridInterpolant::polynomial(double theta, double alpha,
                                            Eigen::Matrix<double, 3, 2>* gradient) const {
  const bool tilt_inside = theta >= tilt_.front() && theta <= tilt_.back();
  const bool oblique_inside = alpha >= oblique_.front() && alpha <= oblique_.back();
  const double xi = (std::clamp(theta, tilt_.front(), tilt_.back()) - tilt_centre_) / tilt_half_;
  const double eta =
      (std::clamp(alpha, oblique_.front(), oblique_.back()) - oblique_centre_) / oblique_half_;
  double xp[17], ep[17];
  xp[0] = ep[0] = 1.0;
  for (int i = 1; i <= degree_; ++i) {
    xp[i] = xp[i - 1] * xi;
    ep[i] = ep[i - 1] * eta;
  }
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  Eigen::Vector3d d_xi = Eigen::Vector3d::Zero(), d_eta = Eigen::Vector3d::Zero();
  for (std::size_t m = 0; m < powers_.size(); ++m) {
    const int p = powers_[m][0], q = powers_[m][1];
    const Eigen::Vector3d c = coefficients_.row(static_cast<Eigen::Index>(m)).transpose();
    f += c * (xp[p] * ep[q]);
    if (gradient) {
      if (p > 0) d_xi += c * (p * xp[p - 1] * ep[q]);
      if (q > 0) d_eta += c * (q * xp[p] * ep[q - 1]);
    }
  }
  if (gradient) {
    gradient->col(0) = tilt_inside ? Eigen::Vector3d(d_xi / tilt_half_) : Eigen::Vector3d::Zero();
    gradient->col(1) =
        oblique_inside ? Eigen::Vector3d(d_eta / oblique_half_) : Eigen::Vector3d::Zero();
  }
  return f;
}

// ---------------------------------------------------------------------------
// ForceTableInterpolator

ForceTableInterpolator::ForceTableInterpolator(const ForceTable& table, double rpm,
                                               TableInterpolation method, int degree)
    : rpm_(rpm) {
  if (table.grids.empty()) throw InputError(table.file.string() + ": no data rows");
  for (const ForceGrid& grid : table.grids) grids_.emplace_back(grid, method, degree, table.file);
  const std::size_t n = grids_.size();
  if (rpm <= grids_.front().rpm()) {
    lower_ = upper_ = 0;
    clamped_ = rpm < grids_.front().rpm();
  } else if (rpm >= grids_.back().rpm()) {
    lower_ = upper_ = n - 1;
    clamped_ = rpm > grids_.back().rpm();
  } else {
    upper_ = 1;
    while (grids_[upper_].rpm() <= rpm) ++upper_;
    lower_ = upper_ - 1;
    weight_ = (rpm - grids_[lower_].rpm()) / (grids_[upper_].rpm() - grids_[lower_].rpm());
    if (weight_ == 0.0) upper_ = lower_;  // exactly on a table
  }
}

Eigen::Vector3d ForceTableInterpolator::evaluate(double theta, double alpha,
                                                 Eigen::Matrix<double, 3, 2>* gradient) const {
  if (lower_ == upper_) return grids_[lower_].evaluate(theta, alpha, gradient);
  Eigen::Matrix<double, 3, 2> g_lower, g_upper;
  const Eigen::Vector3d f_lower =
      grids_[lower_].evaluate(theta, alpha, gradient ? &g_lower : nullptr);
  const Eigen::Vector3d f_upper =
      grids_[upper_].evaluate(theta, alpha, gradient ? &g_upper : nullptr);
  if (gradient) *gradient = (1 - weight_) * g_lower + weight_ * g_upper;
  return (1 - weight_) * f_lower + weight_ * f_upper;
}

std::string ForceTableInterpolator::describe() const {
  const std::string here = "rpm " + number(rpm_, 6);
  const double lo = grids_.front().rpm(), hi = grids_.back().rpm();
  if (clamped_) {
    const double used = grids_[lower_].rpm();
    const std::string opposite =
        rpm_ * used < 0 ? " (spin opposite to the table's: its lift is not reversed)" : "";
    if (grids_.size() == 1)
      return here + " but the table has only " + number(used, 6) + " rpm: clamped to it" + opposite;
    return here + " outside the table's " + number(lo, 6) + ".." + number(hi, 6) +
           " rpm: clamped to the " + number(used, 6) + " rpm table" + opposite;
  }
  if (lower_ == upper_) return here + " (one of the file's tables)";
  return here + " between the " + number(grids_[lower_].rpm(), 6) + " and " +
         number(grids_[upper_].rpm(), 6) + " rpm tables (weight " + number(weight_, 3) + " on " +
         number(grids_[upper_].rpm(), 6) + ")";
}

// ---------------------------------------------------------------------------
// The table force

namespace {

using Jet6 = ceres::Jet<double, 6>;
constexpr double kNormalSpeedFloor = 1e-12;  // m/s

inline double value_of(double x) { return x; }
inline double value_of(const Jet6& x) { return x.a; }

// atan2 that stays finite (derivative zero) where y = x = 0.
template <typename T>
T safe_atan2(const T& y, const T& x) {
  using std::atan2;
  if (value_of(x) == 0.0 && value_of(y) == 0.0) return T(0.0);
  return atan2(y, x);
}

// The table's rpm at the reference speed with the case's spin ratio
// a = (D/2) omega / U: the force coefficients are functions of a (and the
// angles), so a table made at U_ref holds the case's coefficients at
// rpm U_ref / U.  Without current the force is zero anyway (U^2).
double equivalent_table_rpm(const Case& c) {
  const double current = c.environment.current_speed, reference = c.hydro.table_reference_speed;
  return current > 0.0 ? c.drive.rpm * reference / current : c.drive.rpm;
}

class TableForce final : public HydroForce {
 public:
  TableForce(const Case& c, std::shared_ptr<const ForceTable> table)
      : table_(std::move(table)),
        interpolator_(*table_, equivalent_table_rpm(c), c.hydro.table_interpolation,
                      c.hydro.table_degree),
        rpm_(c.drive.rpm),
        table_rpm_(equivalent_table_rpm(c)),
        method_(c.hydro.table_interpolation),
        degree_(c.hydro.table_degree),
        current_(c.environment.current_speed),
        reference_(c.hydro.table_reference_speed),
        factor_(std::pow(c.environment.current_speed / c.hydro.table_reference_speed, 2)),
        scale_(c.hydro.fx_scale, c.hydro.fy_scale, c.hydro.fz_scale) {
    if (!(current_ >= 0))
      throw InputError(table_->file.string() +
                       ": environment.current_speed: expected a current >= 0 for hydro.model "
                       "\"table\" (the table is for a current along +x), got " +
                       number(current_));
    const double radius = 0.5 * c.pipe.outer_diameter;
    spin_ratio_ = current_ > 0 ? radius * std::abs(c.drive.omega()) / current_ : 0.0;
    drag_coefficient_ = interpolate_coefficient(c.hydro.drag, spin_ratio_);
    damping_ = 0.5 * c.environment.water_density * c.pipe.outer_diameter * drag_coefficient_;
  }

  Eigen::Vector3d force(const Eigen::Vector3d& r_x, const Eigen::Vector3d& velocity,
                        Eigen::Matrix3d* d_tangent, Eigen::Matrix3d* d_velocity) const override {
    return hydro_detail::force_with_jacobians(*this, r_x, velocity, d_tangent, d_velocity);
  }

  template <typename Law>
  friend Eigen::Vector3d hydro_detail::force_with_jacobians(const Law&, const Eigen::Vector3d&,
                                                            const Eigen::Vector3d&,
                                                            Eigen::Matrix3d*, Eigen::Matrix3d*);

  std::string describe() const override {
    std::string text = "table " + table_->file.filename().string() + " (";
    text += method_ == TableInterpolation::Polynomial
                ? "least-squares polynomial of degree " + std::to_string(degree_)
                : std::string("bilinear");
    text += " in tilt and oblique), indexed by spin ratio: " + number(rpm_, 6) + " rpm at U = " +
            number(current_, 4) + " m/s is a = " + number(spin_ratio_, 4) + ", the table's " +
            number(table_rpm_, 6) + " rpm at U_ref = " + number(reference_, 4) + " m/s; " +
            interpolator_.describe() + "; scaled by (U/U_ref)^2 = " + number(factor_, 4) +
            ", transient drag damping C_D = " + number(drag_coefficient_, 3) +
            " at a = " + number(spin_ratio_, 3);
    if (scale_ != Eigen::Vector3d::Ones())
      text += ", scales fx " + number(scale_.x(), 4) + " fy " + number(scale_.y(), 4) + " fz " +
              number(scale_.z(), 4);
    return text;
  }

 private:
  template <typename T>
  Eigen::Matrix<T, 3, 1> evaluate(const Eigen::Matrix<T, 3, 1>& r_x,
                                  const Eigen::Matrix<T, 3, 1>& rdot) const {
    using std::sqrt;
    using Vec = Eigen::Matrix<T, 3, 1>;
    Vec f = Vec::Zero();
    const T length = sqrt(r_x.squaredNorm());
    if (!(value_of(length) > 0)) return f;  // collapsed gradient: no direction, no force

    // Steady part: the table at the pipe's angles, chained through the Jets.
    const T theta = safe_atan2(r_x[0], r_x[2]);
    const T alpha = safe_atan2(r_x[1], r_x[2]);
    Eigen::Matrix<double, 3, 2> gradient;
    const double theta0 = value_of(theta), alpha0 = value_of(alpha);
    const Eigen::Vector3d f0 = interpolator_.evaluate(theta0, alpha0, &gradient);
    for (int k = 0; k < 3; ++k)
      f[k] = factor_ * (T(f0[k]) + gradient(k, 0) * (theta - T(theta0)) +
                        gradient(k, 1) * (alpha - T(alpha0)));

    // Transient drag damping -1/2 rho_w D C_D |v_n| rdot_n (zero when rdot = 0).
    if (damping_ != 0) {
      const Vec t = r_x / length;
      Vec v = -rdot;
      v[0] += T(current_);
      const Vec v_n = v - v.dot(t) * t;
      const double speed_value = std::hypot(value_of(v_n[0]), value_of(v_n[1]), value_of(v_n[2]));
      if (speed_value >= kNormalSpeedFloor) {
        const Vec rdot_n = rdot - rdot.dot(t) * t;
        f -= (damping_ * sqrt(v_n.squaredNorm())) * rdot_n;
      }
    }
    for (int i = 0; i < 3; ++i) f[i] *= scale_[i];
    return f;
  }

  std::shared_ptr<const ForceTable> table_;
  ForceTableInterpolator interpolator_;
  double rpm_, table_rpm_;  // the case's, and the table's at the same spin ratio
  TableInterpolation method_;
  int degree_;
  double current_, reference_, factor_;
  double spin_ratio_ = 0, drag_coefficient_ = 0, damping_ = 0;
  Eigen::Vector3d scale_;
};

}  // namespace

std::unique_ptr<HydroForce> make_table_force(const Case& c,
                                             std::shared_ptr<const ForceTable> table) {
  return std::make_unique<TableForce>(c, std::move(table));
}

}  // namespace ancfit

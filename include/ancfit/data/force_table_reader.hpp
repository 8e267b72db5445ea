// The thesis' hydrodynamic force tables as read from their CSV files (the
// interpolation of model.md §6 is in model/force_table.hpp).
//
// File format (CSV, read with fast-cpp-csv-parser): lines starting with '#'
// and blank lines are comments; the first other line is the header, which
// must name exactly the columns rpm, tilt_deg, oblique_deg, fx, fy, fz (any
// order, no others); every further line is one point: the force per unit
// length (N/m, global x, y, z) at the reference current speed
// hydro.table_reference_speed, at the tilt theta = atan2(t_x, t_z) and the
// oblique angle alpha = atan2(t_y, t_z) of the pipe axis t, both in degrees
// in [-180, 180], for the given (signed) rpm.  Rows may come in any order.
// For every rpm the (tilt, oblique) points must form a full rectangular grid
// with at least 2 values per axis and no duplicate point.  Every cell is a
// finite number.  Errors are InputError "<file>:<line>: [column <n> (<name>): ]
// <what was expected>".
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <memory>
#include <vector>

#include "ancfit/case/case.hpp"

namespace ancfit {

// The table of one rpm, angles in radians.
struct ForceGrid {
  double rpm = 0.0;
  std::vector<double> tilt;              // rad, strictly increasing, size >= 2
  std::vector<double> oblique;           // rad, strictly increasing, size >= 2
  std::array<Eigen::MatrixXd, 3> force;  // force[k](i, j): component k at tilt[i], oblique[j], N/m
  int first_line = 0;                    // file line of the rpm's first row (for messages)
};

struct ForceTable {
  std::filesystem::path file;
  std::vector<ForceGrid> grids;  // rpm strictly increasing, at least one
};

// Reads and checks a table file (InputError on any defect).
ForceTable read_force_table(const std::filesystem::path& file);

// The table the case's hydrodynamic model reads (c.hydro.table), read once
// for the callers that share it; null unless hydro.model = "table".
// InputError when hydro.table is empty, or as read_force_table.
std::shared_ptr<const ForceTable> read_case_force_table(const Case& c);

}  // namespace ancfit

// Shared helpers for the tests: cases built in code and small utilities.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstring>
#include <numbers>

#include "ancfit/case/case.hpp"
#include "ancfit/fem/material.hpp"
#include "ancfit/model/model.hpp"
#include "ancfit/solvers/steady_solver.hpp"

namespace ancfit::test {

// The tank pipe (Table 3.1) as a bare structure: no gravity, no water, no
// hydrodynamics, top clamped, bottom free, Hookean with the given nu.
inline Case bare_pipe(int elements = 16, double poisson = 0.3) {
  Case c;
  c.name = "bare";
  c.pipe = PipeSpec{3.155, 0.01905, 0.01588, 2160.0, false};
  c.material.model = MaterialModel::Hookean;
  c.material.youngs_modulus = 0.640e9;
  c.material.poisson_ratio = poisson;
  c.environment.gravity = 0.0;
  c.environment.water_density = 0.0;
  c.environment.length_in_air = 0.0;
  c.boundary = {EndCondition::Clamped, EndCondition::Free};
  c.hydro.model = HydroModel::None;
  c.mesh.elements = elements;
  return c;
}

// Sets the material of `c` to `model` with small-strain Young's modulus E
// and Poisson's ratio nu (hyperelastic: c10 + c01 = mu / 2, c01 a fraction).
inline void set_material(Case& c, MaterialModel model, double youngs, double poisson, double c01_fraction = 0.3) {
  c.material.model = model;
  c.material.youngs_modulus = youngs;
  c.material.poisson_ratio = poisson;
  if (model != MaterialModel::Hookean) {
    const SmallStrainModuli m = moduli_from_youngs_poisson(youngs, poisson);
    const double fraction = model == MaterialModel::MooneyRivlin ? c01_fraction : 0.0;
    c.material.c01 = fraction * m.shear / 2.0;
    c.material.c10 = (1.0 - fraction) * m.shear / 2.0;
    c.material.bulk_modulus = m.bulk;
  }
}

inline LoadSpec point_load(double s, Vec3 force, Vec3 moment = {0, 0, 0}) {
  LoadSpec load;
  load.kind = LoadKind::Point;
  load.s = s;
  load.force = force;
  load.moment = moment;
  return load;
}

inline LoadSpec distributed_load(double s_from, double s_to, Vec3 force) {
  LoadSpec load;
  load.kind = LoadKind::Distributed;
  load.s_from = s_from;
  load.s_to = s_to;
  load.force = force;
  return load;
}

inline double second_moment(const Case& c) {
  return std::numbers::pi / 64.0 * (std::pow(c.pipe.outer_diameter, 4) - std::pow(c.pipe.inner_diameter, 4));
}
inline double area(const Case& c) {
  return std::numbers::pi / 4.0 * (std::pow(c.pipe.outer_diameter, 2) - std::pow(c.pipe.inner_diameter, 2));
}

// Solves the steady problem of c; returns all coordinates.
inline Eigen::VectorXd solve(const Case& c) {
  const Model model(c);
  SteadyOptions options;
  return solve_steady(model, options).coordinates;
}

// Coordinates of node `node` (12 entries).
inline Eigen::Matrix<double, 12, 1> node_coordinates(const Eigen::VectorXd& e, int node) {
  return e.segment<12>(12 * node);
}

// Same shape and the same bits (a NaN equals a NaN of the same bits): what
// "bitwise identical" means in the tests of threads, processes and resumes.
inline bool bitwise_equal(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

}  // namespace ancfit::test

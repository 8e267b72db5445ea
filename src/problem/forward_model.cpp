#include "ancfit/problem/forward_model.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "ancfit/case/case_io.hpp"
#include "ancfit/data/force_table_reader.hpp"
#include "ancfit/model/assembly.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/model/model.hpp"
#include "ancfit/case/parameters.hpp"
#include "ancfit/solvers/steady_solver.hpp"

namespace ancfit {
namespace {

// Full residual at fixed free coordinates `e` for the case c (prescribed
// coordinates replaced by c's own).
Eigen::VectorXd residual_at(const Case& c, const std::shared_ptr<const ForceTable>& table, const Eigen::VectorXd& e,
                            Eigen::VectorXd* prescribed) {
  const Model model(c, table);
  Eigen::VectorXd state = model.state_at_phase(0.0);
  for (int full : model.constraints().free_to_full()) state(full) = e(full);
  if (prescribed) *prescribed = state;
  const Assembler assembler(model, false);
  Eigen::VectorXd residual;
  assembler.steady(state, LoadLevel{}, residual, nullptr);
  return residual;
}

}  // namespace

ForwardModel::ForwardModel(Case base, std::vector<std::string> parameters, std::vector<MarkerLocation> markers)
    : base_(std::move(base)), parameters_(std::move(parameters)), markers_(std::move(markers)) {
  for (const auto& p : parameters_) get_parameter(base_, p);  // names checked once
  force_table_ = read_case_force_table(base_);
}

ForwardModel::ForwardModel(Case base, std::vector<std::string> parameters, std::vector<MarkerLocation> markers,
                           std::shared_ptr<const ForceTable> table)
    : base_(std::move(base)),
      parameters_(std::move(parameters)),
      markers_(std::move(markers)),
      force_table_(std::move(table)) {
  for (const auto& p : parameters_) get_parameter(base_, p);  // names checked once
}

Case ForwardModel::case_at(const std::vector<double>& values) const {
  Case c = base_;
  for (std::size_t i = 0; i < parameters_.size(); ++i) set_parameter(c, parameters_[i], values[i]);
  return c;
}

ForwardEvaluation ForwardModel::evaluate(const std::vector<double>& values, bool derivatives,
                                         DerivativeMethod method) const {
  const Case c = case_at(values);
  validate(c, c.source.string());
  if (!derivatives || method == DerivativeMethod::Exact) return solve(c, derivatives, values);
  // Central differences of whole solves (the oracle for the exact Jacobian).
  ForwardEvaluation result = solve(c, false, values);
  const Eigen::Index m = static_cast<Eigen::Index>(markers_.size());
  result.dx_dp.resize(m, parameters_.size());
  result.dy_dp.resize(m, parameters_.size());
  for (std::size_t j = 0; j < parameters_.size(); ++j) {
    const double h = 1e-5 * std::max(std::abs(values[j]), 1e-3);
    std::vector<double> plus = values, minus = values;
    plus[j] += h;
    minus[j] -= h;
    const ForwardEvaluation up = solve(case_at(plus), false, plus);
    const ForwardEvaluation down = solve(case_at(minus), false, minus);
    result.dx_dp.col(j) = (up.x - down.x) / (2.0 * h);
    result.dy_dp.col(j) = (up.y - down.y) / (2.0 * h);
  }
  return result;
}

void ForwardModel::reset_warm_start() const {
  std::lock_guard<std::mutex> lock(warm_start_mutex_);
  warm_start_.resize(0);
}

void ForwardModel::set_warm_start(const Eigen::VectorXd& coordinates) const {
  std::lock_guard<std::mutex> lock(warm_start_mutex_);
  warm_start_ = coordinates;
}

SteadySolution ForwardModel::solve_warm(SteadySolver& solver, Eigen::Index coordinates) const {
  Eigen::VectorXd start;
  {
    std::lock_guard<std::mutex> lock(warm_start_mutex_);
    start = warm_start_;
  }
  // Warm start from the previous solution; a start too far from this
  // parameter point (another geometry, say) may fail where a cold start does not.
  SteadySolution solution;
  bool solved = false;
  if (start.size() == coordinates) {
    try {
      solution = solver.solve(&start);
      solved = true;
    } catch (const SolverError&) {}
  }
  if (!solved) solution = solver.solve();
  {
    std::lock_guard<std::mutex> lock(warm_start_mutex_);
    warm_start_ = solution.coordinates;
  }
  return solution;
}

ForwardEvaluation ForwardModel::solve(const Case& c, bool derivatives, const std::vector<double>& values) const {
  const Model model(c, force_table_);
  SteadySolver solver(model, SteadyOptions::from_case(c));
  const SteadySolution solution = solve_warm(solver, model.mesh().num_coordinates());
  ForwardEvaluation out;
  out.coordinates = solution.coordinates;
  out.newton_iterations = solution.iterations;
  const Eigen::VectorXd& e = solution.coordinates;
  const Eigen::Index m = static_cast<Eigen::Index>(markers_.size());
  out.x.resize(m);
  out.y.resize(m);
  std::vector<DepthPoint> points;
  points.reserve(markers_.size());
  for (Eigen::Index i = 0; i < m; ++i) {
    const MarkerLocation& marker = markers_[i];
    DepthPoint point;
    if (marker.s) {
      const auto [element, xi] = model.mesh().locate(*marker.s);
      const double h = model.mesh().element_length(element);
      const ElementVector ee = e.segment<kElementCoordinates>(Mesh::element_offset(element));
      point = {element, xi, *marker.s, centreline_position(ee, xi, h), centreline_tangent(ee, xi, h)};
    } else {
      point = locate_depth(e, model.mesh(), marker.z);
    }
    out.x(i) = point.position.x();
    out.y(i) = point.position.y();
    points.push_back(point);
  }
  if (derivatives) marker_derivatives(model, solver, e, points, values, out);
  return out;
}

void ForwardModel::marker_derivatives(const Model& model, SteadySolver& solver, const Eigen::VectorXd& e,
                                      const std::vector<DepthPoint>& points, const std::vector<double>& values,
                                      ForwardEvaluation& out) const {
  // Implicit differentiation: de_free/dp = -J^-1 (dR/dp at fixed e_free).
  const Constraints& constraints = model.constraints();
  const auto& free_to_full = constraints.free_to_full();
  const int p = static_cast<int>(parameters_.size());
  Eigen::MatrixXd rhs(free_to_full.size(), p);
  Eigen::MatrixXd prescribed_rate = Eigen::MatrixXd::Zero(e.size(), p);
  for (int j = 0; j < p; ++j) {
    const double step = 1e-6 * std::max(std::abs(values[j]), 1e-3);
    std::vector<double> plus = values, minus = values;
    plus[j] += step;
    minus[j] -= step;
    Eigen::VectorXd state_plus, state_minus;
    const Eigen::VectorXd r_plus = residual_at(case_at(plus), force_table_, e, &state_plus);
    const Eigen::VectorXd r_minus = residual_at(case_at(minus), force_table_, e, &state_minus);
    prescribed_rate.col(j) = (state_plus - state_minus) / (2.0 * step);  // zero on free coordinates
    for (std::size_t i = 0; i < free_to_full.size(); ++i)
      rhs(i, j) = -(r_plus(free_to_full[i]) - r_minus(free_to_full[i])) / (2.0 * step);
  }
  solver.factorization().solve_in_place(rhs);
  Eigen::MatrixXd de_dp = prescribed_rate;
  for (std::size_t i = 0; i < free_to_full.size(); ++i) de_dp.row(free_to_full[i]) = rhs.row(i);

  const Eigen::Index m = static_cast<Eigen::Index>(markers_.size());
  out.dx_dp.resize(m, p);
  out.dy_dp.resize(m, p);
  for (Eigen::Index i = 0; i < m; ++i) {
    const DepthPoint& point = points[i];
    const ShapeValues n = shape_values(point.xi, 0.0, 0.0, model.mesh().element_length(point.element));
    const Eigen::Index offset = Mesh::element_offset(point.element);
    for (int j = 0; j < p; ++j) {
      Eigen::Vector3d dr = Eigen::Vector3d::Zero();
      for (int k = 0; k < kElementBlocks; ++k) dr += n(k) * de_dp.block<3, 1>(offset + 3 * k, j);
      if (!markers_[i].s) dr -= point.tangent * (dr.z() / point.tangent.z());  // at fixed depth
      out.dx_dp(i, j) = dr.x();
      out.dy_dp(i, j) = dr.y();
    }
  }
}

}  // namespace ancfit

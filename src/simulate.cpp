#include "ancfit/simulate.hpp"

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>

#include "ancfit/errors.hpp"
#include "ancfit/model.hpp"
#include "ancfit/steady_solver.hpp"

namespace ancfit {
namespace {

Vec3 to_array(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

Reactions compute_reactions(const Model& model, const Eigen::VectorXd& e,
                            const Eigen::VectorXd& residual) {
  // R = Q_int - Q_ext at a prescribed coordinate is the generalized force of
  // the support on the pipe.  The moment of the gradient forces is
  // sum_g g x Q_g (a virtual rotation turns each gradient g by dtheta x g).
  const Constraints& constraints = model.constraints();
  auto held = [&](int full) { return constraints.prescribed(full) ? residual(full) : 0.0; };
  auto generalized = [&](int offset) {
    return Eigen::Vector3d(held(offset), held(offset + 1), held(offset + 2));
  };
  Reactions reactions;
  reactions.top_force = to_array(generalized(0));
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
  for (int gradient = 3; gradient < kCoordinatesPerNode; gradient += 3)
    torque += Eigen::Vector3d(e.segment<3>(gradient)).cross(generalized(gradient));
  reactions.top_torque = to_array(torque);
  reactions.bottom_force =
      to_array(generalized(static_cast<int>(Mesh::node_offset(model.mesh().num_nodes() - 1))));
  return reactions;
}

}  // namespace

SimulationResult simulate(const Case& c, const SimulateOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (c.solver.method != SolverMethod::Steady)
    throw InputError(c.source.string() +
                     ": solver.method: the transient solver is not available in this build; "
                     "expected \"steady\"");
  auto model = std::make_shared<const Model>(c);
  SteadyOptions steady;
  steady.max_iterations = c.solver.max_iterations;
  steady.tolerance = c.solver.tolerance;
  steady.max_load_steps = c.solver.max_load_steps;
  steady.verbose = !options.quiet;
  const SteadySolution solution = solve_steady(*model, steady);

  SimulationResult result;
  result.converged = solution.converged;
  result.iterations = solution.iterations;
  result.load_steps = solution.load_steps;
  result.residual_norm = solution.residual_norm;
  result.coordinates = solution.coordinates;
  result.reactions = compute_reactions(*model, solution.coordinates, solution.residual);
  result.damping = model->damping();
  result.model = model;
  result.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

Profile result_profile(const SimulationResult& r, double ds) {
  const Mesh& mesh = r.model->mesh();
  Profile profile;
  auto add = [&](double s) {
    const auto [element, xi] = mesh.locate(s);
    const ElementVector e = r.coordinates.segment<kElementCoordinates>(Mesh::element_offset(element));
    const Eigen::Vector3d p = centreline_position(e, xi, mesh.element_length());
    profile.s.push_back(s);
    profile.x.push_back(p.x());
    profile.y.push_back(p.y());
    profile.z.push_back(p.z());
  };
  if (ds <= 0.0) {
    for (int node = 0; node < mesh.num_nodes(); ++node) add(mesh.node_s(node));
  } else {
    const int intervals = static_cast<int>(std::ceil(mesh.length() / ds - 1e-9));
    for (int i = 0; i < intervals; ++i) add(i * ds);
    add(mesh.length());
  }
  return profile;
}

nlohmann::json summary_json(const SimulationResult& r) {
  // Extremes over a fine sampling of the centreline (20 points per element).
  const Mesh& mesh = r.model->mesh();
  const Profile fine = result_profile(r, mesh.element_length() / 20.0);
  std::size_t at_x = 0, at_y = 0;
  for (std::size_t i = 0; i < fine.size(); ++i) {
    if (std::abs(fine.x[i]) > std::abs(fine.x[at_x])) at_x = i;
    if (std::abs(fine.y[i]) > std::abs(fine.y[at_y])) at_y = i;
  }
  const Case& c = r.model->spec();
  nlohmann::json j;
  j["name"] = c.name;
  j["converged"] = r.converged;
  j["iterations"] = r.iterations;
  j["load_steps"] = r.load_steps;
  j["residual_norm"] = r.residual_norm;
  j["max_abs_x"] = std::abs(fine.x[at_x]);
  j["max_abs_y"] = std::abs(fine.y[at_y]);
  j["s_at_max_abs_x"] = fine.s[at_x];
  j["s_at_max_abs_y"] = fine.s[at_y];
  j["bottom_z"] = fine.z.back();
  j["top_force"] = r.reactions.top_force;
  j["top_torque"] = r.reactions.top_torque;
  j["bottom_force"] = r.reactions.bottom_force;
  j["omega_b"] = r.damping.omega_b;
  j["gamma_b"] = r.damping.gamma_b;
  j["gamma_d"] = r.damping.gamma_d;
  j["gamma_s"] = r.damping.gamma_s;
  j["damping_ratio"] = c.damping.ratio;
  j["rpm"] = c.drive.rpm;
  j["elements"] = c.mesh.elements;
  j["material"] = to_string(c.material.model);
  j["locking_cure"] = c.material.locking_cure;
  j["dry_weight"] = r.model->loads().dry_weight();
  j["bottom_reaction"] = r.model->loads().bottom_reaction();
  j["wall_time_s"] = r.wall_time_s;
  return j;
}

}  // namespace ancfit

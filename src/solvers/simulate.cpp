#include "ancfit/solvers/simulate.hpp"

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "ancfit/case/markers.hpp"
#include "ancfit/general/atomic_file.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/model/model.hpp"
#include "ancfit/solvers/mesh_error.hpp"
#include "ancfit/solvers/modal_stability.hpp"
#include "ancfit/solvers/steady_solver.hpp"
#include "ancfit/solvers/transient_solver.hpp"

namespace ancfit {
namespace {

Vec3 to_array(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

Reactions compute_reactions(const Model& model, const Eigen::VectorXd& e, const Eigen::VectorXd& residual) {
  // R = Q_int - Q_ext at a prescribed coordinate is the generalized force of
  // the support on the pipe.  The moment of the gradient forces is
  // sum_g g x Q_g (a virtual rotation turns each gradient g by dtheta x g).
  const Constraints& constraints = model.constraints();
  auto held = [&](int full) { return constraints.prescribed(full) ? residual(full) : 0.0; };
  auto generalized = [&](int offset) { return Eigen::Vector3d(held(offset), held(offset + 1), held(offset + 2)); };
  Reactions reactions;
  reactions.top_force = to_array(generalized(0));
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
  for (int gradient = 3; gradient < kCoordinatesPerNode; gradient += 3)
    torque += Eigen::Vector3d(e.segment<3>(gradient)).cross(generalized(gradient));
  reactions.top_torque = to_array(torque);
  reactions.bottom_force = to_array(generalized(static_cast<int>(Mesh::node_offset(model.mesh().num_nodes() - 1))));
  return reactions;
}

Vec3 position_at(const Mesh& mesh, const Eigen::VectorXd& e, double s) {
  const auto [element, xi] = mesh.locate(s);
  return to_array(centreline_position(e.segment<kElementCoordinates>(Mesh::element_offset(element)), xi,
                                      mesh.element_length(element)));
}

double max_centreline_deviation(const Model& model, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double deviation = 0.0;
  for (int node = 0; node < model.mesh().num_nodes(); ++node)
    deviation =
        std::max(deviation, (a.segment<3>(Mesh::node_offset(node)) - b.segment<3>(Mesh::node_offset(node))).norm());
  return deviation;
}

// A short transient from a perturbed relative equilibrium: the steady state
// of the same case with an extra lateral load (5 % of the lateral load the
// supports carry), released under the true loads.  The perturbation is a
// displacement field the element can represent, with the velocities of the
// relative equilibrium, so the run starts smoothly; its deviation from the
// steady shape then decays (stable) or grows (whirl).
void run_perturbed_transient(const Model& model, const Eigen::VectorXd& steady, const Reactions& reactions,
                             bool verbose, StabilityReport& report) {
  const Case& c = model.spec();
  const Mesh& mesh = model.mesh();
  const double lateral_support = std::hypot(reactions.top_force[0], reactions.top_force[1]) +
                                 std::hypot(reactions.bottom_force[0], reactions.bottom_force[1]);
  const double weight_per_length = c.pipe.density * model.section().area() * 9.81;
  Case perturbed = c;
  LoadSpec kick;
  kick.kind = LoadKind::Distributed;
  kick.s_from = 0.0;
  kick.s_to = mesh.length();
  double q = std::max(0.05 * lateral_support / mesh.length(), 1e-3 * weight_per_length);
  perturbed.loads.push_back(kick);
  // The perturbed state is solved from the steady one in one step of the
  // path: a continuation from zero load started at the loaded state does not
  // converge on a long pipe (1423 m: "reached load factor 0").  A kick whose
  // state that step cannot reach is quartered, down to 1/64.
  SteadyOptions steady_options = SteadyOptions::from_case(c);  // its tolerance too
  steady_options.max_load_steps = 1;
  Eigen::VectorXd start;
  for (int attempt = 0;; ++attempt) {
    perturbed.loads.back().force = {q / std::sqrt(2.0), q / std::sqrt(2.0), 0.0};
    const Model perturbed_model(perturbed);
    SteadySolver perturbed_solver(perturbed_model, steady_options);
    try {
      start = perturbed_solver.solve(&steady).coordinates;
      break;
    } catch (const SolverError& error) {
      if (attempt == 3)
        throw SolverError(std::string("stability check: the perturbed state (a lateral kick of ") + std::to_string(q) +
                          " N/m and larger) did not converge from the steady one: " + error.what());
      q *= 0.25;
    }
  }
  const Eigen::VectorXd velocity = model.omega() * spin_operator(start);

  TransientOptions options = TransientOptions::from_case(c);
  options.verbose = verbose;
  const double omega = std::abs(model.omega());
  const double omega_b = std::max(model.damping().omega_b, 1e-6);
  const double revolution = omega > 0.0 ? 2.0 * std::numbers::pi / omega : 0.0;
  report.duration = std::max(5.0 * revolution, 6.0 * std::numbers::pi / omega_b);
  TransientSolver solver(model, options);
  solver.start_from(start, velocity);
  std::vector<double> deviations;
  while (solver.time() < report.duration) {
    solver.step();
    deviations.push_back(max_centreline_deviation(model, solver.coordinates(), steady));
  }
  const std::size_t third = std::max<std::size_t>(deviations.size() / 3, 1);
  double first = 0.0, last = 0.0;
  for (std::size_t i = 0; i < third; ++i) first = std::max(first, deviations[i]);
  for (std::size_t i = deviations.size() - third; i < deviations.size(); ++i) last = std::max(last, deviations[i]);
  report.initial_deviation = max_centreline_deviation(model, start, steady);
  report.amplification = last / std::max(first, 1e-300);
  // The maxima of the first and last thirds lie about 2/3 of the run apart.
  report.growth_rate = std::log(std::max(report.amplification, 1e-300)) / (2.0 / 3.0 * report.duration);
  report.transient_verdict = report.amplification < 0.9   ? "stable"
                             : report.amplification > 1.1 ? "unstable"
                                                          : "marginal";
}

// The eigenvalues first (they decide where they can), then the transient
// as a second opinion; a transient that cannot start does not take away a
// verdict the eigenvalues gave.
StabilityReport check_stability(const Model& model, const Eigen::VectorXd& steady, const Reactions& reactions,
                                bool verbose, int slowest_roots) {
  StabilityReport report;
  report.checked = true;
  ModalStabilityOptions modal_options;
  modal_options.slowest_roots = slowest_roots;
  report.eigenvalues = relative_equilibrium_stability(model, steady, modal_options);
  const ModalStability& modes = report.eigenvalues;
  const bool decided = modes.computed && modes.verdict != "undetermined";
  try {
    run_perturbed_transient(model, steady, reactions, verbose, report);
  } catch (const SolverError& error) {
    if (!decided) throw;
    report.transient_verdict = "not run";
    report.transient_note = error.what();
  }
  report.method = !decided ? "transient" : modes.all_roots ? "eigenvalues" : "slowest eigenvalues";
  report.verdict = decided ? modes.verdict : report.transient_verdict;
  return report;
}

// The stability of the last point of a damping path that did not reach the
// case: a steady state of the case with damping.ratio times its factor.
std::string describe_path_end(const Model& model, const SteadySolver::PathPoint& point, int slowest_roots) {
  Case at_point = model.spec();
  at_point.damping.ratio *= point.damping_factor;
  const Model point_model(at_point, model.force_table());
  ModalStabilityOptions modal_options;
  modal_options.slowest_roots = slowest_roots;
  const ModalStability modes = relative_equilibrium_stability(point_model, point.coordinates, modal_options);
  std::ostringstream text;
  text << "at the path's last point (damping factor " << point.damping_factor
       << ", omega gamma_b = " << std::abs(model.omega()) * point_model.damping().gamma_b << ", "
       << point.turning_points << " turning points passed) ";
  if (!modes.computed) {
    text << "the eigenvalues were not computed (" << modes.reason << ")";
    return text.str();
  }
  text << "the motion is " << modes.verdict << " by "
       << (modes.all_roots ? std::string("eigenvalues") : "its " + std::to_string(modes.roots) + " slowest eigenvalues")
       << " (roots with Re > 0: " << modes.unstable_eigenvalues << ")";
  if (modes.rightmost.empty()) {
    text << ": " << modes.reason;
    return text.str();
  }
  const auto root = [&](std::complex<double> l) {
    text << l.real() << (l.imag() < 0.0 ? " - " : " + ") << std::abs(l.imag()) << "i 1/s";
  };
  text << ", rightmost ";
  root(modes.rightmost.front());
  text << ", slowest ";
  root(modes.slowest);
  return text.str();
}

}  // namespace

std::vector<double> marker_arc_lengths(const Case& c) {
  // Undeformed arc lengths of the marker depths, down to the pipe's end.
  std::vector<double> s;
  const double waterline = c.environment.length_in_air;
  for (double depth : marker_depths(c.pipe.length - waterline + 1e-12)) s.push_back(waterline + depth);
  return s;
}

namespace {

// One solve on the case's own mesh.
SimulationResult simulate_once(const Case& c, const SimulateOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  auto model = std::make_shared<const Model>(c);
  SimulationResult result;
  result.model = model;
  result.damping = model->damping();
  if (c.solver.method == SolverMethod::Steady) {
    SteadyOptions steady = SteadyOptions::from_case(c);
    steady.verbose = !options.quiet;
    SteadySolver solver(*model, steady);
    const bool warm = options.initial && options.initial->size() == model->mesh().num_coordinates();
    SteadySolution solution;
    try {
      solution = solver.solve(warm ? options.initial : nullptr);
    } catch (const SolverError& error) {
      // Where a damping path ended short of the case, --check-stability
      // says what the motion about that last point does.
      const SteadySolver::PathPoint& last = solver.last_path_point();
      if (!options.check_stability || last.coordinates.size() == 0 || !(last.damping_factor > 0.0)) throw;
      std::string described;
      try {
        described = describe_path_end(*model, last, options.stability_roots);
      } catch (const std::exception&) {
        throw error;  // the solver's own failure, not the description's
      }
      throw SolverError(std::string(error.what()) + "; " + described);
    }
    result.converged = solution.converged;
    result.iterations = solution.iterations;
    result.load_steps = solution.load_steps;
    result.path_points = solution.path_points;
    result.turning_points = solution.turning_points;
    result.residual_norm = solution.residual_norm;
    result.coordinates = solution.coordinates;
    result.reactions = compute_reactions(*model, solution.coordinates, solution.residual);
    if (options.check_stability)
      result.stability =
          check_stability(*model, solution.coordinates, result.reactions, !options.quiet, options.stability_roots);
  } else {
    result.method = "transient";
    TransientOptions transient = TransientOptions::from_case(c);
    transient.verbose = !options.quiet;
    const std::vector<double> markers = marker_arc_lengths(c);
    if (options.record_history) result.history.marker_s = markers;
    TransientObserver observer;
    if (options.record_history)
      observer = [&](double t, const Eigen::VectorXd& e, const Eigen::VectorXd&) {
        result.history.time.push_back(t);
        std::vector<Vec3> row;
        row.reserve(markers.size());
        for (double s : markers) row.push_back(position_at(model->mesh(), e, s));
        result.history.position.push_back(std::move(row));
      };
    const TransientResult run = run_transient(*model, transient, observer);
    result.converged = true;  // every step converged (a failure throws)
    result.settled = run.settled;
    result.simulated_time = run.time;
    result.iterations = run.newton_iterations;
    result.coordinates = run.averaged_coordinates;
    result.reactions = compute_reactions(*model, run.averaged_coordinates, run.averaged_residual);
  }
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

// The extra solves of a mesh-error estimate: quiet, no history, no stability check.
SimulateOptions trial_options() {
  SimulateOptions o;
  o.quiet = true;
  return o;
}

// mesh.elements = "auto": the auto sequence from 6 elements until the
// estimate against the previous mesh is under the tolerance.
SimulationResult simulate_auto(const Case& c, const SimulateOptions& options) {
  if (c.solver.method != SolverMethod::Steady)
    throw InputError(c.name +
                     ": mesh.elements = \"auto\" needs solver.method = \"steady\" (each "
                     "trial mesh is a full solve)");
  const auto start = std::chrono::steady_clock::now();
  const double tolerance = c.mesh.tolerance > 0.0 ? c.mesh.tolerance : kDefaultMeshTolerance;
  constexpr int kLargestAutoMesh = 4096;
  Case trial = c;
  std::optional<SimulationResult> previous;
  std::string last_failure;
  for (trial.mesh.elements = 6; trial.mesh.elements <= kLargestAutoMesh;
       trial.mesh.elements = next_auto_mesh(trial.mesh.elements)) {
    // A trial mesh whose solve fails is passed over: the estimate compares
    // two converged meshes.
    std::optional<SimulationResult> current;
    try {
      current = simulate_once(trial, trial_options());
    } catch (const SolverError& error) {
      last_failure = error.what();
      if (!options.quiet)
        std::fprintf(stderr, "  auto mesh: %d elements: the solve failed, trying the next mesh\n", trial.mesh.elements);
      previous.reset();
      continue;
    }
    if (previous) {
      const MeshErrorEstimate estimate = compare_meshes(*current, *previous);
      if (!estimate.same_branch()) {
        if (!options.quiet)
          std::fprintf(stderr, "  auto mesh: %d elements: no estimate (%s), trying the next mesh\n",
                       trial.mesh.elements, estimate.branch_note().c_str());
        previous = std::move(current);
        continue;
      }
      if (!options.quiet)
        std::fprintf(stderr, "  auto mesh: %d elements, estimated error %.3g of the peak (tolerance %.3g)\n",
                     trial.mesh.elements, estimate.relative(), tolerance);
      if (estimate.relative() <= tolerance) {
        if (options.check_stability)
          current->stability = check_stability(*current->model, current->coordinates, current->reactions,
                                               !options.quiet, options.stability_roots);
        current->mesh_error = estimate;
        current->wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        return std::move(*current);
      }
    }
    previous = std::move(current);
  }
  throw SolverError(c.name + ": mesh.elements = \"auto\": no mesh up to " + std::to_string(kLargestAutoMesh) +
                    " elements reaches mesh.tolerance " + std::to_string(tolerance) + " of the peak" +
                    (last_failure.empty() ? std::string() : " (last failed solve: " + last_failure + ")"));
}

}  // namespace

SimulationResult simulate(const Case& c, const SimulateOptions& options) {
  if (c.mesh.auto_elements) return simulate_auto(c, options);
  SimulationResult result = simulate_once(c, options);
  if (options.estimate_mesh_error && result.method == "steady") {
    Case coarse = c;
    coarse.mesh.elements = coarser_mesh(c.mesh.elements);
    if (coarse.mesh.elements >= c.mesh.elements) {
      result.mesh_error_note =
          "not estimated: " + std::to_string(c.mesh.elements) + " element(s) leave no coarser mesh to compare with";
      return result;
    }
    try {
      const MeshErrorEstimate estimate = compare_meshes(result, simulate_once(coarse, trial_options()));
      if (estimate.same_branch())
        result.mesh_error = estimate;
      else
        result.mesh_error_note = "not estimated: " + estimate.branch_note() +
                                 " (mesh.elements = \"auto\" looks for two meshes on one branch)";
    } catch (const SolverError& error) {
      result.mesh_error_note = "not estimated: the solve on " + std::to_string(coarse.mesh.elements) +
                               " elements failed (" + error.what() + ")";
    }
  }
  return result;
}

void write_history_csv(const MarkerHistory& history, const std::string& path) {
  std::string text = "t,marker,s,x,y,z\n";
  char line[256];
  for (std::size_t i = 0; i < history.time.size(); ++i)
    for (std::size_t m = 0; m < history.marker_s.size(); ++m) {
      const Vec3& p = history.position[i][m];
      std::snprintf(line, sizeof line, "%.9g,%zu,%.17g,%.17g,%.17g,%.17g\n", history.time[i], m, history.marker_s[m],
                    p[0], p[1], p[2]);
      text += line;
    }
  write_file_atomically(path, text);
}

Profile result_profile(const SimulationResult& r, double ds) {
  const Mesh& mesh = r.model->mesh();
  Profile profile;
  auto add = [&](double s) {
    const auto [element, xi] = mesh.locate(s);
    const ElementVector e = r.coordinates.segment<kElementCoordinates>(Mesh::element_offset(element));
    const Eigen::Vector3d p = centreline_position(e, xi, mesh.element_length(element));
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

}  // namespace ancfit

// One forward solve of a case, end to end: case -> model -> solver -> profile.
//
// This is the library entry point the CLI (`ancfit simulate`) and the fit use.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "ancfit/case.hpp"
#include "ancfit/damping.hpp"
#include "ancfit/profile.hpp"

namespace ancfit {

class Model;

struct SimulateOptions {
  bool quiet = true;  // false: Newton progress on stderr
};

struct Reactions {
  Vec3 top_force{0, 0, 0};   // N, force of the top support on the pipe
  Vec3 top_torque{0, 0, 0};  // N m, about the top node
  Vec3 bottom_force{0, 0, 0};  // N, force of the bottom support on the pipe
};

struct SimulationResult {
  bool converged = false;
  int iterations = 0;          // Newton iterations, all load steps
  int load_steps = 0;          // continuation steps taken
  double residual_norm = 0.0;  // final, infinity norm of the free residual (N)
  double wall_time_s = 0.0;
  Eigen::VectorXd coordinates;  // all nodal coordinates, 12 per node
  Reactions reactions;
  DampingParameters damping;
  std::shared_ptr<const Model> model;
};

// Throws SolverError when the solve fails (the message says why).
SimulationResult simulate(const Case& c, const SimulateOptions& options = {});

// Profile at the mesh nodes (ds <= 0) or every ds of arc length (ends included).
Profile result_profile(const SimulationResult& r, double ds = 0.0);

// The summary object of interfaces.md (converged, iterations, max_abs_x, ...).
nlohmann::json summary_json(const SimulationResult& r);

}  // namespace ancfit

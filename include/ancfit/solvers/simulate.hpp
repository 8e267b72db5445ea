// One forward solve of a case, end to end: case -> model -> solver -> profile.
//
// This is the library entry point the CLI (`ancfit simulate`) and the fit use.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ancfit/case/case.hpp"
#include "ancfit/model/damping.hpp"
#include "ancfit/data/profile.hpp"
#include "ancfit/solvers/mesh_error.hpp"
#include "ancfit/solvers/modal_stability.hpp"

namespace ancfit {

class Model;

struct SimulateOptions {
  bool quiet = true;            // false: progress on stderr
  bool record_history = false;  // transient: marker time histories
  // Steady: report whether the relative equilibrium is stable, by the
  // eigenvalues of its linearized motion and by a short perturbed transient.
  bool check_stability = false;
  // Above modal_stability's dense limit, how many of the slowest roots the
  // check computes; 0: as many as reach past the spin.
  int stability_roots = 0;
  // Steady: a second solve on a coarser mesh estimates the profile's
  // discretization error (mesh_error.hpp).  Always done for mesh.elements =
  // "auto", where it picks the mesh.
  bool estimate_mesh_error = false;
  // Steady: the Newton solve starts from these coordinates (the solution of
  // a nearby case on the same mesh: a warm start, as a fit's forward model
  // and a study's runs do) instead of the straight pipe.  Ignored when its
  // size is not the mesh's (another mesh, mesh.elements = "auto") and for a
  // transient run.  A warm start that fails throws as a cold one does.
  const Eigen::VectorXd* initial = nullptr;
};

// mesh.tolerance default of simulate: the estimated mesh error as a fraction
// of the peak lateral deflection.
inline constexpr double kDefaultMeshTolerance = 1e-4;

// Marker positions in time (transient runs): markers every 0.1 m of
// reference depth below the waterline, as in the tank.
struct MarkerHistory {
  std::vector<double> marker_s;             // m, arc length of each marker
  std::vector<double> time;                 // s
  std::vector<std::vector<Vec3>> position;  // [time][marker]
};

// Whether the steady state is dynamically stable (docs/model-notes.md,
// "Stability by eigenvalues" and "Stability check by a transient").  The
// verdict is the eigenvalues' where they decide (modal_stability.hpp: all
// roots, or the slowest past the spin, or one unstable), else the
// transient's; the transient runs beside them as a second opinion.
struct StabilityReport {
  bool checked = false;
  std::string verdict;  // "stable", "unstable" or "marginal"
  std::string method;   // what gave the verdict: "eigenvalues", "slowest eigenvalues" or "transient"
  // The roots of the motion linearized about the state (computed = false:
  // not done, reason says why).
  ModalStability eigenvalues;
  // The short perturbed transient.
  std::string transient_verdict;  // "stable", "unstable" or "marginal"; "not run" (transient_note says why)
  std::string transient_note;
  double amplification = 0.0;      // deviation, last third / first third of the run
  double growth_rate = 0.0;        // 1/s, ln(amplification) / elapsed
  double duration = 0.0;           // s simulated
  double initial_deviation = 0.0;  // m
};

struct Reactions {
  Vec3 top_force{0, 0, 0};     // N, force of the top support on the pipe
  Vec3 top_torque{0, 0, 0};    // N m, about the top node
  Vec3 bottom_force{0, 0, 0};  // N, force of the bottom support on the pipe
};

struct SimulationResult {
  bool converged = false;
  int iterations = 0;          // Newton iterations, all load steps
  int load_steps = 0;          // continuation steps taken
  int path_points = 0;         // steady: points of the arclength damping stage (0: not used)
  int turning_points = 0;      // steady: turning points passed on it
  double residual_norm = 0.0;  // final, infinity norm of the free residual (N)
  double wall_time_s = 0.0;
  Eigen::VectorXd coordinates;  // all nodal coordinates, 12 per node
                                // (transient: averaged over the last revolutions)
  std::string method = "steady";
  bool settled = true;          // transient: the profile stopped changing
  double simulated_time = 0.0;  // transient: s
  MarkerHistory history;
  StabilityReport stability;
  Reactions reactions;
  DampingParameters damping;
  std::optional<MeshErrorEstimate> mesh_error;
  std::string mesh_error_note;  // why there is no estimate, when asked for one
  std::shared_ptr<const Model> model;
};

// Throws SolverError when the solve fails (the message says why).
SimulationResult simulate(const Case& c, const SimulateOptions& options = {});

// Profile at the mesh nodes (ds <= 0) or every ds of arc length (ends included).
Profile result_profile(const SimulationResult& r, double ds = 0.0);

// "t,marker,s,x,y,z" per time and marker, atomically.
void write_history_csv(const MarkerHistory& history, const std::string& path);

// Markers every 0.1 m below the waterline (reference s of each).
std::vector<double> marker_arc_lengths(const Case& c);

}  // namespace ancfit

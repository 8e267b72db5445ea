// The scalar record of one simulation (interfaces.md, the summary object):
// computed once from a SimulationResult; the summary JSON, the lines of
// `ancfit simulate` and the outputs of a sensitivity study are views of it.
//
//   const SimulationSummary s = summarize(result);
//   write(summary_json(s).dump(2));   // or s.max_abs_x, s.bottom_z, ...
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "ancfit/model/damping.hpp"
#include "ancfit/solvers/mesh_error.hpp"
#include "ancfit/solvers/simulate.hpp"

namespace ancfit {

struct SimulationSummary {
  std::string name;  // the case's
  bool converged = false;
  int iterations = 0;  // Newton iterations, all load steps
  int load_steps = 0;
  // The steady solver's arclength damping stage: its points and the turning
  // points passed (both 0 when the damping came in without it).
  int path_points = 0;
  int turning_points = 0;
  double residual_norm = 0.0;  // N

  // Extremes over a fine sampling of the centreline (20 points per shortest
  // element, result_profile), m.
  double max_abs_x = 0.0, max_abs_y = 0.0;
  double s_at_max_abs_x = 0.0, s_at_max_abs_y = 0.0;
  double bottom_z = 0.0;  // z of the bottom end (s = L)

  Reactions reactions;
  DampingParameters damping;
  double damping_ratio = 0.0;  // the case's damping.ratio
  double rpm = 0.0;
  int elements = 0;
  std::string element;         // formulation, as the case spells it
  bool elements_auto = false;  // mesh.elements = "auto" chose `elements`
  std::optional<MeshErrorEstimate> mesh_error;
  std::string mesh_error_note;  // why there is no estimate, when asked for one
  std::string material;
  bool locking_cure = false;
  double dry_weight = 0.0;        // N
  double bottom_reaction = 0.0;   // N, upward
  std::string method;             // "steady" or "transient"
  bool settled = true;            // transient only
  double simulated_time_s = 0.0;  // transient only
  std::string hydro;              // the hydrodynamic law, or "none"
  StabilityReport stability;      // checked = false: not asked for
  double wall_time_s = 0.0;
};

SimulationSummary summarize(const SimulationResult& r);

// The summary object of interfaces.md (converged, iterations, max_abs_x, ...).
nlohmann::json summary_json(const SimulationSummary& s);
nlohmann::json summary_json(const SimulationResult& r);

}  // namespace ancfit

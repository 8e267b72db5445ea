#include "ancfit/solvers/summary.hpp"

#include <cmath>

#include "ancfit/data/profile.hpp"
#include "ancfit/model/model.hpp"

namespace ancfit {

SimulationSummary summarize(const SimulationResult& r) {
  // Extremes over a fine sampling of the centreline (20 points per shortest element).
  const Mesh& mesh = r.model->mesh();
  const Profile fine = result_profile(r, mesh.shortest_element() / 20.0);
  std::size_t at_x = 0, at_y = 0;
  for (std::size_t i = 0; i < fine.size(); ++i) {
    if (std::abs(fine.x[i]) > std::abs(fine.x[at_x])) at_x = i;
    if (std::abs(fine.y[i]) > std::abs(fine.y[at_y])) at_y = i;
  }
  const Case& c = r.model->spec();
  SimulationSummary s;
  s.name = c.name;
  s.converged = r.converged;
  s.iterations = r.iterations;
  s.load_steps = r.load_steps;
  s.path_points = r.path_points;
  s.turning_points = r.turning_points;
  s.residual_norm = r.residual_norm;
  s.max_abs_x = std::abs(fine.x[at_x]);
  s.max_abs_y = std::abs(fine.y[at_y]);
  s.s_at_max_abs_x = fine.s[at_x];
  s.s_at_max_abs_y = fine.s[at_y];
  s.bottom_z = fine.z.back();
  s.reactions = r.reactions;
  s.damping = r.damping;
  s.damping_ratio = c.damping.ratio;
  s.rpm = c.drive.rpm;
  s.elements = c.mesh.elements;
  s.element = to_string(c.mesh.element);
  s.elements_auto = c.mesh.auto_elements;
  s.mesh_error = r.mesh_error;
  s.mesh_error_note = r.mesh_error_note;
  s.material = to_string(c.material.model);
  s.locking_cure = c.material.locking_cure;
  s.dry_weight = r.model->loads().dry_weight();
  s.bottom_reaction = r.model->loads().bottom_reaction();
  s.method = r.method;
  s.settled = r.settled;
  s.simulated_time_s = r.simulated_time;
  s.hydro = r.model->hydro_force() ? r.model->hydro_force()->describe() : "none";
  s.stability = r.stability;
  s.wall_time_s = r.wall_time_s;
  return s;
}

nlohmann::json summary_json(const SimulationSummary& s) {
  // An object: the keys are written sorted, whatever the order here.
  nlohmann::json j = {{"name", s.name},
                      {"converged", s.converged},
                      {"iterations", s.iterations},
                      {"load_steps", s.load_steps},
                      {"path_points", s.path_points},
                      {"turning_points", s.turning_points},
                      {"residual_norm", s.residual_norm},
                      {"max_abs_x", s.max_abs_x},
                      {"max_abs_y", s.max_abs_y},
                      {"s_at_max_abs_x", s.s_at_max_abs_x},
                      {"s_at_max_abs_y", s.s_at_max_abs_y},
                      {"bottom_z", s.bottom_z},
                      {"top_force", s.reactions.top_force},
                      {"top_torque", s.reactions.top_torque},
                      {"bottom_force", s.reactions.bottom_force},
                      {"omega_b", s.damping.omega_b},
                      {"gamma_b", s.damping.gamma_b},
                      {"gamma_d", s.damping.gamma_d},
                      {"gamma_s", s.damping.gamma_s},
                      {"damping_ratio", s.damping_ratio},
                      {"rpm", s.rpm},
                      {"elements", s.elements},
                      {"element", s.element},
                      {"material", s.material},
                      {"locking_cure", s.locking_cure},
                      {"dry_weight", s.dry_weight},
                      {"bottom_reaction", s.bottom_reaction},
                      {"method", s.method},
                      {"hydro", s.hydro},
                      {"wall_time_s", s.wall_time_s}};
  if (s.elements_auto) j["elements_auto"] = true;
  if (s.mesh_error) {
    const MeshErrorEstimate& m = *s.mesh_error;
    j["mesh_error"] = {{"profile_m", m.profile},
                       {"relative_to_peak", m.relative()},
                       {"max_abs_x_m", m.max_abs_x},
                       {"max_abs_y_m", m.max_abs_y},
                       {"compared_with_elements", m.coarse_elements},
                       {"order", m.order}};
  } else if (!s.mesh_error_note.empty()) {
    j["mesh_error"] = {{"note", s.mesh_error_note}};
  }
  if (s.method == "transient") {
    j["settled"] = s.settled;
    j["simulated_time_s"] = s.simulated_time_s;
  }
  if (s.stability.checked) {
    const StabilityReport& st = s.stability;
    j["stability"] = {{"verdict", st.verdict},
                      {"method", st.method},
                      {"transient_verdict", st.transient_verdict},
                      {"amplification", st.amplification},
                      {"growth_rate_per_s", st.growth_rate},
                      {"duration_s", st.duration},
                      {"initial_deviation_m", st.initial_deviation}};
    const ModalStability& roots = st.eigenvalues;
    if (roots.computed) {
      nlohmann::json rightmost = nlohmann::json::array();
      for (const auto& l : roots.rightmost) rightmost.push_back({l.real(), l.imag()});
      j["stability"]["eigenvalue_roots"] = roots.roots;
      j["stability"]["eigenvalue_coverage_per_s"] = roots.coverage;
      j["stability"]["unstable_eigenvalues"] = roots.unstable_eigenvalues;
      j["stability"]["rightmost_eigenvalues_per_s"] = rightmost;
      j["stability"]["eigenvalue_backward_error"] = roots.backward_error;
    }
    if (!roots.reason.empty()) j["stability"]["eigenvalue_note"] = roots.reason;
    if (!st.transient_note.empty()) j["stability"]["transient_note"] = st.transient_note;
  }
  return j;
}

nlohmann::json summary_json(const SimulationResult& r) { return summary_json(summarize(r)); }

}  // namespace ancfit

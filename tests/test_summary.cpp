// The summary of a simulation (solvers/summary.hpp): its extremes against an
// independent reading of the profile, and the JSON as a view of the struct.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <string>

#include "ancfit/case/case_io.hpp"
#include "ancfit/model/mesh.hpp"
#include "ancfit/model/model.hpp"
#include "ancfit/solvers/simulate.hpp"
#include "ancfit/solvers/summary.hpp"

namespace {

using namespace ancfit;

// The 250 rpm tank case on 8 elements; `everything`: with a mesh-error
// estimate and a stability check, so that every optional part is there.
SimulationResult tank_result(bool everything) {
  const Case c =
      read_case(std::string(ANCFIT_SOURCE_DIR) + "/experiments/osaka/table52_250rpm.toml", {"mesh.elements=8"});
  SimulateOptions options;
  options.estimate_mesh_error = everything;
  options.check_stability = everything;
  return simulate(c, options);
}

}  // namespace

TEST_CASE("summary: extremes agree with the profile read independently", "[summary]") {
  const SimulationResult r = tank_result(false);
  const SimulationSummary s = summarize(r);
  // The same sampling as the summary: 20 points per shortest element.
  const Profile fine = result_profile(r, r.model->mesh().shortest_element() / 20.0);
  const auto by_abs = [](double a, double b) { return std::abs(a) < std::abs(b); };
  const auto x = std::max_element(fine.x.begin(), fine.x.end(), by_abs);
  const auto y = std::max_element(fine.y.begin(), fine.y.end(), by_abs);
  CHECK(s.max_abs_x == std::abs(*x));
  CHECK(s.max_abs_y == std::abs(*y));
  CHECK(s.s_at_max_abs_x == fine.s[static_cast<std::size_t>(x - fine.x.begin())]);
  CHECK(s.s_at_max_abs_y == fine.s[static_cast<std::size_t>(y - fine.y.begin())]);
  // The nodes are a coarser sampling: never more than the fine maximum.
  const Profile nodes = result_profile(r);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    CHECK(std::abs(nodes.x[i]) <= s.max_abs_x * (1 + 1e-12));
    CHECK(std::abs(nodes.y[i]) <= s.max_abs_y * (1 + 1e-12));
  }
  CHECK(s.bottom_z == nodes.z.back());
  CHECK(s.max_abs_y > 0.0);
  CHECK(s.name == r.model->spec().name);
  CHECK(s.elements == 8);
}

TEST_CASE("summary: the JSON holds the struct's fields", "[summary]") {
  const SimulationResult r = tank_result(true);
  const SimulationSummary s = summarize(r);
  const nlohmann::json j = summary_json(s);
  CHECK(j == summary_json(r));
  CHECK(j["name"] == s.name);
  CHECK(j["converged"] == s.converged);
  CHECK(j["iterations"] == s.iterations);
  CHECK(j["load_steps"] == s.load_steps);
  CHECK(j["path_points"] == s.path_points);
  CHECK(j["turning_points"] == s.turning_points);
  CHECK(j["residual_norm"] == s.residual_norm);
  CHECK(j["max_abs_x"] == s.max_abs_x);
  CHECK(j["max_abs_y"] == s.max_abs_y);
  CHECK(j["s_at_max_abs_x"] == s.s_at_max_abs_x);
  CHECK(j["s_at_max_abs_y"] == s.s_at_max_abs_y);
  CHECK(j["bottom_z"] == s.bottom_z);
  CHECK(j["top_force"] == s.reactions.top_force);
  CHECK(j["top_torque"] == s.reactions.top_torque);
  CHECK(j["bottom_force"] == s.reactions.bottom_force);
  CHECK(j["omega_b"] == s.damping.omega_b);
  CHECK(j["gamma_b"] == s.damping.gamma_b);
  CHECK(j["gamma_d"] == s.damping.gamma_d);
  CHECK(j["gamma_s"] == s.damping.gamma_s);
  CHECK(j["damping_ratio"] == s.damping_ratio);
  CHECK(j["rpm"] == s.rpm);
  CHECK(j["elements"] == s.elements);
  CHECK(j["element"] == s.element);
  CHECK_FALSE(j.contains("elements_auto"));
  REQUIRE(s.mesh_error);
  CHECK(j["mesh_error"]["profile_m"] == s.mesh_error->profile);
  CHECK(j["mesh_error"]["relative_to_peak"] == s.mesh_error->relative());
  CHECK(j["mesh_error"]["max_abs_x_m"] == s.mesh_error->max_abs_x);
  CHECK(j["mesh_error"]["max_abs_y_m"] == s.mesh_error->max_abs_y);
  CHECK(j["mesh_error"]["compared_with_elements"] == s.mesh_error->coarse_elements);
  CHECK(j["mesh_error"]["order"] == s.mesh_error->order);
  CHECK(j["material"] == s.material);
  CHECK(j["locking_cure"] == s.locking_cure);
  CHECK(j["dry_weight"] == s.dry_weight);
  CHECK(j["bottom_reaction"] == s.bottom_reaction);
  CHECK(j["method"] == s.method);
  CHECK_FALSE(j.contains("settled"));  // steady
  CHECK(j["hydro"] == s.hydro);
  REQUIRE(s.stability.checked);
  CHECK(j["stability"]["verdict"] == s.stability.verdict);
  CHECK(j["stability"]["amplification"] == s.stability.amplification);
  CHECK(j["stability"]["growth_rate_per_s"] == s.stability.growth_rate);
  CHECK(j["stability"]["duration_s"] == s.stability.duration);
  CHECK(j["stability"]["initial_deviation_m"] == s.stability.initial_deviation);
  CHECK(j["stability"]["method"] == s.stability.method);
  CHECK(j["stability"]["transient_verdict"] == s.stability.transient_verdict);
  const ModalStability& roots = s.stability.eigenvalues;
  REQUIRE(roots.computed);
  CHECK(j["stability"]["unstable_eigenvalues"] == roots.unstable_eigenvalues);
  CHECK(j["stability"]["eigenvalue_backward_error"] == roots.backward_error);
  REQUIRE(j["stability"]["rightmost_eigenvalues_per_s"].size() == roots.rightmost.size());
  for (std::size_t k = 0; k < roots.rightmost.size(); ++k) {
    CHECK(j["stability"]["rightmost_eigenvalues_per_s"][k][0] == roots.rightmost[k].real());
    CHECK(j["stability"]["rightmost_eigenvalues_per_s"][k][1] == roots.rightmost[k].imag());
  }
  CHECK(j["stability"]["eigenvalue_roots"] == roots.roots);
  CHECK(j["stability"]["eigenvalue_coverage_per_s"] == roots.coverage);
  CHECK(j["stability"].size() == 12);  // no eigenvalue_note: computed
  CHECK(j["wall_time_s"] == s.wall_time_s);
  CHECK(j.size() == 32);  // no key the struct does not account for (path_points, turning_points: 2026-12-15)
}

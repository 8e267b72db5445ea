// The a-posteriori mesh error (solvers/mesh_error.hpp): the estimate against
// the true error on the tank case, mesh.elements = "auto", and the CLI.
#include <catch2/catch.hpp>

#include <cmath>
#include <nlohmann/json.hpp>

#include "fixtures.hpp"
#include "ancfit/case/case_io.hpp"
#include "ancfit/model/model.hpp"
#include "ancfit/solvers/mesh_error.hpp"
#include "ancfit/solvers/simulate.hpp"
#include "run_ancfit.hpp"

using namespace ancfit;
using namespace ancfit::test;

namespace {

using ancfit::test::kTankCase;

SimulationResult solve_tank(int elements, bool estimate) {
  SimulateOptions options;
  options.estimate_mesh_error = estimate;
  return simulate(read_case(kTankCase, {"mesh.elements=" + std::to_string(elements)}), options);
}

// The true error: the largest lateral distance to a 120-element solution at
// equal arc length.
double true_error(const SimulationResult& r, const SimulationResult& reference) {
  const double ds = r.model->spec().pipe.length / 400.0;
  const Profile a = result_profile(r, ds), b = result_profile(reference, ds);
  double worst = 0.0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    worst = std::max(worst, std::hypot(a.x[i] - b.x[i], a.y[i] - b.y[i]));
  return worst;
}

}  // namespace

TEST_CASE("auto mesh sequence and the coarser mesh of an estimate", "[mesh_error]") {
  std::vector<int> sequence = {6};
  while (sequence.size() < 9) sequence.push_back(next_auto_mesh(sequence.back()));
  CHECK(sequence == std::vector<int>{6, 8, 12, 16, 24, 32, 48, 64, 96});
  CHECK(coarser_mesh(12) == 8);
  CHECK(coarser_mesh(30) == 16);
  CHECK(coarser_mesh(240) == 128);
  // Small meshes against 3 or 4 elements, not 2.
  CHECK(coarser_mesh(6) == 4);
  CHECK(coarser_mesh(5) == 3);
  CHECK(coarser_mesh(4) == 3);
  CHECK(coarser_mesh(8) == 6);
  CHECK(richardson_factor(30, 15, 4.0) == Approx(1.0 / 15.0));
  CHECK(richardson_factor(6, 4, 4.0) == 1.0);  // below the asymptotic range: the difference itself
  // Below 3 elements there is nothing coarser: no estimate, and a note.
  CHECK(coarser_mesh(2) >= 2);
  const SimulationResult two = solve_tank(2, true);
  CHECK_FALSE(two.mesh_error);
  CHECK(two.mesh_error_note.find("no coarser mesh") != std::string::npos);
}

TEST_CASE("mesh error estimate against the true error of the tank case", "[mesh_error]") {
  // Measured: the estimate is 2.3 / 1.30 / 1.47 / 1.26 x the true error at 6
  // / 12 / 16 / 30 elements (p = 4 is a little slower than the h^5 the case
  // shows there): on the safe side.  At 6 it was 0.57 with the h^4
  // extrapolation from 4 elements, and less against 2.
  const SimulationResult reference = solve_tank(120, false);
  for (int elements : {6, 12, 16, 30}) {
    const SimulationResult r = solve_tank(elements, true);
    REQUIRE(r.mesh_error);
    const double truth = true_error(r, reference);
    INFO(elements << " elements: estimate " << r.mesh_error->profile << " m, true " << truth << " m, ratio "
                  << r.mesh_error->profile / truth);
    CHECK(r.mesh_error->profile / truth > 1.0);
    // At 6 elements (against 4, no extrapolation) measured 2.3: the plain difference is the safe side.
    CHECK(r.mesh_error->profile / truth < (elements < 8 ? 3.0 : 2.0));
  }
}

TEST_CASE("mesh.elements = auto picks the smallest mesh under the tolerance", "[mesh_error]") {
  SimulateOptions options;
  const SimulationResult chosen = simulate(read_case(kTankCase, {"mesh.elements=auto"}), options);
  REQUIRE(chosen.mesh_error);
  const int elements = chosen.model->mesh().num_elements();
  INFO("chosen " << elements << " elements, estimate " << chosen.mesh_error->relative());
  CHECK(chosen.mesh_error->relative() <= kDefaultMeshTolerance);
  // The true error at the chosen mesh is under the tolerance too...
  const SimulationResult reference = solve_tank(120, false);
  CHECK(true_error(chosen, reference) / chosen.mesh_error->peak <= kDefaultMeshTolerance);
  // ... and the mesh before it in the sequence was not good enough.
  const SimulationResult previous = solve_tank(coarser_mesh(elements), true);
  REQUIRE(previous.mesh_error);
  CHECK(previous.mesh_error->coarse_elements < previous.mesh_error->elements);
  CHECK(previous.mesh_error->relative() > kDefaultMeshTolerance);
  // A looser tolerance takes a coarser mesh.
  const SimulationResult loose = simulate(read_case(kTankCase, {"mesh.elements=auto", "mesh.tolerance=0.01"}), options);
  CHECK(loose.model->mesh().num_elements() < elements);
  CHECK(loose.mesh_error->relative() <= 0.01);
}

TEST_CASE("ancfit simulate reports the mesh error, and auto and its errors through the binary", "[mesh_error][cli]") {
  const TempDir dir;
  const std::string profile = shell_quoted((dir.path() / "p.csv").string());
  const std::string summary_path = (dir.path() / "s.json").string();
  const std::string summary = shell_quoted(summary_path);
  const std::string tank = shell_quoted(kTankCase);

  Run run = run_ancfit(dir, "simulate " + tank + " -o " + profile + " --summary " + summary + " --quiet");
  REQUIRE(run.status == 0);
  nlohmann::json j = nlohmann::json::parse(read_text(summary_path));
  REQUIRE(j.contains("mesh_error"));
  CHECK(j["mesh_error"]["compared_with_elements"] == 16);
  CHECK(j["mesh_error"]["relative_to_peak"].get<double>() < 1e-4);
  CHECK(run.out.find("mesh error: about") != std::string::npos);

  run = run_ancfit(
      dir, "simulate --force " + tank + " -o " + profile + " --summary " + summary + " --quiet --no-mesh-error");
  REQUIRE(run.status == 0);
  CHECK_FALSE(nlohmann::json::parse(read_text(summary_path)).contains("mesh_error"));

  run = run_ancfit(dir, "simulate --force " + tank + " -o " + profile + " --summary " + summary +
                            " --quiet --set mesh.elements=auto");
  REQUIRE(run.status == 0);
  j = nlohmann::json::parse(read_text(summary_path));
  CHECK(j["elements_auto"] == true);
  CHECK(j["elements"] == 24);
  CHECK(run.out.find("chosen by mesh.elements = \"auto\"") != std::string::npos);

  run = run_ancfit(dir, "simulate --force " + tank + " -o " + profile + " --set mesh.elements=many");
  CHECK(run.status == 2);
  CHECK(run.err.find("mesh.elements") != std::string::npos);
  CHECK(run.err.find("\"auto\"") != std::string::npos);

  run = run_ancfit(
      dir, "simulate --force " + tank + " -o " + profile + " --set mesh.elements=auto --set solver.method=transient");
  CHECK(run.status == 2);
  CHECK(run.err.find("mesh.elements") != std::string::npos);
  CHECK(run.err.find("\"auto\" needs the steady solver") != std::string::npos);

  run = run_ancfit(dir, "simulate --force " + tank + " -o " + profile + " --set mesh.tolerance=-1");
  CHECK(run.status == 2);
  CHECK(run.err.find("mesh.tolerance") != std::string::npos);
}

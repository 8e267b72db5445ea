// What the real binary says when the data or the fit file are wrong (issue
// 21, items 2 and 3): a parameter at its bound, a run that belongs to
// another case, data in millimetres, sigmas in the wrong unit.  Each case
// asserts the exit code, the message and the result.json fields.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <regex>

#include "run_ancfit.hpp"
#include "twin_runs.hpp"

using namespace ancfit;
using test::run_ancfit;
using test::shell_quoted;

namespace {

nlohmann::json read_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

// The files of a replicate with `line_from` in a run replaced by `line_to`.
void replace_in_file(const std::string& path, const std::regex& pattern, const std::string& replacement) {
  std::string text = test::read_text(path);
  text = std::regex_replace(text, pattern, replacement);
  std::ofstream(path, std::ios::binary) << text;
}

}  // namespace

TEST_CASE("ancfit fit: a parameter at its bound is held there, with no interval past any bound",
          "[honest][bounds][cli]") {
  // Truth NR = 31 with NR's upper bound at 25.
  std::vector<test::TwinTruth> truth = test::exact_truth();
  for (auto& t : truth) t.overrides[2] = "bottom_reaction.nr_percent=31";
  const test::TwinRuns twins(truth);
  test::TempDir dir;
  const auto data = twins.write(dir, 7);
  const auto file = test::write_twin_fit(dir, "fit.toml", truth, data, test::demo_parameters("shared", 25.0));
  const auto out = dir.path() / "out";
  const test::Run run = run_ancfit(
      dir, "fit " + shell_quoted(file.string()) + " -o " + shell_quoted(out.string()) + " --no-plots --quiet");
  INFO(run.out << run.err);
  REQUIRE(run.status == 0);
  const nlohmann::json result = read_json(out / "result.json");
  const nlohmann::json& nr = result["parameters"][2];
  CHECK(nr["name"] == "bottom_reaction.nr_percent");
  CHECK(nr["at_bound"] == "upper");
  CHECK(nr["estimate"].get<double>() == Approx(25.0).epsilon(1e-9));
  CHECK(nr["std_error"].is_null());
  CHECK(nr["ci95"][0].is_null());
  CHECK(nr["identifiable"] == false);
  for (int i = 0; i < 2; ++i) {
    const nlohmann::json& p = result["parameters"][i];
    CHECK(p["at_bound"].is_null());
    REQUIRE(p["ci95"][0].is_number());
    CHECK(p["ci95"][0].get<double>() >= p["lower"].get<double>());
    CHECK(p["ci95"][1].get<double>() <= p["upper"].get<double>());
  }
  const std::string overview = result["identifiability"]["statements"][0];
  CHECK_THAT(overview, Catch::Contains("at a bound of the fit and held there (bottom_reaction.nr_percent)"));
  CHECK_THAT(overview, !Catch::Contains("All 3"));
  CHECK_THAT(run.out, Catch::Contains("at its upper bound (held there; no interval)"));
  CHECK_THAT(test::read_text(out / "report.md"), Catch::Contains("at its upper bound"));
  // No lack-of-fit assertion: fy_scale and xi make up for NR so well that
  // 1.5 mm noise hides the rest (measured family p 0.16 on this seed).
}

TEST_CASE("ancfit check and fit refuse a run whose metadata belong to another case", "[honest][metadata][cli]") {
  const std::vector<test::TwinTruth> truth = test::exact_truth({200, 300});
  const test::TwinRuns twins(truth);
  test::TempDir dir;
  auto data = twins.write(dir, 3);
  std::swap(data[0], data[1]);  // the 300 rpm run given to the 200 rpm case
  const auto file = test::write_twin_fit(dir, "fit.toml", truth, data, test::demo_parameters());
  const test::Run check = run_ancfit(dir, "check " + shell_quoted(file.string()));
  INFO(check.out << check.err);
  CHECK(check.status == 2);
  CHECK_THAT(check.err, Catch::Contains(data[0]) && Catch::Contains("metadata rpm = 300") &&
                            Catch::Contains(test::tank_case_file(200)) && Catch::Contains("drive.rpm = 200") &&
                            Catch::Contains("check_metadata = false"));
  const auto out = dir.path() / "out";
  const test::Run fit = run_ancfit(
      dir, "fit " + shell_quoted(file.string()) + " -o " + shell_quoted(out.string()) + " --no-plots --quiet");
  CHECK(fit.status == 2);
  CHECK_THAT(fit.err, Catch::Contains("metadata rpm = 300"));
  CHECK_FALSE(std::filesystem::exists(out / "result.json"));

  // The current speed and the name are compared too.
  auto same = twins.write(dir, 4);
  replace_in_file(same[0], std::regex("# current_speed = [^\n]*"), "# current_speed = 0.25");
  const auto speed = test::write_twin_fit(dir, "speed.toml", truth, same, test::demo_parameters());
  const test::Run wrong_speed = run_ancfit(dir, "check " + shell_quoted(speed.string()));
  CHECK(wrong_speed.status == 2);
  CHECK_THAT(wrong_speed.err,
             Catch::Contains("metadata current_speed = 0.25") && Catch::Contains("environment.current_speed = 0.3"));

  // check_metadata = false: the user says the difference is intended.
  std::string text = test::read_text(file);
  text = std::regex_replace(text, std::regex("\\[\\[case\\]\\]\n"), "[[case]]\ncheck_metadata = false\n");
  const auto allowed = dir.write("allowed.toml", text);
  const test::Run ok = run_ancfit(dir, "check " + shell_quoted(allowed.string()));
  INFO(ok.err);
  CHECK(ok.status == 0);
  const auto typo =
      dir.write("typo.toml", std::regex_replace(text, std::regex("check_metadata = false"), "check_metadata = \"no\""));
  const test::Run bad = run_ancfit(dir, "check " + shell_quoted(typo.string()));
  CHECK(bad.status == 2);
  CHECK_THAT(bad.err, Catch::Contains("case.0.check_metadata: expected true or false"));
}

TEST_CASE("data in millimetres or sigmas in the wrong unit are named as such", "[honest][units][cli]") {
  const std::vector<test::TwinTruth> truth = test::exact_truth();
  const test::TwinRuns twins(truth);
  test::TempDir dir;

  // x and y in millimetres: the markers sit metres off the axis.
  auto data = twins.write(dir, 5);
  TankRun run = read_tank_run(data[1]);
  for (TankMarker& m : run.markers) m.x *= 1000.0, m.y *= 1000.0, *m.sigma_x *= 1000.0, *m.sigma_y *= 1000.0;
  write_tank_run(run, data[1]);
  const auto file = test::write_twin_fit(dir, "mm.toml", truth, data, test::demo_parameters());
  const test::Run check = run_ancfit(dir, "check " + shell_quoted(file.string()));
  INFO(check.err);
  CHECK(check.status == 2);
  CHECK_THAT(check.err, Catch::Contains(data[1]) && Catch::Contains("farther off the axis than the pipe is long") &&
                            Catch::Contains("millimetres"));

  // Depths in millimetres as well: below the bottom, with the same hint.
  for (TankMarker& m : run.markers) m.z *= 1000.0, m.x /= 1000.0, m.y /= 1000.0;
  write_tank_run(run, data[1]);
  const test::Run deep = run_ancfit(dir, "check " + shell_quoted(file.string()));
  CHECK(deep.status == 2);
  CHECK_THAT(deep.err, Catch::Contains("below the bottom of the pipe") && Catch::Contains("millimetres"));

  // Sigma written in metres a thousand times too small (the data right): the
  // fit runs and its residuals are thousands of sigma wide.
  auto tiny = twins.write(dir, 6, true, 1e-3);
  const auto small_sigma = test::write_twin_fit(dir, "sigma.toml", truth, tiny, test::demo_parameters());
  const auto out = dir.path() / "out";
  const test::Run fit = run_ancfit(
      dir, "fit " + shell_quoted(small_sigma.string()) + " -o " + shell_quoted(out.string()) + " --no-plots --quiet");
  INFO(fit.out << fit.err);
  REQUIRE(fit.status == 0);
  const nlohmann::json result = read_json(out / "result.json");
  CHECK(result["adequacy"]["verdict"] == "inadequate");
  REQUIRE(result["adequacy"]["warnings"].size() == 1);
  CHECK_THAT(result["adequacy"]["warnings"][0].get<std::string>(),
             Catch::Contains("sigma wide") && Catch::Contains("millimetres"));
  // Measured about 1000 sigma (the noise is 1000 of the sigmas).
  CHECK(result["adequacy"]["rms_sigma"].get<double>() == Approx(1000.0).epsilon(0.15));
  CHECK_THAT(fit.out, Catch::Contains("WARNING: the residuals are"));
}

TEST_CASE("posterior and design carry the lack-of-fit verdict of their fit", "[honest][adequacy][cli]") {
  const test::TwinRuns twins(test::misspecified_truth());
  test::TempDir dir;
  const auto data = twins.write(dir, 11);
  const auto file = test::write_twin_fit(dir, "fit.toml", twins.truth(), data, test::demo_parameters());
  const std::string fit = shell_quoted(file.string());
  const auto out = [&](const char* name) { return " -o " + shell_quoted((dir.path() / name).string()); };

  const test::Run posterior =
      run_ancfit(dir, "posterior " + fit + " --steps 20 --walkers 8 --burn-in 10 --quiet --no-plots" + out("post"));
  INFO(posterior.out << posterior.err);
  REQUIRE(posterior.status == 0);
  const nlohmann::json p = read_json(dir.path() / "post" / "posterior.json");
  CHECK(p["adequacy"]["verdict"] == "inadequate");
  CHECK_THAT(test::read_text(dir.path() / "post" / "report.md"), Catch::Contains("credible intervals are too narrow"));
  CHECK_THAT(posterior.out, Catch::Contains("misses a systematic effect"));

  const test::Run design = run_ancfit(dir, "design " + fit + " --candidate rpm=275 --quiet --no-plots" + out("design"));
  INFO(design.out << design.err);
  REQUIRE(design.status == 0);
  CHECK(read_json(dir.path() / "design" / "design.json")["adequacy"]["verdict"] == "inadequate");
  CHECK_THAT(test::read_text(dir.path() / "design" / "report.md"), Catch::Contains("## Lack of fit"));

  // The same data fitted by the variant that holds the twin's physics: adequate.
  const auto per_case =
      test::write_twin_fit(dir, "per_case.toml", twins.truth(), data, test::per_case_lift_with_drag_parameters());
  const test::Run design_ok = run_ancfit(
      dir, "design " + shell_quoted(per_case.string()) + " --candidate rpm=275 --quiet --no-plots" + out("design_ok"));
  REQUIRE(design_ok.status == 0);
  CHECK(read_json(dir.path() / "design_ok" / "design.json")["adequacy"]["verdict"] == "adequate");
}

// Promises of the README kept through the real binary (issue 23): a
// directory holding one command's results is not written over by another,
// and an interrupted study says how to continue it (before, it died by the
// signal with no word; fit's own test is in test_fit_interrupt.cpp).
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <map>
#include <regex>
#include <sstream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "ancfit/data/tank_data.hpp"
#include "fixtures.hpp"
#include "run_ancfit.hpp"
#include "twin_runs.hpp"

using ancfit::test::kSource;
using ancfit::test::read_text;
using ancfit::test::Run;
using ancfit::test::run_ancfit;
using ancfit::test::shell_quoted;
using ancfit::test::TempDir;
using Catch::Matchers::Contains;

namespace {

struct Stopped {
  int status = -1;
  std::string err;
};

// Starts `ancfit ARGS` in the background, waits until `file` (in dir) has
// `lines` lines, sends SIGINT, waits for the exit.
Stopped interrupt_after_lines(const TempDir& dir, const std::string& arguments, const std::string& file, int lines) {
  const auto err = dir.path() / "interrupted-err.txt", status = dir.path() / "interrupted-status.txt";
  const std::string watched = shell_quoted((dir.path() / file).string());
  const std::string script = shell_quoted(ANCFIT_BINARY) + " " + arguments + " > /dev/null 2> " +
                             shell_quoted(err.string()) + " & pid=$!; n=0; while [ \"$(cat " + watched +
                             " 2>/dev/null | wc -l)\" -lt " + std::to_string(lines) +
                             " ] && [ $n -lt 1200 ]; do sleep 0.02; n=$((n+1)); done; kill -INT $pid; wait $pid; "
                             "echo $? > " +
                             shell_quoted(status.string());
  std::system(("sh -c " + shell_quoted(script)).c_str());
  return {std::stoi(read_text(status)), read_text(err)};
}

}  // namespace

TEST_CASE("a command refuses a directory holding another command's results", "[cli][promises]") {
  const TempDir dir;
  const std::string fit = shell_quoted(kSource + "/fits/demo.toml");
  const auto out = dir.path() / "out";
  REQUIRE(run_ancfit(dir, "fit " + fit + " -o " + shell_quoted(out.string()) + " --quiet --no-plots").status == 0);
  const std::string report = read_text(out / "report.md");
  const std::string refusal = out.string() +
                              ": holds the outputs of 'ancfit fit' (result.json), which 'ancfit posterior' would "
                              "partly replace (their report.md and plots/, and fit's, posterior's and sensitivity's "
                              "journal.jsonl); write to another -o DIR, or use --force to write there anyway";
  const Run posterior = run_ancfit(dir, "posterior " + fit + " -o " + shell_quoted(out.string()) + " --quiet");
  CHECK(posterior.status == 2);
  CHECK(posterior.err == "ancfit: " + refusal + "\n");
  // The study, the design and the validation alike, each naming itself (compare shares no file name).
  const std::string small_study = "--method local --param hydro.fy_scale=1:2 --set mesh.elements=6 --no-plots";
  for (const auto& [command, arguments] :
       {std::pair<std::string, std::string>{"sensitivity", "sensitivity " + fit + " " + small_study},
        {"design", "design " + fit + " --candidate rpm=200:300:50"},
        {"validate", "validate " + fit}}) {
    INFO(arguments);
    const Run run = run_ancfit(dir, arguments + " -o " + shell_quoted(out.string()) + " --quiet");
    CHECK(run.status == 2);
    CHECK_THAT(run.err, Contains("holds the outputs of 'ancfit fit' (result.json), which 'ancfit " + command + "'"));
  }
  CHECK(read_text(out / "report.md") == report);  // nothing was written over
  // The fit itself is refused with its own message, and --force writes anyway.
  const Run again = run_ancfit(dir, "fit " + fit + " -o " + shell_quoted(out.string()) + " --quiet --no-plots");
  CHECK(again.status == 2);
  CHECK_THAT(again.err, Contains("result.json: exists; use --force"));
}

TEST_CASE("an interrupted study says how to resume it, and --resume finishes it as one run would",
          "[cli][promises][sensitivity][interrupt]") {
  const TempDir dir;
  const std::string study = "sensitivity " + shell_quoted(ancfit::test::kTankCase) +
                            " --method sobol --samples 64 --bootstrap 20 --seed 3 --set mesh.elements=8"
                            " --param hydro.fy_scale=1:2 --param bottom_reaction.nr_percent=20:35"
                            " --threads 1 --cold-start --no-plots --quiet -o ";
  const auto stopped_dir = dir.path() / "stopped", whole_dir = dir.path() / "whole";
  const Stopped stopped =
      interrupt_after_lines(dir, study + shell_quoted(stopped_dir.string()), "stopped/journal.jsonl", 20);
  INFO(stopped.err);
  CHECK(stopped.status == 3);
  const std::string journal = (stopped_dir / "journal.jsonl").string();
  CHECK_THAT(stopped.err, Contains("sensitivity: interrupted: the finished runs are kept in " + journal +
                                   "; run the same command with --resume to continue"));
  const std::string records = read_text(journal);
  const auto kept = std::count(records.begin(), records.end(), '\n');
  CHECK(kept >= 20);
  CHECK(kept < 1 + 64 * 4);  // stopped before the end
  // Run again without --resume: the unfinished journal is named, with both ways on.
  const Run plain = run_ancfit(dir, study + shell_quoted(stopped_dir.string()));
  CHECK(plain.status == 2);
  CHECK_THAT(plain.err, Contains(journal + ": the journal of an unfinished run; use --resume to continue it or "
                                           "--force to start over"));
  const Run resumed = run_ancfit(dir, study + shell_quoted(stopped_dir.string()) + " --resume");
  INFO(resumed.err);
  REQUIRE(resumed.status == 0);
  REQUIRE(run_ancfit(dir, study + shell_quoted(whole_dir.string())).status == 0);
  const auto a = nlohmann::json::parse(read_text(stopped_dir / "sensitivity.json"));
  const auto b = nlohmann::json::parse(read_text(whole_dir / "sensitivity.json"));
  for (const char* key : {"S1", "ST", "S1_conf", "ST_conf", "output_statistics"}) {
    INFO(key);
    CHECK(a[key] == b[key]);  // every double to the last bit
  }
}

TEST_CASE("a fit of runs without sigma columns draws its plots", "[cli][promises][plots]") {
  // Documented mode: sigma estimated from the residuals.  profiles.csv then
  // has nan in its sigma columns, which the plot script refused.
  const TempDir dir;
  std::ostringstream fit;
  fit << "name = \"no-sigma\"\n";
  for (int rpm : {200, 250, 300}) {
    ancfit::TankRun run =
        ancfit::read_tank_run(kSource + "/experiments/osaka/runs/synthetic_" + std::to_string(rpm) + "rpm.csv");
    for (ancfit::TankMarker& m : run.markers) m.sigma_x.reset(), m.sigma_y.reset();
    const auto path = dir.path() / ("run_" + std::to_string(rpm) + ".csv");
    ancfit::write_tank_run(run, path);
    fit << "[[case]]\nfile = \"" << ancfit::test::tank_case_file(rpm) << "\"\ndata = \"" << path.string() << "\"\n";
  }
  fit << ancfit::test::demo_parameters();
  const auto file = dir.write("fit.toml", fit.str());
  const auto out = dir.path() / "out";
  const Run run =
      run_ancfit(dir, "fit " + shell_quoted(file.string()) + " -o " + shell_quoted(out.string()) + " --quiet");
  INFO(run.err << read_text(out / "plots.log"));
  REQUIRE(run.status == 0);
  CHECK_THAT(read_text(out / "result.json"), Contains("\"sigma_convention\": \"estimated\""));
  CHECK_THAT(read_text(out / "profiles.csv"), Contains(",nan,nan"));
  for (const char* plot : {"profiles.png", "residuals.png", "correlation.png"})
    CHECK(std::filesystem::exists(out / "plots" / plot));
  CHECK(run.err.find("plot") == std::string::npos);  // no warning that the plots failed
  // The correlations are of log(damping.ratio), the fitted coordinate: the plot says so.
  CHECK_THAT(read_text(out / "plots" / "correlation.svg"), Contains("log(damping.ratio)"));
  CHECK_THAT(read_text(out / "report.md"), Contains("`profiles.csv` (z, x, y and sigma in m)"));
}

TEST_CASE("ancfit check reads a material test", "[cli][promises]") {
  const TempDir dir;
  const std::string shipped = kSource + "/experiments/materials/teflon_uniaxial_synthetic.csv";
  const std::string text = read_text(shipped);
  int rows = -1;  // less the header
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);)
    if (!line.empty() && line[0] != '#') ++rows;
  const Run ok = run_ancfit(dir, "check " + shell_quoted(shipped));
  CHECK(ok.status == 0);
  CHECK(ok.out == shipped + ": ok (material test, uniaxial, " + std::to_string(rows) + " points)\n");
  // A bad one is refused with its line, by the reader the fit uses.
  const auto bad = dir.write("bad.csv", "# kind = uniaxial\nstretch,nominal_stress,sigma\n1.1,2e6,1e4\n-1.2,3e6,1e4\n");
  const Run refused = run_ancfit(dir, "check " + shell_quoted(bad.string()));
  CHECK(refused.status == 2);
  CHECK_THAT(refused.err, Contains(bad.string() + ":4:"));
}

TEST_CASE("fit --profile-likelihood says its intervals on the terminal and in report.md", "[cli][promises][fit]") {
  // The demo's runs and parameters on 8 elements: 33 profile fits, cheap
  // enough for the sanitizers.
  const TempDir dir;
  std::ostringstream text;
  text << "name = \"profiled\"\n";
  for (int rpm : {200, 250, 300})
    text << "[[case]]\nfile = \"" << ancfit::test::tank_case_file(rpm) << "\"\ndata = \"" << kSource
         << "/experiments/osaka/runs/synthetic_" << rpm << "rpm.csv\"\nset = [\"mesh.elements=8\"]\n";
  text << ancfit::test::demo_parameters();
  const auto fit = dir.write("fit.toml", text.str());
  const auto out = dir.path() / "out";
  const Run run = run_ancfit(dir, "fit " + shell_quoted(fit.string()) + " -o " + shell_quoted(out.string()) +
                                      " --profile-likelihood --quiet --no-plots");
  INFO(run.err);
  REQUIRE(run.status == 0);
  const auto result = nlohmann::json::parse(read_text(out / "result.json"));
  const std::string report = read_text(out / "report.md");
  REQUIRE(result["profile_likelihood"].size() == 3);
  CHECK_THAT(report, Contains("## Profile likelihood"));
  for (const auto& p : result["profile_likelihood"]) {
    // The sentence carries result.json's interval to 6 digits, on both views.
    const auto number = [](const nlohmann::json& v) {
      char text[64];
      std::snprintf(text, sizeof text, "%.6g", v.get<double>());
      return std::string(text);
    };
    REQUIRE(p["interval"][0].is_number());
    REQUIRE(p["interval"][1].is_number());
    const std::string sentence = p["parameter"].get<std::string>() + ": 95 % profile-likelihood interval [" +
                                 number(p["interval"][0]) + ", " + number(p["interval"][1]) + "] (linearized [";
    INFO(sentence);
    CHECK_THAT(run.out, Contains("  - " + sentence));
    CHECK_THAT(report, Contains("- " + sentence));
  }
}

TEST_CASE("a Sobol report at small N never shows an estimate outside its own interval, and says N is too small",
          "[cli][promises][sensitivity]") {
  const TempDir dir;
  const auto out = dir.path() / "out";
  const Run run = run_ancfit(dir, "sensitivity " + shell_quoted(ancfit::test::kTankCase) +
                                      " --method sobol --samples 8 --bootstrap 100 --seed 5 --set mesh.elements=8"
                                      " --param hydro.fy_scale=1:2 --param bottom_reaction.nr_percent=20:35"
                                      " --param damping.ratio=0.01:0.05 --threads 1 --quiet --no-plots -o " +
                                      shell_quoted(out.string()));
  INFO(run.err);
  REQUIRE(run.status == 0);
  const std::string report = read_text(out / "report.md");
  INFO(report);
  CHECK_THAT(report, Contains("**Too few samples to read the shares:**"));
  // Every "A % (B–C %)" has B <= A <= C.
  const std::regex share("([0-9.]+) %(?: \\(estimate [-0-9.]+ %, outside 0–100 %\\))? \\(([0-9.]+)–([0-9.]+) %\\)");
  int shares = 0;
  for (auto it = std::sregex_iterator(report.begin(), report.end(), share); it != std::sregex_iterator(); ++it) {
    const double a = std::stod((*it)[1]), b = std::stod((*it)[2]), c = std::stod((*it)[3]);
    INFO((*it)[0]);
    CHECK(b <= a);
    CHECK(a <= c);
    ++shares;
  }
  CHECK(shares >= 2);
}

TEST_CASE("a fit's estimates carry their units on the terminal, in report.md and in result.json", "[cli][promises]") {
  const TempDir dir;
  const auto out = dir.path() / "out";
  const Run run = run_ancfit(dir, "fit " + shell_quoted(kSource + "/fits/demo.toml") + " -o " +
                                      shell_quoted(out.string()) + " --quiet --no-plots");
  REQUIRE(run.status == 0);
  const auto result = nlohmann::json::parse(read_text(out / "result.json"));
  const std::string report = read_text(out / "report.md");
  // The units are the case schema's (docs/case-keys.md): NR in percent, the factors pure numbers.
  const std::map<std::string, std::string> units = {
      {"hydro.fy_scale", ""}, {"damping.ratio", ""}, {"bottom_reaction.nr_percent", "%"}};
  for (const auto& p : result["parameters"]) {
    const std::string name = p["name"].get<std::string>();
    INFO(name);
    REQUIRE(units.count(name));
    CHECK(p["unit"] == units.at(name));
    CHECK_THAT(report, Contains("| " + name + " | " + (units.at(name).empty() ? "-" : units.at(name)) + " | "));
  }
  const std::regex nr_line("  bottom_reaction\\.nr_percent +[0-9.]+ +\\+- [0-9.]+ +95% \\[[0-9.]+, [0-9.]+\\] %\n");
  CHECK(std::regex_search(run.out, nr_line));
}

TEST_CASE("mesh.elements = \"auto\" in a fit is decided again at the optimum", "[cli][promises][fit][mesh]") {
  // The demo's runs with "auto": 16 elements at the starting values; at the
  // optimum 16 gave 0.101 and 0.133 sigma at 250 and 300 rpm (measured
  // 2026-12-22), so those cases are refitted on a finer mesh chosen there.
  const TempDir dir;
  std::string fit = read_text(kSource + "/fits/demo.toml");
  fit = std::regex_replace(fit, std::regex("\\.\\./experiments"), kSource + "/experiments");
  fit = std::regex_replace(fit, std::regex("(data = \"[^\"]+\")"), "$1\nset = [\"mesh.elements=auto\"]");
  const auto file = dir.write("auto.toml", fit);
  const auto out = dir.path() / "out";
  const Run run = run_ancfit(
      dir, "fit " + shell_quoted(file.string()) + " -o " + shell_quoted(out.string()) + " --quiet --no-plots");
  REQUIRE(run.status == 0);
  const auto result = nlohmann::json::parse(read_text(out / "result.json"));
  int refitted = 0;
  for (const auto& c : result["cases"]) {
    INFO(c.dump());
    REQUIRE(c.contains("mesh_choice"));
    const std::string choice = c["mesh_choice"].get<std::string>();
    CHECK_THAT(choice, Contains("at the starting values"));
    // Every case meets the tolerance where the estimates are.
    CHECK(c["mesh_error"]["max_sigma"].get<double>() <= 0.1);
    if (choice.find("at the optimum") != std::string::npos) {
      ++refitted;
      CHECK(c["elements"].get<int>() > 16);
      CHECK_THAT(run.out + read_text(out / "report.md"), Contains(choice));
    }
  }
  CHECK(refitted >= 1);
  // The refit is the fit on the chosen meshes: a fit with those meshes fixed
  // reaches the same optimum.
  std::string fixed = read_text(kSource + "/fits/demo.toml");
  fixed = std::regex_replace(fixed, std::regex("\\.\\./experiments"), kSource + "/experiments");
  std::size_t at = 0;
  for (const auto& c : result["cases"]) {
    at = fixed.find("data = \"", at);
    at = fixed.find('\n', at);
    fixed.insert(at, "\nset = [\"mesh.elements=" + std::to_string(c["elements"].get<int>()) + "\"]");
  }
  const auto fixed_file = dir.write("fixed.toml", fixed);
  const auto fixed_out = dir.path() / "fixed";
  REQUIRE(run_ancfit(dir, "fit " + shell_quoted(fixed_file.string()) + " -o " + shell_quoted(fixed_out.string()) +
                              " --quiet --no-plots")
              .status == 0);
  const auto reference = nlohmann::json::parse(read_text(fixed_out / "result.json"));
  for (std::size_t j = 0; j < result["parameters"].size(); ++j) {
    const double a = result["parameters"][j]["estimate"], b = reference["parameters"][j]["estimate"];
    const double se = reference["parameters"][j]["std_error"];
    INFO(result["parameters"][j]["name"] << ": " << a << " against " << b << " +- " << se);
    CHECK(std::abs(a - b) < 1e-3 * se);
  }
}

TEST_CASE("the damped 1423 m pipe on 120 elements graded 8 reaches its damping by arclength",
          "[cli][promises][solver][fullscale]") {
  // Before: "Newton at damping factor 1 did not converge from the path's
  // points around it" (the path crossed at 1.0058).  Now the last step is
  // retaken shorter.  The reference is the 2846-element solve of
  // docs/performance.md: 32.1814 / 67.4542 m; measured 32.1708 / 67.4416 m.
  const TempDir dir;
  const auto summary = dir.path() / "summary.json";
  const Run run = run_ancfit(dir, "simulate " + shell_quoted(kSource + "/experiments/fullscale/fullscale_1423m.toml") +
                                      " --set mesh.elements=120 --set mesh.grading=8 -o " +
                                      shell_quoted((dir.path() / "out").string()) + " --summary " +
                                      shell_quoted(summary.string()) + " --no-mesh-error");
  INFO(run.err);
  REQUIRE(run.status == 0);
  const auto s = nlohmann::json::parse(read_text(summary));
  CHECK(std::abs(s["max_abs_x"].get<double>() - 32.1814) < 0.05);
  CHECK(std::abs(s["max_abs_y"].get<double>() - 67.4542) < 0.05);
}

TEST_CASE("a mesh-error estimate across damping paths with different turning points is refused",
          "[cli][promises][solver][fullscale]") {
  // The 1423 m pipe: its damping path passes 10 turning points on 60
  // elements, none on the 32 the estimate compares with; the old estimate
  // said 0.145 m where the error against 2846 elements is 0.41 m.
  const TempDir dir;
  const auto summary = dir.path() / "summary.json";
  const Run run = run_ancfit(dir, "simulate " + shell_quoted(kSource + "/experiments/fullscale/fullscale_1423m.toml") +
                                      " --set mesh.elements=60 -o " + shell_quoted((dir.path() / "out").string()) +
                                      " --summary " + shell_quoted(summary.string()));
  INFO(run.err);
  REQUIRE(run.status == 0);
  const auto s = nlohmann::json::parse(read_text(summary));
  CHECK(s["turning_points"] == 10);
  REQUIRE(s["mesh_error"].contains("note"));
  CHECK_FALSE(s["mesh_error"].contains("profile_m"));
  const std::string note = s["mesh_error"]["note"];
  CHECK_THAT(note, Contains("60 and 32 elements passed 10 and 0 turning points"));
  CHECK_THAT(note, Contains("different branches"));
  CHECK_THAT(run.out, Contains("mesh error: not estimated: the damping paths"));
}

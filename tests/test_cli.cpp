// The `ancfit` executable as a user's script sees it: exit statuses, messages,
// and the files `simulate` writes.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "ancfit/version.hpp"
#include "run_ancfit.hpp"
#include "temp_dir.hpp"

namespace {

using ancfit::test::read_text;
using ancfit::test::Run;
using ancfit::test::run_ancfit;
using ancfit::test::shell_quoted;
using ancfit::test::TempDir;

// A cantilever small enough to solve in a blink: hookean, 4 elements, no
// gravity, no water, a side load at the tip.
const std::string kSmallCase = R"(name = "cli-cantilever"
[pipe]
length = 1.0
outer_diameter = 0.02
inner_diameter = 0.016
density = 2000.0
flooded = false
[material]
model = "hookean"
youngs_modulus = 1.0e9
poisson_ratio = 0.3
[environment]
gravity = 0.0
water_density = 0.0
[boundary]
top = "clamped"
bottom = "free"
[[load]]
kind = "point"
s = 1.0
force = [0.1, 0.0, 0.0]
[mesh]
elements = 4
)";

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

}  // namespace

TEST_CASE("ancfit --version prints the version", "[cli]") {
  const TempDir dir;
  const Run run = run_ancfit(dir, "--version");
  CHECK(run.status == 0);
  CHECK(run.out == std::string("ancfit ") + ancfit::kVersion + "\n");
}

TEST_CASE("ancfit --help lists the commands", "[cli]") {
  const TempDir dir;
  const Run run = run_ancfit(dir, "--help");
  CHECK(run.status == 0);
  CHECK_THAT(run.out, Catch::Contains("simulate") && Catch::Contains("check"));
  for (const char* command : {"simulate", "check"}) {
    const Run help = run_ancfit(dir, std::string(command) + " --help");
    INFO(command);
    CHECK(help.status == 0);
    CHECK_THAT(help.out, Catch::Contains(std::string("ancfit ") + command));
  }
}

TEST_CASE("ancfit rejects an unknown command and bad options", "[cli]") {
  const TempDir dir;
  const Run unknown = run_ancfit(dir, "frobnicate");
  CHECK(unknown.status == 2);
  CHECK_THAT(unknown.err, Catch::Contains("frobnicate"));
  const Run bad_option = run_ancfit(dir, "simulate --no-such-option");
  CHECK(bad_option.status == 2);
  CHECK_THAT(bad_option.err, Catch::Contains("--help"));
  const Run no_output = run_ancfit(dir, "simulate case.toml");
  CHECK(no_output.status == 2);
  CHECK_THAT(no_output.err, Catch::Contains("-o"));
}

TEST_CASE("ancfit simulate on a missing file names it", "[cli]") {
  const TempDir dir;
  const auto missing = dir.path() / "no-such-case.toml";
  const Run run = run_ancfit(
      dir, "simulate " + shell_quoted(missing.string()) + " -o " + shell_quoted((dir.path() / "p.csv").string()));
  CHECK(run.status == 2);  // an input error (README: exit 2)
  CHECK_THAT(run.err, Catch::Contains(missing.string()) && Catch::Contains("cannot open"));
  CHECK(lines_of(run.err).size() == 1);
}

TEST_CASE("ancfit simulate with a bad key exits 2 naming the key", "[cli]") {
  const TempDir dir;
  const auto file = dir.write("bad.toml", "[pipe]\nlenght = 3.0\n");
  const Run run = run_ancfit(
      dir, "simulate " + shell_quoted(file.string()) + " -o " + shell_quoted((dir.path() / "p.csv").string()));
  CHECK(run.status == 2);
  CHECK_THAT(run.err, Catch::Contains("pipe.lenght") && Catch::Contains("unknown key"));

  const auto good = dir.write("good.toml", kSmallCase);
  const Run set = run_ancfit(dir, "simulate " + shell_quoted(good.string()) + " -o " +
                                      shell_quoted((dir.path() / "p.csv").string()) + " --set mesh.elements=0");
  CHECK(set.status == 2);
  CHECK_THAT(set.err, Catch::Contains("--set mesh.elements"));
  CHECK_FALSE(std::filesystem::exists(dir.path() / "p.csv"));
}

TEST_CASE("ancfit check says ok or what is wrong", "[cli]") {
  const TempDir dir;
  const auto good = dir.write("good.toml", kSmallCase);
  const Run ok = run_ancfit(dir, "check " + shell_quoted(good.string()));
  CHECK(ok.status == 0);
  CHECK(ok.out == good.string() + ": ok (case 'cli-cantilever', hookean, 4 elements)\n");

  const auto bad = dir.write("bad.toml", "[mesh]\nelements = -4\n");
  const Run wrong = run_ancfit(dir, "check " + shell_quoted(bad.string()));
  CHECK(wrong.status == 2);
  CHECK(wrong.err == "ancfit: " + bad.string() + ":2: mesh.elements: expected an integer in [2, 10000], got -4\n");

  const auto syntax = dir.write("syntax.toml", "[mesh\n");
  const Run broken = run_ancfit(dir, "check " + shell_quoted(syntax.string()));
  CHECK(broken.status == 2);
  CHECK_THAT(broken.err, Catch::Contains(syntax.string() + ":1:"));

  // An empty or comment-only file is not a pipe in still water: it is refused, by check and by simulate.
  for (const std::string& text : {std::string(), std::string("# only a comment\n\n   \n")}) {
    const auto empty = dir.write("empty.toml", text);
    const std::string refusal = "ancfit: " + empty.string() +
                                ": no keys (an empty or comment-only case file); set at least the keys that differ "
                                "from the defaults (docs/case-keys.md)\n";
    for (const std::string& command :
         {"check " + shell_quoted(empty.string()),
          "simulate " + shell_quoted(empty.string()) + " -o " + shell_quoted((dir.path() / "empty.csv").string())}) {
      INFO(command << " on '" << text << "'");
      const Run refused = run_ancfit(dir, command);
      CHECK(refused.status == 2);
      CHECK(refused.err == refusal);
    }
  }
}

TEST_CASE("ancfit check validates a fit file with the cases and runs it names", "[cli]") {
  const TempDir dir;
  dir.write("good.toml", kSmallCase);
  // Markers at depth z below the waterline (the cantilever hangs from z = 0).
  dir.write("run.csv", "z,x,y\n0.25,0.001,0.0\n0.5,0.004,0.0\n0.75,0.008,0.0\n");
  const std::string parameters =
      "[[parameter]]\nname = \"material.youngs_modulus\"\ninitial = 1.0e9\n"
      "lower = 1.0e8\nupper = 1.0e10\n";
  const auto fit = dir.write("fit.toml",
                             "name = \"cli-fit\"\n[[case]]\nfile = \"good.toml\"\n"
                             "data = \"run.csv\"\n" +
                                 parameters);
  const Run ok = run_ancfit(dir, "check " + shell_quoted(fit.string()));
  CHECK(ok.status == 0);
  CHECK(ok.out == fit.string() +
                      ": ok (fit 'cli-fit', 1 case, 6 data, 1 free parameter: "
                      "material.youngs_modulus)\n");

  // Everything the fit names is read: a missing run, a marker below the
  // pipe, an unknown parameter are errors naming the file that is wrong.
  const auto missing = dir.write("missing.toml",
                                 "[[case]]\nfile = \"good.toml\"\n"
                                 "data = \"nowhere.csv\"\n" +
                                     parameters);
  const Run no_run = run_ancfit(dir, "check " + shell_quoted(missing.string()));
  CHECK(no_run.status == 2);
  CHECK_THAT(no_run.err, Catch::Contains(missing.string()) && Catch::Contains("nowhere.csv"));

  dir.write("deep.csv", "z,x,y\n0.5,0.004,0.0\n1.5,0.01,0.0\n");
  const auto deep = dir.write("deep.toml", "[[case]]\nfile = \"good.toml\"\ndata = \"deep.csv\"\n" + parameters);
  const Run below = run_ancfit(dir, "check " + shell_quoted(deep.string()));
  CHECK(below.status == 2);
  CHECK_THAT(below.err, Catch::Contains("deep.csv:3"));

  const auto unknown = dir.write("unknown.toml",
                                 "[[case]]\nfile = \"good.toml\"\ndata = \"run.csv\"\n"
                                 "[[parameter]]\nname = \"hydro.lift_scale\"\ninitial = 1.0\nlower = 0.5\n"
                                 "upper = 2.0\n");
  const Run bad_name = run_ancfit(dir, "check " + shell_quoted(unknown.string()));
  CHECK(bad_name.status == 2);
  CHECK_THAT(bad_name.err, Catch::Contains(unknown.string()) && Catch::Contains("hydro.lift_scale"));
}

TEST_CASE("ancfit simulate writes the profile and the summary", "[cli][core]") {
  const TempDir dir;
  const auto file = dir.write("small.toml", kSmallCase);
  const auto profile = dir.path() / "out" / "profile.csv";
  const auto summary = dir.path() / "out" / "summary.json";
  std::filesystem::create_directories(profile.parent_path());
  const Run run = run_ancfit(dir, "simulate " + shell_quoted(file.string()) + " -o " + shell_quoted(profile.string()) +
                                      " --summary " + shell_quoted(summary.string()) + " --quiet");
  INFO(run.err);
  REQUIRE(run.status == 0);
  CHECK_THAT(run.out, Catch::Contains("converged"));

  const auto rows = lines_of(read_text(profile));
  REQUIRE(rows.size() == 6);
  CHECK(rows[0] == "s,x,y,z");
  CHECK(rows[1].rfind("0,", 0) == 0);

  const auto json = nlohmann::json::parse(read_text(summary));
  for (const char* key : {"converged", "iterations", "max_abs_x", "max_abs_y", "s_at_max_abs_x", "s_at_max_abs_y",
                          "bottom_z", "top_force", "top_torque", "omega_b", "gamma_d", "gamma_s", "wall_time_s"}) {
    INFO(key);
    CHECK(json.contains(key));
  }
  CHECK(json["top_force"].size() == 3);
  CHECK(json["top_torque"].size() == 3);
  // A tip load along +x bends the cantilever toward +x, most at the tip, by
  // P L^3 / (3 E I) (7.2 mm; the elastic line is exact for it at 4 elements,
  // the 0.7 % rotation shortens it by about 1e-5).
  const double second_moment = std::numbers::pi / 64.0 * (std::pow(0.02, 4) - std::pow(0.016, 4));
  CHECK(json["max_abs_x"].get<double>() == Approx(0.1 / (3.0 * 1.0e9 * second_moment)).epsilon(1e-4));
  // The top holds the load: its reaction balances P.
  CHECK(json["top_force"][0].get<double>() == Approx(-0.1).epsilon(1e-6));
  CHECK(json["s_at_max_abs_x"].get<double>() == Approx(1.0));

  // With --ds the rows are at that spacing, ends included.
  const auto fine = dir.path() / "fine.csv";
  const Run spaced = run_ancfit(
      dir, "simulate " + shell_quoted(file.string()) + " -o " + shell_quoted(fine.string()) + " --ds 0.1 --quiet");
  REQUIRE(spaced.status == 0);
  CHECK(lines_of(read_text(fine)).size() == 12);
}

TEST_CASE("every command that writes a result refuses to overwrite it without --force", "[cli]") {
  // One check (cli/common refuse_overwrite) with each command's own message, exit 2,
  // before any work is done.
  const TempDir dir;
  const std::string small = shell_quoted(dir.write("small.toml", kSmallCase).string());
  const auto taken = dir.write("taken.csv", "x\n");
  const auto result_dir = dir.path() / "result", study_dir = dir.path() / "study";
  dir.write("result/result.json", "{}");
  dir.write("study/sensitivity.json", "{}");
  const std::string fit = shell_quoted(std::string(ANCFIT_SOURCE_DIR) + "/fits/demo.toml");
  const struct {
    std::string arguments, message;
  } commands[] = {
      {"synth " + small + " -o " + shell_quoted(taken.string()), taken.string() + ": exists; use --force to overwrite"},
      {"average " + small + " -o " + shell_quoted(taken.string()),
       taken.string() + ": exists (use --force to overwrite it)"},
      {"fit " + fit + " -o " + shell_quoted(result_dir.string()),
       (result_dir / "result.json").string() + ": exists; use --force to overwrite an earlier result"},
      {"sensitivity " + small + " --method local --param drive.rpm -o " + shell_quoted(study_dir.string()),
       (study_dir / "sensitivity.json").string() + ": exists; use --force to overwrite an earlier result"},
  };
  for (const auto& command : commands) {
    INFO(command.arguments);
    const Run run = run_ancfit(dir, command.arguments);
    CHECK(run.status == 2);
    CHECK(run.err == "ancfit: " + command.message + "\n");
  }
  CHECK(read_text(taken) == "x\n");
}

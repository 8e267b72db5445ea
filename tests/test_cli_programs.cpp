// `ancfit` and `ancfit-calibrate` (CMakeLists.txt, docs/performance.md
// "Start-up"): ancfit runs simulate, check, average and synth itself and
// becomes ancfit-calibrate from its own directory for the commands that need
// Ceres, NLopt or MPI.  The user sees one program.
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

#include "run_ancfit.hpp"
#include "temp_dir.hpp"

namespace {

using ancfit::test::Run;
using ancfit::test::run_ancfit;
using ancfit::test::shell_quoted;
using ancfit::test::TempDir;

constexpr const char* kCalibrationCommands[] = {"fit", "compare", "design", "posterior", "sensitivity"};

using ancfit::test::run_program;

}  // namespace

TEST_CASE("ancfit runs the calibration commands through ancfit-calibrate", "[cli]") {
  const TempDir dir;
  const std::filesystem::path calibrate =
      std::filesystem::path(ANCFIT_BINARY).parent_path() / ANCFIT_CALIBRATION_PROGRAM;
  REQUIRE(std::filesystem::exists(calibrate));
  for (const char* command : kCalibrationCommands) {
    INFO(command);
    const Run help = run_ancfit(dir, std::string(command) + " --help");
    CHECK(help.status == 0);
    CHECK_THAT(help.out, Catch::Contains(std::string("ancfit ") + command));
    // Byte for byte what ancfit-calibrate says itself, errors too.
    CHECK(help.out == run_program(dir, calibrate, std::string(command) + " --help").out);
    const Run bad = run_ancfit(dir, std::string(command) + " --no-such-option");
    const Run direct = run_program(dir, calibrate, std::string(command) + " --no-such-option");
    CHECK(bad.status == 2);
    CHECK(bad.status == direct.status);
    CHECK(bad.err == direct.err);
    CHECK_THAT(bad.err, Catch::StartsWith("ancfit: "));
  }
  // The other program has every command and the same --help and --version.
  CHECK(run_program(dir, calibrate, "--help").out == run_ancfit(dir, "--help").out);
  CHECK(run_program(dir, calibrate, "--version").out == run_ancfit(dir, "--version").out);
}

TEST_CASE("ancfit without ancfit-calibrate beside it names the missing file", "[cli]") {
  const TempDir dir;
  const std::filesystem::path alone = dir.path() / "bin" / "ancfit";
  std::filesystem::create_directories(alone.parent_path());
  std::filesystem::copy_file(ANCFIT_BINARY, alone);
  const std::string missing = (alone.parent_path() / ANCFIT_CALIBRATION_PROGRAM).string();
  for (const char* command : kCalibrationCommands) {
    INFO(command);
    const Run run = run_program(dir, alone, std::string(command) + " fit.toml -o out");
    CHECK(run.status == 4);
    CHECK(run.out.empty());
    CHECK_THAT(run.err, Catch::StartsWith(std::string("ancfit: ") + command + ": cannot run " + missing +
                                          " (No such file or directory)"));
  }
  // The commands of ancfit itself do not need it.
  CHECK(run_program(dir, alone, "--version").status == 0);
  const Run check = run_program(
      dir, alone, "check " + shell_quoted(std::string(ANCFIT_SOURCE_DIR) + "/experiments/osaka/table52_250rpm.toml"));
  CHECK(check.status == 0);
  CHECK_THAT(check.out, Catch::Contains(": ok (case "));
}

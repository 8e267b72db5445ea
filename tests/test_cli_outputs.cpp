// What `ancfit simulate` does with its output files, through the binary:
// it refuses to overwrite without --force, refuses one file for two outputs
// and empty names, and in every refusal leaves what exists untouched.
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

#include "run_ancfit.hpp"

using ancfit::test::run_ancfit;
using ancfit::test::shell_quoted;

namespace {

const std::string kQuotedCase = shell_quoted(std::string(ANCFIT_SOURCE_DIR) + "/experiments/osaka/table52_250rpm.toml");

}  // namespace

TEST_CASE("simulate refuses to overwrite without --force and overwrites with it", "[cli][outputs]") {
  ancfit::test::TempDir dir;
  const auto profile = dir.write("p.csv", "keep me\n");
  const std::string p = shell_quoted(profile.string());
  auto run = run_ancfit(dir, "simulate " + kQuotedCase + " -o " + p + " --quiet");
  CHECK(run.status == 2);
  CHECK(run.err == "ancfit: " + profile.string() + ": exists (use --force to overwrite it)\n");
  CHECK(ancfit::test::read_text(profile) == "keep me\n");
  run = run_ancfit(dir, "simulate " + kQuotedCase + " -o " + p + " --quiet --force");
  CHECK(run.status == 0);
  CHECK(ancfit::test::read_text(profile).rfind("s,x,y,z", 0) == 0);
}

TEST_CASE("simulate refuses one file for two outputs and empty file names", "[cli][outputs]") {
  ancfit::test::TempDir dir;
  const std::string same = shell_quoted((dir.path() / "s.csv").string());
  auto run = run_ancfit(dir, "simulate " + kQuotedCase + " -o " + same + " --summary " + same + " --quiet");
  CHECK(run.status == 2);
  CHECK(run.err.find("--summary " + (dir.path() / "s.csv").string() +
                     ": the same file as -o; give each output its own file") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir.path() / "s.csv"));
  // The same file by another spelling.
  run = run_ancfit(dir, "simulate " + kQuotedCase + " -o " + same + " --summary " +
                            shell_quoted((dir.path() / "." / "s.csv").string()) + " --quiet");
  CHECK(run.status == 2);
  CHECK(run.err.find("the same file as -o") != std::string::npos);
  run = run_ancfit(dir, "simulate " + kQuotedCase + " -o '' --quiet");
  CHECK(run.status == 2);
  CHECK(run.err == "ancfit: -o: expected a file name, got an empty one\n");
}

TEST_CASE("simulate refuses an empty summary or history name instead of skipping it", "[cli][outputs]") {
  ancfit::test::TempDir dir;
  const std::string p = shell_quoted((dir.path() / "p.csv").string());
  for (const std::string option : {"--summary", "--history"}) {
    INFO(option);
    const auto run = run_ancfit(dir, "simulate " + kQuotedCase + " -o " + p + " " + option + " '' --quiet");
    CHECK(run.status == 2);
    CHECK(run.err == "ancfit: " + option + ": expected a file name, got an empty one\n");
  }
}

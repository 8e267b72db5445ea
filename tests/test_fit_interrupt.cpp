// Interrupting `ancfit fit` (SIGINT, SIGTERM) through the real binary: the
// best point so far is written, marked interrupted in result.json and in the
// report, and the exit status is 3.  Before, Ceres' abort made the iterate
// unusable and the fit ended "every start failed" with nothing written.
#include <catch2/catch.hpp>

#include <csignal>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>

#include "run_ancfit.hpp"

using ancfit::test::shell_quoted;

namespace {

struct Interrupted {
  int status = -1;
  std::string err;
};

// Starts the demo fit, waits until it has printed its third iteration, sends
// `signal_name`, waits for the exit.
Interrupted interrupt_fit(const ancfit::test::TempDir& dir, const std::string& signal_name) {
  const auto err = dir.path() / "err.txt", status = dir.path() / "status.txt";
  const std::string script =
      shell_quoted(ANCFIT_BINARY) + " fit " + shell_quoted(std::string(ANCFIT_SOURCE_DIR) + "/fits/demo.toml") +
      " -o " + shell_quoted((dir.path() / "out").string()) + " --no-plots > /dev/null 2> " +
      shell_quoted(err.string()) + " & pid=$!; n=0; " + "while ! grep -q 'iteration   3' " +
      shell_quoted(err.string()) + " && [ $n -lt 1200 ]; do sleep 0.05; n=$((n+1)); done; kill -" + signal_name +
      " $pid; wait $pid; echo $? > " + shell_quoted(status.string());
  std::system(("sh -c " + shell_quoted(script)).c_str());
  Interrupted out;
  out.status = std::stoi(ancfit::test::read_text(status));
  out.err = ancfit::test::read_text(err);
  return out;
}

double first_objective(const std::string& log) {
  std::smatch match;
  REQUIRE(std::regex_search(log, match, std::regex("iteration +0 +objective ([0-9.e+-]+)")));
  return std::stod(match[1]);
}

}  // namespace

TEST_CASE("an interrupted fit writes its best point so far", "[fit][cli][interrupt]") {
  for (const std::string signal_name : {"INT", "TERM"}) {
    INFO("SIG" << signal_name);
    ancfit::test::TempDir dir;
    const Interrupted run = interrupt_fit(dir, signal_name);
    CHECK(run.status == 3);
    const auto result_path = dir.path() / "out" / "result.json";
    REQUIRE(std::filesystem::exists(result_path));
    const auto result = nlohmann::json::parse(ancfit::test::read_text(result_path));
    CHECK(result["interrupted"] == true);
    CHECK(result["converged"] == false);
    // The best point is better than the start: iterations were kept.
    const double objective = result["objective"].get<double>();
    CHECK(objective < 0.1 * first_objective(run.err));
    CHECK(ancfit::test::read_text(dir.path() / "out" / "report.md").find("**interrupted**") != std::string::npos);
    // How to go on is said, and said again to a plain re-run (not "use --force",
    // which would throw the finished starts away).
    const std::string journal = (dir.path() / "out" / "journal.jsonl").string();
    CHECK_THAT(run.err, Catch::Contains("fit: interrupted: the finished starts are kept in " + journal +
                                        "; run the same command with --resume to continue (--force would start over)"));
    const ancfit::test::Run plain =
        ancfit::test::run_ancfit(dir, "fit " + shell_quoted(std::string(ANCFIT_SOURCE_DIR) + "/fits/demo.toml") +
                                          " -o " + shell_quoted((dir.path() / "out").string()) + " --no-plots --quiet");
    CHECK(plain.status == 2);
    CHECK(plain.err ==
          "ancfit: " + journal +
              ": the journal of an unfinished run; use --resume to continue it or --force to start over\n");
  }
}

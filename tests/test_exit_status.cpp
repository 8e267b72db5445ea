// Two README promises through the real binary for every calibration command
// (issue 23, suite item 8): a solver failure exits 3 with a message saying
// what failed and leaves no result behind, and a write that fails half-way
// (a file-size limit: write() stops with EFBIG, as on a full disk) exits 2
// naming the file and leaves the earlier result whole.  fit, simulate and
// synth have their own tests (test_degenerate_input.cpp, test_atomic_write.cpp).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <map>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "fixtures.hpp"
#include "result_files.hpp"
#include "run_ancfit.hpp"

namespace fs = std::filesystem;
using ancfit::test::kSource;
using ancfit::test::read_text;
using ancfit::test::result_files;
using ancfit::test::Run;
using ancfit::test::run_ancfit;
using ancfit::test::shell_quoted;
using ancfit::test::TempDir;
using Catch::Matchers::Contains;

namespace exit_status {

// Two tank cases on 6 elements (validate holds each out), the lift free;
// `set` more overrides of both cases, `parameters` more [[parameter]] tables.
fs::path two_case_fit(const TempDir& dir, const std::string& name, const std::string& set,
                      const std::string& parameters = "") {
  std::ostringstream t;
  t << "name = \"" << name << "\"\n";
  for (int rpm : {200, 250})
    t << "[[case]]\nfile = \"" << ancfit::test::tank_case_file(rpm) << "\"\ndata = \"" << kSource
      << "/experiments/osaka/runs/synthetic_" << rpm << "rpm.csv\"\nset = [\"mesh.elements=6\"" << set << "]\n";
  t << "[[parameter]]\nname = \"hydro.fy_scale\"\ninitial = 1.5\nlower = 0.5\nupper = 3.0\n" << parameters;
  return dir.write(name + ".toml", t.str());
}

const char* kNrFree =
    "[[parameter]]\nname = \"bottom_reaction.nr_percent\"\ninitial = 20.0\nlower = 0.0\nupper = 60.0\n";

// Raw bytes of every file under `root` (temporaries too).
std::map<std::string, std::string> raw_files(const fs::path& root) {
  std::map<std::string, std::string> files;
  if (!fs::exists(root)) return files;
  for (const auto& entry : fs::recursive_directory_iterator(root))
    if (entry.is_regular_file()) files[fs::relative(entry.path(), root).string()] = read_text(entry.path());
  return files;
}

}  // namespace exit_status

using namespace exit_status;

TEST_CASE("a solver failure exits 3 from every calibration command, naming it, and leaves no result",
          "[cli][promises][exit]") {
  // Young's modulus 1e22: the loads are below the stiffness' round-off floor
  // at every value of the lift, so no forward solve can succeed
  // (test_degenerate_input.cpp: simulate exits 3 on it).
  const TempDir dir;
  const std::string stiff = ", \"material.youngs_modulus=1e22\"";
  const std::string fit = shell_quoted(two_case_fit(dir, "stiff", stiff).string());
  const std::string variant = shell_quoted(two_case_fit(dir, "stiff-variant", stiff, kNrFree).string());
  // Each message says what failed and why: the fits' names the first
  // failed solve (before, only "every start failed").
  const std::string fit_failed =
      "ancfit: fit: every start failed (forward solves did not converge at the starting "
      "values; the first: case 'osaka-table52-";
  const struct {
    std::string name, arguments, message;
  } commands[] = {
      {"fit", "fit " + fit + " --no-plots", fit_failed},
      {"posterior", "posterior " + fit + " --walkers 4 --steps 4 --no-plots", fit_failed},
      {"design", "design " + fit + " --candidate rpm=200:300:100 --no-plots", fit_failed},
      {"compare-law", "compare " + fit + " --law neo-hookean,mooney-rivlin", fit_failed},
      {"compare-variant", "compare " + fit + " --variant " + variant, fit_failed},
      {"validate", "validate " + fit + " --no-plots", fit_failed},
      {"sensitivity-local", "sensitivity " + fit + " --method local --no-plots", "ancfit: steady solver: the loads"},
      // Once "morris: morris: only ...".
      {"sensitivity-morris", "sensitivity " + fit + " --method morris --trajectories 2 --seed 1 --threads 1 --no-plots",
       "ancfit: morris: only 0 of 2 trajectories without a failed run (4 failed runs); at least 2 are needed; 4 of 4 "
       "runs failed (first: steady solver: the loads"},
  };

  for (const auto& command : commands) {
    INFO(command.arguments);
    const fs::path out = dir.path() / command.name;
    const Run run = run_ancfit(dir, command.arguments + " --quiet -o " + shell_quoted(out.string()));
    INFO(run.err);
    CHECK(run.status == 3);
    CHECK_THAT(run.err,
               Contains(command.message) && Contains("steady solver: the loads") && Contains("round-off floor"));
    // Nothing but the journal of the failed run (its state, not a result).
    auto left = raw_files(out);
    left.erase("journal.jsonl");
    CHECK(left.empty());
  }
}

namespace exit_status {

// Raw tracks of 40 markers over 20 frames for `ancfit average`: a profile of
// about 5 kB.
std::string raw_tracks() {
  std::string text = "# rpm = 250\nt,marker,s,x,y,z\n";
  for (int i = 0; i < 20; ++i)
    for (int m = 0; m < 40; ++m)
      text += std::to_string(0.1 * i) + ",M" + std::to_string(m) + "," + std::to_string(0.05 * m) + "," +
              std::to_string(0.001 * m + 0.0001 * (i % 3)) + "," + std::to_string(0.0005 * m) + "," +
              std::to_string(-0.05 * m) + "\n";
  return text;
}

// `ancfit ARGS` with files limited to `bytes` (whole 512-byte blocks: sh is
// dash) and SIGXFSZ ignored, so that a write past the limit fails with EFBIG
// half-way.
Run run_limited(const TempDir& dir, const std::string& arguments, std::uintmax_t bytes) {
  return ancfit::test::run_program(dir, ANCFIT_BINARY, arguments,
                                   "trap '' XFSZ; ulimit -f " + std::to_string(bytes / 512) + "; ");
}

}  // namespace exit_status

TEST_CASE("an atomic write that fails half-way keeps every command's earlier result whole", "[cli][promises][atomic]") {
  // Each command run once, then again with --force under a file-size limit
  // above its journal (which must take every record) and below its largest
  // result: the first result past the limit fails.  Exit 2 naming it, that
  // file byte for byte the earlier one, no temporary beside it, and every
  // file of the earlier result still whole (those written before the failure
  // are the same run's, equal but for wall times).
  const TempDir dir;
  const std::string fit = shell_quoted(two_case_fit(dir, "plain", "").string());
  const std::string variant = shell_quoted(two_case_fit(dir, "plain-variant", "", kNrFree).string());
  const std::string tracks = shell_quoted(dir.write("tracks.csv", raw_tracks()).string());
  const struct {
    std::string name, arguments;
  } commands[] = {
      {"posterior", "posterior " + fit + " --walkers 4 --steps 12 --burn-in 0 --predictive-samples 4 --no-plots"},
      {"design", "design " + fit + " --candidate rpm=200:300:50 --no-plots"},
      {"compare-law", "compare " + fit + " --law neo-hookean,mooney-rivlin"},
      {"compare-variant", "compare " + fit + " --variant " + variant},
      {"validate", "validate " + fit + " --no-plots"},
      {"sensitivity-local", "sensitivity " + fit + " --method local --no-plots"},
      {"sensitivity-morris",
       "sensitivity " + fit + " --method morris --trajectories 3 --seed 1 --threads 1 --no-plots"},
      {"average", "average " + tracks},
  };
  for (const auto& command : commands) {
    INFO(command.arguments);
    const bool one_file = command.name == "average";
    const fs::path root = dir.path() / command.name, out = one_file ? root / "profile.csv" : root;
    const std::string with_out = command.arguments + " --quiet -o " + shell_quoted(out.string());
    if (one_file) fs::create_directories(root);
    Run run = run_ancfit(dir, with_out);
    INFO(run.err);
    REQUIRE(run.status == 0);
    const auto earlier = raw_files(root);
    const auto earlier_results = result_files(root).files;
    std::uintmax_t journal = 0, largest = 0;
    for (const auto& [name, content] : earlier) {
      if (name == "journal.jsonl")
        journal = content.size();
      else
        largest = std::max<std::uintmax_t>(largest, content.size());
    }
    const std::uintmax_t limit = std::max<std::uintmax_t>(1024, (journal / 512 + 1) * 512);
    INFO("journal " << journal << " B, largest result " << largest << " B, limit " << limit << " B");
    REQUIRE(largest > limit);  // so that a result's write fails, not the journal's

    run = run_limited(dir, with_out + " --force", limit);
    INFO(run.err);
    CHECK(run.status == 2);
    // "ancfit: ROOT/NAME: cannot write (File too large)": the file named.
    const std::string head = "ancfit: " + root.string() + "/",
                      tail = std::string(": cannot write (") + std::strerror(EFBIG) + ")\n";
    REQUIRE(run.err.size() > head.size() + tail.size());
    REQUIRE(run.err.substr(0, head.size()) == head);
    REQUIRE(run.err.substr(run.err.size() - tail.size()) == tail);
    const std::string name = run.err.substr(head.size(), run.err.size() - head.size() - tail.size());
    REQUIRE(earlier.count(name) == 1);
    CHECK(read_text(root / name) == earlier.at(name));
    const auto now = result_files(root);
    CHECK(now.temporaries.empty());
    auto results = now.files, before = earlier_results;
    results.erase("journal.jsonl"), before.erase("journal.jsonl");  // --force starts it anew
    INFO("differing: " << Catch::Detail::stringify(ancfit::test::differing_files(before, results)));
    CHECK(results == before);
  }
}

// The README's interruption promises through the real binary (issue 23,
// suite item 8), on a fit, a posterior and a Morris study, each tiny:
//  - Ctrl-C as a terminal sends it, SIGINT to the whole process group (of one
//    process, and of mpirun -np 2, which passes it on to its ranks), once the
//    run is under way and at seeded moments: exit 3 saying how to resume (one
//    process), and --resume ends with the files of one uninterrupted run;
//  - SIGKILL at moments drawn from a fixed-seed generator over the run's
//    measured duration (not the ANCFIT_KILL_AFTER_RECORDS hook), before the
//    journal exists, at its header and anywhere after: every run resumes (or,
//    as the refusal says, restarts) to the files of one uninterrupted run.
// "The files" as tests/result_files.hpp compares them: wall times apart.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "fixtures.hpp"
#include "result_files.hpp"
#include "run_ancfit.hpp"

namespace fs = std::filesystem;
using ancfit::test::read_text;
using ancfit::test::result_files;
using ancfit::test::ResultFiles;
using ancfit::test::shell_quoted;
using ancfit::test::TempDir;
using Catch::Matchers::Contains;

namespace kill_points {

using Clock = std::chrono::steady_clock;

// A command of the three, less its -o DIR and the --resume / --force a
// continuation adds.
struct Job {
  std::string name;
  std::string arguments;
};

// The three jobs on 6 elements, a few tenths of a second each: 1 + 3 starts
// of a two-parameter fit, a 4-walker chain of 30 iterations, a 12-run Morris
// study (warm-started: a resume solves again the parents it needs).
std::vector<Job> tiny_jobs(const TempDir& dir) {
  const std::string tank = ancfit::test::kTankCase;
  const std::string data = ancfit::test::kSource + "/experiments/osaka/runs/synthetic_250rpm.csv";
  const std::string fit_case = "[[case]]\nfile = \"" + tank + "\"\ndata = \"" + data +
                               "\"\nset = [\"mesh.elements=6\"]\n"
                               "[[parameter]]\nname = \"hydro.fy_scale\"\ninitial = 1.0\nlower = 0.5\nupper = 3.0\n";
  const fs::path fit = dir.write("kill-fit.toml", "name = \"kill-fit\"\n" + fit_case +
                                                      "[[parameter]]\nname = \"bottom_reaction.nr_percent\"\n"
                                                      "initial = 10.0\nlower = 0.0\nupper = 60.0\n"
                                                      "[solver]\nmultistart = 3\nseed = 2\n");
  const fs::path chain = dir.write("kill-posterior.toml", "name = \"kill-posterior\"\n" + fit_case);
  return {
      {"fit", "fit " + shell_quoted(fit.string()) + " --no-plots --quiet"},
      {"posterior", "posterior " + shell_quoted(chain.string()) +
                        " --walkers 4 --steps 30 --burn-in 5 --predictive-samples 4 --threads 1 --no-plots --quiet"},
      {"sensitivity", "sensitivity " + shell_quoted(tank) +
                          " --method morris --trajectories 4 --bootstrap 20 --seed 3 --threads 1 --set mesh.elements=6"
                          " --param hydro.fy_scale=1:2 --param bottom_reaction.nr_percent=20:35 --no-plots --quiet"},
  };
}

std::string with_output(const Job& job, const fs::path& out) { return job.arguments + " -o " + shell_quoted(out); }

// `mpirun -np 2` before the binary, as run_ancfit_mpi starts it.
std::string mpirun_prefix() {
  return shell_quoted(ANCFIT_MPIEXEC) + (geteuid() == 0 ? " --allow-run-as-root" : "") + " --oversubscribe -np 2 ";
}

// `command` (a shell command line) exec'd by sh, so that the pid is the
// command's; stdout and stderr to `log`.  `own_group`: in a session of its
// own (setsid), its process group's id its pid, as a terminal starts a job.
pid_t start(const std::string& command, const fs::path& log, bool own_group) {
  const std::string script = "exec " + command;  // built before fork: the child only calls async-safe functions
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (own_group) ::setsid();
    const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int in = ::open("/dev/null", O_RDONLY);
    if (out < 0 || in < 0) ::_exit(126);
    ::dup2(in, 0), ::dup2(out, 1), ::dup2(out, 2);
    ::execl("/bin/sh", "sh", "-c", script.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  REQUIRE(pid > 0);
  return pid;
}

// The status the shell would show (128 + N for death by signal N), or -1
// while it runs.
int poll_exit(pid_t pid) {
  int raw = 0;
  const pid_t done = ::waitpid(pid, &raw, WNOHANG);
  if (done == 0) return -1;
  REQUIRE(done == pid);
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
}

// Waits for the exit; past `limit_s` the process group is killed and the test fails.
int wait_exit(pid_t pid, double limit_s = 120.0) {
  const auto until = Clock::now() + std::chrono::duration<double>(limit_s);
  for (;;) {
    const int status = poll_exit(pid);
    if (status >= 0) return status;
    if (Clock::now() > until) {
      ::kill(-pid, SIGKILL), ::kill(pid, SIGKILL);
      wait_exit(pid);
      FAIL("still running after " << limit_s << " s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

// Complete lines of the journal in `out` (0 when there is none).
int journal_lines(const fs::path& out) {
  const std::string text = read_text(out / "journal.jsonl");
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

bool journal_finished(const fs::path& out) {
  return read_text(out / "journal.jsonl").find("{\"end\":true}\n") != std::string::npos;
}

// Polls until the journal in `out` has `lines` complete lines or the
// process ends; true for the former.
bool wait_for_journal(pid_t pid, const fs::path& out, int lines, int& status) {
  const auto until = Clock::now() + std::chrono::seconds(120);
  while (Clock::now() < until) {
    if (journal_lines(out) >= lines) return true;
    if ((status = poll_exit(pid)) >= 0) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  FAIL("the journal in " << out << " never reached " << lines << " lines");
  return false;
}

struct Reference {
  ResultFiles files;
  double seconds = 0.0;
};

// One uninterrupted run of `job`: its files and its duration.
Reference reference_run(const TempDir& dir, const Job& job) {
  const fs::path out = dir.path() / (job.name + "-whole");
  const auto began = Clock::now();
  const int status = wait_exit(
      start(shell_quoted(ANCFIT_BINARY) + " " + with_output(job, out), dir.path() / (job.name + "-whole.log"), false));
  Reference r;
  r.seconds = std::chrono::duration<double>(Clock::now() - began).count();
  INFO(read_text(dir.path() / (job.name + "-whole.log")));
  REQUIRE(status == 0);
  r.files = result_files(out);
  REQUIRE(r.files.temporaries.empty());
  REQUIRE(r.files.files.count("journal.jsonl") == 1);
  REQUIRE(journal_finished(out));
  return r;
}

// The units (starts, iterations, runs) of the uninterrupted run: its
// journal's lines less the header and the end record.
int units_of(const Reference& whole) {
  const std::string& journal = whole.files.files.at("journal.jsonl");
  return static_cast<int>(std::count(journal.begin(), journal.end(), '\n')) - 2;
}

// The files in `out` are those of the uninterrupted run.
void check_same_files(const Reference& whole, const fs::path& out) {
  const ResultFiles files = result_files(out);
  INFO("differing: " << Catch::Detail::stringify(ancfit::test::differing_files(whole.files.files, files.files)));
  CHECK(files.files == whole.files.files);
}

// Continues the run stopped in `out` as its messages say: --resume; when
// that finds no journal (killed before it was made) the plain command, when
// the journal has no complete header the same with --force.  Returns the
// stderr of what finished it (REQUIREd to exit 0).
std::string continue_run(const TempDir& dir, const Job& job, const fs::path& out, bool under_mpirun = false) {
  const auto run = [&](const std::string& extra) {
    if (!under_mpirun) return ancfit::test::run_ancfit(dir, with_output(job, out) + extra);
    ancfit::test::Run r;
    r.status = ancfit::test::run_ancfit_mpi(dir, with_output(job, out) + extra, r.err);
    return r;
  };
  ancfit::test::Run r = run(" --resume");
  if (r.status == 2 && r.err.find("no journal to resume") != std::string::npos) {
    CHECK_THAT(r.err, Contains("run without --resume to start one"));
    r = run("");
  } else if (r.status == 2 && r.err.find("no complete header line") != std::string::npos) {
    CHECK_THAT(r.err, Contains("run with --force instead of --resume"));
    r = run(" --force");
  }
  INFO(r.err);
  REQUIRE(r.status == 0);
  return r.err;
}

// "N (a where, b where, ...)" of a tally of outcomes.
std::string tally_text(const std::map<std::string, int>& tally) {
  std::string text;
  int n = 0;
  for (const auto& [where, count] : tally) {
    text += (text.empty() ? "" : ", ") + std::to_string(count) + " " + where;
    n += count;
  }
  return std::to_string(n) + " (" + text + ")";
}

// A 53-bit fraction in [0, 1) from the engine: the same on every standard
// library (std::uniform_real_distribution's algorithm is not specified).
double fraction(std::mt19937_64& engine) { return static_cast<double>(engine() >> 11) * 0x1p-53; }

}  // namespace kill_points

using namespace kill_points;

TEST_CASE(
    "Ctrl-C to the process group of a fit, a posterior and a study: exit 3, how to resume, and --resume "
    "ends as one run",
    "[cli][promises][kill][interrupt]") {
  const TempDir dir;
  std::mt19937_64 engine(0x23'08'2026 + 1);  // the seeded moments, the same on every run
  std::map<std::string, int> outcomes;
  for (const Job& job : tiny_jobs(dir)) {
    INFO(job.name);
    const Reference whole = reference_run(dir, job);
    const fs::path out = dir.path() / (job.name + "-int"), log = dir.path() / (job.name + "-int.log");
    const pid_t pid = start(shell_quoted(ANCFIT_BINARY) + " " + with_output(job, out), log, true);
    int status = -1;
    // After the header and two units: the run is under way, its guard set.
    const bool running = wait_for_journal(pid, out, 3, status);
    REQUIRE(running);
    REQUIRE(::kill(-pid, SIGINT) == 0);  // the group, as a terminal's Ctrl-C
    status = wait_exit(pid);
    const std::string err = read_text(log);
    INFO(err);
    CHECK(status == 3);
    CHECK_THAT(err, Contains(job.name + ": interrupted: the finished ") &&
                        Contains((out / "journal.jsonl").string() +
                                 "; run the same command with --resume to continue (--force would start over)"));
    CHECK_FALSE(journal_finished(out));
    CHECK(result_files(out).temporaries.empty());
    continue_run(dir, job, out);
    check_same_files(whole, out);

    // Then at two seeded moments of the run: exit 3 saying how to resume;
    // or death by the signal where no guard is set: before the journal
    // exists (the files still being read), while fit and posterior write
    // their outputs (the writes are atomic), after the end record (the
    // summary being printed); or the run already over.  Each continued as
    // its messages say, to the same files.
    for (int k = 0; k < 2; ++k) {
      const double moment = 1.2 * whole.seconds * fraction(engine);
      INFO("SIGINT at " << moment << " s of " << whole.seconds << " s");
      const fs::path at = dir.path() / (job.name + "-int" + std::to_string(k));
      const fs::path at_log = dir.path() / (job.name + "-int" + std::to_string(k) + ".log");
      const auto began = Clock::now();
      const pid_t group = start(shell_quoted(ANCFIT_BINARY) + " " + with_output(job, at), at_log, true);
      int code = -1;
      while (Clock::now() < began + std::chrono::duration<double>(moment) && (code = poll_exit(group)) < 0)
        std::this_thread::sleep_for(std::chrono::microseconds(500));
      if (code < 0) {
        ::kill(-group, SIGINT);
        code = wait_exit(group);
      }
      const std::string said = read_text(at_log);
      INFO(said);
      if (code == 0) {
        ++outcomes["finished first"];
        CHECK(journal_finished(at));
      } else if (code == 3) {
        ++outcomes["exit 3"];
        CHECK_THAT(said, Contains("; run the same command with --resume to continue"));
      } else {
        CHECK(code == 128 + SIGINT);
        const int lines = journal_lines(at);
        const bool starting = lines == 0, ended = journal_finished(at),
                   writing = lines == 1 + units_of(whole) && job.name != "sensitivity";
        CHECK((starting || ended || writing));
        ++outcomes[starting ? "died starting" : ended ? "died after the end record" : "died writing"];
      }
      if (code != 0) continue_run(dir, job, at);
      check_same_files(whole, at);
    }
  }
  WARN("seeded SIGINTs: " << tally_text(outcomes));
}

TEST_CASE(
    "Ctrl-C to the process group of mpirun -np 2 running a fit or a posterior: --resume under mpirun ends "
    "as one run",
    "[cli][promises][kill][interrupt][mpi]") {
  // A terminal's Ctrl-C reaches mpirun's process group; Open MPI puts each
  // rank in a group of its own and mpirun passes the signal on to them after
  // a moment (measured: some 20 starts of the fit below later), then
  // SIGKILLs them (docs/calibration.md).  The exit status is mpirun's (1);
  // what is promised is the journal: --resume under mpirun ends with the
  // one-process files.  Longer jobs than tiny_jobs', so that the signal
  // lands before the end; one that ends first must be complete.
  ancfit::test::require_mpi();
  const TempDir dir;
  std::vector<Job> jobs = tiny_jobs(dir);
  jobs.resize(2);  // a study on several ranks keeps no journal (docs/journal.md)
  const fs::path fit = dir.path() / "kill-fit.toml";
  dir.write("kill-fit.toml", std::regex_replace(read_text(fit), std::regex("multistart = 3"), "multistart = 49"));
  jobs[1].arguments = std::regex_replace(jobs[1].arguments, std::regex("--steps 30"), "--steps 200");
  for (const Job& job : jobs) {
    INFO(job.name);
    const Reference whole = reference_run(dir, job);
    const fs::path out = dir.path() / (job.name + "-mpi"), log = dir.path() / (job.name + "-mpi.log");
    const pid_t pid = start(mpirun_prefix() + shell_quoted(ANCFIT_BINARY) + " " + with_output(job, out), log, true);
    int status = -1;
    const bool running = wait_for_journal(pid, out, 3, status);
    REQUIRE(running);
    REQUIRE(::kill(-pid, SIGINT) == 0);  // mpirun's process group, as a terminal's Ctrl-C
    status = wait_exit(pid);
    const std::string err = read_text(log);
    INFO("mpirun exited " << status << ":\n" << err);
    if (journal_finished(out)) {
      WARN(job.name << " under mpirun ended before the signal reached its ranks");
      check_same_files(whole, out);
      continue;
    }
    CHECK_THAT(err, Contains(job.name + ": interrupted: the finished ") && Contains("--resume to continue"));
    continue_run(dir, job, out, true);
    check_same_files(whole, out);
  }
}

TEST_CASE("a fit, a posterior and a study SIGKILLed at seeded moments resume bitwise", "[cli][promises][kill]") {
  const TempDir dir;
  std::mt19937_64 engine(0x23'08'2026);  // issue 23, item 8: the schedule is the same on every run
  const std::vector<int> random_points = {7, 7, 6};
  // Where each kill landed, for the fixed and the seeded moments apart.
  std::map<std::string, int> fixed, seeded;
  int temporaries = 0;
  const std::vector<Job> jobs = tiny_jobs(dir);
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    const Job& job = jobs[j];
    const Reference whole = reference_run(dir, job);
    const int units = units_of(whole);
    // The moments: right after the fork (before the journal can exist), as
    // the header appears, as the last unit's record appears (the analysis
    // and the writes), then seeded fractions of 1.2 times the measured run
    // (a few land after the end: the run must then be complete).
    std::vector<double> moments = {0.0, -1.0, -2.0};  // -1, -2: on the journal's header, its last unit
    for (int i = 0; i < random_points[j]; ++i) moments.push_back(1.2 * whole.seconds * fraction(engine));
    for (std::size_t k = 0; k < moments.size(); ++k) {
      INFO(job.name << ", kill point " << k << " at " << moments[k] << " s of " << whole.seconds << " s");
      const fs::path out = dir.path() / (job.name + "-kill" + std::to_string(k));
      const fs::path log = dir.path() / (job.name + "-kill" + std::to_string(k) + ".log");
      const auto began = Clock::now();
      const pid_t pid = start(shell_quoted(ANCFIT_BINARY) + " " + with_output(job, out), log, false);
      int status = -1;
      if (moments[k] < 0.0) {
        wait_for_journal(pid, out, moments[k] == -1.0 ? 1 : 1 + units, status);
      } else {
        const auto when = began + std::chrono::duration<double>(moments[k]);
        while (Clock::now() < when && (status = poll_exit(pid)) < 0)
          std::this_thread::sleep_for(std::chrono::microseconds(500));
      }
      if (status < 0) {
        ::kill(pid, SIGKILL);
        status = wait_exit(pid);
      }
      INFO(read_text(log));
      std::map<std::string, int>& tally = k < 3 ? fixed : seeded;
      if (status == 0) {  // it finished before the moment: complete, finished journal
        ++tally["after the end"];
        CHECK(journal_finished(out));
        CHECK(result_files(out).temporaries.empty());
        check_same_files(whole, out);
        continue;
      }
      CHECK(status == 128 + SIGKILL);
      const int lines = journal_lines(out);
      ++tally[lines == 0          ? "before the journal"
              : lines == 1        ? "on its header"
              : lines < 1 + units ? "mid-run"
                                  : "after the last unit"];  // in the analysis or the writes
      temporaries += static_cast<int>(result_files(out).temporaries.size());
      continue_run(dir, job, out);
      check_same_files(whole, out);
      CHECK(journal_finished(out));
      CHECK(result_files(out).temporaries.empty());  // a killed write's temporary gone with the rewrite
    }
  }
  WARN("seeded kill points: " << tally_text(seeded) << "; fixed: " << tally_text(fixed) << "; " << temporaries
                              << " temporaries left by a kill inside a write (removed by the resume)");
  int points = 0;
  for (const auto* tally : {&fixed, &seeded})
    for (const auto& [where, count] : *tally) points += count;
  CHECK(points == 29);
  CHECK(fixed["before the journal"] == 3);  // the kills right after the fork
  CHECK(seeded["mid-run"] > 0);             // the schedule reached into the runs
}

TEST_CASE("a posterior stopped before 4 iterations after burn-in reports no posterior, not zeros",
          "[cli][promises][kill][posterior]") {
  // What a Ctrl-C during the posterior's fit leaves (0 iterations), made
  // without a signal: 3 iterations, no burn-in.  posterior.json said mean 0,
  // sd 0, credible [0, 0] and the mean 304 SE from the estimate.
  const TempDir dir;
  const Job job = tiny_jobs(dir)[1];
  const fs::path out = dir.path() / "short";
  const std::string arguments =
      std::regex_replace(job.arguments, std::regex("--steps 30 --burn-in 5"), "--steps 3 --burn-in 0");
  const ancfit::test::Run run = ancfit::test::run_ancfit(dir, arguments + " -o " + shell_quoted(out.string()));
  INFO(run.err);
  REQUIRE(run.status == 0);
  const auto posterior = nlohmann::json::parse(read_text(out / "posterior.json"));
  const auto& p = posterior["parameters"][0];
  for (const char* key : {"mean", "sd", "median", "mcse", "tau", "ess", "rhat"}) {
    INFO(key);
    CHECK(p[key].is_null());
  }
  CHECK(p["credible95"] == nlohmann::json::array({nullptr, nullptr}));
  CHECK(p["linearized"]["shift_in_se"].is_null());
  CHECK(p["linearized"]["estimate"].is_number());  // the fit's, there all the same
  CHECK(posterior["verdict"] == "too short to trust");
}

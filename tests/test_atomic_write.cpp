// Outputs are written to a temporary file and renamed (general/atomic_file):
// when a write fails, the command exits 2 naming the file, an earlier output
// is left byte for byte, and neither a half-written file nor a temporary
// remains (issue 10).  The failures are made so that they work as root too
// (the suite may run as root, where a read-only directory is still
// writable): a file-size limit (`ulimit -f`, SIGXFSZ ignored: write() fails
// with EFBIG half-way, as on a full disk), a target that is a directory
// (the rename fails) and a parent that is a regular file (the open fails).
#include <catch2/catch.hpp>

#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>

#include "ancfit/general/atomic_file.hpp"
#include "ancfit/general/errors.hpp"
#include "run_ancfit.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using ancfit::test::read_text;
using ancfit::test::Run;
using ancfit::test::shell_quoted;
using ancfit::test::TempDir;

namespace {

// Every file under `root` (relative name -> content; directories as "<dir>/"),
// less the streams run_ancfit captures.
std::map<std::string, std::string> snapshot(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    const std::string name = fs::relative(entry.path(), root).string();
    if (name == "stdout.txt" || name == "stderr.txt") continue;
    files[entry.is_directory() ? name + "/" : name] = entry.is_directory() ? "" : read_text(entry.path());
  }
  return files;
}

// `ancfit ARGS` with files limited to `blocks` 512-byte blocks and SIGXFSZ
// ignored, so that a write past the limit fails with EFBIG (the streams
// captured stay far below it).
Run run_ancfit_limited(const TempDir& dir, const std::string& arguments, int blocks = 2) {
  return ancfit::test::run_program(dir, ANCFIT_BINARY, arguments,
                                   "trap '' XFSZ; ulimit -f " + std::to_string(blocks) + "; ");
}

std::string cannot_write(const fs::path& path, int error_number) {
  return "ancfit: " + path.string() + ": cannot write (" + std::strerror(error_number) + ")\n";
}

// A 1 m cantilever with a tip load, 4 elements: solved in a blink.
const std::string kCantilever = R"(name = "cantilever"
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
[hydro]
model = "none"
[boundary]
top = "clamped"
bottom = "free"
[[load]]
kind = "point"
s = 1.0
force = [0.1, 0.05, 0.0]
[mesh]
elements = 4
)";

}  // namespace

TEST_CASE("write_file_atomically replaces a file and leaves nothing beside it", "[atomic]") {
  const TempDir dir;
  const fs::path path = dir.path() / "out.txt";
  ancfit::write_file_atomically(path, "first\n");
  CHECK(read_text(path) == "first\n");
  const std::string large(200000, 'x');
  ancfit::write_file_atomically(path, large);
  CHECK(read_text(path) == large);
  ancfit::write_file_atomically(path, "");
  CHECK(read_text(path).empty());
  CHECK(snapshot(dir.path()) == std::map<std::string, std::string>{{"out.txt", ""}});
  // Mode 0666 less the umask, as an ordinary file.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  CHECK((fs::status(path).permissions() & fs::perms::all) == (static_cast<fs::perms>(0666 & ~mask) & fs::perms::all));
}

TEST_CASE("write_file_atomically removes the temporaries a killed write of the same file left", "[atomic]") {
  // A SIGKILL between the temporary's create and its rename leaves it (the
  // kill points of test_kill_points.cpp found one after a resume); the next
  // write of that file removes it, and only its own.
  const TempDir dir;
  dir.write(".out.txt.0badf00d.tmp", "half a result");
  dir.write(".out.txt.12345678.tmp", "another");
  const auto others = std::map<std::string, std::string>{{".other.txt.0badf00d.tmp", "not out.txt's"},
                                                         {".out.txt.notmine.tmp", "not of this writer"},
                                                         {"out.txt.0badf00d.tmp", "not hidden"}};
  for (const auto& [name, content] : others) dir.write(name, content);
  ancfit::write_file_atomically(dir.path() / "out.txt", "whole\n");
  auto expected = others;
  expected["out.txt"] = "whole\n";
  CHECK(snapshot(dir.path()) == expected);
}

TEST_CASE("write_file_atomically names the file and leaves no temporary when the open or rename fails", "[atomic]") {
  const TempDir dir;
  const fs::path plain = dir.write("plain", "a regular file\n");
  const fs::path taken = dir.path() / "taken";
  fs::create_directory(taken);
  dir.write("taken/inside.txt", "kept\n");
  const auto before = snapshot(dir.path());

  const auto message_of = [](const fs::path& path) {
    try {
      ancfit::write_file_atomically(path, "content\n");
    } catch (const ancfit::InputError& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  // The directory to hold the temporary is a regular file: the open fails.
  CHECK(message_of(plain / "out.txt") ==
        (plain / "out.txt").string() + ": cannot write (" + std::strerror(ENOTDIR) + ")");
  // The target is a directory: the temporary is written, the rename fails
  // and the temporary goes.
  const std::string over_directory = message_of(taken);
  CHECK_THAT(over_directory, Catch::StartsWith(taken.string() + ": cannot write ("));
  // No directory at all, and an empty name.
  CHECK(message_of(dir.path() / "missing" / "out.txt") ==
        (dir.path() / "missing" / "out.txt").string() + ": cannot write (" + std::strerror(ENOENT) + ")");
  CHECK_THAT(message_of(""), Catch::Contains("cannot write"));
  CHECK(snapshot(dir.path()) == before);
}

TEST_CASE("write_file_atomically that fails half-way keeps the old file and removes the temporary", "[atomic]") {
  // In a child process: 4 KiB files at most and SIGXFSZ ignored, so write()
  // stops with EFBIG after the first 4 KiB of 100 KiB (a full disk).
  const TempDir dir;
  const fs::path path = dir.write("out.txt", "the earlier result\n");
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{4096, 4096};
    if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) ::_exit(10);
    try {
      ancfit::write_file_atomically(path, std::string(100000, 'y'));
    } catch (const ancfit::InputError& error) {
      const std::string expected = path.string() + ": cannot write (" + std::strerror(EFBIG) + ")";
      ::_exit(error.what() == expected ? 0 : 11);
    } catch (...) {
      ::_exit(12);
    }
    ::_exit(13);  // no error at all
  }
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  REQUIRE(WIFEXITED(status));
  INFO(
      "child: 0 the expected error, 10 setrlimit failed, 11 another message, 12 another "
      "exception, 13 no error");
  CHECK(WEXITSTATUS(status) == 0);
  CHECK(snapshot(dir.path()) == std::map<std::string, std::string>{{"out.txt", "the earlier result\n"}});
}

TEST_CASE("simulate whose write fails exits 2 naming the file and keeps the earlier one", "[atomic][cli]") {
  const TempDir dir;
  const fs::path case_file = dir.write("case.toml", kCantilever);
  const fs::path profile = dir.write("p.csv", "the earlier profile\n");
  const std::string c = shell_quoted(case_file.string());
  // 1001 rows at ds = 1 mm: about 60 kB against a 1 kB limit.
  Run run = run_ancfit_limited(
      dir, "simulate " + c + " -o " + shell_quoted(profile.string()) + " --ds 0.001 --force --quiet");
  CHECK(run.status == 2);
  CHECK(run.err == cannot_write(profile, EFBIG));
  CHECK(snapshot(dir.path()) ==
        std::map<std::string, std::string>{{"case.toml", kCantilever}, {"p.csv", "the earlier profile\n"}});

  // The summary's name is taken by a directory: the profile is written, the
  // summary's rename fails; the directory and what it holds stay.
  fs::create_directory(dir.path() / "s.json");
  dir.write("s.json/kept.txt", "kept\n");
  const fs::path fresh = dir.path() / "fresh.csv";
  run = ancfit::test::run_ancfit(dir, "simulate " + c + " -o " + shell_quoted(fresh.string()) + " --summary " +
                                          shell_quoted((dir.path() / "s.json").string()) +
                                          " --force --quiet --no-mesh-error");
  CHECK(run.status == 2);
  CHECK_THAT(run.err, Catch::StartsWith("ancfit: " + (dir.path() / "s.json").string() + ": cannot write ("));
  auto files = snapshot(dir.path());
  CHECK(files.count("fresh.csv") == 1);
  files.erase("fresh.csv");
  CHECK(files == std::map<std::string, std::string>{{"case.toml", kCantilever},
                                                    {"p.csv", "the earlier profile\n"},
                                                    {"s.json/", ""},
                                                    {"s.json/kept.txt", "kept\n"}});

  // An output whose directory is a regular file: refused before the solve.
  const fs::path plain = dir.write("plain", "x\n");
  run = ancfit::test::run_ancfit(dir, "simulate " + c + " -o " + shell_quoted((plain / "p.csv").string()) + " --quiet");
  CHECK(run.status == 2);
  CHECK(run.err == "ancfit: " + (plain / "p.csv").string() + ": cannot write (no directory " + plain.string() + ")\n");
  CHECK(read_text(plain) == "x\n");
}

TEST_CASE("synth whose write fails exits 2 naming the file and keeps the earlier run", "[atomic][cli]") {
  const TempDir dir;
  const fs::path case_file = dir.write("case.toml", kCantilever);
  const fs::path run_file = dir.write("run.csv", "the earlier run\n");
  const std::string synth = "synth " + shell_quoted(case_file.string()) + " --noise 0.001 --seed 3 -o ";
  // Nine markers with their metadata: about 1.5 kB against a 1 kB limit.
  Run run = run_ancfit_limited(dir, synth + shell_quoted(run_file.string()) + " --force");
  CHECK(run.status == 2);
  CHECK(run.err == cannot_write(run_file, EFBIG));
  CHECK(snapshot(dir.path()) ==
        std::map<std::string, std::string>{{"case.toml", kCantilever}, {"run.csv", "the earlier run\n"}});
  // Without the limit the same command writes the run.
  run = ancfit::test::run_ancfit(dir, synth + shell_quoted(run_file.string()) + " --force");
  CHECK(run.status == 0);
  CHECK_THAT(read_text(run_file), Catch::StartsWith("# synthetic = true\n"));
  CHECK(read_text(run_file).size() > 1024);  // so the limit above was what failed it

  // In a directory that is a regular file.
  const fs::path plain = dir.write("plain", "x\n");
  run = ancfit::test::run_ancfit(dir, synth + shell_quoted((plain / "run.csv").string()));
  CHECK(run.status == 2);
  CHECK(run.err == cannot_write(plain / "run.csv", ENOTDIR));
  CHECK(read_text(plain) == "x\n");
}

TEST_CASE("fit whose writes fail exits 2 naming the file and keeps the earlier result", "[atomic][cli][fit]") {
  const TempDir dir;
  dir.write("case.toml", kCantilever);
  Run run = ancfit::test::run_ancfit(
      dir, "synth " + shell_quoted((dir.path() / "case.toml").string()) + " --noise 0.0001 --seed 5 -o " +
               shell_quoted((dir.path() / "run.csv").string()) + " --set material.youngs_modulus=1.2e9");
  REQUIRE(run.status == 0);
  const fs::path fit = dir.write("fit.toml", R"(name = "atomic"
[[case]]
file = "case.toml"
data = "run.csv"
[[parameter]]
name = "material.youngs_modulus"
initial = 1.0e9
lower = 1.0e8
upper = 1.0e10
transform = "log"
)");
  const fs::path out = dir.path() / "out";
  const std::string command = "fit " + shell_quoted(fit.string()) + " --no-plots --quiet -o ";
  run = ancfit::test::run_ancfit(dir, command + shell_quoted(out.string()));
  INFO(run.err);
  REQUIRE(run.status == 0);
  // The journal (docs/journal.md) is the state of the run in progress: a
  // new run with --force starts a new one; the results are what must stay.
  const auto results = [](std::map<std::string, std::string> files) {
    files.erase("journal.jsonl");
    return files;
  };
  const auto earlier = results(snapshot(out));
  REQUIRE(earlier.count("result.json") == 1);
  REQUIRE(earlier.count("calibrated/cantilever.toml") == 1);

  // Again with --force, every file limited to 1 kB: the first write (the
  // calibrated case) fails; everything of the earlier result is as it was.
  run = run_ancfit_limited(dir, command + shell_quoted(out.string()) + " --force");
  CHECK(run.status == 2);
  CHECK(run.err == cannot_write(out / "calibrated" / "cantilever.toml", EFBIG));
  CHECK(results(snapshot(out)) == earlier);

  // result.json, written last, is taken by a directory: the rename fails,
  // naming it, and no temporary stays beside the files written before it.
  const fs::path second = dir.path() / "second";
  fs::create_directories(second / "result.json");
  dir.write("second/result.json/kept.txt", "kept\n");
  run = ancfit::test::run_ancfit(dir, command + shell_quoted(second.string()) + " --force");
  CHECK(run.status == 2);
  CHECK_THAT(run.err, Catch::StartsWith("ancfit: " + (second / "result.json").string() + ": cannot write ("));
  auto files = snapshot(second);
  CHECK(files.erase("result.json/kept.txt") == 1);
  std::map<std::string, std::string> names;
  for (const auto& [name, content] : files) names[name] = "";
  CHECK(names == std::map<std::string, std::string>{{"calibrated/", ""},
                                                    {"calibrated/cantilever.toml", ""},
                                                    {"journal.jsonl", ""},
                                                    {"profiles.csv", ""},
                                                    {"report.md", ""},
                                                    {"result.json/", ""}});

  // DIR below a regular file: exit 2 naming DIR, before the fit (it used to
  // fail after it), the file untouched.
  const fs::path plain = dir.write("plain", "x\n");
  run = ancfit::test::run_ancfit(dir, command + shell_quoted((plain / "out").string()));
  CHECK(run.status == 2);
  CHECK(run.err ==
        "ancfit: " + (plain / "out").string() + ": cannot create (" + plain.string() + " is not a directory)\n");
  CHECK(read_text(plain) == "x\n");
}

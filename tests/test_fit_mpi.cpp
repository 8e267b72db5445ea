// `mpirun -np 2 ancfit fit`, through the real binary: the starts of a
// multistart are spread over the two processes (each says so on stderr) and
// rank 0 writes the files one process writes, byte for byte (less the wall
// times and dates); a run resumed under mpirun from a journal cut short solves
// only the missing starts, spread too.  A build without MPI fails these tests
// (make test installs Open MPI): it is a broken build, not a skipped test.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "fixtures.hpp"
#include "run_ancfit.hpp"

using ancfit::test::read_text;
using ancfit::test::require_mpi;
using ancfit::test::shell_quoted;
using ancfit::test::TempDir;
namespace fs = std::filesystem;

namespace {

using ancfit::test::kSource;

// One case, two parameters, a coarse mesh, 1 + 3 starts (a few seconds).
std::string four_start_fit() {
  return "name = \"mpi-test\"\n"
         "[[case]]\nfile = \"" +
         kSource +
         "/experiments/osaka/table52_250rpm.toml\"\n"
         "data = \"" +
         kSource +
         "/experiments/osaka/runs/synthetic_250rpm.csv\"\n"
         "set = [\"mesh.elements=8\"]\n"
         "[[parameter]]\nname = \"hydro.fy_scale\"\ninitial = 1.0\nlower = 0.5\nupper = 3.0\n"
         "[[parameter]]\nname = \"bottom_reaction.nr_percent\"\ninitial = 10.0\nlower = 0.0\nupper = 60.0\n"
         "[solver]\nmultistart = 3\nseed = 4\n";
}

std::string without_wall_time(const fs::path& file) {
  nlohmann::json j = nlohmann::json::parse(read_text(file));
  j.erase("wall_time_s");
  return j.dump(1);
}

// A text file less the lines holding `mask` (dates, wall times).
std::string without_lines(const fs::path& file, const std::string& mask) {
  std::string out;
  const std::string text = read_text(file);
  std::size_t begin = 0;
  for (std::size_t end; (end = text.find('\n', begin)) != std::string::npos; begin = end + 1) {
    const std::string line = text.substr(begin, end - begin);
    if (line.find(mask) == std::string::npos) out += line + "\n";
  }
  return out + text.substr(begin);
}

// Every output of `a` and `b` the same, less wall times and dates.
void check_same_outputs(const fs::path& a, const fs::path& b) {
  CHECK(without_wall_time(a / "result.json") == without_wall_time(b / "result.json"));
  CHECK(read_text(a / "profiles.csv") == read_text(b / "profiles.csv"));
  int calibrated = 0;
  for (const auto& entry : fs::directory_iterator(a / "calibrated")) {
    const fs::path other = b / "calibrated" / entry.path().filename();
    REQUIRE(fs::exists(other));
    CHECK(without_lines(entry.path(), "# Calibrated by ancfit") == without_lines(other, "# Calibrated by ancfit"));
    ++calibrated;
  }
  CHECK(calibrated == 1);
  CHECK(without_lines(a / "report.md", "rejected forward solves") ==
        without_lines(b / "report.md", "rejected forward solves"));
}

// The journal's records (neither the header nor the end line).
std::vector<nlohmann::json> journal_records(const fs::path& journal) {
  std::vector<nlohmann::json> records;
  const std::string text = read_text(journal);
  std::size_t begin = 0;
  for (std::size_t end; (end = text.find('\n', begin)) != std::string::npos; begin = end + 1) {
    const auto line = nlohmann::json::parse(text.substr(begin, end - begin));
    if (line.contains("start")) records.push_back(line);
  }
  return records;
}

// The starts each rank began, from its "start I of 4 on rank R" lines.
std::vector<std::set<int>> starts_by_rank(const std::string& log) {
  std::vector<std::set<int>> ranks(2);
  const std::regex line("start ([0-9]+) of 4 on rank ([0-9]+)");
  for (auto it = std::sregex_iterator(log.begin(), log.end(), line); it != std::sregex_iterator(); ++it) {
    const int rank = std::stoi((*it)[2]);
    REQUIRE(rank >= 0);
    REQUIRE(rank < 2);
    CHECK(ranks[static_cast<std::size_t>(rank)].insert(std::stoi((*it)[1])).second);
  }
  return ranks;
}

}  // namespace

TEST_CASE("mpirun -np 2 ancfit fit spreads the starts and writes the one-process files", "[fit][cli][mpi]") {
  require_mpi();
  const TempDir dir;
  const fs::path fit = dir.write("fit.toml", four_start_fit());
  const fs::path serial = dir.path() / "serial", spread = dir.path() / "spread";
  const std::string common = "fit " + shell_quoted(fit.string()) + " --no-plots -o ";
  const auto one = ancfit::test::run_ancfit(dir, common + shell_quoted(serial.string()));
  INFO(one.err);
  REQUIRE(one.status == 0);
  std::string log;
  const int status = ancfit::test::run_ancfit_mpi(dir, common + shell_quoted(spread.string()), log);
  INFO(log);
  REQUIRE(status == 0);
  // Start k (0-based) on rank k mod 2: starts 1 and 3 on rank 0, 2 and 4 on rank 1.
  const auto ranks = starts_by_rank(log);
  CHECK(ranks[0] == std::set<int>{1, 3});
  CHECK(ranks[1] == std::set<int>{2, 4});
  // Only rank 0 reports: one summary line, saying how the starts ran.
  CHECK(std::regex_search(log, std::regex("fit 'mpi-test': converged.*starts on 2 MPI ranks")));
  CHECK(log.find("report: ") == log.rfind("report: "));
  check_same_outputs(serial, spread);
  // The journal holds the same four starts (in the order rank 0 got them) and is finished.
  const auto a = journal_records(serial / "journal.jsonl"), b = journal_records(spread / "journal.jsonl");
  REQUIRE(a.size() == 4);
  REQUIRE(b.size() == 4);
  for (const auto& record : a) {
    INFO(record.dump());
    int same = 0;
    for (const auto& other : b) same += other == record ? 1 : 0;
    CHECK(same == 1);
  }
  CHECK(read_text(spread / "journal.jsonl").find("{\"end\":true}") != std::string::npos);
}

TEST_CASE("mpirun -np 2 ancfit fit --resume solves only the missing starts", "[fit][cli][mpi][resume]") {
  require_mpi();
  const TempDir dir;
  const fs::path fit = dir.write("fit.toml", four_start_fit());
  const fs::path serial = dir.path() / "serial", resumed = dir.path() / "resumed";
  const std::string common = "fit " + shell_quoted(fit.string()) + " --no-plots -o ";
  const auto one = ancfit::test::run_ancfit(dir, common + shell_quoted(serial.string()));
  INFO(one.err);
  REQUIRE(one.status == 0);
  // A run killed after its first two starts: the header and two records.
  const std::string journal = read_text(serial / "journal.jsonl");
  std::size_t cut = 0;
  for (int line = 0; line < 3; ++line) cut = journal.find('\n', cut) + 1;
  fs::create_directories(resumed);
  dir.write("resumed/journal.jsonl", journal.substr(0, cut));
  std::string log;
  const int status = ancfit::test::run_ancfit_mpi(dir, common + shell_quoted(resumed.string()) + " --resume", log);
  INFO(log);
  REQUIRE(status == 0);
  CHECK(log.find("resumed: 2 of 4 starts") != std::string::npos);
  // The missing starts 3 and 4, one on each rank.
  const auto ranks = starts_by_rank(log);
  CHECK(ranks[0] == std::set<int>{3});
  CHECK(ranks[1] == std::set<int>{4});
  check_same_outputs(serial, resumed);
  CHECK(journal_records(resumed / "journal.jsonl").size() == 4);
}

// Resuming a killed run from its journal, through the real binary: a
// multistart fit and a Morris study are run once uninterrupted, once killed
// with SIGKILL after their first journal records and resumed with --resume;
// the outputs must be byte-identical (less the wall times and the dates) and
// the resumed run must run only the units the journal did not hold.  Inputs
// that changed between the kill and the resume are refused.
#include <catch2/catch.hpp>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "ancfit/fit/ensemble_sampler.hpp"
#include "ancfit/fit/fit_solve.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/journal.hpp"
#include "fixtures.hpp"
#include "run_ancfit.hpp"

using ancfit::test::read_text;
using ancfit::test::shell_quoted;
using ancfit::test::TempDir;
namespace fs = std::filesystem;

namespace {

using ancfit::test::kSource;

// A one-case fit of two parameters on a coarse mesh, 1 + 5 starts.
std::string small_fit(const std::string& extra = "") {
  return "name = \"resume-test\"\n"
         "[[case]]\nfile = \"" +
         kSource +
         "/experiments/osaka/table52_250rpm.toml\"\n"
         "data = \"" +
         kSource +
         "/experiments/osaka/runs/synthetic_250rpm.csv\"\n"
         "set = [\"mesh.elements=16\"]\n"
         "[[parameter]]\nname = \"hydro.fy_scale\"\ninitial = 1.0\nlower = 0.5\nupper = 3.0\n"
         "[[parameter]]\nname = \"bottom_reaction.nr_percent\"\ninitial = 10.0\nlower = 0.0\nupper = 60.0\n"
         "[solver]\nmultistart = 5\nseed = 2\n" +
         extra;
}

// The journal's complete lines (header, records, end).
std::vector<nlohmann::json> journal_lines(const fs::path& journal) {
  std::vector<nlohmann::json> lines;
  const std::string text = read_text(journal);
  std::size_t begin = 0;
  for (std::size_t end; (end = text.find('\n', begin)) != std::string::npos; begin = end + 1)
    lines.push_back(nlohmann::json::parse(text.substr(begin, end - begin)));
  return lines;
}

// A JSON output without its wall time.
std::string resume_without_wall_time(const fs::path& file) {
  nlohmann::json j = nlohmann::json::parse(read_text(file));
  j.erase("wall_time_s");
  return j.dump(1);
}

// A text output less the lines holding `mask` (dates, wall times).
std::string resume_without_lines(const fs::path& file, const std::string& mask) {
  std::string out;
  const std::string text = read_text(file);
  std::size_t begin = 0;
  for (std::size_t end; (end = text.find('\n', begin)) != std::string::npos; begin = end + 1) {
    const std::string line = text.substr(begin, end - begin);
    if (line.find(mask) == std::string::npos) out += line + "\n";
  }
  return out + text.substr(begin);
}

// "resumed: P of N <units> from ..." -> P (and N).
int resumed_count(const std::string& err, int& total) {
  std::smatch m;
  REQUIRE(std::regex_search(err, m, std::regex("resumed: ([0-9]+) of ([0-9]+) [a-z]+ from .*journal\\.jsonl")));
  total = std::stoi(m[2]);
  return std::stoi(m[1]);
}

// The lines of `text` that match `pattern` whole.
int count_lines(const std::string& text, const std::regex& pattern) {
  int n = 0;
  std::size_t begin = 0;
  for (std::size_t end; (end = text.find('\n', begin)) != std::string::npos; begin = end + 1)
    n += std::regex_match(text.substr(begin, end - begin), pattern) ? 1 : 0;
  return n;
}

}  // namespace

TEST_CASE("a multistart fit killed with SIGKILL resumes from its journal bitwise", "[fit][cli][resume]") {
  TempDir dir;
  const fs::path fit = dir.write("fit.toml", small_fit());
  const fs::path a = dir.path() / "a", b = dir.path() / "b";
  const std::string common = shell_quoted(fit.string()) + " --no-plots -o ";

  const auto whole = ancfit::test::run_ancfit(dir, "fit " + common + shell_quoted(a.string()));
  REQUIRE(whole.status == 0);
  const auto whole_lines = journal_lines(a / "journal.jsonl");
  REQUIRE(whole_lines.size() == 1 + 6 + 1);  // header, six starts, end
  CHECK(whole_lines.back() == nlohmann::json{{"end", true}});

  const int killed = kill_after_records(dir, "fit " + common + shell_quoted(b.string()), 1);
  CHECK(killed == 128 + 9);
  const auto partial = journal_lines(b / "journal.jsonl");
  REQUIRE(partial.size() >= 2);
  REQUIRE(partial.size() == 1 + 1);  // the header and the first start: no end record
  CHECK_FALSE(fs::exists(b / "result.json"));

  // Without --resume the unfinished journal is not overwritten.
  const auto refused = ancfit::test::run_ancfit(dir, "fit " + common + shell_quoted(b.string()));
  CHECK(refused.status == 2);
  CHECK(refused.err.find("journal.jsonl") != std::string::npos);
  CHECK(refused.err.find("--resume") != std::string::npos);

  const auto resumed = ancfit::test::run_ancfit(dir, "fit " + common + shell_quoted(b.string()) + " --resume");
  INFO(resumed.err);
  REQUIRE(resumed.status == 0);
  int total = 0;
  const int preloaded = resumed_count(resumed.err, total);
  CHECK(total == 6);
  INFO("fit: resumed " << preloaded << " of " << total << " starts");
  CHECK(preloaded == static_cast<int>(partial.size()) - 1);
  // Only the missing starts were solved, each recorded once.
  CHECK(count_lines(resumed.err, std::regex("start [0-9]+ of 6")) == total - preloaded);
  CHECK(count_lines(whole.err, std::regex("start [0-9]+ of 6")) == total);
  const auto lines = journal_lines(b / "journal.jsonl");
  REQUIRE(lines.size() == 1 + 6 + 1);
  std::set<int> starts;
  for (std::size_t i = 1; i + 1 < lines.size(); ++i) starts.insert(lines[i]["start"].get<int>());
  CHECK(starts.size() == 6);
  // The records, and so every output, are those of the uninterrupted run.
  for (std::size_t i = 1; i + 1 < lines.size(); ++i)
    for (std::size_t j = 1; j + 1 < whole_lines.size(); ++j)
      if (whole_lines[j]["start"] == lines[i]["start"]) CHECK(whole_lines[j] == lines[i]);

  CHECK(resume_without_wall_time(a / "result.json") == resume_without_wall_time(b / "result.json"));
  CHECK(read_text(a / "profiles.csv") == read_text(b / "profiles.csv"));
  for (const auto& entry : fs::directory_iterator(a / "calibrated")) {
    const fs::path other = b / "calibrated" / entry.path().filename();
    REQUIRE(fs::exists(other));
    CHECK(resume_without_lines(entry.path(), "# Calibrated by ancfit") ==
          resume_without_lines(other, "# Calibrated by ancfit"));
  }
  CHECK(resume_without_lines(a / "report.md", "rejected forward solves") ==
        resume_without_lines(b / "report.md", "rejected forward solves"));
}

TEST_CASE("a resume with changed inputs or without a journal is refused", "[fit][sensitivity][cli][resume]") {
  TempDir dir;
  const fs::path fit = dir.write("fit.toml", small_fit());
  const fs::path b = dir.path() / "b";
  const std::string common = shell_quoted(fit.string()) + " --no-plots -o " + shell_quoted(b.string());
  kill_after_records(dir, "fit " + common, 1);
  REQUIRE(journal_lines(b / "journal.jsonl").size() >= 2);

  // The fit file edited between the kill and the resume.
  dir.write("fit.toml", small_fit("max_iterations = 7\n"));
  const auto edited = ancfit::test::run_ancfit(dir, "fit " + common + " --resume");
  CHECK(edited.status == 2);
  CHECK(edited.err.find((b / "journal.jsonl").string()) != std::string::npos);
  CHECK(edited.err.find("fit file") != std::string::npos);
  CHECK_FALSE(fs::exists(b / "result.json"));

  // --resume into a directory without a journal, and together with --force.
  const auto none = ancfit::test::run_ancfit(dir, "fit " + shell_quoted(fit.string()) + " --no-plots --resume -o " +
                                                      shell_quoted((dir.path() / "c").string()));
  CHECK(none.status == 2);
  CHECK(none.err.find("journal.jsonl") != std::string::npos);
  const auto both = ancfit::test::run_ancfit(dir, "fit " + common + " --resume --force");
  CHECK(both.status == 2);

  // A sensitivity study resumed with another seed.
  const fs::path s = dir.path() / "s";
  const std::string study = "sensitivity " + shell_quoted(kSource + "/experiments/osaka/table52_250rpm.toml") +
                            " --method morris --trajectories 4 --bootstrap 10 --threads 1 --no-plots"
                            " --set mesh.elements=16 --param hydro.fy_scale=1:2 -o " +
                            shell_quoted(s.string());
  kill_after_records(dir, study + " --seed 3", 1);
  REQUIRE(journal_lines(s / "journal.jsonl").size() >= 2);
  const auto reseeded = ancfit::test::run_ancfit(dir, study + " --seed 4 --resume");
  CHECK(reseeded.status == 2);
  CHECK(reseeded.err.find((s / "journal.jsonl").string()) != std::string::npos);
  CHECK(reseeded.err.find("seed") != std::string::npos);
  // ... and with cold starts where the journal's runs were warm-started.
  const auto cold = ancfit::test::run_ancfit(dir, study + " --seed 3 --cold-start --resume");
  CHECK(cold.status == 2);
  CHECK(cold.err.find("starts") != std::string::npos);
}

TEST_CASE("a warm-started Sobol study on 2 threads killed with SIGKILL resumes bitwise",
          "[sensitivity][cli][resume][warm]") {
  TempDir dir;
  const fs::path a = dir.path() / "a", b = dir.path() / "b";
  const std::string study = "sensitivity " + shell_quoted(kSource + "/fits/sensitivity_250rpm.toml") +
                            " --method sobol --samples 4 --bootstrap 50 --threads 2 --no-plots"
                            " --set mesh.elements=16 --param hydro.fy_scale=1:2 --param drive.rpm=200:300"
                            " --param damping.ratio=0.01:0.08:log -o ";
  const int runs = 4 * (3 + 2);  // waves [0,4) [4,8) [8,16) [16,20)

  const auto whole = ancfit::test::run_ancfit(dir, study + shell_quoted(a.string()));
  INFO(whole.err);
  REQUIRE(whole.status == 0);
  // Killed in the third wave: the resumed runs need parents the journal holds.
  const int killed = kill_after_records(dir, study + shell_quoted(b.string()), 9);
  CHECK(killed == 128 + 9);
  REQUIRE(journal_lines(b / "journal.jsonl").size() == 1 + 9);  // killed in the third wave (rows 8-15)
  const auto resumed = ancfit::test::run_ancfit(dir, study + shell_quoted(b.string()) + " --resume");
  INFO(resumed.err);
  REQUIRE(resumed.status == 0);
  CHECK(nlohmann::json::parse(read_text(b / "sensitivity.json"))["starts"] == "warm");
  CHECK(resume_without_wall_time(a / "sensitivity.json") == resume_without_wall_time(b / "sensitivity.json"));
  CHECK(read_text(a / "samples.csv") == read_text(b / "samples.csv"));
  CHECK(read_text(a / "sobol.csv") == read_text(b / "sobol.csv"));
}

TEST_CASE("a Morris study killed with SIGKILL resumes from its journal bitwise", "[sensitivity][cli][resume]") {
  TempDir dir;
  const fs::path a = dir.path() / "a", b = dir.path() / "b";
  const std::string study =
      "sensitivity " + shell_quoted(kSource + "/fits/sensitivity_250rpm.toml") +
      " --method morris --trajectories 3 --bootstrap 50 --threads 1 --no-plots"
      " --set mesh.elements=16 --param hydro.fy_scale=1:2 --param bottom_reaction.nr_percent=20:35"
      " --param damping.ratio=0.01:0.08:log -o ";
  const int runs = 3 * (3 + 1);

  const auto whole = ancfit::test::run_ancfit(dir, study + shell_quoted(a.string()));
  INFO(whole.err);
  REQUIRE(whole.status == 0);
  REQUIRE(journal_lines(a / "journal.jsonl").size() == static_cast<std::size_t>(1 + runs + 1));

  const int killed = kill_after_records(dir, study + shell_quoted(b.string()), 2);
  CHECK(killed == 128 + 9);
  const auto partial = journal_lines(b / "journal.jsonl");
  REQUIRE(partial.size() >= 3);
  REQUIRE(partial.size() == 1 + 2);
  CHECK_FALSE(fs::exists(b / "sensitivity.json"));

  const auto resumed = ancfit::test::run_ancfit(dir, study + shell_quoted(b.string()) + " --resume");
  INFO(resumed.err);
  REQUIRE(resumed.status == 0);
  int total = 0;
  const int preloaded = resumed_count(resumed.err, total);
  CHECK(total == runs);
  INFO("morris: resumed " << preloaded << " of " << total << " runs");
  CHECK(preloaded == static_cast<int>(partial.size()) - 1);
  // The progress line counts the runs made now: the others.
  const std::string now = std::to_string(runs - preloaded);
  CHECK(resumed.err.find("samples: " + now + "/" + now + " ") != std::string::npos);
  const auto lines = journal_lines(b / "journal.jsonl");
  REQUIRE(lines.size() == static_cast<std::size_t>(1 + runs + 1));
  std::set<long> rows;
  for (std::size_t i = 1; i + 1 < lines.size(); ++i) rows.insert(lines[i]["run"].get<long>());
  CHECK(rows.size() == static_cast<std::size_t>(runs));

  CHECK(resume_without_wall_time(a / "sensitivity.json") == resume_without_wall_time(b / "sensitivity.json"));
  int tables = 0;
  for (const auto& entry : fs::directory_iterator(a)) {
    if (entry.path().extension() != ".csv") continue;
    ++tables;
    CHECK(read_text(entry.path()) == read_text(b / entry.path().filename()));
  }
  CHECK(tables > 0);
}

TEST_CASE("an oat study resumes past a torn last journal line", "[sensitivity][cli][resume]") {
  TempDir dir;
  const fs::path a = dir.path() / "a", b = dir.path() / "b";
  const std::string study = "sensitivity " + shell_quoted(kSource + "/experiments/osaka/table52_250rpm.toml") +
                            " --method oat --sweep hydro.fy_scale=1:2:0.25 --threads 1 --no-plots"
                            " --set mesh.elements=16 -o ";
  const auto whole = ancfit::test::run_ancfit(dir, study + shell_quoted(a.string()));
  INFO(whole.err);
  REQUIRE(whole.status == 0);
  const std::string journal = read_text(a / "journal.jsonl");
  // What a kill while writing the fourth line leaves: header, two records
  // and part of a third.
  std::size_t cut = 0;
  for (int line = 0; line < 3; ++line) cut = journal.find('\n', cut) + 1;
  dir.write("b/journal.jsonl", journal.substr(0, cut + 40));

  const auto resumed = ancfit::test::run_ancfit(dir, study + shell_quoted(b.string()) + " --resume");
  INFO(resumed.err);
  REQUIRE(resumed.status == 0);
  int total = 0;
  CHECK(resumed_count(resumed.err, total) == 2);
  CHECK(total == 5);
  CHECK(read_text(b / "journal.jsonl").substr(0, cut) == journal.substr(0, cut));
  REQUIRE(journal_lines(b / "journal.jsonl").size() == 1 + 5 + 1);  // every line whole
  CHECK(resume_without_wall_time(a / "sensitivity.json") == resume_without_wall_time(b / "sensitivity.json"));
  for (const char* table : {"oat_hydro.fy_scale.csv", "oat_outputs.csv"}) {
    REQUIRE(fs::exists(a / table));
    CHECK(read_text(a / table) == read_text(b / table));
  }
}

// Found by fuzz_journal: a header of another type than an object ended
// --resume with nlohmann's invalid_iterator, and an "end" that is not a
// boolean made finished_at throw type_error, instead of the documented
// InputError and false.
TEST_CASE("a journal with a header that is not an object, or a non-boolean end, is damaged", "[resume][journal]") {
  using ancfit::RunJournal;
  const TempDir dir;
  std::vector<nlohmann::json> records;
  const nlohmann::json header = {{"command", "fit"}};
  for (const char* bad_header : {"\"the header\"", "[1, 2]", "3", "null"}) {
    const fs::path path =
        dir.write("journal.jsonl", std::string("{\"ancfit_journal\": 1, \"header\": ") + bad_header + "}\n");
    CAPTURE(bad_header);
    CHECK_THROWS_AS(RunJournal::resume(path, header, records), ancfit::InputError);
    CHECK_THROWS_WITH(RunJournal::resume(path, header, records),
                      Catch::StartsWith(path.string() + ": line 1: expected the header an object of named fields"));
  }
  const std::string start = "{\"ancfit_journal\": 1, \"header\": {\"command\": \"fit\"}}\n";
  CHECK_FALSE(RunJournal::finished_at(dir.write("numbered.jsonl", start + "{\"end\": 1}\n")));
  CHECK_FALSE(RunJournal::finished_at(dir.write("text.jsonl", start + "{\"end\": \"true\"}\n")));
  CHECK(RunJournal::finished_at(dir.write("finished.jsonl", start + "{\"end\": true}\n")));
  CHECK_FALSE(RunJournal::finished_at(dir.write("unfinished.jsonl", start + "{\"end\": false}\n")));
}

// Found by fuzz_journal: a count written as a float beyond int's range
// (1e300) was cast to int, undefined behaviour (UBSan's float-cast-overflow)
// and a garbage count, instead of a damaged-journal InputError.
TEST_CASE("a journal record's counts must be integers in range", "[resume][journal]") {
  const fs::path journal = "run/journal.jsonl";
  const auto start = [](const std::string& counts) {
    return nlohmann::json::parse(R"({"start": 0, "values": ["0x1p+0"], "objective": "0x1p-2", )" + counts + "}");
  };
  for (const char* bad : {R"("iterations": 1e300)", R"("iterations": 2.5)", R"("failed_evaluations": -1)",
                          R"("failed_evaluations": 4294967296)"}) {
    CAPTURE(bad);
    const nlohmann::json record = start(bad);
    ancfit::JournalRecord fields(journal, record);
    CHECK_THROWS_WITH(ancfit::read_finished_start(fields, 1, 1),
                      Catch::Contains("start 0: expected converged") && Catch::Contains("the journal is damaged"));
  }
  const nlohmann::json good = start(R"("iterations": 7, "failed_evaluations": 2)");
  ancfit::JournalRecord fields(journal, good);
  const auto [index, finished] = ancfit::read_finished_start(fields, 1, 1);
  CHECK(index == 0);
  CHECK(finished.optimum.iterations == 7);
  CHECK(finished.failed_evaluations == 2);

  const auto iteration = [](const std::string& tail) {
    return nlohmann::json::parse(
        R"({"iteration": 0, "positions": ["0x1p+0", "0x1p+1"], "log_density": ["-0x1p+0", "-inf"], )" + tail + "}");
  };
  for (const char* bad : {R"("accepted": [1, 1e300], "failed": 0)", R"("accepted": [1, 0], "failed": 1e300)",
                          R"("accepted": [1, 2], "failed": 0)", R"("accepted": [1, 0], "failed": -3)"}) {
    CAPTURE(bad);
    const nlohmann::json record = iteration(bad);
    ancfit::JournalRecord fields(journal, record);
    long failed = 0;
    CHECK_THROWS_WITH(ancfit::read_ensemble_state(fields, 0, 4, 2, 1, failed),
                      Catch::Contains("iteration 0: expected accepted (2 of 0 or 1)"));
  }
  const nlohmann::json record = iteration(R"("accepted": [1, 0], "failed": 3)");
  ancfit::JournalRecord state_fields(journal, record);
  long failed = 0;
  const ancfit::EnsembleState state = ancfit::read_ensemble_state(state_fields, 0, 4, 2, 1, failed);
  CHECK(failed == 3);
  CHECK(state.accepted == std::vector<char>{1, 0});
  CHECK(state.positions(1, 0) == 2.0);
}

TEST_CASE("is_integer_in takes an integer inside both bounds, whatever JSON type holds it", "[resume][journal]") {
  using nlohmann::json;
  CHECK(ancfit::is_integer_in(json(3), 0, 5));
  CHECK(ancfit::is_integer_in(json(3u), 3, 3));
  CHECK_FALSE(ancfit::is_integer_in(json(2u), 3, 5));  // unsigned below the lower bound
  CHECK_FALSE(ancfit::is_integer_in(json(6u), 3, 5));
  CHECK_FALSE(ancfit::is_integer_in(json(-1), 0, 5));
  CHECK_FALSE(ancfit::is_integer_in(json(18446744073709551615ull), 0, 9223372036854775807ll));
  CHECK_FALSE(ancfit::is_integer_in(json(1.0), 0, 5));  // a float is not a count
  CHECK_FALSE(ancfit::is_integer_in(json("1"), 0, 5));
}

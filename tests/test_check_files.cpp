// `ancfit check` validates what a case refers to, through the binary: a force
// table with NaN cells, a missing column, a duplicate row or no rows fails
// check as it would fail simulate (before, check said "ok"), a force table is
// recognised as one, and a fit's multistart is bounded.
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "ancfit/data/force_table_reader.hpp"
#include "run_ancfit.hpp"

using ancfit::test::run_ancfit;
using ancfit::test::shell_quoted;

namespace {

const std::string kTable = std::string(ANCFIT_SOURCE_DIR) + "/experiments/tables/nominal_forces.csv";

std::string replace_first(std::string text, const std::string& from, const std::string& to) {
  text.replace(text.find(from), from.size(), to);
  return text;
}

}  // namespace

TEST_CASE("check reads the force table a case names and a force table given alone", "[cli][check]") {
  ancfit::test::TempDir dir;
  const std::string good = ancfit::test::read_text(kTable);
  const std::string header = "rpm,tilt_deg,oblique_deg,fx,fy,fz\n";
  const std::string first_row = "200,-20,-10,0.715100107,-0.572972462,0.159244649\n";
  REQUIRE(good.find(header + first_row) != std::string::npos);
  const std::vector<std::pair<std::string, std::string>> defects = {
      {"nan", replace_first(good, first_row, "200,-20,-10,nan,-0.572972462,0.159244649\n")},
      {"missing", replace_first(replace_first(good, header, "rpm,tilt_deg,oblique_deg,fx,fy\n"), first_row,
                                "200,-20,-10,0.715100107,-0.572972462\n")},
      {"duplicate", replace_first(good, first_row, first_row + first_row)},
      {"empty", header}};
  const std::string tank_case = std::string(ANCFIT_SOURCE_DIR) + "/experiments/osaka/table52_250rpm.toml";
  for (const auto& [name, text] : defects) {
    INFO(name);
    const auto table = dir.write(name + ".csv", text);
    // Alone, and through the case that names it.
    auto run = run_ancfit(dir, "check " + shell_quoted(table.string()));
    CHECK(run.status == 2);
    CHECK(run.err.find("ancfit: " + table.string()) == 0);
    run = run_ancfit(dir, "check " + shell_quoted(tank_case) + " --set hydro.model=table --set " +
                              shell_quoted("hydro.table=" + table.string()));
    CHECK(run.status == 2);
    CHECK(run.err.find(table.string()) != std::string::npos);
  }
  auto run = run_ancfit(dir, "check " + shell_quoted(kTable));
  CHECK(run.status == 0);
  CHECK(run.out == kTable + ": ok (force table, 3 rpm values, 108 points)\n");
  run = run_ancfit(dir, "check " + shell_quoted(tank_case) + " --set hydro.model=table --set " +
                            shell_quoted("hydro.table=" + kTable));
  CHECK(run.status == 0);
  CHECK(run.out.find("force table " + kTable) != std::string::npos);
}

TEST_CASE("check bounds a fit's multistart to what can run", "[cli][check]") {
  ancfit::test::TempDir dir;
  const std::string fit = replace_first(ancfit::test::read_text(std::string(ANCFIT_SOURCE_DIR) + "/fits/demo.toml"),
                                        "[solver]", "[solver]\nmultistart = 2147483648");
  const auto file = dir.write("fits/many.toml", fit);
  std::filesystem::create_directory_symlink(std::string(ANCFIT_SOURCE_DIR) + "/experiments",
                                            dir.path() / "experiments");
  const auto run = run_ancfit(dir, "check " + shell_quoted(file.string()));
  CHECK(run.status == 2);
  CHECK(run.err.find("solver.multistart: expected an integer in [0, 10000], got 2147483648") != std::string::npos);
}

TEST_CASE("a fit whose data names a directory says so", "[cli][check]") {
  ancfit::test::TempDir dir;
  const std::string fit = replace_first(ancfit::test::read_text(std::string(ANCFIT_SOURCE_DIR) + "/fits/demo.toml"),
                                        "data = \"../experiments/osaka/runs/synthetic_200rpm.csv\"",
                                        "data = \"../experiments/osaka/runs\"");
  const auto file = dir.write("fits/dir.toml", fit);
  std::filesystem::create_directory_symlink(std::string(ANCFIT_SOURCE_DIR) + "/experiments",
                                            dir.path() / "experiments");
  const auto run = run_ancfit(dir, "check " + shell_quoted(file.string()));
  CHECK(run.status == 2);
  CHECK(run.err.find("expected a file, got the directory") != std::string::npos);
}

TEST_CASE("a force table with a quoted header reads as the plain one", "[cli][check][hydro]") {
  // Tank runs accept quoted header cells; force tables refused them.
  ancfit::test::TempDir dir;
  const std::string quoted = replace_first(ancfit::test::read_text(kTable), "rpm,tilt_deg,oblique_deg,fx,fy,fz",
                                           "\"rpm\",\"tilt_deg\",\"oblique_deg\",\"fx\",\"fy\",\"fz\"");
  const auto file = dir.write("quoted.csv", quoted);
  const ancfit::ForceTable a = ancfit::read_force_table(file), b = ancfit::read_force_table(kTable);
  REQUIRE(a.grids.size() == b.grids.size());
  for (std::size_t k = 0; k < a.grids.size(); ++k)
    for (int c = 0; c < 3; ++c) CHECK(a.grids[k].force[c] == b.grids[k].force[c]);
  const auto run = run_ancfit(dir, "check " + shell_quoted(file.string()));
  CHECK(run.status == 0);
  CHECK(run.out == file.string() + ": ok (force table, 3 rpm values, 108 points)\n");
}

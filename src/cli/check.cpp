// `ancfit check FILE`: validate a case file, a fit specification, a tank run,
// a material test or a CFD force table.
#include <toml++/toml.h>

#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "ancfit/case/case_io.hpp"
#include "ancfit/case/schema.hpp"
#include "ancfit/data/force_table_reader.hpp"
#include "ancfit/general/text_file.hpp"
#include "ancfit/model/model.hpp"
#include "ancfit/general/csv.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/format.hpp"
#include "ancfit/problem/fit_problem.hpp"
#include "ancfit/problem/fit_schema.hpp"
#include "ancfit/problem/fit_spec.hpp"
#include "ancfit/data/tank_data.hpp"
#include "ancfit/problem/material_test.hpp"
#include "commands.hpp"
#include "common.hpp"

namespace ancfit::cli {
namespace {

namespace po = boost::program_options;

// A fit specification has top-level [[case]] or [[parameter]] arrays.  A file
// that does not parse is left to read_case(), which reports it properly.
bool is_fit_file(const std::string& path) {
  try {
    const toml::table root = toml::parse_file(path);
    return root.contains("case") || root.contains("parameter");
  } catch (const toml::parse_error&) {
    return false;
  }
}

// The header of a CSV file: the first line that is not a comment or blank.
// A CFD force table's names tilt_deg, a material test's stretch; any other
// is read as a tank run.
std::string csv_header(const std::string& path) {
  std::istringstream text(read_text_file(path));
  for (std::string line; std::getline(text, line);) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    return line;
  }
  return "";
}

bool header_names(const std::string& header, const std::string& column) {
  for (const std::string& cell : split_cells(header))
    if (trim_cell(cell) == column) return true;
  return false;
}

}  // namespace

int run_check(int argc, char** argv) {
  return run_guarded("check", [&] {
    po::options_description visible(
        "Usage: ancfit check FILE [options]\n"
        "       ancfit check --keys | --fit-keys\n"
        "Validates a case file or a fit specification (.toml), or a tank run, a material test or a\n"
        "CFD force table (.csv, told apart by their header), and says\n"
        "what is wrong.  A fit file is checked with everything it names: its case\n"
        "files, their tank runs against the pipe, and its parameters.\n\nOptions");
    add_help_option(visible);
    visible.add_options()("keys", "print the reference of every case-file key (docs/case-keys.md) and exit")(
        "fit-keys", "print the reference of every fit-file key (docs/fit-keys.md) and exit");
    add_set_option(visible, "override a case key before checking (repeatable)");
    const auto parsed = parse_command_line(argc, argv, visible, "file");
    if (!parsed) return kExitOk;
    const po::variables_map& args = *parsed;
    if (args.count("keys")) {
      std::cout << case_keys_markdown();
      return kExitOk;
    }
    if (args.count("fit-keys")) {
      std::cout << fit_keys_markdown();
      return kExitOk;
    }
    require(args, "file", "check", "FILE");
    const std::string file = args["file"].as<std::string>();
    const std::string extension = std::filesystem::path(file).extension().string();
    if (extension != ".csv" && extension != ".toml")
      throw InputError(file + ": expected a .toml case or fit file or a .csv data file");
    const bool case_file = extension == ".toml" && !is_fit_file(file);
    if (args.count("set") && !case_file) throw UsageError("check: --set applies to case files, not to " + file);

    const std::string header = extension == ".csv" ? csv_header(file) : "";
    if (extension == ".csv" && header_names(header, "stretch")) {
      const MaterialTestData test = read_material_test(file);
      std::cout << file << ": ok (material test, " << to_string(test.test) << ", " << test.points.size()
                << (test.points.size() == 1 ? " point)\n" : " points)\n");
      return kExitOk;
    }
    if (extension == ".csv" && header.find("tilt_deg") != std::string::npos) {
      const ForceTable table = read_force_table(file);
      std::size_t points = 0;
      for (const ForceGrid& grid : table.grids) points += grid.tilt.size() * grid.oblique.size();
      std::cout << file << ": ok (force table, " << table.grids.size()
                << (table.grids.size() == 1 ? " rpm, " : " rpm values, ") << points << " points)\n";
      return kExitOk;
    }
    if (extension == ".csv") {
      // A tank run: the reader checks columns, numbers and sigma; without a
      // pipe only the waterline can be checked of the geometry.
      const TankRun run = read_tank_run(file);
      check_tank_run_geometry(run, 0.0, std::numeric_limits<double>::infinity(), 0);
      const auto rpm = run.number("rpm");
      std::cout << file << ": ok (tank run, " << run.markers.size()
                << (run.markers.size() == 1 ? " marker" : " markers")
                << ", rpm = " << (rpm ? format_number(*rpm) : std::string("not given")) << ", sigma "
                << (run.has_sigma() ? "given" : "not given") << ")\n";
      return kExitOk;
    }
    if (!case_file) {
      // The same reading as `ancfit fit` up to the first forward solve.
      const FitSpec spec = read_fit_spec(file);
      const FitProblem problem(spec);
      std::cout << file << ": ok (fit " << (spec.name.empty() ? "without a name" : "'" + spec.name + "'") << ", "
                << spec.cases.size() << (spec.cases.size() == 1 ? " case, " : " cases, ");
      if (!problem.material_tests().empty())
        std::cout << problem.material_tests().size() << " material test"
                  << (problem.material_tests().size() == 1 ? "" : "s") << " (" << problem.num_material_residuals()
                  << " points), ";
      std::cout << problem.num_residuals() << " data, " << problem.num_parameters() << " free parameter"
                << (problem.num_parameters() == 1 ? "" : "s") << ":";
      for (const FreeParameter& parameter : problem.parameters()) std::cout << " " << parameter.label;
      std::cout << ")\n";
      return kExitOk;
    }
    const Case c = read_case(file, values_of(args, "set"));
    // Everything short of the solve: the force table it names, the damping
    // split, the material law and the mesh.
    const Model model(c, read_case_force_table(c));
    std::cout << file << ": ok (case '" << c.name << "', " << to_string(c.material.model) << ", " << c.mesh.elements
              << " elements" << (c.hydro.model == HydroModel::Table ? ", force table " + c.hydro.table.string() : "")
              << ")\n";
    return kExitOk;
  });
}

}  // namespace ancfit::cli

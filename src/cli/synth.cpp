// `ancfit synth CASE.toml -o RUN.csv --noise SIGMA --seed N [--set KEY=VALUE ...] [--force]`
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "ancfit/case/case_io.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/problem/synthetic.hpp"
#include "ancfit/data/tank_data.hpp"
#include "commands.hpp"
#include "common.hpp"

namespace ancfit::cli {

int run_synth(int argc, char** argv) {
  namespace po = boost::program_options;
  return run_guarded("synth", [&] {
    po::options_description visible(
        "Usage: ancfit synth CASE.toml -o RUN.csv --noise SIGMA --seed N [options]\n"
        "Synthetic tank run: the model at the case's values, markers every 0.1 m below the\n"
        "waterline, Gaussian noise of standard deviation SIGMA (m) on x and y.\n\nOptions");
    add_help_option(visible);
    visible.add_options()("output,o", po::value<std::string>()->value_name("RUN.csv"), "tank run to write (required)")(
        "noise", po::value<double>()->value_name("SIGMA")->default_value(0.0, "0"), "noise, m")(
        "seed", po::value<unsigned>()->value_name("N")->default_value(1), "random seed");
    add_set_option(visible, "override a case key (repeatable)");
    visible.add_options()("force", "overwrite an existing RUN.csv");
    const auto parsed = parse_command_line(argc, argv, visible, "case");
    if (!parsed) return kExitOk;
    const po::variables_map& args = *parsed;
    require(args, "case", "synth", "CASE.toml");
    require(args, "output", "synth", "-o RUN.csv");
    const double noise = args["noise"].as<double>();
    if (!(noise >= 0.0)) throw InputError("--noise: expected a standard deviation >= 0 m");
    const std::string output = args["output"].as<std::string>();
    refuse_overwrite(output, args.count("force") > 0, "; use --force to overwrite");
    const std::vector<std::string> overrides = values_of(args, "set");
    const Case c = read_case(args["case"].as<std::string>(), overrides);
    const TankRun run = synthesize_run(c, noise, args["seed"].as<unsigned>(), overrides);
    write_tank_run(run, output);
    std::printf("%s: %zu synthetic markers of case '%s' (noise %g m, seed %u)\n", output.c_str(), run.markers.size(),
                c.name.c_str(), noise, args["seed"].as<unsigned>());
    return kExitOk;
  });
}

}  // namespace ancfit::cli

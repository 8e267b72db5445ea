// `ancfit synth CASE.toml -o RUN.csv --noise SIGMA --seed N [--set KEY=VALUE ...] [--force]`
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "ancfit/case/case_io.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/data/synthetic.hpp"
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
    visible.add_options()("help,h", "show this help")(
        "output,o", po::value<std::string>()->value_name("RUN.csv"), "tank run to write (required)")(
        "noise", po::value<double>()->value_name("SIGMA")->default_value(0.0, "0"), "noise, m")(
        "seed", po::value<unsigned>()->value_name("N")->default_value(1), "random seed")(
        "set", po::value<std::vector<std::string>>()->value_name("KEY=VALUE")->composing(),
        "override a case key (repeatable)")("force", "overwrite an existing RUN.csv");
    po::options_description hidden;
    hidden.add_options()("case", po::value<std::string>());
    po::positional_options_description positional;
    positional.add("case", 1);
    const auto args = parse_arguments(argc, argv, visible, hidden, positional);
    if (args.count("help")) {
      std::cout << visible << "\n";
      return kExitOk;
    }
    if (!args.count("case")) throw UsageError("synth: missing CASE.toml");
    if (!args.count("output")) throw UsageError("synth: missing -o RUN.csv");
    const double noise = args["noise"].as<double>();
    if (!(noise >= 0.0)) throw InputError("--noise: expected a standard deviation >= 0 m");
    const std::string output = args["output"].as<std::string>();
    if (!args.count("force") && std::filesystem::exists(output))
      throw InputError(output + ": exists; use --force to overwrite");
    const auto overrides =
        args.count("set") ? args["set"].as<std::vector<std::string>>() : std::vector<std::string>{};
    const Case c = read_case(args["case"].as<std::string>(), overrides);
    const TankRun run = synthesize_run(c, noise, args["seed"].as<unsigned>(), overrides);
    write_tank_run(run, output);
    std::printf("%s: %zu synthetic markers of case '%s' (noise %g m, seed %u)\n", output.c_str(),
                run.markers.size(), c.name.c_str(), noise, args["seed"].as<unsigned>());
    return kExitOk;
  });
}

}  // namespace ancfit::cli

// `ancfit validate FIT.toml -o DIR [--force] [--quiet] [--no-plots] [--set ...]`
//
// Each case held out in turn, fitted from the others and predicted with its
// band (validation.hpp, docs/calibration.md "When the model is wrong").
#include <cstdio>
#include <filesystem>

#include "ancfit/problem/fit_spec.hpp"
#include "ancfit/fit/validation.hpp"
#include "commands.hpp"
#include "common.hpp"

namespace ancfit::cli {

int run_validate(int argc, char** argv) {
  namespace po = boost::program_options;
  return run_guarded("validate", [&] {
    po::options_description visible(
        "Usage: ancfit validate FIT.toml -o DIR [options]\n"
        "Whether the calibration carries to a run it has not seen: for each case of FIT.toml (at\n"
        "least two), the fit of the others, then that case predicted with a band (the parameters'\n"
        "uncertainty, a per-case parameter's spread over cases, the noise), and how much of the\n"
        "held-out run falls inside it (50, 90, 95 % bands, log predictive score).  Writes\n"
        "DIR/validation.json, DIR/predictions.csv, DIR/report.md and DIR/plots/validation.{png,svg}.\n\n"
        "Options");
    add_help_option(visible);
    visible.add_options()("output,o", po::value<std::string>()->value_name("DIR"), "result directory (required)")(
        "force", "overwrite an existing validation in DIR")("no-plots", "do not draw the plot")(
        "quiet,q", "no progress on stderr");
    add_set_option(visible, "override a key of every case of the fit (repeatable)");
    const auto parsed = parse_command_line(argc, argv, visible, "fit");
    if (!parsed) return kExitOk;
    const po::variables_map& args = *parsed;
    require(args, "fit", "validate", "FIT.toml");
    require(args, "output", "validate", "-o DIR");
    const std::filesystem::path directory = args["output"].as<std::string>();
    const bool force = args.count("force") > 0;
    refuse_other_command_outputs(directory, "validate", force);
    for (const char* file : {"validation.json", "predictions.csv", "report.md"})
      refuse_overwrite(directory / file, force, kOverwriteResult);
    require_creatable_directory(directory);
    FitSpec spec = read_fit_spec(args["fit"].as<std::string>());
    for (FitCaseSpec& c : spec.cases)
      for (const std::string& assignment : values_of(args, "set")) c.overrides.push_back(assignment);
    ValidationOptions options;
    options.quiet = args.count("quiet") > 0;
    const Validation v = validate_fit(spec, options);
    write_validation(v, directory, args.count("no-plots") == 0);

    std::printf("validate '%s': %zu cases held out in turn, %.3g s\n", v.name.c_str(), v.cases.size(), v.wall_time_s);
    std::printf("  %-28s %9s %9s %9s %10s %8s  %s\n", "held out", "50% band", "90% band", "95% band", "log score",
                "RMS z", "fit of the others");
    for (const HeldOutCase& h : v.cases)
      std::printf("  %-28s %8.1f%% %8.1f%% %8.1f%% %10.4g %8.3g  lack of fit %s\n", h.name.c_str(),
                  100.0 * h.scores.coverage50, 100.0 * h.scores.coverage90, 100.0 * h.scores.coverage95,
                  h.scores.log_score, h.scores.rms_standardized,
                  h.training_adequacy.adequate ? "none detected" : "INADEQUATE");
    std::printf("  %-28s %8.1f%% %8.1f%% %8.1f%% %10.4g %8.3g\n", "all", 100.0 * v.overall.coverage50,
                100.0 * v.overall.coverage90, 100.0 * v.overall.coverage95, v.overall.log_score,
                v.overall.rms_standardized);
    std::printf("  %s\n", v.verdict.c_str());
    std::printf("report: %s\n", (directory / "report.md").string().c_str());
    return kExitOk;
  });
}

}  // namespace ancfit::cli

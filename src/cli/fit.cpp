// `ancfit fit FIT.toml -o DIR [--force] [--profile-likelihood] [--quiet]`
#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "ancfit/general/errors.hpp"
#include "ancfit/fit/fit.hpp"
#include "ancfit/fit/fit_report.hpp"
#include "ancfit/fit/fit_spec.hpp"
#include "commands.hpp"
#include "common.hpp"

namespace ancfit::cli {
namespace {

namespace po = boost::program_options;
std::atomic<bool> interrupted{false};
// A second signal then ends the process (the first one's writing may take a
// while, and a batch system's SIGKILL follows SIGTERM anyway).
extern "C" void on_interrupt(int signal_number) {
  interrupted = true;
  std::signal(signal_number, SIG_DFL);
}

}  // namespace

int run_fit(int argc, char** argv) {
  return run_guarded("fit", [&] {
    po::options_description visible(
        "Usage: ancfit fit FIT.toml -o DIR [options]\n"
        "Calibrates the cases of a fit file against their tank runs; writes DIR/result.json,\n"
        "DIR/profiles.csv, DIR/calibrated/*.toml, DIR/report.md and DIR/plots/.\n"
        "Ctrl-C stops the optimizer and writes the best point so far.\n\nOptions");
    add_help_option(visible);
    visible.add_options()(
        "output,o", po::value<std::string>()->value_name("DIR"), "result directory (required)")(
        "force", "overwrite an existing result in DIR")(
        "profile-likelihood", "also compute profile-likelihood intervals (slow)")(
        "no-plots", "do not draw the plots")("quiet,q", "no progress on stderr");
    const auto parsed = parse_command_line(argc, argv, visible, "fit");
    if (!parsed) return kExitOk;
    const po::variables_map& args = *parsed;
    require(args, "fit", "fit", "FIT.toml");
    require(args, "output", "fit", "-o DIR");
    const std::filesystem::path directory = args["output"].as<std::string>();
    refuse_overwrite(directory / "result.json", args.count("force") > 0, kOverwriteResult);
    require_creatable_directory(directory);

    const FitSpec spec = read_fit_spec(args["fit"].as<std::string>());
    const FitProblem problem(spec);
    FitOptions options;
    options.quiet = args.count("quiet") > 0;
    options.profile_likelihood = args.count("profile-likelihood") > 0;
    options.interrupt = &interrupted;
    // Ctrl-C or a batch system's SIGTERM: stop, and write the best point so far.
    std::signal(SIGINT, on_interrupt);
    std::signal(SIGTERM, on_interrupt);
    const FitResult result = run_fit(problem, options);
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    write_fit_outputs(problem, result, directory, true, args.count("no-plots") == 0);

    const UncertaintyResult& u = result.uncertainty;
    std::printf("fit '%s': %s, objective %.6g over %d data (sigma %s), %.3g s\n", spec.name.c_str(),
                result.interrupted ? "INTERRUPTED (best point so far written)"
                : result.best.converged ? "converged"
                                        : "NOT converged",
                result.best.objective, u.n, problem.sigma_given() ? "given" : "estimated",
                result.wall_time_s);
    for (int i = 0; i < problem.num_parameters(); ++i) {
      if (std::isfinite(u.std_error(i)))
        std::printf("  %-40s %12.6g  +- %-10.3g 95%% [%.6g, %.6g]\n", problem.parameters()[i].label.c_str(),
                    result.best.values[i], u.std_error(i), u.ci95[i][0], u.ci95[i][1]);
      else
        std::printf("  %-40s %12.6g  not identifiable\n", problem.parameters()[i].label.c_str(),
                    result.best.values[i]);
    }
    for (const auto& statement : u.statements) std::printf("  - %s\n", statement.c_str());
    for (const auto& line : mesh_error_statements(problem, result)) std::printf("  - %s\n", line.c_str());
    std::printf("report: %s\n", (directory / "report.md").string().c_str());
    return result.interrupted ? kExitSolverFailed : kExitOk;
  });
}

}  // namespace ancfit::cli

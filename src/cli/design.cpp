// `ancfit design FIT.toml --candidate KEY=lo:hi:step [--candidate ...] -o DIR
//  [--count K] [--posterior DIR] [--posterior-samples N] [--threads T]
//  [--force] [--quiet] [--no-plots] [--set ...]`
//
// Which tank run to do next: the fit of FIT.toml, then every candidate run
// ranked by how much it would shrink the parameter uncertainty
// (design_study.hpp, docs/calibration.md "Designing the next run").
#include <cstdio>
#include <filesystem>

#include "ancfit/fit/design_study.hpp"
#include "ancfit/problem/fit_spec.hpp"
#include "commands.hpp"
#include "common.hpp"

namespace ancfit::cli {

int run_design(int argc, char** argv) {
  namespace po = boost::program_options;
  return run_guarded("design", [&] {
    po::options_description visible(
        "Usage: ancfit design FIT.toml --candidate KEY=lo:hi:step [--candidate ...] -o DIR [options]\n"
        "Which tank run to do next: fits FIT.toml, then ranks candidate runs (every case of the fit\n"
        "times every point of the --candidate grids, their cartesian product) by the covariance the fit\n"
        "would have with that run added, from the exact Jacobian at the estimate: D-optimal (log det)\n"
        "and A-optimal (trace), with the predicted standard error of every parameter.  A candidate run\n"
        "has the markers and sigma of its case's measured run.  Writes DIR/design.json, DIR/design.csv,\n"
        "DIR/report.md and DIR/plots/predicted_se.{png,svg}.\n\nOptions");
    add_help_option(visible);
    visible.add_options()(
        "candidate", po::value<std::vector<std::string>>()->value_name("KEY=lo:hi:step")->composing(),
        "a grid over a numeric case key (repeatable): KEY=lo:hi:step or KEY=a,b,c; rpm means drive.rpm")(
        "output,o", po::value<std::string>()->value_name("DIR"), "result directory (required)")(
        "count", po::value<int>()->value_name("K")->default_value(1), "choose K runs greedily (D-optimal)")(
        "posterior", po::value<std::string>()->value_name("DIR"),
        "average the criteria over the samples of DIR/chains.csv (ancfit posterior) instead of "
        "linearizing at the estimate")("posterior-samples",
                                       po::value<int>()->value_name("N")->default_value(kDefaultPosteriorSamples),
                                       "evenly thinned samples taken after the burn-in")(
        "threads,j", po::value<int>()->value_name("T")->default_value(0),
        "forward solves at once (0: the fit file's solver.threads)")("force", "overwrite an existing design in DIR")(
        "no-plots", "do not draw the plot")("quiet,q", "no progress on stderr");
    add_set_option(visible, "override a key of every case of the fit (repeatable)");
    const auto parsed = parse_command_line(argc, argv, visible, "fit");
    if (!parsed) return kExitOk;
    const po::variables_map& args = *parsed;
    require(args, "fit", "design", "FIT.toml");
    require(args, "output", "design", "-o DIR");
    require(args, "candidate", "design", "--candidate KEY=lo:hi:step");
    std::vector<CandidateGrid> grids;
    for (const std::string& spec : values_of(args, "candidate")) grids.push_back(parse_candidate_grid(spec));
    DesignOptions options;
    options.count = args["count"].as<int>();
    if (options.count < 1) throw UsageError("--count: expected an integer >= 1, got " + std::to_string(options.count));
    options.threads = args["threads"].as<int>();
    if (options.threads < 0)
      throw UsageError("--threads: expected an integer >= 0, got " + std::to_string(options.threads));
    const int samples = args["posterior-samples"].as<int>();
    if (samples < 1 || samples > 100000)
      throw UsageError("--posterior-samples: expected an integer from 1 to 100000, got " + std::to_string(samples));
    options.quiet = args.count("quiet") > 0;
    const std::filesystem::path directory = args["output"].as<std::string>();
    const bool force = args.count("force") > 0;
    refuse_other_command_outputs(directory, "design", force);
    for (const char* name : {"design.json", "design.csv", "report.md", "plots/predicted_se.png"})
      refuse_overwrite(directory / name, force, kOverwriteResult);
    require_creatable_directory(directory);
    std::optional<std::filesystem::path> posterior;
    if (args.count("posterior")) posterior = args["posterior"].as<std::string>();

    FitSpec spec = read_fit_spec(args["fit"].as<std::string>());
    for (FitCaseSpec& c : spec.cases)
      for (const std::string& assignment : values_of(args, "set")) c.overrides.push_back(assignment);
    const DesignStudy study = ancfit::run_design(spec, grids, posterior, samples, options);
    write_design(study, directory, args.count("no-plots") == 0);

    std::printf("design '%s': %zu candidate runs, %s\n", study.name.c_str(), study.candidates.size(),
                study.method == "linearized"
                    ? "linearized at the estimate"
                    : ("averaged over " + std::to_string(study.samples.size()) + " posterior samples").c_str());
    for (const std::string& line : study.adequacy.statements) std::printf("  %s\n", line.c_str());
    std::printf("  now:");
    for (std::size_t j = 0; j < study.labels.size(); ++j)
      std::printf("  %s SE %.3g", study.labels[j].c_str(), study.current.std_error(j));
    std::printf("\n");
    for (std::size_t i = 0; i < study.greedy.size(); ++i) {
      const GreedyStep& g = study.greedy[i];
      std::printf("  pick %zu: %s:", i + 1, study.candidates[g.candidate].label.c_str());
      for (Eigen::Index j = 0; j < g.uncertainty.std_error.size(); ++j)
        std::printf("  SE %.3g", g.uncertainty.std_error(j));
      std::printf("  (log det %.6g)\n", g.uncertainty.log_det);
    }
    for (const std::string& note : study.notes) std::printf("  - %s\n", note.c_str());
    std::printf("report: %s\n", (directory / "report.md").string().c_str());
    return kExitOk;
  });
}

}  // namespace ancfit::cli

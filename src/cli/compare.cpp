// `ancfit compare FIT.toml --law hookean,neo-hookean,mooney-rivlin -o DIR [--force] [--quiet] [--set ...]`
// `ancfit compare FIT.toml --variant OTHER.toml [--variant ...] -o DIR [...]`
//
// The fit of FIT.toml once per law, or FIT.toml and each variant fit file;
// DIR/comparison.json and DIR/comparison.md (law_comparison.hpp,
// variant_comparison.hpp, docs/calibration.md "Comparing material laws" and
// "When the model is wrong").
#include <cstdio>
#include <filesystem>

#include "ancfit/problem/fit_spec.hpp"
#include "ancfit/fit/law_comparison.hpp"
#include "ancfit/fit/variant_comparison.hpp"
#include "commands.hpp"
#include "common.hpp"

namespace ancfit::cli {

namespace {

boost::program_options::options_description compare_options() {
  namespace po = boost::program_options;
  po::options_description visible(
      "Usage: ancfit compare FIT.toml --law LIST -o DIR [options]\n"
      "       ancfit compare FIT.toml --variant OTHER.toml [--variant ...] -o DIR [options]\n"
      "Which material law the data support: fits FIT.toml once per law of LIST (hookean,\n"
      "neo-hookean, mooney-rivlin; comma separated) with the same data and free parameters,\n"
      "each law from the same small-strain material, and writes DIR/comparison.json and\n"
      "DIR/comparison.md: SSR, AIC, AICc, BIC, Akaike weights, the likelihood-ratio test of\n"
      "neo-hookean inside mooney-rivlin, and which law the data prefer.  With --variant:\n"
      "FIT.toml and each variant (the same cases and data, other free parameters or scopes)\n"
      "fitted and compared the same way, with the likelihood-ratio test of every nested pair\n"
      "(shared against per-case, a parameter fixed against freed) and each fit's lack of fit.\n\nOptions");
  add_help_option(visible);
  visible.add_options()(
      "law", po::value<std::string>()->value_name("LIST")->default_value("hookean,neo-hookean,mooney-rivlin"),
      "the laws to compare")("variant", po::value<std::vector<std::string>>()->value_name("OTHER.toml"),
                             "a variant fit file to compare with FIT.toml (repeatable; instead of --law)")(
      "output,o", po::value<std::string>()->value_name("DIR"), "result directory (required)")(
      "force", "overwrite an existing comparison in DIR")("quiet,q", "no progress on stderr");
  add_set_option(visible, "override a key of every case of the fit (repeatable)");
  return visible;
}

}  // namespace

int run_compare(int argc, char** argv) {
  namespace po = boost::program_options;
  return run_guarded("compare", [&] {
    const po::options_description visible = compare_options();
    const auto parsed = parse_command_line(argc, argv, visible, "fit");
    if (!parsed) return kExitOk;
    const po::variables_map& args = *parsed;
    require(args, "fit", "compare", "FIT.toml");
    require(args, "output", "compare", "-o DIR");
    const std::filesystem::path directory = args["output"].as<std::string>();
    const bool force = args.count("force") > 0;
    refuse_overwrite(directory / "comparison.json", force, kOverwriteResult);
    refuse_overwrite(directory / "comparison.md", force, kOverwriteResult);
    require_creatable_directory(directory);
    FitSpec spec = read_fit_spec(args["fit"].as<std::string>());
    for (FitCaseSpec& c : spec.cases)
      for (const std::string& assignment : values_of(args, "set")) c.overrides.push_back(assignment);
    LawComparisonOptions options;
    options.quiet = args.count("quiet") > 0;
    if (args.count("variant")) {
      if (!args["law"].defaulted()) throw UsageError("compare: --law and --variant compare different things; give one");
      std::vector<FitSpec> specs = {spec};
      for (const std::string& file : args["variant"].as<std::vector<std::string>>()) {
        specs.push_back(read_fit_spec(file));
        for (FitCaseSpec& c : specs.back().cases)
          for (const std::string& assignment : values_of(args, "set")) c.overrides.push_back(assignment);
      }
      const VariantComparison comparison = compare_variants(specs, options);
      write_variant_comparison(comparison, directory);
      std::printf("compare '%s': %zu variants, %d data (sigma %s)\n", spec.name.c_str(), comparison.variants.size(),
                  comparison.n, comparison.sigma_given ? "given" : "estimated");
      std::printf("  %-24s %3s %14s %14s %9s %8s  %s\n", "variant", "k", "SSR", "AICc", "dAICc", "weight",
                  "lack of fit");
      for (const VariantFit& f : comparison.variants)
        std::printf("  %-24s %3d %14.8g %14.8g %9.3g %8.3g  %s%s\n", f.name.c_str(), f.criteria.k, f.ssr,
                    f.criteria.aicc, f.delta_aicc, f.akaike_weight, f.adequacy.adequate ? "none" : "INADEQUATE",
                    f.converged ? "" : "  NOT converged");
      for (const NestedVariantTest& t : comparison.tests)
        std::printf("  LRT %s inside %s: statistic %.4g on %d dof, p = %.3g\n",
                    comparison.variants[t.smaller].name.c_str(), comparison.variants[t.larger].name.c_str(),
                    t.statistic, t.df, t.p_value);
      std::printf("  %s\n", comparison.verdict.c_str());
      for (const std::string& note : comparison.notes) std::printf("  - %s\n", note.c_str());
      std::printf("report: %s\n", (directory / "comparison.md").string().c_str());
      return kExitOk;
    }
    const std::vector<MaterialModel> laws = parse_law_list(args["law"].as<std::string>());
    const LawComparison comparison = compare_laws(spec, laws, options);
    write_comparison(comparison, directory);

    std::printf("compare '%s': %d data (sigma %s)\n", spec.name.c_str(), comparison.n,
                comparison.sigma_given ? "given" : "estimated");
    std::printf("  %-14s %3s %14s %14s %14s %14s %9s %8s\n", "law", "k", "SSR", "AIC", "AICc", "BIC", "dAICc",
                "weight");
    for (const LawFit& f : comparison.laws)
      std::printf("  %-14s %3d %14.8g %14.8g %14.8g %14.8g %9.3g %8.3g%s\n", to_string(f.law), f.criteria.k, f.ssr,
                  f.criteria.aic, f.criteria.aicc, f.criteria.bic, f.delta_aicc, f.akaike_weight,
                  f.converged ? "" : "  NOT converged");
    for (const LikelihoodRatioTest& t : comparison.tests)
      std::printf("  LRT %s inside %s: statistic %.4g, p = %.3g (%s)\n", to_string(t.smaller), to_string(t.larger),
                  t.statistic, t.p_value, t.reference.c_str());
    for (const LawFit& f : comparison.laws)
      if (!f.adequacy.adequate)
        std::printf("  lack of fit with %s (family p = %.2g): the model misses a systematic effect\n", to_string(f.law),
                    f.adequacy.family_p_value);
    std::printf("  %s\n", comparison.verdict.c_str());
    for (const std::string& note : comparison.notes) std::printf("  - %s\n", note.c_str());
    std::printf("report: %s\n", (directory / "comparison.md").string().c_str());
    return kExitOk;
  });
}

}  // namespace ancfit::cli

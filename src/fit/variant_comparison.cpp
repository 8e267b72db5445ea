// Model variants compared (include/ancfit/fit/variant_comparison.hpp).
#include "ancfit/fit/variant_comparison.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>

#include "ancfit/general/atomic_file.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/format.hpp"

namespace ancfit {
namespace {

std::string fmt(double v, int digits = 6) { return format_significant(v, digits); }

// The same data: cases in the same order with the same case files, data
// files and weights.
void require_same_data(const FitSpec& base, const FitSpec& variant) {
  const auto differ = [&](const std::string& what) {
    throw InputError(variant.source.string() + ": " + what + " than " + base.source.string() +
                     " (expected a variant with the same cases, data files and weights: only the free "
                     "parameters and their scopes may differ)");
  };
  if (variant.cases.size() != base.cases.size())
    differ("has " + std::to_string(variant.cases.size()) + " cases, other");
  for (std::size_t k = 0; k < base.cases.size(); ++k) {
    if (variant.cases[k].data != base.cases[k].data)
      differ("case." + std::to_string(k) + ".data is " + variant.cases[k].data.string() + ", another file");
    if (variant.cases[k].file != base.cases[k].file)
      differ("case." + std::to_string(k) + ".file is " + variant.cases[k].file.string() + ", another case");
    if (variant.cases[k].weight != base.cases[k].weight)
      differ("case." + std::to_string(k) + ".weight is " + fmt(variant.cases[k].weight) + ", another weight");
    if (variant.cases[k].overrides != base.cases[k].overrides)
      differ("case." + std::to_string(k) + ".set differs, another case");
  }
  if (variant.material_tests.size() != base.material_tests.size()) differ("has other [[material_test]] tables");
  for (std::size_t t = 0; t < base.material_tests.size(); ++t)
    if (variant.material_tests[t].data != base.material_tests[t].data ||
        variant.material_tests[t].weight != base.material_tests[t].weight)
      differ("material_test." + std::to_string(t) + " has another file or weight");
  if (variant.solver.match != base.solver.match) differ("matches the markers otherwise (solver.match)");
}

// What `larger` frees beyond `smaller` when `smaller` is nested in it
// (header); empty when it is not.
// Two discrepancy models alike (none, or the same settings).
bool same_discrepancy(const FitDiscrepancySpec& a, const FitDiscrepancySpec& b) {
  if (a.model != b.model) return false;
  if (a.model == DiscrepancyModel::None) return true;
  return a.kernel == b.kernel && a.amplitude == b.amplitude && a.length_scale == b.length_scale &&
         a.case_correlation == b.case_correlation && a.estimate_case_correlation == b.estimate_case_correlation &&
         a.max_amplitude == b.max_amplitude && a.length_scale_lower == b.length_scale_lower &&
         a.length_scale_upper == b.length_scale_upper;
}

std::vector<std::string> nesting(const FitSpec& smaller, const FitSpec& larger, int k_smaller, int k_larger) {
  if (k_larger <= k_smaller) return {};
  // A discrepancy's amplitude 0 is on the boundary of its range, and other
  // settings are other likelihoods: only variants alike in it nest here.
  if (!same_discrepancy(smaller.discrepancy, larger.discrepancy)) return {};
  std::map<std::string, ParameterScope> big;
  for (const FitParameterSpec& p : larger.parameters) big[p.name] = p.scope;
  std::vector<std::string> extra;
  for (const FitParameterSpec& p : smaller.parameters) {
    const auto it = big.find(p.name);
    if (it == big.end()) return {};
    if (p.scope == ParameterScope::PerCase && it->second == ParameterScope::Shared) return {};
    if (p.scope == ParameterScope::Shared && it->second == ParameterScope::PerCase)
      extra.push_back(p.name + " per case");
    big.erase(it);
  }
  for (const auto& [name, scope] : big) extra.push_back(name + (scope == ParameterScope::PerCase ? " (per case)" : ""));
  return extra;
}

std::string list_text(const std::vector<std::string>& items) {
  std::string text;
  for (std::size_t i = 0; i < items.size(); ++i)
    text += (i == 0 ? "" : i + 1 == items.size() ? " and " : ", ") + items[i];
  return text;
}

}  // namespace

VariantComparison compare_variants(const std::vector<FitSpec>& specs, const LawComparisonOptions& options) {
  if (specs.size() < 2) throw InputError("compare --variant: expected at least one variant beside the fit file");
  VariantComparison c;
  c.name = specs.front().name;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const FitSpec& spec = specs[i];
    if (spec.solver.loss != RobustLoss::None)
      throw InputError(spec.source.string() + ": solver.loss = \"" + to_string(spec.solver.loss) +
                       "\": the comparison uses the Gaussian likelihood; use loss = \"none\"");
    if (i > 0) require_same_data(specs.front(), spec);
    const auto started = std::chrono::steady_clock::now();
    if (!options.quiet)
      std::cerr << "compare: variant " << i + 1 << "/" << specs.size() << ": " << spec.source.filename().string()
                << "\n";
    const FitProblem problem(spec);
    FitOptions fit_options;
    fit_options.quiet = options.quiet;
    const FitResult result = run_fit(problem, fit_options);
    VariantFit f;
    f.name = spec.source.stem().string();
    for (int repeat = 2; std::any_of(c.variants.begin(), c.variants.end(),
                                     [&](const VariantFit& other) { return other.name == f.name; });
         ++repeat)
      f.name = spec.source.stem().string() + "-" + std::to_string(repeat);
    f.file = spec.source;
    fill_compared_fit(problem, result, f);
    f.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    c.sigma_given = problem.sigma_given();
    c.n = problem.num_residuals();
    if (!options.quiet)
      std::cerr << "compare: " << f.name << ": SSR " << fmt(f.ssr) << ", AICc " << fmt(f.criteria.aicc, 8)
                << (f.converged ? "" : " (NOT converged)") << ", " << fmt(f.wall_time_s, 3) << " s\n";
    if (!f.converged) c.notes.push_back("the fit of " + spec.source.string() + " did not converge");
    c.variants.push_back(std::move(f));
  }
  summarize_variants(c, specs);
  return c;
}

void summarize_variants(VariantComparison& c, const std::vector<FitSpec>& specs) {
  const int m = static_cast<int>(c.variants.size());
  std::vector<double> aicc;
  for (const VariantFit& f : c.variants) aicc.push_back(f.criteria.aicc);
  const std::vector<double> w = akaike_weights(aicc);
  c.best = static_cast<int>(std::min_element(aicc.begin(), aicc.end()) - aicc.begin());
  c.runner_up = -1;
  for (int i = 0; i < m; ++i) {
    c.variants[i].akaike_weight = w[i];
    c.variants[i].delta_aicc = aicc[i] - aicc[c.best];
    if (i != c.best && (c.runner_up < 0 || aicc[i] < aicc[c.runner_up])) c.runner_up = i;
  }
  c.aicc_gap = c.runner_up >= 0 ? aicc[c.runner_up] - aicc[c.best] : 0.0;
  c.deviance_gap = c.runner_up >= 0 ? std::abs(c.variants[c.runner_up].criteria.minus_two_log_likelihood -
                                               c.variants[c.best].criteria.minus_two_log_likelihood)
                                    : 0.0;
  c.preference = preference_of(c.aicc_gap, c.deviance_gap);

  c.tests.clear();
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < m; ++b) {
      if (a == b) continue;
      const int ka = c.variants[a].criteria.k, kb = c.variants[b].criteria.k;
      const std::vector<std::string> extra = nesting(specs[a], specs[b], ka, kb);
      if (extra.empty()) continue;
      NestedVariantTest t;
      t.smaller = a;
      t.larger = b;
      t.df = kb - ka;
      t.extra = extra;
      const double difference =
          c.variants[a].criteria.minus_two_log_likelihood - c.variants[b].criteria.minus_two_log_likelihood;
      t.statistic = std::max(0.0, difference);
      t.p_value = chi_square_upper_tail(t.statistic, t.df);
      // Below 0.1 in -2 log L: the optimizer's stopping tolerance, not a local optimum.
      if (difference < -0.1)
        c.notes.push_back(c.variants[b].name + " ended " + fmt(-difference, 3) + " worse in -2 log L than " +
                          c.variants[a].name + ", which it contains: " +
                          (specs[a].discrepancy.model == DiscrepancyModel::GaussianProcess
                               ? "with a discrepancy its settings are restricted-likelihood estimates, not the "
                                 "likelihood's maximum, so the test is approximate"
                               : "a local optimum") +
                          "; the statistic is taken as 0");
      c.tests.push_back(t);
    }

  for (int a = 1; a < m; ++a)
    if (!same_discrepancy(specs[0].discrepancy, specs[a].discrepancy)) {
      c.notes.push_back(
          "the variants' [discrepancy] tables differ: those pairs are compared by AICc alone (no "
          "likelihood-ratio test: a discrepancy's amplitude 0 lies on the boundary of its range)");
      break;
    }
  std::ostringstream s;
  const VariantFit& best = c.variants[c.best];
  if (c.preference == Preference::Indistinguishable)
    s << "The data cannot tell the variants apart: the best two (" << best.name << ", "
      << (c.runner_up >= 0 ? c.variants[c.runner_up].name : "-") << ") differ by " << fmt(c.deviance_gap, 3)
      << " in -2 log L and " << fmt(c.aicc_gap, 3) << " in AICc.";
  else
    s << "The data prefer " << best.name << " (" << to_string(c.preference) << ": AICc " << fmt(c.aicc_gap, 3)
      << " below " << c.variants[c.runner_up].name << ", the next best; Akaike weight " << fmt(best.akaike_weight, 3)
      << ").";
  for (const NestedVariantTest& t : c.tests) {
    s << " " << c.variants[t.smaller].name << " inside " << c.variants[t.larger].name << " (which frees "
      << list_text(t.extra) << "): likelihood ratio " << fmt(t.statistic, 4) << " on " << t.df
      << " dof, p = " << fmt(t.p_value, 3)
      << (t.p_value < 0.01 ? ", so the data need the extra freedom" : ", no evidence that the data need it") << ".";
  }
  if (!best.adequacy.adequate)
    s << " Even the preferred variant shows lack of fit (family p = " << fmt(best.adequacy.family_p_value, 2)
      << "): its intervals are too narrow.";
  c.verdict = s.str();
}

nlohmann::json variant_comparison_json(const VariantComparison& c) {
  nlohmann::json variants = nlohmann::json::array();
  for (const VariantFit& f : c.variants) {
    nlohmann::json entry = compared_fit_json(f);
    entry["name"] = f.name;
    entry["file"] = f.file.string();
    variants.push_back(entry);
  }
  nlohmann::json tests = nlohmann::json::array();
  for (const NestedVariantTest& t : c.tests)
    tests.push_back({{"smaller", c.variants[t.smaller].name},
                     {"larger", c.variants[t.larger].name},
                     {"extra", t.extra},
                     {"df", t.df},
                     {"statistic", t.statistic},
                     {"p_value", t.p_value},
                     {"reference", "chi2 with df = k_larger - k_smaller (Wilks 1938)"}});
  return {{"name", c.name},
          {"kind", "variants"},
          {"sigma_convention", c.sigma_given ? "given" : "estimated"},
          {"n", c.n},
          {"weights_from", "aicc"},
          {"variants", variants},
          {"likelihood_ratio_tests", tests},
          {"best", c.variants[c.best].name},
          {"runner_up", c.runner_up >= 0 ? nlohmann::json(c.variants[c.runner_up].name) : nlohmann::json()},
          {"aicc_gap", c.aicc_gap},
          {"deviance_gap_best_two", c.deviance_gap},
          {"preference", to_string(c.preference)},
          {"verdict", c.verdict},
          {"notes", c.notes}};
}

std::string variant_comparison_markdown(const VariantComparison& c) {
  std::ostringstream md;
  md << "# Model variants compared: " << c.name << "\n\n"
     << c.n << " data, sigma " << (c.sigma_given ? "given" : "estimated (k counts it)")
     << "; Akaike weights from AICc.\n\n"
     << "| variant | k | SSR | -2 log L | AICc | BIC | dAICc | weight | lack of fit | converged |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const VariantFit& f : c.variants)
    md << "| " << f.name << " | " << f.criteria.k << " | " << fmt(f.ssr, 8) << " | "
       << fmt(f.criteria.minus_two_log_likelihood, 8) << " | " << fmt(f.criteria.aicc, 8) << " | "
       << fmt(f.criteria.bic, 8) << " | " << fmt(f.delta_aicc, 3) << " | " << fmt(f.akaike_weight, 3) << " | "
       << (f.adequacy.adequate ? "none detected" : "**inadequate** (p = " + fmt(f.adequacy.family_p_value, 2) + ")")
       << " | " << (f.converged ? "yes" : "NO") << " |\n";
  md << "\n## Estimates\n\n";
  for (const VariantFit& f : c.variants)
    md << "- " << f.name << " (`" << f.file.filename().string() << "`):" << compared_fit_estimates(f) << "\n";
  if (!c.tests.empty()) {
    md << "\n## Likelihood-ratio tests of nested variants\n\n";
    for (const NestedVariantTest& t : c.tests)
      md << "- " << c.variants[t.smaller].name << " inside " << c.variants[t.larger].name << " (frees "
         << list_text(t.extra) << "): statistic " << fmt(t.statistic, 4) << " on " << t.df
         << " dof, p = " << fmt(t.p_value, 3) << "\n";
  }
  md << "\n## Verdict\n\n" << c.verdict << "\n";
  if (!c.notes.empty()) {
    md << "\n## Notes\n\n";
    for (const std::string& n : c.notes) md << "- " << n << "\n";
  }
  return md.str();
}

void write_variant_comparison(const VariantComparison& c, const std::filesystem::path& directory) {
  std::error_code error;
  std::filesystem::create_directories(directory, error);
  if (error) throw InputError(directory.string() + ": cannot create (" + error.message() + ")");
  write_file_atomically(directory / "comparison.json", variant_comparison_json(c).dump(2) + "\n");
  write_file_atomically(directory / "comparison.md", variant_comparison_markdown(c));
}

}  // namespace ancfit

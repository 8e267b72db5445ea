// Model variants compared (`ancfit compare FIT.toml --variant OTHER.toml
// ...`, docs/calibration.md "When the model is wrong"): fit files with the
// same cases and data but other free parameters or scopes (is fy_scale the
// same at every rpm?), each fitted, then SSR, AIC, AICc, BIC, Akaike weights,
// the lack of fit of each, and for every nested pair the likelihood-ratio
// test.  The likelihood, the criteria and the strength of a preference are
// the law comparison's (law_comparison.hpp).
//
// Nesting: variant A is nested in B when every free parameter of A is free
// in B with the same scope, or shared in A and per-case in B, and B frees
// more.  Then A is B with the extra freedom fixed (a per-case parameter
// made equal over the cases, a parameter fixed at its case value), an
// interior restriction, and 2 (log L_B - log L_A) ~ chi2 with df = k_B - k_A
// under A (Wilks), provided the value A fixes lies inside B's bounds (not
// checked here: the user's to see).  Only variants with the same
// [discrepancy] table nest; with a discrepancy its settings are REML
// estimates and the test is approximate.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ancfit/problem/adequacy.hpp"
#include "ancfit/fit/fit_solve.hpp"
#include "ancfit/problem/fit_spec.hpp"
#include "ancfit/fit/law_comparison.hpp"

namespace ancfit {

struct VariantFit : ComparedFit {
  std::string name;  // the fit file's stem (unique: "-2", "-3" after repeats)
  std::filesystem::path file;
};

struct NestedVariantTest {
  int smaller = 0, larger = 0;  // indices into variants
  int df = 0;
  std::vector<std::string> extra;  // what the larger frees: "hydro.fy_scale per case", "hydro.fx_scale"
  double statistic = 0.0, p_value = 1.0;
};

struct VariantComparison {
  std::string name;
  bool sigma_given = true;
  int n = 0;
  std::vector<VariantFit> variants;  // the fit file first, then the --variant files in order
  std::vector<NestedVariantTest> tests;
  int best = 0, runner_up = -1;
  double aicc_gap = 0.0, deviance_gap = 0.0;
  Preference preference = Preference::Indistinguishable;
  std::string verdict;
  std::vector<std::string> notes;
};

// Throws InputError when a variant fits other data (other cases, data files
// or weights) or has a robust loss.
VariantComparison compare_variants(const std::vector<FitSpec>& specs, const LawComparisonOptions& options = {});

// The criteria, weights, nested tests and verdict from the fits alone.
void summarize_variants(VariantComparison& comparison, const std::vector<FitSpec>& specs);

nlohmann::json variant_comparison_json(const VariantComparison& comparison);
std::string variant_comparison_markdown(const VariantComparison& comparison);
void write_variant_comparison(const VariantComparison& comparison, const std::filesystem::path& directory);

}  // namespace ancfit

// Model variants compared (issue 21, item 4): information criteria and the
// likelihood-ratio test of nested variants, over replicates of a
// misspecified and of a correctly specified twin, and through the binary.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <fstream>

#include "ancfit/fit/variant_comparison.hpp"
#include "run_ancfit.hpp"
#include "twin_runs.hpp"

using namespace ancfit;

namespace {

struct Replicate {
  double weight_of_per_case = 0.0, shared_vs_per_case_p = 1.0;
  bool base_adequate = true, per_case_adequate = true;
};

// base (shared fy_scale) against per-case fy_scale with hydro.fx_scale free.
Replicate compare_replicate(const test::TwinRuns& twins, const test::TempDir& dir, unsigned seed) {
  const auto data = twins.write(dir, seed);
  const auto base = test::write_twin_fit(dir, "shared.toml", twins.truth(), data, test::demo_parameters());
  const auto larger =
      test::write_twin_fit(dir, "per_case.toml", twins.truth(), data, test::per_case_lift_with_drag_parameters());
  LawComparisonOptions options;
  options.quiet = true;
  const VariantComparison c = compare_variants({read_fit_spec(base), read_fit_spec(larger)}, options);
  REQUIRE(c.variants.size() == 2);
  REQUIRE(c.tests.size() == 1);
  CHECK(c.tests[0].smaller == 0);
  CHECK(c.tests[0].larger == 1);
  CHECK(c.tests[0].df == 3);  // two more lift factors and the drag factor
  Replicate r;
  r.weight_of_per_case = c.variants[1].akaike_weight;
  r.shared_vs_per_case_p = c.tests[0].p_value;
  r.base_adequate = c.variants[0].adequacy.adequate;
  r.per_case_adequate = c.variants[1].adequacy.adequate;
  return r;
}

}  // namespace

TEST_CASE("compare --variant prefers per-case lift with free drag on the misspecified twin",
          "[variants][twin][slow][unsanitized]") {
  const test::TwinRuns twins(test::misspecified_truth());
  test::TempDir dir;
  int preferred = 0, rejected = 0, larger_adequate = 0;
  double smallest_weight = 1.0, largest_p = 0.0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const Replicate r = compare_replicate(twins, dir, 300 + seed);
    preferred += r.weight_of_per_case > 0.9;
    rejected += r.shared_vs_per_case_p < 1e-3;
    larger_adequate += r.per_case_adequate;
    smallest_weight = std::min(smallest_weight, r.weight_of_per_case);
    largest_p = std::max(largest_p, r.shared_vs_per_case_p);
  }
  WARN("per-case + fx preferred (weight > 0.9) in "
       << preferred << " of 20 (smallest weight " << smallest_weight << "); shared rejected (p < 1e-3) in " << rejected
       << " (largest p " << largest_p << "); the larger variant adequate in " << larger_adequate);
  CHECK(preferred == 20);
  CHECK(rejected == 20);
  // The variant that holds the truth's physics passes the lack-of-fit test
  // about as often as an exact model does (level 1e-3).
  CHECK(larger_adequate >= 19);
}

TEST_CASE("compare --variant does not reject the shared lift on a correctly specified twin",
          "[variants][twin][slow][unsanitized]") {
  const test::TwinRuns twins(test::exact_truth());
  test::TempDir dir;
  const int replicates = 40;
  int not_rejected = 0;
  for (unsigned seed = 1; seed <= replicates; ++seed)
    not_rejected += compare_replicate(twins, dir, 500 + seed).shared_vs_per_case_p > 0.01;
  WARN("shared lift not rejected (p > 0.01) in " << not_rejected << " of " << replicates);
  CHECK(not_rejected >= 0.9 * replicates);
}

TEST_CASE("ancfit compare --variant writes the comparison and refuses a variant over other data", "[variants][cli]") {
  const test::TwinRuns twins(test::misspecified_truth());
  test::TempDir dir;
  const auto data = twins.write(dir, 41);
  const auto base = test::write_twin_fit(dir, "shared.toml", twins.truth(), data, test::demo_parameters());
  const auto larger =
      test::write_twin_fit(dir, "per_case.toml", twins.truth(), data, test::per_case_lift_with_drag_parameters());
  const auto out = dir.path() / "out";
  const std::string arguments = "compare " + test::shell_quoted(base.string()) + " --variant " +
                                test::shell_quoted(larger.string()) + " -o " + test::shell_quoted(out.string()) +
                                " --quiet";
  const test::Run run = test::run_ancfit(dir, arguments);
  INFO(run.out << run.err);
  REQUIRE(run.status == 0);
  std::ifstream in(out / "comparison.json");
  const nlohmann::json c = nlohmann::json::parse(in);
  CHECK(c["kind"] == "variants");
  CHECK(c["best"] == "per_case");
  REQUIRE(c["variants"].size() == 2);
  CHECK(c["variants"][0]["adequacy"]["verdict"] == "inadequate");
  CHECK(c["variants"][1]["k"] == 6);
  CHECK(c["likelihood_ratio_tests"][0]["df"] == 3);
  CHECK(c["likelihood_ratio_tests"][0]["p_value"].get<double>() < 1e-3);
  CHECK_THAT(run.out, Catch::Contains("LRT shared inside per_case"));
  CHECK_THAT(test::read_text(out / "comparison.md"), Catch::Contains("the data need the extra freedom"));

  // A second run without --force is refused; --law and --variant together too.
  const test::Run again = test::run_ancfit(dir, arguments);
  CHECK(again.status == 2);
  CHECK_THAT(again.err, Catch::Contains("--force"));
  const test::Run both = test::run_ancfit(dir, arguments + " --force --law neo-hookean,mooney-rivlin");
  CHECK(both.status == 2);
  CHECK_THAT(both.err, Catch::Contains("--law and --variant"));

  // A variant over another run is not a variant.
  const auto other = twins.write(dir, 42);
  const auto elsewhere = test::write_twin_fit(dir, "elsewhere.toml", twins.truth(), other, test::demo_parameters());
  const test::Run refused = test::run_ancfit(
      dir, "compare " + test::shell_quoted(base.string()) + " --variant " + test::shell_quoted(elsewhere.string()) +
               " -o " + test::shell_quoted((dir.path() / "refused").string()) + " --quiet");
  CHECK(refused.status == 2);
  CHECK_THAT(refused.err, Catch::Contains(elsewhere.string()) && Catch::Contains("another file") &&
                              Catch::Contains("the same cases, data files and weights"));
}

TEST_CASE("variants nest by their free parameters and scopes, and only with the same discrepancy", "[variants]") {
  const auto spec = [](std::vector<std::pair<std::string, ParameterScope>> parameters, bool gp) {
    FitSpec s;
    for (const auto& [name, scope] : parameters) {
      FitParameterSpec p;
      p.name = name;
      p.scope = scope;
      s.parameters.push_back(p);
    }
    if (gp) s.discrepancy.model = DiscrepancyModel::GaussianProcess;
    return s;
  };
  const auto shared = ParameterScope::Shared, per_case = ParameterScope::PerCase;
  const std::vector<FitSpec> specs = {
      spec({{"hydro.fy_scale", shared}, {"damping.ratio", shared}}, false),
      spec({{"hydro.fy_scale", per_case}, {"damping.ratio", shared}}, false),
      spec({{"hydro.fy_scale", shared}, {"damping.ratio", shared}}, true),
      spec({{"hydro.fy_scale", per_case}, {"damping.ratio", shared}, {"hydro.fx_scale", shared}}, true),
      spec({{"hydro.fy_scale", shared}, {"hydro.fx_scale", shared}}, false)};
  // -2 log L and k (parameters; the discrepancies count their two estimated hyperparameters).
  const double deviance[] = {100.0, 90.0, 95.0, 80.0, 99.0};
  const int k[] = {2, 4, 4, 7, 2};
  VariantComparison c;
  for (int i = 0; i < 5; ++i) {
    VariantFit f;
    f.name = "v" + std::to_string(i);
    f.criteria = information_criteria(deviance[i], 174, k[i], true, 0.0);
    c.variants.push_back(f);
  }
  summarize_variants(c, specs);
  std::vector<std::pair<int, int>> pairs;
  for (const NestedVariantTest& t : c.tests) pairs.push_back({t.smaller, t.larger});
  // v0 in v1 (fy per case: df 2), v2 in v3 (fy per case, fx: df 3); nothing
  // across a discrepancy, nothing between v0 and v4 (damping.ratio against
  // fx_scale: neither contains the other).
  CHECK(pairs == std::vector<std::pair<int, int>>{{0, 1}, {2, 3}});
  REQUIRE(c.tests.size() == 2);
  CHECK(c.tests[0].df == 2);
  CHECK(c.tests[0].statistic == Approx(10.0));
  CHECK(c.tests[0].p_value == Approx(std::exp(-5.0)).epsilon(1e-12));  // chi2_2 tail: exp(-t/2)
  CHECK(c.tests[1].df == 3);
  CHECK(c.tests[1].extra == std::vector<std::string>{"hydro.fy_scale per case", "hydro.fx_scale"});
  CHECK_THAT(c.notes.front(), Catch::Contains("compared by AICc alone"));
}

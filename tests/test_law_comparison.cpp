// Which material law the data support (`ancfit compare`, law_comparison.hpp,
// issue 11 part 2): the information criteria against a hand-computed
// regression, the boundary likelihood-ratio test against chi-square table
// values, a large-strain twin that must find its law, tank strains that must
// not, and the command end to end.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "fixtures.hpp"
#include "ancfit/case/case_io.hpp"
#include "ancfit/case/parameters.hpp"
#include "ancfit/problem/synthetic.hpp"
#include "ancfit/data/tank_data.hpp"
#include "ancfit/fem/material.hpp"
#include "ancfit/problem/fit_spec.hpp"
#include "ancfit/fit/law_comparison.hpp"
#include "run_ancfit.hpp"
#include "support.hpp"
#include "temp_dir.hpp"
#include "twin_runs.hpp"

using namespace ancfit;

namespace {

using ancfit::test::kSource;

// Tank strains (~1e-3): the 250 rpm tank case on 10 elements, synthesized on
// 80, 1.5 mm noise; `parameters` the [[parameter]] tables.
std::filesystem::path tank_twin(const test::TempDir& dir, const std::string& parameters) {
  const std::string file = kSource + "/experiments/osaka/table52_250rpm.toml";
  const std::vector<std::string> truth = {"hydro.fy_scale=1.75", "damping.ratio=0.02",
                                          "bottom_reaction.nr_percent=22.5"};
  std::vector<std::string> on_fit_mesh = truth;
  on_fit_mesh.push_back("mesh.elements=10");
  const TankRun run = test::synthesize_twin(read_case(file, on_fit_mesh), 0.0015, 7, on_fit_mesh);
  write_tank_run(run, dir.path() / "run.csv");
  std::ostringstream text;
  text << "name = \"tank-twin\"\n[[case]]\nfile = \"" << file << "\"\ndata = \"" << (dir.path() / "run.csv").string()
       << "\"\nset = [";
  for (const auto& s : truth) text << "\"" << s << "\", ";
  text << "\"mesh.elements=10\"]\n" << parameters;
  return dir.write("fit.toml", text.str());
}

const std::string kFyScale = "[[parameter]]\nname = \"hydro.fy_scale\"\ninitial = 1.5\nlower = 0.5\nupper = 3.0\n";

}  // namespace

TEST_CASE("law comparison: information criteria of nested regressions computed by hand", "[compare][unit]") {
  // y at x = 0..7; model 1 the mean (1 parameter), model 2 a line (2).
  const std::vector<double> x = {0, 1, 2, 3, 4, 5, 6, 7}, y = {1.2, 1.9, 3.2, 3.8, 5.1, 6.2, 6.8, 8.1};
  const int n = 8;
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  for (int i = 0; i < n; ++i) sx += x[i], sy += y[i], sxx += x[i] * x[i], sxy += x[i] * y[i], syy += y[i] * y[i];
  const double ssr1 = syy - sy * sy / n;                                            // about the mean
  const double ssr2 = ssr1 - std::pow(sxy - sx * sy / n, 2) / (sxx - sx * sx / n);  // about the line

  SECTION("sigma estimated: profile likelihood, k counts sigma") {
    const InformationCriteria c1 = information_criteria(ssr1, n, 1, false);
    const InformationCriteria c2 = information_criteria(ssr2, n, 2, false);
    const double m2ll1 = n * std::log(2 * std::numbers::pi * ssr1 / n) + n;
    const double m2ll2 = n * std::log(2 * std::numbers::pi * ssr2 / n) + n;
    CHECK(c1.k == 2);
    CHECK(c2.k == 3);
    CHECK(c1.minus_two_log_likelihood == Approx(m2ll1).epsilon(1e-13));
    CHECK(c2.aic == Approx(m2ll2 + 6).epsilon(1e-13));
    CHECK(c2.aicc == Approx(m2ll2 + 6 + 2.0 * 3 * 4 / (8 - 3 - 1)).epsilon(1e-13));
    CHECK(c1.bic == Approx(m2ll1 + 2 * std::log(8.0)).epsilon(1e-13));
    // The line is overwhelmingly better than the mean.
    const std::vector<double> w = akaike_weights({c1.aicc, c2.aicc});
    CHECK(w[0] + w[1] == Approx(1.0));
    CHECK(w[0] / w[1] == Approx(std::exp(-(c1.aicc - c2.aicc) / 2)).epsilon(1e-12));
    CHECK(w[1] > 0.999);
  }
  SECTION("sigma given: -2 log L = SSR / sigma^2 + constant") {
    const double sigma = 0.2;
    const double constant = n * std::log(2 * std::numbers::pi) + 2 * n * std::log(sigma);
    const InformationCriteria c2 = information_criteria(ssr2 / (sigma * sigma), n, 2, true, constant);
    CHECK(c2.k == 2);
    CHECK(c2.minus_two_log_likelihood == Approx(ssr2 / 0.04 + constant).epsilon(1e-13));
    CHECK(c2.aicc == Approx(c2.minus_two_log_likelihood + 4 + 2.0 * 2 * 3 / 5).epsilon(1e-13));
    CHECK(c2.bic == Approx(c2.minus_two_log_likelihood + 2 * std::log(8.0)).epsilon(1e-13));
  }
}

TEST_CASE("law comparison: the boundary likelihood-ratio test and the preference rule", "[compare][unit]") {
  // chi2_1 table: P(chi2_1 >= 3.841459) = 0.05, P(>= 2.705543) = 0.10, P(>= 6.634897) = 0.01.
  CHECK(chi_square_survival(3.841458820694124, 1) == Approx(0.05).epsilon(1e-9));
  CHECK(chi_square_survival(2.705543454095404, 1) == Approx(0.10).epsilon(1e-9));
  CHECK(chi_square_survival(5.991464547107979, 2) == Approx(0.05).epsilon(1e-9));
  // The 50:50 mixture halves them; at 0 the smaller law is not rejected at all.
  CHECK(boundary_lrt_p_value(2.705543454095404) == Approx(0.05).epsilon(1e-9));
  CHECK(boundary_lrt_p_value(6.634896601021214) == Approx(0.005).epsilon(1e-9));
  CHECK(boundary_lrt_p_value(0.0) == 1.0);

  CHECK(preference_of(1.9, 50.0) == Preference::Indistinguishable);
  CHECK(preference_of(3.0, 50.0) == Preference::Weak);
  CHECK(preference_of(7.0, 50.0) == Preference::Strong);
  CHECK(preference_of(10.5, 50.0) == Preference::Decisive);
  CHECK(preference_of(2.2, 0.01) == Preference::Indistinguishable);  // the penalty alone

  // Hand-made fits: neo-hookean inside mooney-rivlin, sigma given.
  LawComparison c;
  c.name = "hand";
  c.n = 40;
  const auto law_fit = [](MaterialModel law, std::vector<std::string> labels, double ssr) {
    LawFit f;
    f.law = law;
    f.labels = labels;
    f.estimates.assign(labels.size(), 1.0);
    f.std_errors.assign(labels.size(), 0.1);
    f.ssr = ssr;
    f.criteria = information_criteria(ssr, 40, static_cast<int>(labels.size()), true);
    f.converged = true;
    return f;
  };
  c.laws = {law_fit(MaterialModel::Hookean, {"material.shear_modulus"}, 95.0),
            law_fit(MaterialModel::NeoHookean, {"material.shear_modulus"}, 60.0),
            law_fit(MaterialModel::MooneyRivlin, {"material.shear_modulus", "material.c01_fraction"}, 38.0)};
  summarize_comparison(c);
  REQUIRE(c.tests.size() == 1);
  CHECK(c.tests[0].statistic == Approx(22.0));
  // 0.5 P(chi2_1 > 22): the density integrated by Simpson's rule over [22, 200] (200000 intervals).
  CHECK(c.tests[0].p_value == Approx(1.3632523280775e-06).epsilon(1e-9));
  CHECK(c.best == 2);
  CHECK(c.runner_up == 1);
  // AICc: 60 + 2 + 4/38 against 38 + 4 + 12/37.
  CHECK(c.aicc_gap == Approx((62.0 + 4.0 / 38) - (42.0 + 12.0 / 37)));
  CHECK(c.preference == Preference::Decisive);
  CHECK(c.verdict.find("The data prefer mooney-rivlin (decisive") == 0);

  // The best two alike in -2 log L, the runner-up one parameter more (AICc
  // gap 2 + 12/37 - 4/38 = 2.22, the penalty alone), a third law far off:
  // the verdict compares the best two only (it read "weak" when the spread
  // was taken over all laws).
  c.laws = {law_fit(MaterialModel::Hookean, {"material.shear_modulus"}, 95.0),
            law_fit(MaterialModel::NeoHookean, {"material.shear_modulus"}, 38.0),
            law_fit(MaterialModel::MooneyRivlin, {"material.shear_modulus", "material.c01_fraction"}, 38.0)};
  summarize_comparison(c);
  CHECK(c.best == 1);
  CHECK(c.runner_up == 2);
  CHECK(c.aicc_gap == Approx(2.0 + 12.0 / 37 - 4.0 / 38));
  CHECK(c.deviance_gap == Approx(0.0).margin(1e-12));
  CHECK(c.deviance_spread == Approx(95.0 - 38.0));  // sigma given: -2 log L = SSR + const
  CHECK(c.preference == Preference::Indistinguishable);
  CHECK(c.verdict.find("only by its parameter penalty") != std::string::npos);
  CHECK(c.verdict.find("cannot tell neo-hookean and mooney-rivlin apart") != std::string::npos);
  CHECK(c.verdict.find("hookean fits worse") != std::string::npos);
}

TEST_CASE("law comparison: a Mooney-Rivlin twin stretched 4 to 14 percent prefers Mooney-Rivlin", "[compare][twin]") {
  // A 1 m pipe clamped at the top, pulled at its free end by T = 2, 4, 7 kN
  // along the pipe and 0.05 T across it: the centreline stretches 4, 7 and
  // 14 % (the laws differ in the centreline's finite-strain response,
  // docs/locking.md) and the lateral deflection x(s) = lambda s sin(theta)
  // shows the stretch.  Truth: Mooney-Rivlin, c01 fraction 0.5, on 96
  // elements; the fit on 12 (graded), markers matched by arc length, 40 um noise.
  const test::TempDir dir;
  std::ostringstream fit;
  fit << "name = \"stretch-twin\"\n";
  const double truth_fraction = 0.5, length = 1.0;
  const double tensions[] = {2000.0, 4000.0, 7000.0};
  Case reference;
  for (int i = 0; i < 3; ++i) {
    Case c = test::bare_pipe(12);
    c.name = "pull" + std::to_string(i + 1);
    c.pipe.length = length;
    c.mesh.grading = 4.0;
    test::set_material(c, MaterialModel::MooneyRivlin, 0.640e9, 0.46, truth_fraction);
    c.loads = {test::point_load(length, {0.05 * tensions[i], 0.0, tensions[i]})};
    reference = c;
    const auto case_file = dir.write(c.name + ".toml", case_to_toml(c));
    TankRun run = test::synthesize_twin(c, 4e-5, 11 + i);
    std::erase_if(run.markers, [&](const TankMarker& m) { return m.z > length - 1e-6; });
    const auto run_file = dir.path() / (c.name + ".csv");
    write_tank_run(run, run_file);
    fit << "[[case]]\nfile = \"" << case_file.string() << "\"\ndata = \"" << run_file.string() << "\"\n";
  }
  const double mu = get_parameter(reference, "material.shear_modulus");
  fit << "[[parameter]]\nname = \"material.shear_modulus\"\ninitial = " << 0.8 * mu << "\nlower = " << 0.2 * mu
      << "\nupper = " << 5.0 * mu << "\ntransform = \"log\"\n[solver]\nmatch = \"arc-length\"\n";
  const FitSpec spec = read_fit_spec(dir.write("fit.toml", fit.str()));

  // The mapping: every law starts from the same small-strain material.
  for (MaterialModel law : {MaterialModel::Hookean, MaterialModel::NeoHookean, MaterialModel::MooneyRivlin}) {
    const FitSpec s = law_fit_spec(spec, law);
    REQUIRE(s.cases[0].material);
    CHECK(s.cases[0].material->model == law);
    const MaterialSpec& m = *s.cases[0].material;
    const SmallStrainModuli moduli = law == MaterialModel::Hookean
                                         ? moduli_from_youngs_poisson(m.youngs_modulus, m.poisson_ratio)
                                         : moduli_from_shear_bulk(2 * (m.c10 + m.c01), m.bulk_modulus);
    CHECK(moduli.shear == Approx(mu).epsilon(1e-12));
    CHECK(moduli.youngs == Approx(0.640e9).epsilon(1e-12));
    CHECK(s.parameters.size() == (law == MaterialModel::MooneyRivlin ? 2u : 1u));
  }

  const LawComparison c =
      compare_laws(spec, parse_law_list("hookean,neo-hookean,mooney-rivlin"), test::quiet<LawComparisonOptions>());
  for (const LawFit& f : c.laws) {
    INFO(to_string(f.law) << ": SSR " << f.ssr << ", AICc " << f.criteria.aicc << ", weight " << f.akaike_weight
                          << ", mu " << f.estimates[0]);
    CHECK(f.converged);
  }
  INFO(c.verdict);
  REQUIRE(c.laws[c.best].law == MaterialModel::MooneyRivlin);
  CHECK(c.laws[2].akaike_weight > 0.99);
  CHECK(c.aicc_gap > 10.0);
  CHECK(c.preference == Preference::Decisive);
  // Data with sigma: the right law fits to the noise (SSR about n).
  CHECK(c.laws[2].ssr < 2.0 * c.n);
  // It finds the truth: c01 fraction 0.5, shear modulus mu.
  INFO("mooney-rivlin: mu " << c.laws[2].estimates[0] << " (truth " << mu << "), c01 fraction "
                            << c.laws[2].estimates[1]);
  CHECK(c.laws[2].estimates[1] == Approx(truth_fraction).margin(0.05));
  CHECK(c.laws[2].estimates[0] == Approx(mu).epsilon(0.02));
  REQUIRE(c.tests.size() == 1);
  CHECK(c.tests[0].p_value < 1e-6);
}

TEST_CASE("law comparison: at tank strains the laws cannot be told apart", "[compare][tank]") {
  const test::TempDir dir;
  SECTION("material fixed: same free parameters, same fit") {
    const FitSpec spec = read_fit_spec(tank_twin(dir, kFyScale));
    const LawComparison c =
        compare_laws(spec, parse_law_list("hookean,neo-hookean,mooney-rivlin"), test::quiet<LawComparisonOptions>());
    INFO(c.verdict);
    CHECK(c.preference == Preference::Indistinguishable);
    for (const LawFit& f : c.laws) {
      INFO(to_string(f.law) << ": -2 log L " << f.criteria.minus_two_log_likelihood << ", weight " << f.akaike_weight);
      CHECK(f.delta_aicc < 0.01);
      CHECK(f.akaike_weight == Approx(1.0 / 3.0).margin(0.005));
    }
    CHECK(c.tests.empty());  // the same parameters: not a nested pair
    CHECK(c.verdict.find("cannot tell") != std::string::npos);
  }
  SECTION("shear modulus free: Mooney-Rivlin's c01 fraction is uninformative") {
    const Case base = read_case(kSource + "/experiments/osaka/table52_250rpm.toml");
    const double mu = get_parameter(base, "material.shear_modulus");
    std::ostringstream p;
    p << kFyScale << "[[parameter]]\nname = \"material.shear_modulus\"\ninitial = " << 1.2 * mu
      << "\nlower = " << 0.3 * mu << "\nupper = " << 3.0 * mu << "\ntransform = \"log\"\n";
    const FitSpec spec = read_fit_spec(tank_twin(dir, p.str()));
    const LawComparison c =
        compare_laws(spec, parse_law_list("neo-hookean,mooney-rivlin"), test::quiet<LawComparisonOptions>());
    INFO(c.verdict);
    CHECK(c.deviance_spread < 0.1);
    CHECK(c.preference == Preference::Indistinguishable);
    REQUIRE(c.tests.size() == 1);
    CHECK(c.tests[0].p_value > 0.3);
    CHECK(c.laws[0].akaike_weight > c.laws[1].akaike_weight);  // the penalty of the extra parameter
  }
}

TEST_CASE("ancfit compare end to end: outputs and verdict and overwrite refusal", "[compare][cli]") {
  const test::TempDir dir;
  const auto fit = tank_twin(dir, kFyScale);
  const std::string out = (dir.path() / "out").string();
  const std::string args = "compare " + test::shell_quoted(fit.string()) +
                           " --law neo-hookean,mooney-rivlin --quiet -o " + test::shell_quoted(out);
  const test::Run first = test::run_ancfit(dir, args);
  INFO(first.out << first.err);
  REQUIRE(first.status == 0);
  CHECK(first.err.empty());
  CHECK(first.out.find("cannot tell") != std::string::npos);
  std::ifstream in(out + "/comparison.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  REQUIRE(j["laws"].size() == 2);
  for (const auto& law : j["laws"]) {
    for (const char* key :
         {"ssr", "log_likelihood", "k", "n", "aic", "aicc", "bic", "akaike_weight", "converged", "estimates"})
      CHECK(law.contains(key));
    CHECK(law["k"] == 1);
    CHECK(law["converged"] == true);
    CHECK(law["estimates"].contains("hydro.fy_scale"));
    // A correctly specified twin: every law fits it without lack of fit.
    CHECK(law["adequacy"]["verdict"] == "adequate");
  }
  CHECK(j["laws"][0]["law"] == "neo-hookean");
  CHECK(j["preference"] == "cannot be told apart");
  CHECK(j["sigma_convention"] == "given");
  CHECK(j["verdict"].get<std::string>().find("Burnham") != std::string::npos);
  CHECK(std::filesystem::exists(out + "/comparison.md"));

  const test::Run again = test::run_ancfit(dir, args);
  CHECK(again.status == 2);
  CHECK(again.err.find("exists") != std::string::npos);
  CHECK(test::run_ancfit(dir, args + " --force").status == 0);
  const test::Run bad = test::run_ancfit(dir, "compare " + test::shell_quoted(fit.string()) +
                                                  " --law hookean,rubber -o " + test::shell_quoted(out) + " --force");
  CHECK(bad.status == 2);
  CHECK(bad.err.find("rubber") != std::string::npos);
  const test::Run one = test::run_ancfit(
      dir, "compare " + test::shell_quoted(fit.string()) + " --law hookean -o " + test::shell_quoted(out) + " --force");
  CHECK(one.status == 2);
  CHECK(one.err.find("at least two") != std::string::npos);
  const test::Run help = test::run_ancfit(dir, "--help");
  CHECK(help.out.find("compare FIT.toml") != std::string::npos);
  const test::Run own = test::run_ancfit(dir, "compare --help");
  CHECK(own.status == 0);
  CHECK(own.out.find("ancfit compare FIT.toml --law LIST -o DIR") != std::string::npos);
}

TEST_CASE("ancfit compare leaves out a law that cannot describe the material test", "[compare][cli]") {
  // fits/demo_material.toml's uniaxial test reaches stretch 2.0; St.
  // Venant-Kirchhoff (nu = 0.46) carries a uniaxial stretch only to
  // sqrt(1 + 1/nu) = 1.78.  The comparison goes on with the other two (it
  // stopped with exit 2 before) and says why hookean is missing.
  test::TempDir dir;
  const std::string out = (dir.path() / "out").string();
  const test::Run run =
      test::run_ancfit(dir, "compare " + test::shell_quoted(kSource + "/fits/demo_material.toml") +
                                " --law hookean,neo-hookean,mooney-rivlin --quiet -o " + test::shell_quoted(out));
  INFO(run.err);
  REQUIRE(run.status == 0);
  const nlohmann::json json = nlohmann::json::parse(test::read_text(dir.path() / "out" / "comparison.json"));
  REQUIRE(json["laws"].size() == 2);
  CHECK(json["laws"][0]["law"] == "neo-hookean");
  CHECK(json["laws"][1]["law"] == "mooney-rivlin");
  REQUIRE(json["notes"].size() >= 1);
  CHECK_THAT(json["notes"][0].get<std::string>(),
             Catch::Contains("the hookean law is left out") && Catch::Contains("teflon_uniaxial_synthetic.csv:22"));
  // With only hookean and one other, fewer than two laws remain: exit 2.
  const test::Run two =
      test::run_ancfit(dir, "compare " + test::shell_quoted(kSource + "/fits/demo_material.toml") +
                                " --law hookean,neo-hookean --quiet --force -o " + test::shell_quoted(out));
  CHECK(two.status == 2);
  CHECK_THAT(two.err, Catch::Contains("fewer than two of the laws can describe the material tests"));
}

// Which material law the data support (law_comparison.hpp).
#include "ancfit/general/json_number.hpp"
#include "ancfit/fit/law_comparison.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>

#include "ancfit/case/case_io.hpp"
#include "ancfit/fem/material.hpp"
#include "ancfit/problem/fit_problem.hpp"
#include "ancfit/general/atomic_file.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/format.hpp"

namespace ancfit {
namespace {

constexpr const char* kStiffness[] = {"material.c10", "material.c01", "material.shear_modulus",
                                      "material.youngs_modulus"};
constexpr const char* kFraction = "material.c01_fraction";
constexpr const char* kRule =
    "AICc gap between the best law and the next: < 2 cannot be told apart, 2-4 weak, 4-10 strong, "
    "> 10 decisive (Burnham & Anderson 2002); also cannot be told apart when the runner-up's -2 log L "
    "is within 2 of the best's (the two then differ by parameter penalties alone, Arnold 2010)";

bool is_stiffness(const std::string& name) {
  return std::find(std::begin(kStiffness), std::end(kStiffness), name) != std::end(kStiffness);
}

SmallStrainModuli moduli_of(const MaterialSpec& m) {
  return m.model == MaterialModel::Hookean ? moduli_from_youngs_poisson(m.youngs_modulus, m.poisson_ratio)
                                           : moduli_from_shear_bulk(2.0 * (m.c10 + m.c01), m.bulk_modulus);
}

double own_fraction(const MaterialSpec& m) {
  if (m.model != MaterialModel::MooneyRivlin) return kDefaultC01Fraction;
  const double sum = m.c10 + m.c01;
  return sum != 0.0 ? std::clamp(m.c01 / sum, 0.0, kMaxC01Fraction) : kDefaultC01Fraction;
}

std::string printf_g(double v, int digits = 6) {
  if (!std::isfinite(v)) return "inf";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, v);
  return buffer;
}

std::string law_list_text(const std::vector<std::string>& names) {
  std::string text;
  for (std::size_t i = 0; i < names.size(); ++i)
    text += (i == 0 ? "" : i + 1 == names.size() ? " and " : ", ") + names[i];
  return text;
}

}  // namespace

std::vector<MaterialModel> parse_law_list(const std::string& list) {
  std::vector<MaterialModel> laws;
  std::stringstream stream(list);
  std::string name;
  while (std::getline(stream, name, ',')) {
    name.erase(0, name.find_first_not_of(" \t"));
    name.erase(name.find_last_not_of(" \t") + 1);
    MaterialModel law;
    if (name == "hookean")
      law = MaterialModel::Hookean;
    else if (name == "neo-hookean")
      law = MaterialModel::NeoHookean;
    else if (name == "mooney-rivlin")
      law = MaterialModel::MooneyRivlin;
    else
      throw InputError("--law: " + (name.empty() ? std::string("an empty name") : "\"" + name + "\"") +
                       ": expected hookean, neo-hookean or mooney-rivlin");
    if (std::find(laws.begin(), laws.end(), law) != laws.end()) throw InputError("--law: " + name + " given twice");
    laws.push_back(law);
  }
  if (laws.size() < 2)
    throw InputError("--law " + list + ": expected at least two laws, e.g. hookean,neo-hookean,mooney-rivlin");
  return laws;
}

MaterialSpec material_as(const MaterialSpec& material, MaterialModel law, double c01_fraction) {
  const SmallStrainModuli s = moduli_of(material);
  MaterialSpec out = material;
  out.model = law;
  if (law == MaterialModel::Hookean) {
    out.youngs_modulus = s.youngs;
    out.poisson_ratio = s.poisson;
    out.c10 = out.c01 = out.bulk_modulus = 0.0;
    return out;
  }
  const double f = law == MaterialModel::MooneyRivlin ? c01_fraction : 0.0;
  out.c10 = (1.0 - f) * s.shear / 2.0;
  out.c01 = f * s.shear / 2.0;
  out.bulk_modulus = s.bulk;
  fill_small_strain_moduli(out);
  return out;
}

FitSpec law_fit_spec(const FitSpec& spec, MaterialModel law) {
  FitSpec out = spec;
  std::vector<MaterialSpec> materials;
  for (const FitCaseSpec& cs : spec.cases) materials.push_back(read_case(cs.file, cs.overrides).material);
  // The MR start fraction: the fit's c01_fraction, else case 1's own.
  const auto given_fraction = std::find_if(spec.parameters.begin(), spec.parameters.end(),
                                           [](const FitParameterSpec& p) { return p.name == kFraction; });
  for (std::size_t k = 0; k < spec.cases.size(); ++k) {
    const double f = given_fraction != spec.parameters.end() ? given_fraction->initial : own_fraction(materials[k]);
    out.cases[k].material = material_as(materials[k], law, f);
  }

  const MaterialSpec& reference = materials.front();
  const auto find = [&](const char* name) {
    return std::find_if(spec.parameters.begin(), spec.parameters.end(),
                        [&](const FitParameterSpec& p) { return p.name == name; });
  };
  const auto c10 = find("material.c10"), c01 = find("material.c01");
  int stiffness_count = 0;
  for (const FitParameterSpec& p : spec.parameters)
    stiffness_count += is_stiffness(p.name) && p.name != "material.c01" ? 1 : 0;
  if (stiffness_count == 0 && c01 != spec.parameters.end()) stiffness_count = 1;
  if (stiffness_count > 1)
    throw InputError(spec.source.string() +
                     ": parameter: the comparison of laws takes one of material.c10 "
                     "(+ c01), material.shear_modulus, material.youngs_modulus as the material's stiffness, "
                     "not several");

  out.parameters.clear();
  int stiffness = -1;  // index into out.parameters
  bool shear_done = false;
  for (const FitParameterSpec& p : spec.parameters) {
    if (p.name == "material.c10" || p.name == "material.c01") {
      if (shear_done) continue;
      shear_done = true;
      // 2 (c10 + c01), the fixed one at case 1's value.
      const double fixed10 = reference.c10, fixed01 = reference.c01;
      const bool free10 = c10 != spec.parameters.end(), free01 = c01 != spec.parameters.end();
      FitParameterSpec shear = p;
      shear.name = "material.shear_modulus";
      shear.initial = 2.0 * ((free10 ? c10->initial : fixed10) + (free01 ? c01->initial : fixed01));
      shear.lower = 2.0 * ((free10 ? c10->lower : fixed10) + (free01 ? c01->lower : fixed01));
      shear.upper = 2.0 * ((free10 ? c10->upper : fixed10) + (free01 ? c01->upper : fixed01));
      if (!(shear.lower > 0.0) && shear.transform == ParameterTransform::Log)
        throw InputError(spec.source.string() +
                         ": parameter material.c10/c01: the shear modulus 2 (c10 + c01) "
                         "needs a positive lower bound with transform = \"log\"");
      out.parameters.push_back(shear);
      stiffness = static_cast<int>(out.parameters.size()) - 1;
      continue;
    }
    if (p.name == kFraction) {
      if (law == MaterialModel::MooneyRivlin) out.parameters.push_back(p);
      continue;
    }
    if (p.name == "material.bulk_modulus" && law == MaterialModel::Hookean)
      throw InputError(spec.source.string() +
                       ": parameter material.bulk_modulus: not a parameter of hookean; "
                       "to compare with hookean free material.poisson_ratio instead");
    out.parameters.push_back(p);
    if (is_stiffness(p.name)) stiffness = static_cast<int>(out.parameters.size()) - 1;
  }
  if (law == MaterialModel::MooneyRivlin && stiffness >= 0 && given_fraction == spec.parameters.end()) {
    FitParameterSpec fraction;
    fraction.name = kFraction;
    fraction.initial = own_fraction(reference);
    fraction.lower = 0.0;
    fraction.upper = kMaxC01Fraction;
    fraction.scope = out.parameters[stiffness].scope;
    fraction.transform = ParameterTransform::None;
    out.parameters.push_back(fraction);
  }
  return out;
}

InformationCriteria information_criteria(double ssr, int n, int parameters, bool sigma_given, double log_sigma_term) {
  InformationCriteria c;
  c.n = n;
  c.k = parameters + (sigma_given ? 0 : 1);
  c.minus_two_log_likelihood =
      sigma_given ? ssr + log_sigma_term : n * (std::log(2.0 * std::numbers::pi * ssr / n) + 1.0) + log_sigma_term;
  c.aic = c.minus_two_log_likelihood + 2.0 * c.k;
  c.aicc =
      n - c.k - 1 > 0 ? c.aic + 2.0 * c.k * (c.k + 1.0) / (n - c.k - 1.0) : std::numeric_limits<double>::infinity();
  c.bic = c.minus_two_log_likelihood + c.k * std::log(static_cast<double>(n));
  return c;
}

double log_sigma_term(const FitProblem& problem) {
  double term = 0.0;
  for (const FitCase& fc : problem.cases()) {
    for (Eigen::Index m = 0; m < fc.sigma_x.size(); ++m) {
      if (problem.sigma_given())
        term += 2.0 * std::log(2.0 * std::numbers::pi) + 2.0 * std::log(fc.sigma_x(m)) + 2.0 * std::log(fc.sigma_y(m)) -
                2.0 * std::log(fc.weight);
      else
        term -= 2.0 * std::log(fc.weight);
    }
  }
  for (const FitMaterialTest& test : problem.material_tests())
    for (const MaterialTestPoint& point : test.data.points)
      term += std::log(2.0 * std::numbers::pi) + 2.0 * std::log(point.sigma) - std::log(test.weight);
  return term;
}

// With a discrepancy: its log det C enters -2 log L, and k counts its
// estimated hyperparameters.
InformationCriteria fit_information_criteria(const FitProblem& problem, const FitResult& result) {
  const int hyper = problem.discrepancy_on() ? problem.discrepancy_bounds().estimated() : 0;
  return information_criteria(result.residual.squaredNorm(), problem.num_residuals(), problem.num_parameters() + hyper,
                              problem.sigma_given(), log_sigma_term(problem) + problem.discrepancy_log_det());
}

void fill_compared_fit(const FitProblem& problem, const FitResult& result, ComparedFit& f) {
  for (int j = 0; j < problem.num_parameters(); ++j) {
    f.labels.push_back(problem.parameters()[j].label);
    f.estimates.push_back(result.best.values[j]);
    f.std_errors.push_back(result.uncertainty.std_error(j));
  }
  f.ssr = result.residual.squaredNorm();
  f.criteria = fit_information_criteria(problem, result);
  f.adequacy = result.adequacy;
  f.converged = result.converged();
}

nlohmann::json compared_fit_json(const ComparedFit& f) {
  nlohmann::json parameters = nlohmann::json::array(), estimates = nlohmann::json::object();
  for (std::size_t j = 0; j < f.labels.size(); ++j) {
    parameters.push_back(
        {{"name", f.labels[j]}, {"estimate", f.estimates[j]}, {"std_error", finite_or_null(f.std_errors[j])}});
    estimates[f.labels[j]] = f.estimates[j];
  }
  return {{"ssr", f.ssr},
          {"log_likelihood", -0.5 * f.criteria.minus_two_log_likelihood},
          {"k", f.criteria.k},
          {"n", f.criteria.n},
          {"aic", f.criteria.aic},
          {"aicc", finite_or_null(f.criteria.aicc)},
          {"bic", f.criteria.bic},
          {"delta_aicc", finite_or_null(f.delta_aicc)},
          {"akaike_weight", f.akaike_weight},
          {"converged", f.converged},
          {"adequacy", to_json(f.adequacy)},
          {"estimates", estimates},
          {"parameters", parameters},
          {"wall_time_s", f.wall_time_s}};
}

std::string compared_fit_estimates(const ComparedFit& f) {
  std::string text;
  for (std::size_t j = 0; j < f.labels.size(); ++j)
    text += (j ? ", " : " ") + f.labels[j] + " = " + printf_g(f.estimates[j]) + " +- " +
            (std::isfinite(f.std_errors[j]) ? printf_g(f.std_errors[j], 3) : std::string("(not identifiable)"));
  return text;
}

std::vector<double> akaike_weights(const std::vector<double>& criterion) {
  if (criterion.empty()) return {};
  const double best = *std::min_element(criterion.begin(), criterion.end());
  std::vector<double> w;
  double sum = 0.0;
  for (double c : criterion) {
    w.push_back(std::isfinite(c) ? std::exp(-(c - best) / 2.0) : 0.0);
    sum += w.back();
  }
  // No finite criterion (n <= k + 1 for every law): no weights.
  for (double& x : w) x = sum > 0.0 ? x / sum : std::numeric_limits<double>::quiet_NaN();
  return w;
}

double chi_square_survival(double t, int df) {
  if (t <= 0.0) return 1.0;
  if (df == 1) return std::erfc(std::sqrt(t / 2.0));
  if (df == 2) return std::exp(-t / 2.0);
  throw std::invalid_argument("chi_square_survival: df 1 or 2");
}

double boundary_lrt_p_value(double t) { return t <= 0.0 ? 1.0 : 0.5 * chi_square_survival(t, 1); }

const char* to_string(Preference p) {
  switch (p) {
    case Preference::Indistinguishable:
      return "cannot be told apart";
    case Preference::Weak:
      return "weak";
    case Preference::Strong:
      return "strong";
    case Preference::Decisive:
      return "decisive";
  }
  return "?";
}

Preference preference_of(double aicc_gap, double deviance_spread) {
  if (deviance_spread < 2.0 || aicc_gap < 2.0) return Preference::Indistinguishable;
  if (aicc_gap < 4.0) return Preference::Weak;
  if (aicc_gap <= 10.0) return Preference::Strong;
  return Preference::Decisive;
}

// Long by design: the verdict's rules (nesting, AICc gap, deviance spread) and
// the sentence they make, read top to bottom as docs/calibration.md states them.
void summarize_comparison(LawComparison& c) {
  if (c.laws.empty()) throw std::invalid_argument("summarize_comparison: no laws");
  const int m = static_cast<int>(c.laws.size());
  std::vector<double> aicc;
  for (const LawFit& f : c.laws) aicc.push_back(f.criteria.aicc);
  const std::vector<double> w = akaike_weights(aicc);
  c.best = static_cast<int>(std::min_element(aicc.begin(), aicc.end()) - aicc.begin());
  c.runner_up = -1;
  for (int i = 0; i < m; ++i) {
    c.laws[i].akaike_weight = w[i];
    c.laws[i].delta_aicc = aicc[i] - aicc[c.best];
    if (i != c.best && (c.runner_up < 0 || aicc[i] < aicc[c.runner_up])) c.runner_up = i;
  }
  c.aicc_gap = c.runner_up >= 0 ? aicc[c.runner_up] - aicc[c.best] : 0.0;
  double low = std::numeric_limits<double>::infinity(), high = -low;
  for (const LawFit& f : c.laws) {
    low = std::min(low, f.criteria.minus_two_log_likelihood);
    high = std::max(high, f.criteria.minus_two_log_likelihood);
  }
  c.deviance_spread = high - low;
  // Of the two laws the verdict compares: a third law far off must not make
  // a penalty-only gap between them read as a preference.
  c.deviance_gap = c.runner_up >= 0 ? std::abs(c.laws[c.runner_up].criteria.minus_two_log_likelihood -
                                               c.laws[c.best].criteria.minus_two_log_likelihood)
                                    : 0.0;
  c.preference = preference_of(c.aicc_gap, c.deviance_gap);

  // The nested pair: neo-hookean is mooney-rivlin at c01_fraction = 0 when
  // their free parameters differ by that one parameter.
  c.tests.clear();
  const auto index = [&](MaterialModel law) {
    for (int i = 0; i < m; ++i)
      if (c.laws[i].law == law) return i;
    return -1;
  };
  const int nh = index(MaterialModel::NeoHookean), mr = index(MaterialModel::MooneyRivlin);
  if (nh >= 0 && mr >= 0) {
    std::vector<std::string> extra;
    for (const std::string& label : c.laws[mr].labels)
      if (std::find(c.laws[nh].labels.begin(), c.laws[nh].labels.end(), label) == c.laws[nh].labels.end())
        extra.push_back(label);
    if (extra.size() == 1 && c.laws[mr].labels.size() == c.laws[nh].labels.size() + 1 &&
        extra[0].rfind(kFraction, 0) == 0) {
      LikelihoodRatioTest t;
      t.smaller = MaterialModel::NeoHookean;
      t.larger = MaterialModel::MooneyRivlin;
      t.extra_parameter = extra[0];
      const double difference =
          c.laws[nh].criteria.minus_two_log_likelihood - c.laws[mr].criteria.minus_two_log_likelihood;
      t.statistic = std::max(0.0, difference);
      t.p_value = boundary_lrt_p_value(t.statistic);
      t.reference = "0.5 chi2_0 + 0.5 chi2_1 (c01_fraction = 0 on the boundary; Self & Liang 1987)";
      // Below 0.1 (in -2 log L, against decision steps of 2) the optimizer's
      // stopping tolerance along an uninformed c01_fraction, not a local optimum.
      if (difference < -0.1)
        c.notes.push_back("the mooney-rivlin fit ended " + printf_g(-difference, 3) +
                          " worse in -2 log L than neo-hookean, which it contains (c01_fraction = 0): a "
                          "local optimum of mooney-rivlin; the statistic is taken as 0");
      c.tests.push_back(t);
    } else {
      c.notes.push_back("neo-hookean and mooney-rivlin are not a nested pair here (mooney-rivlin frees " +
                        std::to_string(extra.size()) +
                        " parameters neo-hookean does not; nested needs one, material.c01_fraction, which "
                        "the comparison adds when the material's stiffness is free): no likelihood-ratio test");
    }
  }

  // The sentence.
  // The laws the data cannot tell from the best: the runner-up, and any
  // other within 2 of it in AICc or in -2 log L.
  std::vector<std::string> names, worse;
  const double best_deviance = c.laws[c.best].criteria.minus_two_log_likelihood;
  for (int i = 0; i < m; ++i) {
    const LawFit& f = c.laws[i];
    const bool close = i == c.best || i == c.runner_up || f.delta_aicc < 2.0 ||
                       std::abs(f.criteria.minus_two_log_likelihood - best_deviance) < 2.0;
    (close ? names : worse).push_back(to_string(f.law));
  }
  std::ostringstream s;
  const std::string best = to_string(c.laws[c.best].law);
  if (c.preference == Preference::Indistinguishable) {
    s << "The data cannot tell " << law_list_text(names) << " apart: the best two fits differ by "
      << printf_g(c.deviance_gap, 3) << " in -2 log L and the runner-up ("
      << (c.runner_up >= 0 ? to_string(c.laws[c.runner_up].law) : "-") << ") is " << printf_g(c.aicc_gap, 3)
      << " above " << best << " in AICc";
    if (c.deviance_gap < 2.0 && c.aicc_gap >= 2.0) s << " only by its parameter penalty";
    if (!worse.empty()) s << "; " << law_list_text(worse) << " fit" << (worse.size() == 1 ? "s" : "") << " worse";
    s << " (Akaike weights";
    for (const LawFit& f : c.laws) s << " " << to_string(f.law) << " " << printf_g(f.akaike_weight, 3);
    s << "); choose the law on other grounds, or from tests that stretch the pipe enough to tell the laws apart.";
  } else {
    s << "The data prefer " << best << " (" << to_string(c.preference) << ": AICc " << printf_g(c.aicc_gap, 3)
      << " below " << to_string(c.laws[c.runner_up].law) << ", the next best; Akaike weight "
      << printf_g(c.laws[c.best].akaike_weight, 3) << ").";
  }
  for (const LikelihoodRatioTest& t : c.tests)
    s << " Likelihood-ratio test of neo-hookean inside mooney-rivlin: statistic " << printf_g(t.statistic, 4)
      << ", p = " << printf_g(t.p_value, 3) << " against " << t.reference << ".";
  s << " Rule: " << kRule << ".";
  c.verdict = s.str();
}

LawComparison compare_laws(const FitSpec& spec, const std::vector<MaterialModel>& laws,
                           const LawComparisonOptions& options) {
  if (spec.solver.loss != RobustLoss::None)
    throw InputError(spec.source.string() + ": solver.loss = \"" + to_string(spec.solver.loss) +
                     "\": the comparison of laws uses the Gaussian likelihood; use loss = \"none\"");
  LawComparison c;
  c.name = spec.name;
  for (std::size_t i = 0; i < laws.size(); ++i) {
    const MaterialModel law = laws[i];
    const auto started = std::chrono::steady_clock::now();
    if (!options.quiet) std::cerr << "compare: law " << i + 1 << "/" << laws.size() << ": " << to_string(law) << "\n";
    std::unique_ptr<FitProblem> built;
    try {
      built = std::make_unique<FitProblem>(law_fit_spec(spec, law));
    } catch (const MaterialTestOutOfReach& e) {
      // St. Venant-Kirchhoff beyond its largest stretch: that law is out.
      c.notes.push_back(std::string("the ") + to_string(law) + " law is left out: " + e.what());
      if (!options.quiet) std::cerr << "compare: " << to_string(law) << " left out: " << e.what() << "\n";
      continue;
    }
    const FitProblem& problem = *built;
    FitOptions fit_options;
    fit_options.quiet = options.quiet;
    const FitResult result = run_fit(problem, fit_options);
    LawFit f;
    f.law = law;
    fill_compared_fit(problem, result, f);
    c.sigma_given = problem.sigma_given();
    c.n = problem.num_residuals();
    f.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    if (!options.quiet)
      std::cerr << "compare: " << to_string(law) << ": SSR " << printf_g(f.ssr) << ", AICc "
                << printf_g(f.criteria.aicc, 8) << (f.converged ? "" : " (NOT converged)") << ", "
                << printf_g(f.wall_time_s, 3) << " s\n";
    if (!f.converged) c.notes.push_back(std::string("the ") + to_string(law) + " fit did not converge");
    c.laws.push_back(f);
  }
  if (c.laws.size() < 2)
    throw InputError(spec.source.string() + ": fewer than two of the laws can describe the material tests (" +
                     (c.notes.empty() ? std::string("none") : c.notes.front()) + ")");
  summarize_comparison(c);
  return c;
}

nlohmann::json comparison_json(const LawComparison& c) {
  nlohmann::json laws = nlohmann::json::array();
  for (const LawFit& f : c.laws) {
    nlohmann::json entry = compared_fit_json(f);
    entry["law"] = to_string(f.law);
    laws.push_back(entry);
  }
  nlohmann::json tests = nlohmann::json::array();
  for (const LikelihoodRatioTest& t : c.tests)
    tests.push_back({{"smaller", to_string(t.smaller)},
                     {"larger", to_string(t.larger)},
                     {"extra_parameter", t.extra_parameter},
                     {"statistic", t.statistic},
                     {"p_value", t.p_value},
                     {"reference", t.reference}});
  return {{"name", c.name},
          {"sigma_convention", c.sigma_given ? "given" : "estimated"},
          {"n", c.n},
          {"weights_from", "aicc"},
          {"laws", laws},
          {"likelihood_ratio_tests", tests},
          {"best", to_string(c.laws[c.best].law)},
          {"runner_up", c.runner_up >= 0 ? nlohmann::json(to_string(c.laws[c.runner_up].law)) : nlohmann::json()},
          {"aicc_gap", c.aicc_gap},
          {"deviance_spread", c.deviance_spread},
          {"deviance_gap_best_two", c.deviance_gap},
          {"preference", to_string(c.preference)},
          {"rule", kRule},
          {"verdict", c.verdict},
          {"notes", c.notes}};
}

std::string comparison_markdown(const LawComparison& c) {
  std::ostringstream md;
  md << "# Material laws compared: " << c.name << "\n\n"
     << c.n << " data, sigma " << (c.sigma_given ? "given" : "estimated (k counts it)")
     << "; Akaike weights from AICc.\n\n"
     << "| law | k | SSR | -2 log L | AIC | AICc | BIC | dAICc | weight | converged | lack of fit |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const LawFit& f : c.laws)
    md << "| " << to_string(f.law) << " | " << f.criteria.k << " | " << printf_g(f.ssr, 8) << " | "
       << printf_g(f.criteria.minus_two_log_likelihood, 8) << " | " << printf_g(f.criteria.aic, 8) << " | "
       << printf_g(f.criteria.aicc, 8) << " | " << printf_g(f.criteria.bic, 8) << " | " << printf_g(f.delta_aicc, 3)
       << " | " << printf_g(f.akaike_weight, 3) << " | " << (f.converged ? "yes" : "NO") << " | "
       << (f.adequacy.adequate ? "none detected"
                               : "**inadequate** (p = " + printf_g(f.adequacy.family_p_value, 2) + ")")
       << " |\n";
  md << "\n## Estimates\n\n";
  for (const LawFit& f : c.laws) md << "- " << to_string(f.law) << ":" << compared_fit_estimates(f) << "\n";
  if (!c.tests.empty()) {
    md << "\n## Likelihood-ratio test\n\n";
    for (const LikelihoodRatioTest& t : c.tests)
      md << "- " << to_string(t.smaller) << " inside " << to_string(t.larger) << " (" << t.extra_parameter
         << " = 0): statistic " << printf_g(t.statistic, 4) << ", p = " << printf_g(t.p_value, 3) << ", reference "
         << t.reference << "\n";
  }
  md << "\n## Verdict\n\n" << c.verdict << "\n";
  if (!c.notes.empty()) {
    md << "\n## Notes\n\n";
    for (const std::string& n : c.notes) md << "- " << n << "\n";
  }
  return md.str();
}

void write_comparison(const LawComparison& c, const std::filesystem::path& directory) {
  std::error_code error;
  std::filesystem::create_directories(directory, error);
  if (error) throw InputError(directory.string() + ": cannot create (" + error.message() + ")");
  write_file_atomically(directory / "comparison.json", comparison_json(c).dump(2) + "\n");
  write_file_atomically(directory / "comparison.md", comparison_markdown(c));
}

}  // namespace ancfit

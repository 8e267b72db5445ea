// Which material law the data support (`ancfit compare`, docs/calibration.md
// "Comparing material laws"): the fit of a fit file repeated with each law,
// the same data and the same free parameters, then information criteria,
// Akaike weights, the likelihood-ratio test of the nested pair (neo-Hookean
// inside Mooney–Rivlin) and a sentence saying which law the data prefer.
//
// Each law starts from the same small-strain material: every case's
// material is mapped by its small-strain shear and bulk moduli (hookean:
// E = 9 K mu / (3 K + mu), nu = (3 K - 2 mu) / (2 (3 K + mu)); neo-hookean:
// c10 = mu / 2, bulk K; mooney-rivlin: c10 = (1 - f) mu / 2, c01 = f mu / 2,
// bulk K, f the case's own c01 fraction when it is Mooney–Rivlin, else
// kDefaultC01Fraction).  The free parameters (law_parameters):
//   - material.c10 and/or material.c01 become material.shear_modulus
//     (2 (c10 + c01); bounds and initial value likewise), which every law has;
//   - material.shear_modulus, youngs_modulus, poisson_ratio are kept;
//   - material.bulk_modulus is refused with hookean in the list;
//   - material.c01_fraction is kept for mooney-rivlin, dropped for the others;
//   - when the material's stiffness is free (c10, c01, shear_modulus or
//     youngs_modulus), mooney-rivlin also frees material.c01_fraction in
//     [0, kMaxC01Fraction] (unless the fit already does): its one extra
//     parameter, with neo-hookean its c01_fraction = 0 boundary.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ancfit/case/case.hpp"
#include "ancfit/fit/fit_solve.hpp"
#include "ancfit/problem/fit_spec.hpp"

namespace ancfit {

inline constexpr double kDefaultC01Fraction = 0.25;
inline constexpr double kMaxC01Fraction = 0.95;

// "hookean,neo-hookean,mooney-rivlin" -> laws, in the order given; throws
// InputError for an unknown name, a repeated one, or fewer than two.
std::vector<MaterialModel> parse_law_list(const std::string& list);

// A case's material as `law`, with the same small-strain moduli (above).
MaterialSpec material_as(const MaterialSpec& material, MaterialModel law, double c01_fraction);

// The fit of `spec` with `law` in every case (FitCaseSpec::material) and the
// free parameters mapped (above).  Throws InputError when a free parameter
// cannot be given to the law.
FitSpec law_fit_spec(const FitSpec& spec, MaterialModel law);

// Gaussian likelihood of a least-squares fit with n data.
//   sigma given:     -2 log L = ssr + log_sigma_term (n log 2 pi + 2 sum log sigma_i)
//   sigma estimated: -2 log L = n (log(2 pi ssr / n) + 1) + log_sigma_term
//                    (the profile likelihood; log_sigma_term = -sum log w_i)
// k counts the free parameters, plus 1 when sigma is estimated.
struct InformationCriteria {
  double minus_two_log_likelihood = 0.0, aic = 0.0, aicc = 0.0, bic = 0.0;
  int k = 0, n = 0;
};
InformationCriteria information_criteria(double ssr, int n, int parameters, bool sigma_given,
                                         double log_sigma_term = 0.0);

// -2 log L's constant of a fit's data: n log 2 pi + 2 sum log sigma_i - sum
// log w_i with sigma given, - sum log w_i otherwise (information_criteria);
// and the criteria of a finished fit of `problem` (also the variants',
// variant_comparison.hpp).
double log_sigma_term(const FitProblem& problem);
InformationCriteria fit_information_criteria(const FitProblem& problem, const FitResult& result);

// exp(-Delta_i / 2) / sum_j exp(-Delta_j / 2), Delta_i = c_i - min c.
std::vector<double> akaike_weights(const std::vector<double>& criterion);

// P(chi2_df >= t) for df = 1 (erfc(sqrt(t / 2))) and df = 2 (exp(-t / 2)).
double chi_square_survival(double t, int df);
// The likelihood-ratio test of one parameter on the boundary of its range
// (c01_fraction = 0): the reference is 0.5 chi2_0 + 0.5 chi2_1 (Self & Liang
// 1987), p = 0.5 P(chi2_1 >= t) for t > 0, 1 for t <= 0.
double boundary_lrt_p_value(double t);

// The strength of a preference from the AICc gap between the best law and
// the next (Burnham & Anderson 2002): < 2 cannot be told apart, 2-4 weak,
// 4-10 strong, > 10 decisive.  Also "cannot be told apart" whenever every
// law's -2 log L is within 2 of the best: the criteria then differ by their
// parameter penalties alone (an uninformative extra parameter, Arnold 2010).
enum class Preference { Indistinguishable, Weak, Strong, Decisive };
const char* to_string(Preference);
Preference preference_of(double aicc_gap, double deviance_spread);

// One fit of a comparison, of laws or of variants (variant_comparison.hpp).
struct ComparedFit {
  std::vector<std::string> labels;            // free parameters of this fit
  std::vector<double> estimates, std_errors;  // std_error inf when not identifiable
  double ssr = 0.0;
  InformationCriteria criteria;
  double delta_aicc = 0.0, akaike_weight = 0.0;
  bool converged = false;
  AdequacyResult adequacy;  // lack of fit of this fit
  double wall_time_s = 0.0;
};

// The fields of a finished fit (not the weights: summarize_* set them; the
// wall time is the caller's).
void fill_compared_fit(const FitProblem& problem, const FitResult& result, ComparedFit& f);
// ssr, log_likelihood, k, n, aic, aicc, bic, delta_aicc, akaike_weight,
// converged, adequacy, estimates, parameters, wall_time_s.
nlohmann::json compared_fit_json(const ComparedFit& f);
// "| k | SSR | -2 log L | ..." cells of the comparison tables, and the estimates line.
std::string compared_fit_estimates(const ComparedFit& f);

struct LawFit : ComparedFit {
  MaterialModel law;
};

struct LikelihoodRatioTest {
  MaterialModel smaller, larger;
  std::string extra_parameter;  // material.c01_fraction
  double statistic = 0.0;       // max(0, (-2 log L_smaller) - (-2 log L_larger))
  double p_value = 1.0;
  std::string reference;  // "0.5 chi2_0 + 0.5 chi2_1 (Self & Liang 1987)"
};

struct LawComparison {
  std::string name;
  bool sigma_given = true;
  int n = 0;
  std::vector<LawFit> laws;  // in the order asked
  std::vector<LikelihoodRatioTest> tests;
  int best = 0;  // index into laws (smallest AICc)
  int runner_up = -1;
  double aicc_gap = 0.0;         // AICc of the runner-up - AICc of the best
  double deviance_spread = 0.0;  // max - min of -2 log L over the laws
  double deviance_gap = 0.0;     // |-2 log L of the runner-up - of the best| (the verdict's)
  Preference preference = Preference::Indistinguishable;
  std::string verdict;             // the sentence
  std::vector<std::string> notes;  // e.g. a nested fit worse than its smaller law
};

struct LawComparisonOptions {
  bool quiet = false;  // progress on stderr otherwise
};

// Fits `spec` once per law (run_fit) and compares.  Throws InputError for a
// fit the comparison cannot use (a robust loss: the likelihood is Gaussian).
LawComparison compare_laws(const FitSpec& spec, const std::vector<MaterialModel>& laws,
                           const LawComparisonOptions& options = {});

// Statistics and verdict from the fits alone (compare_laws calls it; tests
// call it with hand-made fits).
void summarize_comparison(LawComparison& comparison);

nlohmann::json comparison_json(const LawComparison& comparison);
std::string comparison_markdown(const LawComparison& comparison);
// DIR/comparison.json and DIR/comparison.md, each atomically (DIR created).
void write_comparison(const LawComparison& comparison, const std::filesystem::path& directory);

}  // namespace ancfit

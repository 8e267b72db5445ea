// Lack-of-fit tests on the residuals at the optimum (include/ancfit/problem/adequacy.hpp).
#include "ancfit/general/json_number.hpp"
#include "ancfit/problem/adequacy.hpp"

#include <boost/math/special_functions/gamma.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "ancfit/general/format.hpp"

namespace ancfit {
namespace {

std::string g(double v, int digits = 2) { return format_significant(v, digits); }

// Ljung-Box with one lag on residuals along the pipe; n < 4 or constant
// residuals have no test.
bool serial_correlation(const Eigen::VectorXd& e, AdequacyTest& test) {
  const Eigen::Index n = e.size();
  if (n < 4) return false;
  const Eigen::VectorXd centred = e.array() - e.mean();
  const double denominator = centred.squaredNorm();
  if (!(denominator > 0.0) || !std::isfinite(denominator)) return false;
  const double r1 = centred.head(n - 1).dot(centred.tail(n - 1)) / denominator;
  const double nn = static_cast<double>(n);
  test.lag1 = r1;
  test.n = static_cast<int>(n);
  test.statistic = nn * (nn + 2.0) * r1 * r1 / (nn - 1.0);
  test.dof = 1.0;
  test.p_value = chi_square_upper_tail(test.statistic, 1.0);
  return true;
}

// Bartlett's test of equal variances: the cases' SSR_k over dof nu_k.
bool bartlett(const std::vector<double>& ssr, const std::vector<double>& nu, AdequacyTest& test) {
  const std::size_t k = ssr.size();
  if (k < 2) return false;
  double nu_total = 0.0, ssr_total = 0.0, log_terms = 0.0, inverse_terms = 0.0;
  for (std::size_t i = 0; i < k; ++i) {
    if (!(nu[i] > 0.0) || !(ssr[i] > 0.0) || !std::isfinite(ssr[i])) return false;
    nu_total += nu[i];
    ssr_total += ssr[i];
    log_terms += nu[i] * std::log(ssr[i] / nu[i]);
    inverse_terms += 1.0 / nu[i];
  }
  const double pooled = ssr_total / nu_total;
  const double correction = 1.0 + (inverse_terms - 1.0 / nu_total) / (3.0 * (static_cast<double>(k) - 1.0));
  test.statistic = (nu_total * std::log(pooled) - log_terms) / correction;
  test.dof = static_cast<double>(k) - 1.0;
  test.p_value = chi_square_upper_tail(test.statistic, test.dof);
  return true;
}

std::string describe(const AdequacyTest& t) {
  if (t.name == "chi-square")
    return (t.case_name.empty() ? std::string("all cases") : t.case_name) + ": chi-square " + g(t.statistic, 4) +
           " on " + g(t.dof, 4) + " degrees of freedom (p = " + g(t.p_value) + ")";
  if (t.name == "equal variances")
    return "the cases' residual variances differ, " + t.case_name + "'s most (Bartlett " + g(t.statistic, 3) + " on " +
           g(t.dof, 2) + " dof, p = " + g(t.p_value) +
           "): the model fits that case worse than the others, or its run is noisier";
  return t.case_name + " " + t.name.substr(t.name.size() - 1) +
         ": residuals correlated along the pipe (lag-1 autocorrelation " + g(t.lag1) + " over " + std::to_string(t.n) +
         " markers, Ljung-Box p = " + g(t.p_value) + ")";
}

}  // namespace

double chi_square_upper_tail(double t, double dof) {
  if (!(dof > 0.0) || std::isnan(t)) return std::numeric_limits<double>::quiet_NaN();
  if (!(t > 0.0)) return 1.0;
  if (!std::isfinite(t)) return 0.0;
  return boost::math::gamma_q(dof / 2.0, t / 2.0);
}

// Long by design: the family of tests (chi-square, Ljung-Box per case and
// coordinate, Bartlett) and the one Bonferroni verdict over all of them.
AdequacyResult assess_adequacy(const AdequacyInput& in) {
  AdequacyResult r;
  r.sigma_given = in.sigma_given;
  r.level = in.level;
  int rows = in.other_rows;
  double ssr = in.other_ssr;
  std::vector<double> case_ssr, case_dof;
  for (const AdequacyCase& c : in.cases) {
    const double s = c.x.squaredNorm() + c.y.squaredNorm();
    const int n = static_cast<int>(c.x.size() + c.y.size());
    rows += n;
    ssr += s;
    case_ssr.push_back(s);
    case_dof.push_back(n - c.parameter_share);
  }
  const double dof = rows - in.parameters;
  if (in.sigma_given) {
    AdequacyTest overall{"chi-square", "", ssr, dof, chi_square_upper_tail(ssr, dof)};
    overall.n = rows;
    if (dof > 0.0) r.tests.push_back(overall);
    if (in.cases.size() > 1)
      for (std::size_t k = 0; k < in.cases.size(); ++k)
        if (case_dof[k] > 0.0) {
          AdequacyTest t{"chi-square", in.cases[k].name, case_ssr[k], case_dof[k],
                         chi_square_upper_tail(case_ssr[k], case_dof[k])};
          t.n = static_cast<int>(in.cases[k].x.size() + in.cases[k].y.size());
          r.tests.push_back(t);
        }
    r.reduced_chi_square = dof > 0.0 ? ssr / dof : std::numeric_limits<double>::quiet_NaN();
    r.rms_sigma = rows > 0 ? std::sqrt(ssr / rows) : 0.0;
  } else {
    AdequacyTest t{"equal variances", "", 0.0, 0.0, 1.0};
    if (bartlett(case_ssr, case_dof, t)) {
      // Named by the case whose variance is furthest from the pooled one (in log).
      double pooled_ssr = 0.0, pooled_dof = 0.0, furthest = -1.0;
      for (std::size_t k = 0; k < case_ssr.size(); ++k) pooled_ssr += case_ssr[k], pooled_dof += case_dof[k];
      for (std::size_t k = 0; k < case_ssr.size(); ++k) {
        const double distance = std::abs(std::log((case_ssr[k] / case_dof[k]) / (pooled_ssr / pooled_dof)));
        if (distance > furthest) furthest = distance, t.case_name = in.cases[k].name;
      }
      r.tests.push_back(t);
    }
  }
  for (const AdequacyCase& c : in.cases)
    for (const auto& [coordinate, e] : {std::pair<const char*, const Eigen::VectorXd*>{"x", &c.x}, {"y", &c.y}}) {
      AdequacyTest t{std::string("serial correlation ") + coordinate, c.name, 0.0, 0.0, 1.0};
      if (serial_correlation(*e, t)) r.tests.push_back(t);
    }

  // A test that cannot be computed (NaN residuals) counts as failed.
  for (AdequacyTest& t : r.tests)
    if (std::isnan(t.p_value)) t.p_value = 0.0;
  const double m = static_cast<double>(r.tests.size());
  for (const AdequacyTest& t : r.tests) r.min_p_value = std::min(r.min_p_value, t.p_value);
  r.family_p_value = std::min(1.0, m * r.min_p_value);
  r.adequate = !(r.family_p_value < in.level);
  std::vector<const AdequacyTest*> fired;
  for (const AdequacyTest& t : r.tests)
    if (m * t.p_value < in.level) {
      fired.push_back(&t);
      if (!t.case_name.empty() &&
          std::find(r.inadequate_cases.begin(), r.inadequate_cases.end(), t.case_name) == r.inadequate_cases.end())
        r.inadequate_cases.push_back(t.case_name);
    }

  if (r.tests.empty()) {
    r.statements.push_back("Lack of fit: not tested (too few residuals).");
  } else if (r.adequate) {
    r.statements.push_back("Lack of fit: none detected (" + std::to_string(r.tests.size()) + " tests, smallest p = " +
                           g(r.min_p_value) + ", family p = " + g(r.family_p_value) + " against the level " +
                           g(in.level) + "): the residuals look like the noise the intervals assume" +
                           (in.sigma_given ? "."
                                           : " (without sigma in the data there is no chi-square test, so "
                                             "this one is weaker: give sigma_x, sigma_y)."));
  } else {
    std::string where;
    for (const auto& name : r.inadequate_cases) where += (where.empty() ? "" : ", ") + name;
    r.statements.push_back(
        "Lack of fit: the model misses a systematic effect" + (where.empty() ? "" : " in " + where) +
        " (family p = " + g(r.family_p_value) + " < " + g(in.level) + ", " + std::to_string(r.tests.size()) +
        " tests): the intervals below assume the model is exact and are too narrow.  Try a variant that frees "
        "more (a per-case parameter, another load factor: ancfit compare --variant), a [discrepancy] model, "
        "or more runs (docs/calibration.md, \"When the model is wrong\").");
    for (const AdequacyTest* t : fired) r.statements.push_back(describe(*t));
  }
  if (in.sigma_given && rows > 0) {
    if (r.rms_sigma > 30.0)
      r.warnings.push_back("the residuals are " + g(r.rms_sigma) +
                           " sigma wide (root mean square): far more than a model error; the data, their "
                           "sigma or the case are probably in other units (millimetres for metres?), or the "
                           "data belong to another case.");
    else if (dof >= 10.0 && r.reduced_chi_square < 0.01)
      r.warnings.push_back("the residuals are " + g(r.rms_sigma) +
                           " of sigma (root mean square): the sigmas are far too large (in millimetres for "
                           "metres?), and so are the intervals.");
  }
  for (const auto& w : r.warnings) r.statements.push_back("WARNING: " + w);
  return r;
}

nlohmann::json to_json(const AdequacyResult& r) {
  nlohmann::json tests = nlohmann::json::array();
  for (const AdequacyTest& t : r.tests) {
    nlohmann::json j = {{"test", t.name},
                        {"case", t.case_name.empty() ? nlohmann::json() : nlohmann::json(t.case_name)},
                        {"statistic", finite_or_null(t.statistic)},
                        {"dof", finite_or_null(t.dof)},
                        {"p_value", finite_or_null(t.p_value)},
                        {"n", t.n}};
    if (t.name.rfind("serial", 0) == 0) j["lag1"] = finite_or_null(t.lag1);
    tests.push_back(j);
  }
  nlohmann::json j = {{"verdict", r.adequate ? "adequate" : "inadequate"},
                      {"level", r.level},
                      {"sigma_given", r.sigma_given},
                      {"family_p_value", finite_or_null(r.family_p_value)},
                      {"min_p_value", finite_or_null(r.min_p_value)},
                      {"tests", tests},
                      {"inadequate_cases", r.inadequate_cases},
                      {"statements", r.statements},
                      {"warnings", r.warnings}};
  if (r.sigma_given) {
    j["reduced_chi_square"] = finite_or_null(r.reduced_chi_square);
    j["rms_sigma"] = finite_or_null(r.rms_sigma);
  }
  return j;
}

}  // namespace ancfit

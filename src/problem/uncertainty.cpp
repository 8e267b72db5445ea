// Covariance, standard errors and t intervals from the SVD of the scaled
// weighted Jacobian, with an explicit rank decision (calibration.md §4).
// The conventions are documented in include/ancfit/problem/uncertainty.hpp.
#include "ancfit/general/json_number.hpp"
#include "ancfit/problem/uncertainty.hpp"

#include "identifiability.hpp"
#include "ancfit/general/format.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>

namespace ancfit {

namespace {

constexpr double kInfinite = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("analyse_uncertainty: " + what);
}

nlohmann::json vector_json(const Eigen::VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(finite_or_null(v(i)));
  return a;
}

nlohmann::json matrix_json(const Eigen::MatrixXd& m) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(finite_or_null(m(i, j)));
    a.push_back(std::move(row));
  }
  return a;
}

}  // namespace

double student_t_quantile(double probability, double dof) {
  if (!(probability > 0.0 && probability < 1.0))
    throw std::invalid_argument("student_t_quantile: probability must be in (0, 1)");
  if (!(dof > 0.0) || std::isinf(dof))
    return boost::math::quantile(boost::math::normal_distribution<double>(0.0, 1.0), probability);
  return boost::math::quantile(boost::math::students_t_distribution<double>(dof), probability);
}

namespace {

// Sizes, finiteness and the tolerances' ranges (std::invalid_argument).
void check_input(const UncertaintyInput& in) {
  const Eigen::Index n = in.jacobian.rows();
  const Eigen::Index p = in.jacobian.cols();
  require(in.residual.size() == n, "residual has " + std::to_string(in.residual.size()) + " entries, the Jacobian " +
                                       std::to_string(n) + " rows");
  require(in.estimate.size() == p, "estimate has " + std::to_string(in.estimate.size()) + " entries, the Jacobian " +
                                       std::to_string(p) + " columns");
  require(in.names.empty() || static_cast<Eigen::Index>(in.names.size()) == p,
          "names has " + std::to_string(in.names.size()) + " entries, expected " + std::to_string(p));
  require(in.scale.size() == 0 || in.scale.size() == p,
          "scale has " + std::to_string(in.scale.size()) + " entries, expected 0 or " + std::to_string(p));
  require(in.jacobian.allFinite(), "the Jacobian has a non-finite entry");
  require(in.residual.allFinite(), "the residual has a non-finite entry");
  require(in.estimate.allFinite(), "the estimate has a non-finite entry");
  require(in.rank_tolerance >= 0.0 && in.rank_tolerance < 1.0, "rank_tolerance must be in [0, 1)");
  require(in.max_relative_std_error > 0.0, "max_relative_std_error must be > 0");
  require(in.involvement_tolerance > 0.0 && in.involvement_tolerance < 1.0, "involvement_tolerance must be in (0, 1)");
  require(in.collinearity_threshold >= 1.0, "collinearity_threshold must be >= 1");
  for (Eigen::Index j = 0; j < in.scale.size(); ++j)
    require(std::isfinite(in.scale(j)) && in.scale(j) > 0.0, "scale must be finite and > 0");
  require(in.log_scale.empty() || static_cast<Eigen::Index>(in.log_scale.size()) == p,
          "log_scale has " + std::to_string(in.log_scale.size()) + " entries, expected 0 or " + std::to_string(p));
  for (Eigen::Index j = 0; j < static_cast<Eigen::Index>(in.log_scale.size()); ++j)
    require(!in.log_scale[j] || in.estimate(j) > 0.0, "a log_scale parameter's estimate must be > 0");
}

bool any_log_scale(const UncertaintyInput& in) {
  return std::find(in.log_scale.begin(), in.log_scale.end(), true) != in.log_scale.end();
}

// The log_scale parameters in log p (UncertaintyInput::log_scale).
UncertaintyInput in_log_coordinates(const UncertaintyInput& in) {
  UncertaintyInput lin = in;
  const Eigen::Index p = in.estimate.size();
  lin.scale = Eigen::VectorXd::Ones(p);
  for (Eigen::Index j = 0; j < p; ++j)
    if (in.log_scale[j]) {
      lin.jacobian.col(j) *= in.estimate(j);
      lin.estimate(j) = std::log(in.estimate(j));
    } else {
      lin.scale(j) = in.scale.size() ? in.scale(j) : (in.estimate(j) != 0.0 ? std::abs(in.estimate(j)) : 1.0);
    }
  return lin;
}

// Back to p by the delta method; the correlation does not change.
void map_back_to_p(const UncertaintyInput& in, UncertaintyResult& r) {
  for (Eigen::Index j = 0; j < in.estimate.size(); ++j) {
    if (!in.log_scale[j]) continue;
    const double p = in.estimate(j), se_log = r.std_error(j);
    r.estimate(j) = p;
    r.std_error(j) = p * se_log;
    r.ci95[j] = {p * std::exp(-r.t_quantile * se_log), p * std::exp(r.t_quantile * se_log)};
    r.covariance.row(j) *= p;
    r.covariance.col(j) *= p;
  }
}

// The names the statements use: log(name) for a free log_scale parameter.
std::vector<std::string> statement_names(const UncertaintyInput& in, const UncertaintyResult& r) {
  std::vector<std::string> names = r.names;
  for (std::size_t j = 0; j < in.log_scale.size(); ++j)
    if (in.log_scale[j] && !r.held[j]) names[j] = "log(" + names[j] + ")";
  return names;
}

// Sizes, names, column scales, the variance factor and the t quantile.
UncertaintyResult conventions(const UncertaintyInput& in) {
  const Eigen::Index n = in.jacobian.rows();
  const Eigen::Index p = in.jacobian.cols();
  UncertaintyResult r;
  r.n = static_cast<int>(n);
  r.p = static_cast<int>(p);
  r.collinearity_threshold = in.collinearity_threshold;
  r.rank_tolerance = in.rank_tolerance;
  r.max_relative_std_error = in.max_relative_std_error;
  r.scaling = in.scale.size() ? "given" : "abs(estimate), 1 where 0";
  r.names = in.names;
  if (r.names.empty())
    for (Eigen::Index j = 0; j < p; ++j) r.names.push_back("p" + std::to_string(j));
  r.estimate = in.estimate;
  r.scale.resize(p);
  for (Eigen::Index j = 0; j < p; ++j)
    r.scale(j) = in.scale.size() ? in.scale(j) : (in.estimate(j) != 0.0 ? std::abs(in.estimate(j)) : 1.0);

  r.ssr = in.residual.squaredNorm();
  r.dof = r.n - r.p;
  r.sigma_convention = in.sigma_given ? "given" : "estimated";
  if (in.sigma_given)
    r.variance_factor = 1.0;
  else
    r.variance_factor = r.dof > 0 ? r.ssr / r.dof : kInfinite;
  r.t_quantile = (r.dof > 0 || in.sigma_given) ? student_t_quantile(0.975, r.dof) : kInfinite;
  return r;
}

// The SVD of the scaled Jacobian `js`, the rank decision (both tests) and
// which parameters are identifiable.
void decide_rank(const UncertaintyInput& in, const Eigen::MatrixXd& js, UncertaintyResult& r) {
  const Eigen::Index n = js.rows(), p = js.cols();
  const double s2 = r.variance_factor;
  const bool noise_test = std::isfinite(s2);
  r.singular_values = Eigen::VectorXd::Zero(p);
  r.right_singular_vectors = Eigen::MatrixXd::Identity(p, p);
  if (n > 0 && p > 0) {
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(js, Eigen::ComputeFullV);
    const Eigen::VectorXd& s = svd.singularValues();
    r.singular_values.head(s.size()) = s;
    r.right_singular_vectors = svd.matrixV();
  }
  const Eigen::VectorXd& sv = r.singular_values;
  const Eigen::MatrixXd& w = r.right_singular_vectors;
  const double s_max = p > 0 ? sv(0) : 0.0;

  r.direction_determined.assign(p, false);
  r.rank = r.numerical_rank = 0;
  for (Eigen::Index i = 0; i < p; ++i) {
    const bool numerical = sv(i) > 0.0 && sv(i) > in.rank_tolerance * s_max;
    const bool noise = !noise_test || std::sqrt(s2) / sv(i) <= in.max_relative_std_error;
    r.numerical_rank += numerical;
    r.direction_determined[i] = numerical && noise;
    r.rank += r.direction_determined[i];
  }
  r.condition_number = (p > 0 && r.numerical_rank == r.p) ? s_max / sv(p - 1) : kInfinite;

  // Identifiable: negligible component in every dropped direction.
  r.identifiable.assign(p, true);
  for (Eigen::Index j = 0; j < p; ++j) {
    double dropped = 0.0;
    for (Eigen::Index i = 0; i < p; ++i)
      if (!r.direction_determined[i]) dropped += w(j, i) * w(j, i);
    r.identifiable[j] = std::sqrt(dropped) <= in.involvement_tolerance;
  }
}

// Covariance, correlation, standard errors and intervals over the
// determined directions.
void fill_covariance(const UncertaintyInput& in, UncertaintyResult& r) {
  const Eigen::Index p = r.p;
  const double s2 = r.variance_factor;
  const Eigen::VectorXd& sv = r.singular_values;
  const Eigen::MatrixXd& w = r.right_singular_vectors;
  // Shape of the covariance in scaled coordinates, over determined directions.
  Eigen::MatrixXd shape = Eigen::MatrixXd::Zero(p, p);
  for (Eigen::Index i = 0; i < p; ++i)
    if (r.direction_determined[i]) shape.noalias() += w.col(i) * w.col(i).transpose() / (sv(i) * sv(i));
  shape = (r.scale.asDiagonal() * shape * r.scale.asDiagonal()).eval();  // parameter units

  r.covariance = Eigen::MatrixXd::Constant(p, p, kNaN);
  r.correlation = Eigen::MatrixXd::Constant(p, p, kNaN);
  r.std_error = Eigen::VectorXd::Constant(p, kInfinite);
  r.ci95.assign(p, {-kInfinite, kInfinite});
  for (Eigen::Index j = 0; j < p; ++j) {
    r.correlation(j, j) = 1.0;
    if (!r.identifiable[j]) {
      r.covariance(j, j) = kInfinite;
      continue;
    }
    for (Eigen::Index k = 0; k < p; ++k) {
      if (!r.identifiable[k]) continue;
      if (std::isfinite(s2)) r.covariance(j, k) = s2 * shape(j, k);
      if (k != j) r.correlation(j, k) = std::clamp(shape(j, k) / std::sqrt(shape(j, j) * shape(k, k)), -1.0, 1.0);
    }
    if (!std::isfinite(s2)) {
      r.covariance(j, j) = kInfinite;
      continue;
    }
    r.std_error(j) = std::sqrt(r.covariance(j, j));
    const double half = r.t_quantile * r.std_error(j);
    r.ci95[j] = {in.estimate(j) - half, in.estimate(j) + half};
  }
}

}  // namespace

namespace {

// Long by design: the reduced analysis and every per-parameter field widened
// back to p, field by field, so that none is missed.
UncertaintyResult analyse_with_held(const UncertaintyInput& in);

}  // namespace

namespace {

// No parameter held: the analysis itself.
UncertaintyResult analyse_free(const UncertaintyInput& in) {
  const bool logs = any_log_scale(in);
  const UncertaintyInput lin = logs ? in_log_coordinates(in) : in;
  UncertaintyResult r = conventions(lin);
  r.held.assign(r.p, false);
  const Eigen::MatrixXd js = lin.jacobian * r.scale.asDiagonal();
  decide_rank(lin, js, r);
  fill_covariance(lin, r);

  // QR of the scaled Jacobian: the columns of R have the inner products of
  // the columns of Js, so every subset is analysed on a small matrix.
  const Eigen::Index m = std::min(js.rows(), js.cols());
  Eigen::MatrixXd r_factor = Eigen::MatrixXd::Zero(m, js.cols());
  if (m > 0) {
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(js);
    r_factor = qr.matrixQR().topRows(m).triangularView<Eigen::Upper>();
  }
  const identifiability::Analysis analysis = identifiability::analyse(lin, r_factor, r);
  if (logs) map_back_to_p(in, r);
  std::vector<std::string> names = statement_names(in, r);
  r.names.swap(names);
  r.statements = identifiability::statements(in, r, analysis, names);
  r.names.swap(names);
  return r;
}

}  // namespace

UncertaintyResult analyse_uncertainty(const UncertaintyInput& in) {
  check_input(in);
  UncertaintyResult r = in.held.empty() ? analyse_free(in) : analyse_with_held(in);
  // "All 3 parameters are determined" holds only for an exact model.
  if (in.model_rejected && !r.statements.empty() && r.statements[0].back() == '.')
    r.statements[0].back() = ';', r.statements[0] +=
                                  " that is, if the model were exact: the lack-of-fit test finds it is not, so the "
                                  "intervals are too narrow.";
  return r;
}

namespace {

// Held parameters (at a bound): the analysis of the free columns alone,
// then every per-parameter field widened back to p with the held ones NaN.
UncertaintyResult analyse_with_held(const UncertaintyInput& in) {
  const Eigen::Index p = in.jacobian.cols();
  std::vector<bool> is_held(p, false);
  require(in.held_notes.size() == in.held.size(), "held_notes must have one sentence per held parameter");
  for (int j : in.held) {
    require(j >= 0 && j < p && !is_held[j], "held must be distinct parameter indices");
    is_held[j] = true;
  }
  std::vector<int> free;
  for (Eigen::Index j = 0; j < p; ++j)
    if (!is_held[j]) free.push_back(static_cast<int>(j));
  const Eigen::Index f = static_cast<Eigen::Index>(free.size());
  UncertaintyInput reduced = in;
  reduced.held.clear();
  reduced.held_notes.clear();
  reduced.model_rejected = false;  // said once, in this overview
  reduced.jacobian.resize(in.jacobian.rows(), f);
  reduced.estimate.resize(f);
  reduced.names.clear();
  reduced.log_scale.clear();
  const bool given_scale = in.scale.size() || any_log_scale(in);
  if (given_scale) reduced.scale.resize(f);
  // Names and scales of every parameter (in log p where asked).
  const UncertaintyResult full_names = conventions(any_log_scale(in) ? in_log_coordinates(in) : in);
  for (Eigen::Index k = 0; k < f; ++k) {
    reduced.jacobian.col(k) = in.jacobian.col(free[k]);
    reduced.estimate(k) = in.estimate(free[k]);
    reduced.names.push_back(full_names.names[free[k]]);
    if (given_scale) reduced.scale(k) = full_names.scale(free[k]);
    if (!in.log_scale.empty()) reduced.log_scale.push_back(in.log_scale[free[k]]);
  }
  UncertaintyResult sub = f > 0 ? analyse_uncertainty(reduced) : conventions(reduced);
  UncertaintyResult r = sub;
  r.p = static_cast<int>(p);
  r.names = full_names.names;
  r.estimate = in.estimate;
  r.scale = full_names.scale;
  r.std_error = Eigen::VectorXd::Constant(p, kNaN);
  r.ci95.assign(p, {kNaN, kNaN});
  r.covariance = Eigen::MatrixXd::Constant(p, p, kNaN);
  r.correlation = Eigen::MatrixXd::Constant(p, p, kNaN);
  r.identifiable.assign(p, false);
  r.held = is_held;
  r.right_singular_vectors = Eigen::MatrixXd::Zero(p, f);
  for (Eigen::Index j = 0; j < p; ++j) r.correlation(j, j) = 1.0;
  for (Eigen::Index a = 0; a < f; ++a) {
    r.std_error(free[a]) = sub.std_error(a);
    r.ci95[free[a]] = sub.ci95[a];
    r.identifiable[free[a]] = sub.identifiable[a];
    r.right_singular_vectors.row(free[a]) = sub.right_singular_vectors.row(a);
    for (Eigen::Index b = 0; b < f; ++b) {
      r.covariance(free[a], free[b]) = sub.covariance(a, b);
      r.correlation(free[a], free[b]) = sub.correlation(a, b);
    }
  }
  for (auto& subset : r.subsets)
    for (int& member : subset.members) member = free[member];
  for (int& member : r.largest_identifiable_subset) member = free[member];

  // The overview (always the first statement) says what is held.
  std::string held_names;
  for (int j : in.held) held_names += (held_names.empty() ? "" : ", ") + r.names[j];
  const std::string cond = std::isfinite(sub.condition_number)
                               ? "condition number " + format_significant(sub.condition_number, 2) +
                                     " of the free parameters' scaled Jacobian"
                               : "their scaled Jacobian is rank deficient";
  std::string overview = std::to_string(in.held.size()) + " of the " + std::to_string(p) + " parameters " +
                         (in.held.size() == 1 ? "is" : "are") + " at a bound of the fit and held there (" + held_names +
                         "), not determined by the data; ";
  if (f == 0)
    overview += "no parameter is left free.";
  else if (sub.rank == f)
    overview += "the other " + std::to_string(f) + (f == 1 ? " is" : " are") + " determined (" + cond + ").";
  else
    overview += "the data determine " + std::to_string(sub.rank) + " of the other " + std::to_string(f) +
                " parameter directions (" + cond + ").";
  std::vector<std::string> statements;
  statements.push_back(overview);
  const std::size_t convention = sub.statements.size() > 1 && f > 0 ? 1 : 0;
  for (std::size_t i = f > 0 ? 1 : 0; i <= convention && i < sub.statements.size(); ++i)
    statements.push_back(sub.statements[i]);
  statements.insert(statements.end(), in.held_notes.begin(), in.held_notes.end());
  for (std::size_t i = convention + 1; f > 0 && i < sub.statements.size(); ++i) statements.push_back(sub.statements[i]);
  r.statements = statements;
  return r;
}

}  // namespace

nlohmann::json to_json(const UncertaintyResult& r) {
  nlohmann::json j;
  j["n"] = r.n;
  j["p"] = r.p;
  j["dof"] = r.dof;
  j["rank"] = r.rank;
  j["numerical_rank"] = r.numerical_rank;
  j["ssr"] = finite_or_null(r.ssr);
  j["variance_factor"] = finite_or_null(r.variance_factor);
  j["sigma_convention"] = r.sigma_convention;
  j["t_quantile"] = finite_or_null(r.t_quantile);
  j["names"] = r.names;
  j["estimate"] = vector_json(r.estimate);
  j["scale"] = vector_json(r.scale);
  j["std_error"] = vector_json(r.std_error);
  nlohmann::json ci = nlohmann::json::array();
  for (const auto& c : r.ci95) ci.push_back({finite_or_null(c[0]), finite_or_null(c[1])});
  j["ci95"] = std::move(ci);
  j["covariance"] = matrix_json(r.covariance);
  j["correlation"] = matrix_json(r.correlation);
  j["singular_values"] = vector_json(r.singular_values);
  j["condition_number"] = finite_or_null(r.condition_number);
  j["identifiable"] = r.identifiable;
  j["held"] = r.held;
  j["statements"] = r.statements;
  nlohmann::json subsets = nlohmann::json::array();
  for (const auto& s : r.subsets) {
    nlohmann::json names = nlohmann::json::array();
    for (int k : s.members) names.push_back(r.names.at(k));
    subsets.push_back({{"members", s.members},
                       {"member_names", std::move(names)},
                       {"collinearity_index", finite_or_null(s.collinearity_index)},
                       {"identifiable", s.identifiable}});
  }
  j["subsets"] = std::move(subsets);
  j["largest_identifiable_subset"] = r.largest_identifiable_subset;
  nlohmann::json largest = nlohmann::json::array();
  for (int k : r.largest_identifiable_subset) largest.push_back(r.names.at(k));
  j["largest_identifiable_subset_names"] = std::move(largest);
  j["collinearity_threshold"] = finite_or_null(r.collinearity_threshold);
  j["rank_tolerance"] = finite_or_null(r.rank_tolerance);
  j["max_relative_std_error"] = finite_or_null(r.max_relative_std_error);
  j["scaling"] = r.scaling;
  return j;
}

}  // namespace ancfit

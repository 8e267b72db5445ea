// Identifiability stated in words (calibration.md §5): the dropped and weak
// directions of the scaled Jacobian as combinations of named parameters,
// one sentence per parameter, strong correlations and the collinearity
// indices.  The mathematics is in identifiability.cpp; conventions in
// uncertainty.hpp.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

#include "ancfit/general/format.hpp"
#include "identifiability.hpp"

namespace ancfit::identifiability {

namespace {

constexpr double kWeakRatio = 1e-3;        // kept direction with s_i < 1e-3 s_max: "weakly determined"
constexpr double kTermDrop = 0.005;        // term shown if its relative weight >= 0.005 of the largest
constexpr double kCorrelationWarn = 0.95;  // |r| above which a pair is reported

// format_significant, with a NaN of either sign written "nan" (printf writes
// "-nan" for the NaN of 0/0, whose sign bit is set).
std::string significant(double v, int digits) { return std::isnan(v) ? "nan" : format_significant(v, digits); }

std::string percent(double fraction) { return significant(100.0 * fraction, 2) + " %"; }

// "±480 % of the parameter values", or "±1.9e+04 times the parameter values".
std::string relative_spread(double fraction) {
  if (fraction > 10.0) return "±" + significant(fraction, 2) + " times the parameter values";
  return "±" + percent(fraction) + " of the parameter values";
}

std::string join_names(const std::vector<int>& idx, const std::vector<std::string>& names, const char* last = " and ") {
  std::string s;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    if (k) s += (k + 1 == idx.size()) ? last : ", ";
    s += names[idx[k]];
  }
  return s;
}

std::string brace_names(const std::vector<int>& idx, const std::vector<std::string>& names) {
  std::string s = "{";
  for (std::size_t k = 0; k < idx.size(); ++k) s += (k ? ", " : "") + names[idx[k]];
  return s + "}";
}

// A linear combination written in parameter units.  `raw[k]` is the
// coefficient of parameter idx[k] in parameter units; `rel[k]` its weight in
// scaled (relative) units, which decides the leading term (normalized to 1)
// and which terms are too small to show.  The first shown term is positive.
std::string combination(const std::vector<int>& idx, const std::vector<double>& raw, const std::vector<double>& rel,
                        const std::vector<std::string>& names, double drop = kTermDrop) {
  std::size_t lead = 0;
  for (std::size_t k = 1; k < idx.size(); ++k)
    if (std::abs(rel[k]) > std::abs(rel[lead])) lead = k;
  const double big = std::abs(rel[lead]);
  std::vector<std::size_t> shown;
  for (std::size_t k = 0; k < idx.size(); ++k)
    if (std::abs(rel[k]) >= drop * big) shown.push_back(k);
  double norm = raw[lead];
  if (raw[shown.front()] / norm < 0.0) norm = -norm;
  std::string s;
  for (std::size_t q = 0; q < shown.size(); ++q) {
    const std::size_t k = shown[q];
    const double c = raw[k] / norm;
    const std::string mag = significant(std::abs(c), 2);
    const std::string coef = (mag == "1") ? "" : mag + " ";
    if (q == 0)
      s += (c < 0.0 ? "-" : "") + coef + names[idx[k]];
    else
      s += (c < 0.0 ? " - " : " + ") + coef + names[idx[k]];
  }
  return s;
}

// Direction w (scaled coordinates) restricted to idx, in parameter units.
std::string direction_text(const std::vector<int>& idx, const Eigen::VectorXd& w, const Eigen::VectorXd& scale,
                           const std::vector<std::string>& names, double drop = kTermDrop) {
  std::vector<double> raw, rel;
  for (int j : idx) {
    raw.push_back(scale(j) * w(j));
    rel.push_back(w(j));
  }
  return combination(idx, raw, rel, names, drop);
}

// Functional f.q (scaled coordinates) restricted to idx, in parameter units.
std::string functional_text(const std::vector<int>& idx, const Eigen::VectorXd& f, const Eigen::VectorXd& scale,
                            const std::vector<std::string>& names) {
  std::vector<double> raw, rel;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    raw.push_back(f(k) / scale(idx[k]));
    rel.push_back(f(k));
  }
  return combination(idx, raw, rel, names);
}

// The overview (rank, condition number) and the variance convention.
void overview(const UncertaintyResult& r, std::vector<std::string>& out) {
  const int p = r.p;
  const std::string cond = std::isfinite(r.condition_number)
                               ? "condition number " + significant(r.condition_number, 2) + " of the scaled Jacobian"
                               : "the scaled Jacobian is rank deficient";
  if (r.rank == p && p == 1)
    out.push_back("The parameter is determined by the data (" + cond + ").");
  else if (r.rank == p)
    out.push_back("All " + std::to_string(p) + " parameters are determined by the data (" + cond + ").");
  else
    out.push_back("The data determine " + std::to_string(r.rank) + " of " + std::to_string(p) +
                  " parameter directions; " + std::to_string(p - r.rank) + (p - r.rank > 1 ? " are" : " is") +
                  " not (" + cond + ").");
  const std::string np = "n = " + std::to_string(r.n) + (r.n == 1 ? " residual" : " residuals") +
                         ", p = " + std::to_string(p) + (p == 1 ? " parameter" : " parameters");
  if (r.sigma_convention == "given") {
    if (r.dof > 0)
      out.push_back(
          "Weights were 1/sigma (sigma given): variance factor 1 (" + np + "); SSR/(n - p) = " + significant(r.ssr, 3) +
          "/" + std::to_string(r.dof) + " = " + significant(r.ssr / r.dof, 2) +
          " (whether that is too far from 1 for the model to be right is the " + "lack-of-fit test's to say).");
    else
      out.push_back("Weights were 1/sigma (sigma given) but n - p = " + std::to_string(r.dof) + " (" + np +
                    "): the 95 % intervals use the normal quantile " + significant(r.t_quantile, 3) + ".");
  } else {
    if (r.dof > 0)
      out.push_back("No sigma given: residual variance estimated as SSR/(n - p) = " +
                    significant(r.variance_factor, 3) + " with n - p = " + std::to_string(r.dof) + " (" + np + ").");
    else
      out.push_back("No sigma given and n - p = " + std::to_string(r.dof) + " (" + np +
                    "): the residual variance cannot be estimated, so every standard error is unbounded.");
  }
}

// "(singular value 3.1e-09 of 4.1)", with how far the data fix directions
// dropped by the noise test alone.
std::string singular_value_clause(const UncertaintyInput& in, const UncertaintyResult& r,
                                  const std::vector<int>& dirs) {
  const Eigen::VectorXd& sv = r.singular_values;
  const double s_max = sv(0);
  std::string s = dirs.size() > 1 ? "singular values " : "singular value ";
  double worst = 0.0;
  bool noise = false;
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    const int i = dirs[k];
    s += (k ? ", " : "") + significant(sv(i), 2);
    if (sv(i) > 0.0 && sv(i) > in.rank_tolerance * s_max) {  // dropped by the noise test only
      noise = true;
      worst = std::max(worst, std::sqrt(r.variance_factor) / sv(i));
    }
  }
  s += " of " + significant(s_max, 2);
  if (noise)
    s += "; the data fix " + std::string(dirs.size() > 1 ? "them" : "it") + " only to " + relative_spread(worst);
  return "(" + s + ")";
}

// One sentence per group of parameters tied by dropped directions.
void group_statement(const UncertaintyInput& in, const UncertaintyResult& r, const DroppedGroup& g,
                     std::vector<std::string>& out) {
  const auto& names = r.names;
  const Eigen::MatrixXd& w = r.right_singular_vectors;
  const auto& mem = g.members;
  const auto& dg = g.directions;
  const int gsize = static_cast<int>(mem.size());
  const int a = static_cast<int>(dg.size());
  const int c = gsize - a;
  const std::string clause = singular_value_clause(in, r, dg);
  if (gsize == 1) {
    const double s = r.singular_values(dg.front());
    const bool noise = s > 0.0 && s > in.rank_tolerance * r.singular_values(0);
    out.push_back(names[mem[0]] + " is not determined: the residuals " + (noise ? "barely depend" : "do not depend") +
                  " on it " + clause + ".");
    return;
  }
  std::vector<std::string> null_texts;
  for (int i : dg) {
    // Show every member that makes a parameter unidentifiable (|w_j| > tol).
    double lead = 0.0;
    for (int j : mem) lead = std::max(lead, std::abs(w(j, i)));
    null_texts.push_back(
        direction_text(mem, w.col(i), r.scale, names, std::min(kTermDrop, in.involvement_tolerance / lead)));
  }
  if (c == 1) {
    const std::string det = functional_text(mem, g.determined, r.scale, names);
    if (a == 1)
      out.push_back("only " + det + " is determined; " + null_texts[0] + " is not " + clause + ".");
    else
      out.push_back("only " + det + " is determined; a change of " + join_names(mem, names) +
                    " that keeps it fixed is not " + clause + ".");
  } else if (c <= 0) {
    out.push_back("none of " + join_names(mem, names, " or ") + " is determined " + clause + ".");
  } else if (a == 1) {
    out.push_back("the combination " + null_texts[0] + " is not determined " + clause + ".");
  } else {
    std::string list;
    for (int k = 0; k < a; ++k) list += (k ? (k + 1 == a ? " and " : ", ") : "") + null_texts[k];
    out.push_back("the combinations " + list + " are not determined " + clause + ".");
  }
}

// Weakly determined (kept) directions.
void weak_statements(const UncertaintyResult& r, std::vector<std::string>& out) {
  const int p = r.p;
  const Eigen::VectorXd& sv = r.singular_values;
  const double s_max = sv(0), s2 = r.variance_factor;
  std::vector<int> all(p);
  std::iota(all.begin(), all.end(), 0);
  for (int i = 0; i < p; ++i) {
    if (!r.direction_determined[i] || !(sv(i) < kWeakRatio * s_max)) continue;
    std::string s = "the combination " + direction_text(all, r.right_singular_vectors.col(i), r.scale, r.names) +
                    " is only weakly determined (singular value " + significant(sv(i), 2) + " of " +
                    significant(s_max, 2);
    if (std::isfinite(s2)) s += "; " + relative_spread(std::sqrt(s2) / sv(i));
    out.push_back(s + ").");
  }
}

// A log_scale parameter's sentence, in p: the interval is asymmetric.
std::string log_scale_sentence(const std::string& name, double p, double se, const std::array<double, 2>& ci) {
  char text[256];
  std::snprintf(text, sizeof text,
                "%s = %.4g ± %.2g (relative standard error %.2g %%; 95 %% interval [%.4g, %.4g], linearized in log p)",
                name.c_str(), p, se, 100.0 * se / p, ci[0], ci[1]);
  return text;
}

// One sentence per parameter, then the strong correlations among identifiable
// ones.  r.names are the statements' names (log(name) for a log_scale one),
// names_in_p the parameters' own; r's values are in p.
void parameter_statements(const UncertaintyInput& in, const UncertaintyResult& r,
                          const std::vector<std::string>& names_in_p, std::vector<std::string>& out) {
  const int p = r.p;
  const auto& names = r.names;
  for (int j = 0; j < p; ++j) {
    const double est = r.estimate(j), se = r.std_error(j);
    const bool log_scale = !in.log_scale.empty() && in.log_scale[j];
    const std::string& name_in_p = names_in_p[j];
    if (!r.identifiable[j]) {
      out.push_back(names[j] +
                    " is not identifiable: its standard error is unbounded (it takes part in a "
                    "combination the data do not determine).");
    } else if (!std::isfinite(se)) {
      out.push_back(name_in_p + " = " + significant(est, 4) +
                    ": determined by the Jacobian, but its standard error is unbounded without an estimate of "
                    "the residual variance.");
    } else if (log_scale) {
      out.push_back(log_scale_sentence(name_in_p, est, se, r.ci95[j]));
    } else {
      const std::string rel = est != 0.0 ? "relative standard error " + percent(se / std::abs(est))
                                         : "relative standard error undefined at estimate 0";
      out.push_back(names[j] + " = " + significant(est, 4) + " ± " + significant(se, 2) + " (" + rel +
                    "; 95 % interval [" + significant(r.ci95[j][0], 4) + ", " + significant(r.ci95[j][1], 4) + "]).");
    }
  }
  for (int j = 0; j < p; ++j)
    for (int k = j + 1; k < p; ++k) {
      const double c = r.correlation(j, k);
      if (r.identifiable[j] && r.identifiable[k] && std::isfinite(c) && std::abs(c) > kCorrelationWarn)
        out.push_back("Warning: " + names[j] + " and " + names[k] + " are strongly correlated (r = " +
                      significant(c, 3) + "): the data mainly determine a combination of them.");
    }
}

// The largest identifiable subset and the pairs above the collinearity threshold.
void subset_statements(const UncertaintyInput& in, const UncertaintyResult& r, const Analysis& analysis,
                       std::vector<std::string>& out) {
  const int p = r.p;
  const auto& names = r.names;
  const auto& best = r.largest_identifiable_subset;
  const double thr = in.collinearity_threshold;
  const std::string how = analysis.enumerated
                              ? ""
                              : " (found greedily: p = " + std::to_string(p) + " > " +
                                    std::to_string(in.max_subset_parameters) + ", subsets not enumerated)";
  const std::string rule = "collinearity index <= " + significant(thr, 3);
  if (best.size() >= 2)
    out.push_back("Largest identifiable subset (" + rule + ")" + how + ": " + brace_names(best, names) + " (index " +
                  significant(analysis.best_gamma, 3) + ").");
  else if (best.size() == 1 && p >= 2)
    out.push_back("No two parameters are identifiable together (" + rule + ")" + how +
                  "; the best determined single one is " + names[best[0]] + ".");
  else if (best.size() == 1)
    out.push_back("Largest identifiable subset: " + brace_names(best, names) + ".");
  else
    out.push_back("No parameter is identifiable, not even alone.");
  for (const auto& s : r.subsets)
    if (s.members.size() == 2 && s.collinearity_index > thr)
      out.push_back("Not identifiable together: " + brace_names(s.members, names) + " (collinearity index " +
                    significant(s.collinearity_index, 2) + " > " + significant(thr, 3) + ").");
}

}  // namespace

std::vector<std::string> statements(const UncertaintyInput& in, const UncertaintyResult& r, const Analysis& analysis,
                                    const std::vector<std::string>& names_in_p) {
  if (r.p == 0) return {"No free parameters: nothing to determine."};
  std::vector<std::string> out;
  overview(r, out);
  for (const DroppedGroup& g : analysis.groups)
    if (!g.directions.empty()) group_statement(in, r, g, out);
  weak_statements(r, out);
  parameter_statements(in, r, names_in_p, out);
  subset_statements(in, r, analysis, out);
  return out;
}

}  // namespace ancfit::identifiability

// Identifiability stated in words (calibration.md §5): the dropped and weak
// directions of the scaled Jacobian as combinations of named parameters,
// one sentence per parameter, strong correlations, and Brun et al. (2001)
// collinearity indices for every subset.  Conventions: uncertainty.hpp.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "ancfit/fit/uncertainty.hpp"

namespace ancfit {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kWeakRatio = 1e-3;        // kept direction with s_i < 1e-3 s_max: "weakly determined"
constexpr double kTermDrop = 0.005;        // term shown if its relative weight >= 0.005 of the largest
constexpr double kCorrelationWarn = 0.95;  // |r| above which a pair is reported

std::string percent(double fraction) { return detail::format_significant(100.0 * fraction, 2) + " %"; }

// "±480 % of the parameter values", or "±1.9e+04 times the parameter values".
std::string relative_spread(double fraction) {
  if (fraction > 10.0) return "±" + detail::format_significant(fraction, 2) + " times the parameter values";
  return "±" + percent(fraction) + " of the parameter values";
}

std::string join_names(const std::vector<int>& idx, const std::vector<std::string>& names,
                       const char* last = " and ") {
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
std::string combination(const std::vector<int>& idx, const std::vector<double>& raw,
                        const std::vector<double>& rel, const std::vector<std::string>& names,
                        double drop = kTermDrop) {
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
    const std::string mag = detail::format_significant(std::abs(c), 2);
    const std::string coef = (mag == "1") ? "" : mag + " ";
    if (q == 0)
      s += (c < 0.0 ? "-" : "") + coef + names[idx[k]];
    else
      s += (c < 0.0 ? " - " : " + ") + coef + names[idx[k]];
  }
  return s;
}

// Direction w (scaled coordinates) restricted to idx, in parameter units.
std::string direction_text(const std::vector<int>& idx, const Eigen::VectorXd& w,
                           const Eigen::VectorXd& scale, const std::vector<std::string>& names,
                           double drop = kTermDrop) {
  std::vector<double> raw, rel;
  for (int j : idx) {
    raw.push_back(scale(j) * w(j));
    rel.push_back(w(j));
  }
  return combination(idx, raw, rel, names, drop);
}

// Functional f.q (scaled coordinates) restricted to idx, in parameter units.
std::string functional_text(const std::vector<int>& idx, const Eigen::VectorXd& f,
                            const Eigen::VectorXd& scale, const std::vector<std::string>& names) {
  std::vector<double> raw, rel;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    raw.push_back(f(k) / scale(idx[k]));
    rel.push_back(f(k));
  }
  return combination(idx, raw, rel, names);
}

struct SubsetEval {
  double gamma;
  bool identifiable;
};

// Brun's index of subset K and whether fitting K alone determines it, from
// the columns of R (a QR factor of the scaled Jacobian).
SubsetEval evaluate_subset(const Eigen::MatrixXd& r_factor, const std::vector<int>& members,
                           const UncertaintyInput& in, double s2) {
  const Eigen::Index k = static_cast<Eigen::Index>(members.size());
  Eigen::MatrixXd sub(r_factor.rows(), k);
  for (Eigen::Index c = 0; c < k; ++c) sub.col(c) = r_factor.col(members[c]);
  const double gamma = collinearity_index(sub);
  bool determined = std::isfinite(gamma) && r_factor.rows() >= k;
  if (determined) {
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(sub);
    const Eigen::VectorXd& s = svd.singularValues();
    const double s_min = s(k - 1), s_max = s(0);
    determined = s_min > 0.0 && s_min > in.rank_tolerance * s_max &&
                 (!std::isfinite(s2) || std::sqrt(s2) / s_min <= in.max_relative_std_error);
  }
  return {gamma, determined && gamma <= in.collinearity_threshold};
}

// Next combination of size k from {0..p-1} in lexicographic order.
bool next_combination(std::vector<int>& c, int p) {
  const int k = static_cast<int>(c.size());
  int i = k - 1;
  while (i >= 0 && c[i] == p - k + i) --i;
  if (i < 0) return false;
  ++c[i];
  for (int j = i + 1; j < k; ++j) c[j] = c[j - 1] + 1;
  return true;
}

}  // namespace

double collinearity_index(const Eigen::MatrixXd& columns) {
  const Eigen::Index k = columns.cols();
  if (k == 0) return 1.0;
  if (columns.rows() < k) return kInf;
  Eigen::MatrixXd s = columns;
  for (Eigen::Index c = 0; c < k; ++c) {
    const double norm = s.col(c).norm();
    if (!(norm > 0.0) || !std::isfinite(norm)) return kInf;
    s.col(c) /= norm;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(s);
  const double s_min = svd.singularValues()(k - 1);
  // Unit columns: s_min at round-off level means exactly collinear.
  if (!(s_min > 4.0 * static_cast<double>(k) * std::numeric_limits<double>::epsilon())) return kInf;
  return 1.0 / s_min;
}

namespace detail {

std::string format_significant(double v, int significant) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", significant, v);
  return buf;
}

void analyse_identifiability(const UncertaintyInput& in, const Eigen::MatrixXd& r_factor,
                             UncertaintyResult& r) {
  const int p = r.p;
  const auto& names = r.names;
  const Eigen::VectorXd& sv = r.singular_values;
  const Eigen::MatrixXd& w = r.right_singular_vectors;
  const double s2 = r.variance_factor;
  const double s_max = p > 0 ? sv(0) : 0.0;
  auto& out = r.statements;
  out.clear();
  r.subsets.clear();
  r.largest_identifiable_subset.clear();

  if (p == 0) {
    out.push_back("No free parameters: nothing to determine.");
    return;
  }

  // Overview and the variance convention.
  const std::string cond = std::isfinite(r.condition_number)
                               ? "condition number " + format_significant(r.condition_number, 2) + " of the scaled Jacobian"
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
      out.push_back("Weights were 1/sigma (sigma given): variance factor 1 (" + np + "); SSR/(n - p) = " +
                    format_significant(r.ssr, 3) + "/" + std::to_string(r.dof) + " = " +
                    format_significant(r.ssr / r.dof, 2) + ", a value far from 1 means the sigmas are off.");
    else
      out.push_back("Weights were 1/sigma (sigma given) but n - p = " + std::to_string(r.dof) + " (" + np +
                    "): the 95 % intervals use the normal quantile " + format_significant(r.t_quantile, 3) + ".");
  } else {
    if (r.dof > 0)
      out.push_back("No sigma given: residual variance estimated as SSR/(n - p) = " +
                    format_significant(r.variance_factor, 3) + " with n - p = " + std::to_string(r.dof) + " (" + np + ").");
    else
      out.push_back("No sigma given and n - p = " + std::to_string(r.dof) + " (" + np +
                    "): the residual variance cannot be estimated, so every standard error is unbounded.");
  }

  // Dropped directions, grouped by the null-space projector (basis free).
  std::vector<int> dropped;
  for (int i = 0; i < p; ++i)
    if (!r.direction_determined[i]) dropped.push_back(i);
  auto sv_clause = [&](const std::vector<int>& dirs) {
    std::string s = dirs.size() > 1 ? "singular values " : "singular value ";
    double worst = 0.0;
    bool noise = false;
    for (std::size_t k = 0; k < dirs.size(); ++k) {
      const int i = dirs[k];
      s += (k ? ", " : "") + format_significant(sv(i), 2);
      if (sv(i) > 0.0 && sv(i) > in.rank_tolerance * s_max) {  // dropped by the noise test only
        noise = true;
        worst = std::max(worst, std::sqrt(s2) / sv(i));
      }
    }
    s += " of " + format_significant(s_max, 2);
    if (noise)
      s += "; the data fix " + std::string(dirs.size() > 1 ? "them" : "it") + " only to " + relative_spread(worst);
    return "(" + s + ")";
  };
  if (!dropped.empty()) {
    Eigen::MatrixXd proj = Eigen::MatrixXd::Zero(p, p);
    for (int i : dropped) proj.noalias() += w.col(i) * w.col(i).transpose();
    const double tol = in.involvement_tolerance;
    std::vector<int> group(p, -1);
    int n_groups = 0;
    for (int j = 0; j < p; ++j) {
      if (group[j] >= 0 || std::sqrt(std::max(proj(j, j), 0.0)) <= tol) continue;
      std::vector<int> stack{j};
      group[j] = n_groups;
      while (!stack.empty()) {
        const int a = stack.back();
        stack.pop_back();
        for (int b = 0; b < p; ++b)
          if (group[b] < 0 && std::sqrt(std::max(proj(b, b), 0.0)) > tol && std::abs(proj(a, b)) > tol * tol) {
            group[b] = n_groups;
            stack.push_back(b);
          }
      }
      ++n_groups;
    }
    std::vector<std::vector<int>> members(n_groups), dirs(n_groups);
    for (int j = 0; j < p; ++j)
      if (group[j] >= 0) members[group[j]].push_back(j);
    for (int i : dropped) {
      int best = 0;
      double best_weight = -1.0;
      for (int g = 0; g < n_groups; ++g) {
        double weight = 0.0;
        for (int j : members[g]) weight += w(j, i) * w(j, i);
        if (weight > best_weight) best_weight = weight, best = g;
      }
      if (n_groups > 0) dirs[best].push_back(i);
    }
    for (int g = 0; g < n_groups; ++g) {
      const auto& mem = members[g];
      const auto& dg = dirs[g];
      if (dg.empty()) continue;
      const int gsize = static_cast<int>(mem.size());
      const int a = static_cast<int>(dg.size());
      const int c = gsize - a;
      if (gsize == 1) {
        const int i = dg.front();
        const bool noise = sv(i) > 0.0 && sv(i) > in.rank_tolerance * s_max;
        out.push_back(names[mem[0]] + " is not determined: the residuals " +
                      (noise ? "barely depend" : "do not depend") + " on it " + sv_clause(dg) + ".");
        continue;
      }
      std::vector<std::string> null_texts;
      for (int i : dg) {
        // Show every member that makes a parameter unidentifiable (|w_j| > tol).
        double lead = 0.0;
        for (int j : mem) lead = std::max(lead, std::abs(w(j, i)));
        null_texts.push_back(direction_text(mem, w.col(i), r.scale, names, std::min(kTermDrop, tol / lead)));
      }
      if (c == 1) {
        // The determined combination: orthogonal to every dropped direction within the group.
        Eigen::MatrixXd b(a, gsize);
        for (int k = 0; k < a; ++k)
          for (int q = 0; q < gsize; ++q) b(k, q) = w(mem[q], dg[k]);
        Eigen::JacobiSVD<Eigen::MatrixXd> svd(b, Eigen::ComputeFullV);
        const Eigen::VectorXd f = svd.matrixV().col(gsize - 1);
        const std::string det = functional_text(mem, f, r.scale, names);
        if (a == 1)
          out.push_back("only " + det + " is determined; " + null_texts[0] + " is not " + sv_clause(dg) + ".");
        else
          out.push_back("only " + det + " is determined; a change of " + join_names(mem, names) +
                        " that keeps it fixed is not " + sv_clause(dg) + ".");
      } else if (c <= 0) {
        out.push_back("none of " + join_names(mem, names, " or ") + " is determined " + sv_clause(dg) + ".");
      } else if (a == 1) {
        out.push_back("the combination " + null_texts[0] + " is not determined " + sv_clause(dg) + ".");
      } else {
        std::string list;
        for (int k = 0; k < a; ++k) list += (k ? (k + 1 == a ? " and " : ", ") : "") + null_texts[k];
        out.push_back("the combinations " + list + " are not determined " + sv_clause(dg) + ".");
      }
    }
  }

  // Weakly determined (kept) directions.
  std::vector<int> all(p);
  std::iota(all.begin(), all.end(), 0);
  for (int i = 0; i < p; ++i) {
    if (!r.direction_determined[i] || !(sv(i) < kWeakRatio * s_max)) continue;
    std::string s = "the combination " + direction_text(all, w.col(i), r.scale, names) +
                    " is only weakly determined (singular value " + format_significant(sv(i), 2) + " of " +
                    format_significant(s_max, 2);
    if (std::isfinite(s2)) s += "; " + relative_spread(std::sqrt(s2) / sv(i));
    out.push_back(s + ").");
  }

  // One sentence per parameter.
  for (int j = 0; j < p; ++j) {
    const double est = r.estimate(j), se = r.std_error(j);
    if (!r.identifiable[j]) {
      out.push_back(names[j] + " is not identifiable: its standard error is unbounded (it takes part in a "
                               "combination the data do not determine).");
    } else if (!std::isfinite(se)) {
      out.push_back(names[j] + " = " + format_significant(est, 4) +
                    ": determined by the Jacobian, but its standard error is unbounded without an estimate of "
                    "the residual variance.");
    } else {
      const std::string rel = est != 0.0 ? "relative standard error " + percent(se / std::abs(est))
                                         : "relative standard error undefined at estimate 0";
      out.push_back(names[j] + " = " + format_significant(est, 4) + " ± " + format_significant(se, 2) + " (" + rel +
                    "; 95 % interval [" + format_significant(r.ci95[j][0], 4) + ", " + format_significant(r.ci95[j][1], 4) +
                    "]).");
    }
  }

  // Strong correlations among identifiable parameters.
  for (int j = 0; j < p; ++j)
    for (int k = j + 1; k < p; ++k) {
      const double c = r.correlation(j, k);
      if (r.identifiable[j] && r.identifiable[k] && std::isfinite(c) && std::abs(c) > kCorrelationWarn)
        out.push_back("Warning: " + names[j] + " and " + names[k] + " are strongly correlated (r = " +
                      format_significant(c, 3) + "): the data mainly determine a combination of them.");
    }

  // Brun's collinearity index.
  const double thr = in.collinearity_threshold;
  std::vector<double> alone(p);  // scaled column norm if determined alone, else -1
  for (int j = 0; j < p; ++j) {
    const double norm = r_factor.rows() > 0 ? r_factor.col(j).norm() : 0.0;
    const bool ok = norm > 0.0 && (!std::isfinite(s2) || std::sqrt(s2) / norm <= in.max_relative_std_error);
    alone[j] = ok ? norm : -1.0;
  }
  std::vector<int> best;
  double best_gamma = kInf;
  auto consider = [&](const std::vector<int>& m, const SubsetEval& e) {
    if (!e.identifiable) return;
    // Ties (within round-off) keep the earlier subset in lexicographic order.
    if (m.size() > best.size() || (m.size() == best.size() && e.gamma < best_gamma * (1.0 - 1e-9))) {
      best = m;
      best_gamma = e.gamma;
    }
  };
  const bool enumerate = p <= in.max_subset_parameters;
  if (enumerate) {
    for (int k = 2; k <= p; ++k) {
      std::vector<int> m(k);
      std::iota(m.begin(), m.end(), 0);
      do {
        const SubsetEval e = evaluate_subset(r_factor, m, in, s2);
        r.subsets.push_back({m, e.gamma, e.identifiable});
        consider(m, e);
      } while (next_combination(m, p));
    }
  } else {
    // Greedy: start from the pair with the smallest index, add the parameter
    // that keeps the index smallest while the subset stays identifiable.
    for (int a = 0; a < p; ++a)
      for (int b = a + 1; b < p; ++b) {
        const std::vector<int> m{a, b};
        consider(m, evaluate_subset(r_factor, m, in, s2));
      }
    while (best.size() >= 2 && static_cast<int>(best.size()) < p) {
      std::vector<int> next;
      double next_gamma = kInf;
      for (int j = 0; j < p; ++j) {
        if (std::find(best.begin(), best.end(), j) != best.end()) continue;
        std::vector<int> m = best;
        m.insert(std::upper_bound(m.begin(), m.end(), j), j);
        const SubsetEval e = evaluate_subset(r_factor, m, in, s2);
        if (e.identifiable && e.gamma < next_gamma) next = m, next_gamma = e.gamma;
      }
      if (next.empty()) break;
      best = next;
      best_gamma = next_gamma;
    }
  }
  if (best.empty()) {
    int single = -1;
    for (int j = 0; j < p; ++j)
      if (alone[j] > 0.0 && (single < 0 || alone[j] > alone[single])) single = j;
    if (single >= 0) best = {single};
  }
  r.largest_identifiable_subset = best;

  const std::string how = enumerate ? "" : " (found greedily: p = " + std::to_string(p) + " > " +
                                               std::to_string(in.max_subset_parameters) +
                                               ", subsets not enumerated)";
  const std::string rule = "collinearity index <= " + format_significant(thr, 3);
  if (best.size() >= 2)
    out.push_back("Largest identifiable subset (" + rule + ")" + how + ": " + brace_names(best, names) +
                  " (index " + format_significant(best_gamma, 3) + ").");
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
                    format_significant(s.collinearity_index, 2) + " > " + format_significant(thr, 3) + ").");
}

}  // namespace detail

}  // namespace ancfit

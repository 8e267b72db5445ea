// Identifiability (calibration.md §5): the parameter groups tied by the
// dropped directions of the scaled Jacobian, and Brun et al. (2001)
// collinearity indices for every subset.  Conventions: uncertainty.hpp; the
// sentences are in identifiability_statements.cpp.
#include "identifiability.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

namespace ancfit {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct SubsetEval {
  double gamma;
  bool identifiable;
};

// Brun's index of subset K and whether fitting K alone determines it, from
// the columns of R (a QR factor of the scaled Jacobian).
SubsetEval evaluate_subset(const Eigen::MatrixXd& r_factor, const std::vector<int>& members, const UncertaintyInput& in,
                           double s2) {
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

// The groups of parameters connected through the projector on the dropped
// directions, each dropped direction assigned to the group it weighs most on.
std::vector<identifiability::DroppedGroup> dropped_groups(const UncertaintyInput& in, const UncertaintyResult& r) {
  const int p = r.p;
  const Eigen::MatrixXd& w = r.right_singular_vectors;
  std::vector<int> dropped;
  for (int i = 0; i < p; ++i)
    if (!r.direction_determined[i]) dropped.push_back(i);
  if (dropped.empty()) return {};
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
  std::vector<identifiability::DroppedGroup> groups(n_groups);
  for (int j = 0; j < p; ++j)
    if (group[j] >= 0) groups[group[j]].members.push_back(j);
  for (int i : dropped) {
    int best = 0;
    double best_weight = -1.0;
    for (int g = 0; g < n_groups; ++g) {
      double weight = 0.0;
      for (int j : groups[g].members) weight += w(j, i) * w(j, i);
      if (weight > best_weight) best_weight = weight, best = g;
    }
    if (n_groups > 0) groups[best].directions.push_back(i);
  }
  return groups;
}

// The one determined combination of a group whose members have one more
// dimension than its dropped directions: orthogonal to all of them.
void set_determined(const Eigen::MatrixXd& w, identifiability::DroppedGroup& g) {
  const int gsize = static_cast<int>(g.members.size());
  const int a = static_cast<int>(g.directions.size());
  if (gsize == 1 || a == 0 || gsize - a != 1) return;
  Eigen::MatrixXd b(a, gsize);
  for (int k = 0; k < a; ++k)
    for (int q = 0; q < gsize; ++q) b(k, q) = w(g.members[q], g.directions[k]);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(b, Eigen::ComputeFullV);
  g.determined = svd.matrixV().col(gsize - 1);
}

// Brun's collinearity index over the subsets (all of them, or greedily past
// max_subset_parameters): fills r.subsets and r.largest_identifiable_subset.
void largest_subset(const UncertaintyInput& in, const Eigen::MatrixXd& r_factor, UncertaintyResult& r,
                    identifiability::Analysis& analysis) {
  const int p = r.p;
  const double s2 = r.variance_factor;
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
  analysis.enumerated = p <= in.max_subset_parameters;
  if (analysis.enumerated) {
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
  analysis.best_gamma = best_gamma;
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

identifiability::Analysis identifiability::analyse(const UncertaintyInput& in, const Eigen::MatrixXd& r_factor,
                                                   UncertaintyResult& r) {
  Analysis analysis;
  r.subsets.clear();
  r.largest_identifiable_subset.clear();
  if (r.p == 0) return analysis;
  analysis.groups = dropped_groups(in, r);
  for (DroppedGroup& g : analysis.groups) set_determined(r.right_singular_vectors, g);
  largest_subset(in, r_factor, r, analysis);
  return analysis;
}

}  // namespace ancfit

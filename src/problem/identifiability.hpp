// Identifiability of a least-squares fit (conventions: uncertainty.hpp),
// private to analyse_uncertainty: the mathematics (identifiability.cpp) and
// its statements in words (identifiability_statements.cpp).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "ancfit/problem/uncertainty.hpp"

namespace ancfit::identifiability {

// Parameters tied together by the dropped directions of the scaled Jacobian
// (connected through the null-space projector, so the groups do not depend
// on the SVD's choice of basis).
struct DroppedGroup {
  std::vector<int> members;     // parameter indices, increasing
  std::vector<int> directions;  // the dropped directions assigned to the group
  // When exactly one combination of the members is determined: its
  // functional f (f . q, scaled coordinates, one entry per member); else empty.
  Eigen::VectorXd determined;
};

struct Analysis {
  std::vector<DroppedGroup> groups;
  double best_gamma = 0.0;  // collinearity index of r.largest_identifiable_subset
  bool enumerated = true;   // every subset evaluated (p <= max_subset_parameters), else greedy
};

// Fills subsets and largest_identifiable_subset of `r`, whose other fields
// are already set, and returns what the statements need besides.  `r_factor`
// is the R of a QR of the scaled Jacobian (min(n,p) x p).
Analysis analyse(const UncertaintyInput& in, const Eigen::MatrixXd& r_factor, UncertaintyResult& r);

// The sentences of uncertainty.hpp ("Statements") in their order.
// r.names are the names the statements use (log(name) for a log_scale
// parameter), names_in_p the parameters' own, for the sentences in p.
std::vector<std::string> statements(const UncertaintyInput& in, const UncertaintyResult& r, const Analysis& analysis,
                                    const std::vector<std::string>& names_in_p);

}  // namespace ancfit::identifiability

// Uncertainty and identifiability of a least-squares fit, from the weighted
// Jacobian at the optimum (calibration.md §4 and §5).  Pure linear algebra:
// no model code.  Implemented in src/problem/uncertainty.cpp (covariance,
// intervals, JSON), src/problem/identifiability.cpp (parameter groups, Brun's
// collinearity index) and src/problem/identifiability_statements.cpp (the
// statements in words).
//
// Conventions (all of them chosen here, and why):
//
// * Scaling.  The rank decision, the singular values, the condition number
//   and the statements use the SCALED Jacobian  Js = J * diag(d)  with
//   d_j = |estimate_j|, or 1 where estimate_j == 0 (or `scale` when given).
//   Its columns are the change of the weighted residuals for a 100 % change
//   of each parameter, so the decisions do not depend on the units (c10 in Pa
//   next to a dimensionless fy_scale).  The covariance is reported back in
//   parameter units: Cov = D Cov_q D.  A parameter whose estimate is tiny but
//   nonzero gets a tiny column and looks undetermined; pass `scale` for such
//   a parameter (e.g. its bound width).
//
// * Rank decision.  Write Js = U S W^T (JacobiSVD, all p right singular
//   vectors; when n < p the missing singular values are 0).  Direction w_i is
//   DETERMINED when both
//     s_i >  rank_tolerance * s_max                         (numerical rank)
//     sqrt(s2) / s_i <= max_relative_std_error              (noise level)
//   The second test: sqrt(s2)/s_i is the standard error of the combination
//   w_i . (p / d), i.e. of a move along w_i measured in fractions of the
//   parameter values.  With the default 1.0 a combination whose 1-sigma
//   uncertainty is larger than the parameters themselves (its 95 % interval
//   spans zero by twice the values: sign and size unknown) is reported as NOT
//   determined instead of with a meaningless finite error.  This is what
//   turns Mooney–Rivlin c10 - c01 at small strain (singular value small but
//   far above round-off) into "not determined".  Set it to +inf to get the
//   purely numerical decision.  When the variance is estimated and cannot be
//   (dof <= 0) only the numerical test is applied.  Noise-free synthetic data
//   with sigma estimated give s2 ~ 0, and then only the numerical test acts:
//   a combination that is determined in exact arithmetic is then reported
//   as determined.  rank_tolerance 1e-8 suits the exact (implicit
//   differentiation) Jacobian; with a finite-difference Jacobian set it to
//   about the relative difference error (1e-6 .. 1e-5).
//
// * Covariance.  Cov_q = s2 * W_r S_r^-2 W_r^T over the determined
//   directions only, never the pseudo-inverse's zero variance for a dropped
//   one.  Parameter j is IDENTIFIABLE when its component in the dropped
//   directions, sqrt(sum_dropped W_jk^2), is <= involvement_tolerance
//   (default 1e-3: a 100 % move along the undetermined combination changes it
//   by less than 0.1 % of its value).  A non-identifiable parameter gets
//   std_error = +inf, ci95 = [-inf, +inf], covariance(j,j) = +inf and
//   covariance/correlation NaN off the diagonal (correlation(j,j) = 1); JSON
//   writes every non-finite number as null.
//
// * Variance factor s2.  sigma_given: s2 = 1 (weights were 1/sigma).
//   Otherwise s2 = SSR / (n - p).  dof = n - p in both cases (not n - rank):
//   it is the §2 convention, the one PEST++/UCODE/Ceres users expect, and the
//   conservative one (smaller dof, wider t interval).  If dof <= 0 with sigma
//   estimated, s2 is +inf: every std_error is +inf and a statement says why.
//
// * Intervals.  ci95 = estimate -/+ t(0.975, dof) * std_error, Student t
//   (Boost).  With sigma given and dof <= 0 the normal quantile 1.96 is used
//   (the variance is known) and a statement says so.
//
// * Brun et al. (2001) collinearity index for every subset K of size >= 2:
//   gamma_K = 1 / sqrt(lambda_min(S_K^T S_K)) with S_K the columns of Js
//   normalized to unit length (so gamma does not depend on the scaling).
//   Computed as 1 / sigma_min(S_K) from the R factor of a QR of Js (exact,
//   independent of n).  gamma = 1 for orthogonal columns, 1/sqrt(1 - |cos|)
//   for two columns at an angle, +inf for exactly collinear (or zero)
//   columns.  Threshold default 20: Brun et al. call 10-15 critical, FME's
//   collin() (the R implementation) uses "less than about 20 is
//   identifiable"; 20 means the other parameters can compensate 95 % of a
//   change of the subset.  A subset is identifiable when gamma_K <=
//   threshold AND fitting only that subset would determine all its
//   directions by the two tests above (Brun pair the index with a
//   sensitivity measure for the same reason: a parameter with no effect is
//   orthogonal to everything).  Subsets are enumerated for p <=
//   max_subset_parameters (default 12: 4083 subsets, about 1 MB of JSON and
//   milliseconds; 16 would be 65519 subsets and ~15 MB); beyond that
//   `subsets` is empty and the largest identifiable subset is found greedily
//   (best pair, then add the parameter that keeps the index smallest).
//   largest_identifiable_subset: the identifiable subset with the most
//   members, ties broken by the smaller gamma; if no subset of size >= 2 is,
//   the single determined parameter with the largest scaled column; empty if
//   none.
//
// * Statements (plain sentences, in this order): an overview (rank,
//   condition number); the variance convention (with SSR/(n - p), which
//   should be near 1 when sigma is given); one per group of parameters tied
//   by dropped directions (groups from the null-space projector, so they do
//   not depend on the SVD's choice of basis); one per weakly determined kept
//   direction (s_i < 1e-3 s_max); one per parameter (value, standard error,
//   relative standard error, interval, or "not identifiable"); a warning per
//   pair of identifiable parameters with |correlation| > 0.95; the largest
//   identifiable subset; each pair with collinearity index above the
//   threshold.  Which parameters take part in a direction is decided in
//   relative (scaled) terms: for a dropped direction every parameter with
//   |w_j| > involvement_tolerance, for a weak one |w_j| >= 0.005 |w|_max (a
//   part that shows when rounded to 2 decimals).  A combination is WRITTEN
//   in parameter units, normalized to coefficient 1 on the parameter with
//   the largest relative part, first term positive, coefficients to 2
//   significant digits and 1 omitted: columns a, a for c10, c01 give
//   "only material.c10 + material.c01 is determined; material.c10 -
//   material.c01 is not (singular value 3.1e-09 of 4.1)" whatever the sizes
//   of c10 and c01.  In parameter units the determined combination of a
//   two-parameter group is unique (it is orthogonal to the null direction),
//   so this is the physical statement (shear modulus 2(c10 + c01)).
//
// Input errors (size mismatch, non-finite entries, non-positive scale) throw
// std::invalid_argument naming the field: they are programming errors of the
// caller, not user input.
#pragma once

#include <array>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

namespace ancfit {

struct UncertaintyInput {
  Eigen::MatrixXd jacobian;              // n x p, d(weighted residual)/d(parameter), parameter units
  Eigen::VectorXd residual;              // n weighted residuals at the optimum
  Eigen::VectorXd estimate;              // p
  std::vector<std::string> names;        // p display names; empty -> "p0", "p1", ...
  bool sigma_given = true;               // weights were 1/sigma: s2 = 1; else SSR/(n-p)
  double rank_tolerance = 1e-8;          // relative to s_max of the scaled Jacobian
  double max_relative_std_error = 1.0;   // noise-level test, see above; +inf disables
  double involvement_tolerance = 1e-3;   // component in a dropped direction that makes a parameter unidentifiable
  double collinearity_threshold = 20.0;  // Brun gamma above which a subset is not identifiable
  int max_subset_parameters = 12;        // enumerate all subsets up to this p
  Eigen::VectorXd scale;                 // optional p positive column scales; empty -> |estimate| (1 where 0)
  // Parameters held at a bound of the fit (distinct indices): analysed as
  // parameters fixed there, i.e. left out (dof = n - free parameters), and
  // reported with NaN std_error, ci95, covariance and correlation rows,
  // identifiable = false; the overview names them and held_notes[k], the
  // caller's sentence on held[k] (which bound, what to do), follows the
  // variance convention.
  std::vector<int> held;
  std::vector<std::string> held_notes;
  // Parameters linearized in log p (a scale parameter, whose likelihood is
  // asymmetric in p): empty, or one flag per parameter, whose estimate must
  // be > 0.  jacobian and estimate stay in p.  The analysis takes the
  // column times p and the estimate log p with scale 1 (a unit step in log p
  // is a 100 % change, as |p| is for the others; `scale` is then reported as
  // given), names the directions and groups in log(name), and maps the
  // per-parameter results back by the delta method: std_error p se_log,
  // ci95 [p exp(-t se_log), p exp(t se_log)], covariance rows and columns
  // times p.  The parameter's sentence is written in p.
  std::vector<bool> log_scale;
  // The fit's lack-of-fit test rejected the model: the overview adds that
  // the intervals hold only if the model were exact.
  bool model_rejected = false;
};

struct UncertaintyResult {
  int n = 0, p = 0, dof = 0;
  int rank = 0;            // determined directions (both tests)
  int numerical_rank = 0;  // directions passing the rank_tolerance test alone
  double ssr = 0.0, variance_factor = 1.0;
  std::string sigma_convention;  // "given" | "estimated"
  double t_quantile = 0.0;       // the factor used for ci95
  std::vector<std::string> names;
  Eigen::VectorXd estimate, scale;

  Eigen::VectorXd std_error;                // +inf when not identifiable
  std::vector<std::array<double, 2>> ci95;  // [-inf, +inf] when not identifiable
  Eigen::MatrixXd covariance, correlation;  // see header comment for non-identifiable rows

  // With held parameters the next three are of the free parameters' columns
  // (length and columns: their count; rows of w: p, zero for a held one).
  Eigen::VectorXd singular_values;         // of the scaled Jacobian, descending, length p
  Eigen::MatrixXd right_singular_vectors;  // p x p, columns w_i (scaled coordinates)
  std::vector<bool> direction_determined;  // per singular value
  double condition_number = 0.0;           // s_max / s_min; +inf if numerical_rank < p (a direction
                                           // dropped only by the noise test keeps its finite ratio)
  std::vector<bool> identifiable;
  std::vector<bool> held;  // per parameter: held at a bound (UncertaintyInput::held)
  std::vector<std::string> statements;

  struct Subset {
    std::vector<int> members;
    double collinearity_index;
    bool identifiable;
  };
  std::vector<Subset> subsets;  // all 2^p - p - 1 subsets of size >= 2 (p <= max_subset_parameters)
  std::vector<int> largest_identifiable_subset;
  double collinearity_threshold = 20.0;
  double rank_tolerance = 0.0, max_relative_std_error = 0.0;  // as used
  std::string scaling;                                        // "abs(estimate), 1 where 0" | "given"
};

UncertaintyResult analyse_uncertainty(const UncertaintyInput& in);

// Keys: n, p, dof, rank, ssr, variance_factor, sigma_convention, t_quantile,
// names, estimate, scale, scaling ("abs(estimate), 1 where 0" or "given"),
// std_error, ci95, covariance, correlation, singular_values,
// condition_number, identifiable, statements, subsets ([{members (indices),
// member_names, collinearity_index, identifiable}]),
// largest_identifiable_subset (indices), largest_identifiable_subset_names,
// collinearity_threshold, rank_tolerance, max_relative_std_error.  Every
// non-finite number is written as null.
nlohmann::json to_json(const UncertaintyResult& r);

// Student t quantile (Boost); dof <= 0 gives the normal quantile.
double student_t_quantile(double probability, double dof);

// Brun's collinearity index of the columns of `columns` (each normalized to
// unit length); +inf when a column is zero or the columns are collinear.
double collinearity_index(const Eigen::MatrixXd& columns);

}  // namespace ancfit

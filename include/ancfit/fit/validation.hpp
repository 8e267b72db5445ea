// Validation on held-out runs (`ancfit validate FIT.toml -o DIR`,
// docs/calibration.md "When the model is wrong"): for each case k, the fit
// of the other cases, then case k predicted with a band, and how often the
// held-out markers fall inside it.
//
// The prediction of case k (predict_markers, the core `ancfit predict`
// will share):
//  * mean: the model of case k at the other cases' estimates; a per-case
//    parameter, which the other cases cannot give, at the mean of their
//    per-case estimates (a random effect: case k is one more draw from the
//    population the other cases come from);
//  * variance at each marker, in m^2: J Sigma J^T (J the model's exact
//    derivatives at the markers, Sigma the estimates' covariance from the
//    fit of the other cases, a per-case parameter's entry its mean's, plus
//    tau^2 (1 + 1/m) for a new draw, tau^2 the spread between cases by
//    moments: the sample variance of the m per-case estimates less the
//    part their own noise puts into it, from the covariance), plus the
//    noise (sigma of the held-out run, or the fit's estimated variance over
//    the case's weight), plus where one is modelled the discrepancy's prior
//    variance (a new case's discrepancy, mean 0: validation.cpp says why
//    not conditioned on the others').
// A parameter held at a bound or not determined in the fit of the others
// enters with no variance (the notes say so: the band is too narrow there).
//
// Scores per case and overall, over every x and y of the held-out markers:
// the standardized errors (measured - predicted) / sd, the coverage of the
// central 50, 90 and 95 % bands, and the mean log predictive density (the
// Gaussian's, per datum).  The verdict: the calibration carries to runs it
// has not seen when the 95 % band covers at least kValidationCoverage of the
// held-out data in every case.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ancfit/problem/adequacy.hpp"
#include "ancfit/fit/fit_solve.hpp"
#include "ancfit/problem/fit_spec.hpp"

namespace ancfit {

inline constexpr double kValidationCoverage = 0.85;

// The model of case k at its markers (file order) with the variance of the
// prediction.  `values`: the full problem's parameters; `covariance`: theirs
// (non-finite entries taken as 0); `extra_variance_x/y`: per marker, added
// (noise, discrepancy), in m^2.
struct MarkerPrediction {
  Eigen::VectorXd x, y;                            // predicted, m
  Eigen::VectorXd x_sd, y_sd;                      // total predictive sd, m
  Eigen::VectorXd x_parameter_sd, y_parameter_sd;  // the parameters' share
};
MarkerPrediction predict_markers(const FitProblem& problem, int k, const std::vector<double>& values,
                                 const Eigen::MatrixXd& covariance, const Eigen::VectorXd& extra_variance_x,
                                 const Eigen::VectorXd& extra_variance_y);

struct PredictionScores {
  int n = 0;  // data scored (x and y of each marker)
  double coverage50 = 0.0, coverage90 = 0.0, coverage95 = 0.0;
  double log_score = 0.0;  // mean log predictive density per datum
  double rms_standardized = 0.0;
};
// Scores of measured data against a prediction (x and y together).
PredictionScores score_prediction(const Eigen::VectorXd& measured_x, const Eigen::VectorXd& measured_y,
                                  const MarkerPrediction& prediction);

struct HeldOutCase {
  std::string name;
  int index = 0;                    // in the fit file
  std::vector<std::string> labels;  // the held-out case's parameters
  std::vector<double> values, sds;  // their predicted values and sd
  std::vector<double> z;            // markers, file order
  Eigen::VectorXd x_measured, y_measured;
  MarkerPrediction prediction;
  Eigen::VectorXd noise_sd_x, noise_sd_y;  // the noise's share of the band
  PredictionScores scores;
  bool training_converged = false;
  double training_objective = 0.0;
  AdequacyResult training_adequacy;  // lack of fit of the fit of the others
  std::vector<std::string> notes;
};

struct Validation {
  std::string name;
  std::filesystem::path fit_file;
  bool sigma_given = true;
  std::vector<HeldOutCase> cases;
  PredictionScores overall;
  bool carries = true;
  std::vector<std::string> failing_cases;
  std::string verdict;
  std::vector<std::string> notes;
  double wall_time_s = 0.0;
};

struct ValidationOptions {
  bool quiet = false;
};

// Throws InputError for fewer than two cases, or [[material_test]] tables
// (a material test is not a run to hold out).
Validation validate_fit(const FitSpec& spec, const ValidationOptions& options = {});

nlohmann::json validation_json(const Validation& v);
std::string validation_markdown(const Validation& v);
// DIR/validation.json, DIR/predictions.csv, DIR/report.md (each atomically)
// and, with `plots`, DIR/plots/validation.{png,svg} (tools/plot_validation.py).
void write_validation(const Validation& v, const std::filesystem::path& directory, bool plots);

}  // namespace ancfit

// The fit specification (a TOML file under fits/, interfaces.md "Fit
// specification"): cases with their tank runs, free parameters, solver.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "ancfit/case/case.hpp"
#include "ancfit/fem/homogeneous_stress.hpp"

namespace ancfit {

enum class ParameterScope { Shared, PerCase };
enum class ParameterTransform { None, Log };
// The prior of `ancfit posterior` (posterior.hpp); the fit ignores it.
enum class ParameterPrior { Uniform, Normal };

struct FitParameterSpec {
  std::string name;  // dotted case path, e.g. hydro.fy_scale
  double initial = 0.0, lower = 0.0, upper = 0.0;
  ParameterScope scope = ParameterScope::Shared;
  ParameterTransform transform = ParameterTransform::None;
  // Uniform within [lower, upper] (default), or normal with prior_mean and
  // prior_sd (parameter units) truncated to [lower, upper].
  ParameterPrior prior = ParameterPrior::Uniform;
  double prior_mean = 0.0, prior_sd = 0.0;
};

struct FitCaseSpec {
  std::filesystem::path file;  // absolute
  std::filesystem::path data;  // absolute
  double weight = 1.0;
  std::vector<std::string> overrides;  // `set = ["key=value", ...]` applied to the case
  // `check_metadata = false`: the run's metadata (rpm, current_speed,
  // length_in_air, name) are not compared with the case (tank_data.hpp,
  // check_tank_run_metadata).
  bool check_metadata = true;
  // Not from a fit file: when set, replaces the case's [material] after the
  // file and its overrides are read (the law comparison, law_comparison.hpp,
  // fits one law after another this way).
  std::optional<MaterialSpec> material;
};

// A [[material_test]] table (material_test.hpp, docs/calibration.md
// "Material-test data"): a lab test of the material fitted with the tank
// runs, evaluated with the first case's material.
struct FitMaterialTestSpec {
  std::filesystem::path data;  // absolute
  double weight = 1.0;
  std::optional<HomogeneousTest> kind;  // the table's `kind`, when given
};

enum class MatchBy { Depth, ArcLength };

struct FitSolverSpec {
  std::string backend = "ceres";                    // ceres | nlopt
  std::string algorithm = "levenberg-marquardt";    // ceres: levenberg-marquardt | dogleg
  std::string local_algorithm = "LN_BOBYQA";        // nlopt G_MLSL_LDS local optimizer
  std::string jacobian = "exact";                   // exact | central
  int multistart = 0;
  unsigned seed = 1;
  std::string loss = "none";                        // none | huber | cauchy
  double loss_scale = 0.0;                          // 0: 1.345 (huber), 2.385 (cauchy)
  int max_iterations = 100;                         // ceres iterations / nlopt evaluations x 10
  int threads = 2;                                  // cases solved concurrently
  MatchBy match = MatchBy::Depth;
};

// The [discrepancy] table (discrepancy.hpp, docs/calibration.md "A
// discrepancy model"): a Gaussian process along the pipe added to the
// model; its amplitude (a fraction of each coordinate's RMS deflection),
// length scale (m) and correlation between cases estimated by the restricted
// marginal likelihood unless given.
enum class DiscrepancyModel { None, GaussianProcess };
inline constexpr double kDefaultCaseCorrelation = 0.75;
enum class DiscrepancyKernel { Matern52, SquaredExponential };
struct FitDiscrepancySpec {
  DiscrepancyModel model = DiscrepancyModel::None;
  DiscrepancyKernel kernel = DiscrepancyKernel::Matern52;
  std::optional<double> amplitude, length_scale;  // fixed when given
  // Fixed by default: the likelihood cannot tell a discrepancy common to the
  // cases from the shared parameters, which absorb it (measured: estimated,
  // it goes to 0 on the misspecified twin), so it is prior knowledge: a
  // load-model error is common to every rpm of one pipe.
  // case_correlation = "estimated" asks for it anyway.
  double case_correlation = kDefaultCaseCorrelation;
  bool estimate_case_correlation = false;
  // Bounds of the estimated ones: the amplitude at most max_amplitude (a
  // discrepancy as large as the profile explains the data without the
  // model); the length scale between these (default: twice the median
  // marker spacing, the span of the markers); the correlation in [0, 0.99].
  double max_amplitude = 0.25;
  std::optional<double> length_scale_lower, length_scale_upper;
};

// The [adequacy] table: the level of the lack-of-fit verdict (adequacy.hpp).
struct FitAdequacySpec {
  double level = 1e-3;
};

struct FitSpec {
  std::string name;
  std::filesystem::path source;
  std::vector<FitCaseSpec> cases;
  std::vector<FitParameterSpec> parameters;
  std::vector<FitMaterialTestSpec> material_tests;  // none unless the file has [[material_test]]
  FitSolverSpec solver;
  FitAdequacySpec adequacy;
  FitDiscrepancySpec discrepancy;
};

// Throws InputError "<file>:<line>: <key>: expected ..." for anything wrong
// (unknown keys, missing files, bounds not containing the initial value,
// non-positive bounds with transform = "log", unknown parameter paths ...).
FitSpec read_fit_spec(const std::filesystem::path& path);

}  // namespace ancfit

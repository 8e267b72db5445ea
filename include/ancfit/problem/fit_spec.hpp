// The fit specification (a TOML file under fits/, interfaces.md "Fit
// specification"): cases with their tank runs, free parameters, solver.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "ancfit/case/case.hpp"
#include "ancfit/fem/homogeneous_stress.hpp"
#include "ancfit/problem/derivative_method.hpp"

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

enum class FitBackend { Ceres, Nlopt };
enum class TrustRegion { LevenbergMarquardt, Dogleg };  // Ceres' strategies
enum class RobustLoss { None, Huber, Cauchy };

// The default scales of the robust losses (in units of the whitened
// residual): 95 % efficiency at the normal distribution (Holland and Welsch
// 1977).
inline constexpr double kHuberDefaultScale = 1.345;
inline constexpr double kCauchyDefaultScale = 2.385;

// When the optimizers stop, besides max_iterations.  Tight: a fit's
// optimum feeds the covariance and the information criteria, and a start
// costs little next to its forward solves.
struct FitTolerances {
  // Ceres: relative change of the cost, max-norm of the projected
  // gradient, relative change of the parameters.
  double function = 1e-12, gradient = 1e-14, parameter = 1e-10;
  // NLopt: relative change of the parameters and of the objective, for the
  // optimizer and for G_MLSL_LDS's local one.
  double xtol_rel = 1e-10, ftol_rel = 1e-14;
  double local_xtol_rel = 1e-8, local_ftol_rel = 1e-12;
};

struct FitSolverSpec {
  FitBackend backend = FitBackend::Ceres;
  TrustRegion trust_region = TrustRegion::LevenbergMarquardt;  // ceres
  // NLopt's own algorithm names (nlopt::opt takes them), checked by the reader.
  std::string nlopt_algorithm = "LN_BOBYQA";
  std::string local_algorithm = "LN_BOBYQA";  // G_MLSL_LDS's local optimizer
  DerivativeMethod jacobian = DerivativeMethod::Exact;
  int multistart = 0;
  unsigned seed = 1;
  RobustLoss loss = RobustLoss::None;
  double loss_scale = 0.0;   // 0: the default scale of the loss
  int max_iterations = 100;  // ceres iterations / nlopt evaluations x 10
  int threads = 2;           // cases solved concurrently
  MatchBy match = MatchBy::Depth;
  FitTolerances tolerances;
};

// Names as fit files spell them.
const char* to_string(FitBackend backend);
const char* to_string(RobustLoss loss);
const char* to_string(DerivativeMethod method);
// "levenberg-marquardt", "dogleg" or the NLopt algorithm.
std::string algorithm_name(const FitSolverSpec& solver);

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

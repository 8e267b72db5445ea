// Sensitivity studies of a case (`ancfit sensitivity`, calibration.md §6 and
// interfaces.md "Sensitivity result"): which parameter moves which part of
// the profile, and how much.
//
//   SensitivityStudy study(base_case, parameters, data);   // what is varied, against what
//   LocalResult  l = run_local(study, local_options);        // exact derivatives
//   OatResult    o = run_oat(study, sweeps, run_options);    // profile families
//   MorrisStudy  m = run_morris(study, morris_options, run_options);   // or study_design,
//                                                                     // evaluate_design, analyse_study
//   SobolStudy   s = run_sobol(study, sobol_options, run_options);
//   write_study_outputs(directory, study, result, write_options);
//
// Sources (src/sensitivity/): study.cpp (the study, its outputs, make_study),
// study_arguments.cpp (--param, --sweep), local.cpp, oat.cpp, global_study.cpp
// (evaluate_design, Morris and Sobol drivers), study_json.cpp, study_csv.cpp,
// study_report.cpp and study_write.cpp (the files); the estimators themselves
// are morris.hpp, sobol.hpp and sample_runner.hpp.
//
// Outputs (scalar quantities of interest), in this order and with these
// names: max_abs_x, max_abs_y, s_at_max_abs_x, s_at_max_abs_y (m; as
// `simulate --summary` reports them, over a sampling of 20 points per
// element), bottom_z (m), top_force_x, top_force_y, top_force_z (N, force
// of the top support on the pipe) and, when the study has data, misfit
// (sum of squared weighted residuals of the fit objective:
// weight ((x_model - x) / sigma_x)^2 + (...y)^2 over the markers, sigma = 1 m
// when the data give none, i.e. then in m^2).
//
// Morris and Sobol runs start from the solution of a nearby run fixed by the
// design alone (warm_samples.hpp; StudyRunOptions::warm_start = false: every
// run from a cold start), oat and local runs from a cold start, so the
// results depend only on the design: the same seed gives bitwise the same
// design, outputs and indices for any thread count, a resumed study those of
// an uninterrupted one, and a slice of the rows evaluated elsewhere (MPI) the
// same numbers.  A run that fails (no convergence, a marker depth not reached,
// impossible values) is recorded with its reason, counted and left out of the
// analysis; it never stops the study.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ancfit/case/markers.hpp"
#include "ancfit/case/case.hpp"
#include "ancfit/problem/fit_spec.hpp"
#include "ancfit/problem/forward_model.hpp"
#include "ancfit/sensitivity/morris.hpp"
#include "ancfit/sensitivity/sample_runner.hpp"
#include "ancfit/sensitivity/sobol.hpp"
#include "ancfit/data/profile.hpp"
#include "ancfit/solvers/simulate.hpp"
#include "ancfit/data/tank_data.hpp"

namespace ancfit {

// The outputs without the misfit, in order.
const std::vector<std::string>& study_output_names();
// "max |y|", "the bottom depth z", ... for sentences; the unit ("m", "N", or
// "" / "m^2" for the misfit) for tables.
std::string output_label(const std::string& output);
std::string output_unit(const std::string& output, bool sigma_given);

// One varied parameter: a dotted case path (parameters.hpp) and, for the
// global methods and default sweeps, its range.  log: sampled uniformly in
// ln(value) (the range must then be > 0); the Morris/Sobol ranges are then
// [ln lower, ln upper] and the effects are per fraction of that range.
struct StudyParameter {
  std::string name;
  double lower = 0.0, upper = 0.0;
  bool has_range = false;
  bool log = false;
};

// "NAME=LO:HI" or "NAME=LO:HI:log" (the --param option); InputError naming
// the option and what was expected.
StudyParameter parse_parameter_range(const std::string& text);

// Tank data to compare with: the run, where its markers are matched, and
// the weights.
struct StudyData {
  TankRun run;
  std::vector<MarkerLocation> markers;  // by depth z, or by s (match = arc length)
  Eigen::VectorXd sigma_x, sigma_y;     // from the data; 1 (m) when not given
  bool sigma_given = false;
  double weight = 1.0;  // the fit file's case weight
};

// Reads and checks (check_tank_run_geometry) a run for the case `c`.
StudyData load_study_data(const std::filesystem::path& path, const Case& c, MatchBy match = MatchBy::Depth,
                          double weight = 1.0, int free_parameters = 0);

class SensitivityStudy {
 public:
  // Checks the parameter names (InputError for an unknown or repeated one)
  // and the ranges that are given (finite, lower < upper, > 0 when log).
  SensitivityStudy(Case base, std::vector<StudyParameter> parameters, std::optional<StudyData> data = std::nullopt);

  const Case& base() const { return base_; }
  const std::vector<StudyParameter>& parameters() const { return parameters_; }
  std::vector<std::string> parameter_names() const;
  const std::vector<std::string>& output_names() const { return outputs_; }
  const std::optional<StudyData>& data() const { return data_; }
  bool has_data() const { return data_.has_value(); }

  // Parameter values of the base case (physical units).
  std::vector<double> base_values() const;
  // The base case with `values` (physical units, one per parameter) written in.
  Case case_at(const std::vector<double>& values) const;

  // Ranges for the estimators: physical, or [ln lower, ln upper] when log.
  // InputError when a parameter has no range.
  std::vector<ParameterRange> sampling_ranges(const char* method) const;
  // A design row in sampling coordinates -> physical values.
  std::vector<double> physical(const std::vector<double>& sampling_row) const;

  // Solves case_at(values) from a cold start and returns the outputs in the
  // order of output_names().  Pure and thread-safe.  Throws SolverError or
  // InputError when the run fails (also when the solve does not converge).
  std::vector<double> outputs(const std::vector<double>& values, SimulationResult* result = nullptr) const;
  // The same, the Newton solve started from `start` (the coordinates of
  // another run of this study; null: a cold start); `state`, when not null,
  // receives the solution's coordinates for runs started from this one.  A
  // warm start that fails (SolverError) is solved again from a cold start, so
  // a run fails only where a cold start fails too.  Pure in (values, start).
  std::vector<double> outputs_from(const std::vector<double>& values, const Eigen::VectorXd* start,
                                   Eigen::VectorXd* state) const;
  // The outputs of a finished simulation of this study's case.
  std::vector<double> outputs_of(const SimulationResult& result) const;

 private:
  Case base_;
  std::vector<StudyParameter> parameters_;
  std::optional<StudyData> data_;
  std::vector<std::string> outputs_;
};

// The study behind `ancfit sensitivity FILE`: FILE is a case, or a fit file
// (recognized by a [[case]] table) whose first case is the base case (with
// its `set` overrides and the [[parameter]] initial values written in: the
// nominal point of local and oat), whose [[parameter]] bounds are the ranges
// (transform "log" -> log sampling) and whose first data file gives the
// misfit.  `overrides` (--set) are applied to the case (and win over an
// initial value of the same key); `params` (--param), when not empty,
// replace the fit file's parameters; `data` (--data), when given, replaces
// the fit file's data file.
struct StudySource {
  std::filesystem::path file;
  bool is_fit = false;
  std::filesystem::path data;  // empty: none
  std::string case_file;       // the base case's file
};
SensitivityStudy make_study(const std::filesystem::path& file, const std::vector<std::string>& overrides,
                            const std::vector<StudyParameter>& params, const std::filesystem::path& data,
                            StudySource* source = nullptr);

// True when the TOML file has a [[case]] table (a fit specification).
bool is_fit_file(const std::filesystem::path& file);

// ---------------------------------------------------------------------------

struct StudyRunOptions {
  int threads = 0;       // 0 = hardware concurrency
  bool progress = true;  // done/total, failed, ETA on stderr
  // Resuming (oat, morris, sobol; local ignores both): rows of the design
  // already run, taken as they are, and a callback for each row run now
  // (SampleRunOptions::finished and on_run; the CLI's journal).  For oat a
  // row is a sweep value in order and its outputs are followed by the
  // profile's s, x, y, z blocks.
  const std::map<Eigen::Index, SampleOutcome>* finished = nullptr;
  std::function<void(Eigen::Index row, const SampleOutcome& outcome)> on_run;
  // Morris and Sobol: each run warm-started from its parent in the design's
  // plan (warm_samples.hpp); false: every run from a cold start.  The
  // outputs differ at the level of the solver tolerance.
  bool warm_start = true;
};

struct FailedRun {
  Eigen::Index row = 0;        // in the design (local: the central-difference runs)
  std::vector<double> values;  // physical parameter values
  std::string reason;
};

// Evaluates the outputs at every row [begin, end) of a design in sampling
// coordinates (run_samples on a thread pool); results[i] belongs to row
// begin + i and is empty for a failed run, which is also appended to
// `failures`.
std::vector<std::vector<double>> evaluate_design(const SensitivityStudy& study, const Eigen::MatrixXd& design,
                                                 Eigen::Index begin, Eigen::Index end, const StudyRunOptions& options,
                                                 std::vector<FailedRun>* failures);

// ------------------------------------------------------------------ local --

struct LocalOptions {
  double default_sigma = 1e-3;  // m, for markers when the data give no sigma (or no data)
  double relative_step = 1e-3;  // central differences of the scalar outputs: h = step * scale
  StudyRunOptions run;
};

// Local sensitivities at the base values.  Scaled by scale_j = |p_j|, or,
// when p_j = 0 (the scaled sensitivity would vanish), by the width of its
// range (upper - lower) when it has one, else by 1 (parameter units); the
// basis is recorded.
//   marker: ss_ij = (scale_j / sigma_i) dy_i/dp_j from the exact derivatives
//           (ForwardModel, implicit differentiation), x and y per marker;
//   css_j = sqrt(mean over markers and x/y of ss_ij^2) (PEST/UCODE);
//   output: scaled_sensitivity_oj = (scale_j / |y_o|) dy_o/dp_j by central
//           differences of the outputs (one-sided 3-point where a side fails).
struct LocalResult {
  std::vector<double> values, scale;
  std::vector<std::string> scale_basis;  // "|p|", "range", "1"
  std::vector<double> marker_z;          // depth of each marker (m)
  std::vector<std::optional<double>> marker_s;
  bool markers_from_data = false;
  Eigen::VectorXd model_x, model_y;  // at the markers
  Eigen::VectorXd sigma_x, sigma_y;
  std::string sigma_source;            // "data" or "assumed ... (why)"
  Eigen::MatrixXd dx_dp, dy_dp;        // markers x parameters
  Eigen::MatrixXd ss_x, ss_y;          // markers x parameters
  Eigen::VectorXd css;                 // per parameter
  std::vector<double> output_values;   // at the base values
  Eigen::MatrixXd output_derivative;   // outputs x parameters (NaN when the runs failed)
  Eigen::MatrixXd scaled_sensitivity;  // outputs x parameters (NaN for y = 0)
  std::vector<double> steps;           // h_j
  int runs = 0;                        // model solves
  std::vector<FailedRun> failures;
  double wall_time_s = 0.0;
  int threads = 1;
};

LocalResult run_local(const SensitivityStudy& study, const LocalOptions& options = {});

// Markers every 0.1 m of depth below the waterline, down to the deformed
// bottom of the base case and the bottom of the pipe.
std::vector<MarkerLocation> default_markers(const Case& c, double bottom_z, double spacing = kMarkerSpacing);

// -------------------------------------------------------------------- oat --

struct Sweep {
  std::string parameter;
  std::vector<double> values;
};

// "NAME=LO:HI:STEP" (LO, LO + STEP, ... up to HI inclusive) or
// "NAME=V1,V2,..." (the --sweep option).
Sweep parse_sweep(const std::string& text);
// `points` equally spaced values over the parameter's range (log-spaced when log).
Sweep sweep_over_range(const StudyParameter& parameter, int points);

struct SweepRun {
  double value = 0.0;
  bool ok = false;
  std::string reason;           // when failed
  std::vector<double> outputs;  // in the order of the study's outputs
  Profile profile;              // every ds of s
};

struct SweepResult {
  std::string parameter;
  std::vector<SweepRun> runs;
};

struct OatResult {
  std::vector<SweepResult> sweeps;
  double ds = 0.02;
  int runs = 0;
  std::vector<FailedRun> failures;  // row = index over all sweep values in order
  double wall_time_s = 0.0;
  int threads = 1;
};

// One parameter at a time, the others at the base values.  The study's
// parameters must include every swept one (make_study / the CLI do this).
OatResult run_oat(const SensitivityStudy& study, const std::vector<Sweep>& sweeps, const StudyRunOptions& options = {},
                  double ds = 0.02);

// -------------------------------------------------------- morris / sobol --

struct GlobalStudy {
  Eigen::MatrixXd design;                    // sampling coordinates
  std::vector<std::vector<double>> outputs;  // per row, empty when failed
  std::vector<FailedRun> failures;           // in row order
  int runs = 0;
  double wall_time_s = 0.0;
  int threads = 1;         // per process
  int ranks = 1;           // MPI processes the rows were split over
  bool warm_start = true;  // StudyRunOptions::warm_start of the evaluation
  unsigned seed = 1;
};

struct MorrisStudy : GlobalStudy {
  MorrisOptions options;
  MorrisResult indices;
};

struct SobolStudy : GlobalStudy {
  SobolOptions options;
  SobolResult indices;
};

// design -> evaluate_design -> analyse, on one process.
MorrisStudy run_morris(const SensitivityStudy& study, const MorrisOptions& options, const StudyRunOptions& run = {});
SobolStudy run_sobol(const SensitivityStudy& study, const SobolOptions& options, const StudyRunOptions& run = {});

// The same steps separately, for a caller that spreads the rows over
// processes (the MPI driver of the CLI): every process makes the same design
// (same seed, same design), evaluates its rows with evaluate_design, one
// gathers design, outputs and failures into the study and analyses.
Eigen::MatrixXd study_design(const SensitivityStudy& study, const MorrisOptions& options);
Eigen::MatrixXd study_design(const SensitivityStudy& study, const SobolOptions& options);
// Fills `result.indices` from result.design and result.outputs (result.options
// set); SolverError naming the failed-run count when too few runs are left.
void analyse_study(const SensitivityStudy& study, MorrisStudy& result);
void analyse_study(const SensitivityStudy& study, SobolStudy& result);

// ---------------------------------------------------------------- output --

// sensitivity.json (interfaces.md): method, parameters, outputs, the indices
// per output and parameter ({output: {parameter: value}}, null where
// undefined), failed_runs, runs, wall_time_s, seed (null for local and oat),
// and more (ranges, failures, data, ...; docs/sensitivity.md).
nlohmann::json study_json(const SensitivityStudy& study, const LocalResult& result);
nlohmann::json study_json(const SensitivityStudy& study, const OatResult& result);
nlohmann::json study_json(const SensitivityStudy& study, const MorrisStudy& result);
nlohmann::json study_json(const SensitivityStudy& study, const SobolStudy& result);

// report.md in plain words, a view of the result as study_json is; `source`
// (when not empty and not the case file) is named as the file the study was
// made from.
std::string study_report(const SensitivityStudy& study, const LocalResult& result, const std::string& source = "");
std::string study_report(const SensitivityStudy& study, const OatResult& result, const std::string& source = "");
std::string study_report(const SensitivityStudy& study, const MorrisStudy& result, const std::string& source = "");
std::string study_report(const SensitivityStudy& study, const SobolStudy& result, const std::string& source = "");

struct StudyWriteOptions {
  bool force = false;  // overwrite an existing DIR/sensitivity.json
  bool plots = true;   // run tools/plot_sensitivity.py
  std::string source;  // the file the study was made from (for the JSON and report)
};

// Writes DIR/sensitivity.json, the CSV tables, DIR/report.md and (plots)
// DIR/plots/*.png|svg, every file atomically; sensitivity.json last.
// InputError when DIR/sensitivity.json exists and not force.  Plotting
// failures are a warning on stderr, not an error.  Returns the JSON.
// Result: LocalResult, OatResult, MorrisStudy or SobolStudy.
template <typename Result>
nlohmann::json write_study_outputs(const std::filesystem::path& directory, const SensitivityStudy& study,
                                   const Result& result, const StudyWriteOptions& options);

}  // namespace ancfit

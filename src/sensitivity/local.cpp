// Local sensitivities at the base values: exact derivatives at the markers,
// central differences of the scalar outputs.
#include <algorithm>
#include <cmath>

#include "ancfit/case/markers.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/format.hpp"
#include "ancfit/sensitivity/sensitivity_study.hpp"
#include "ancfit/solvers/summary.hpp"
#include "sensitivity/study_support.hpp"

namespace ancfit {
using namespace study_detail;

std::vector<MarkerLocation> default_markers(const Case& c, double bottom_z, double spacing) {
  std::vector<MarkerLocation> markers;
  for (double z : marker_depths(deepest_marker_depth(c, bottom_z), spacing)) markers.push_back({z, {}});
  return markers;
}

namespace {

void check_local(const SensitivityStudy& study, const LocalOptions& options) {
  if (study.base().solver.method != SolverMethod::Steady)
    throw InputError(
        "local: the exact derivatives are of the steady solve; set solver.method = \"steady\" "
        "(e.g. --set solver.method=steady)");
  if (study.parameters().empty()) throw InputError("local: no parameters (give --param NAME or a fit file)");
  if (!(options.default_sigma > 0.0)) throw InputError("local: sigma must be > 0");
  if (!(options.relative_step > 0.0 && options.relative_step < 0.5))
    throw InputError("local: relative step must be in (0, 0.5)");
}

// scale_j (|p|, else the range width, else 1) and the difference step h_j.
void set_scales(const SensitivityStudy& study, const LocalOptions& options, LocalResult& out) {
  for (std::size_t j = 0; j < study.parameters().size(); ++j) {
    const StudyParameter& p = study.parameters()[j];
    const double v = out.values[j];
    if (v != 0.0)
      out.scale.push_back(std::abs(v)), out.scale_basis.push_back("|p|");
    else if (p.has_range)
      out.scale.push_back(p.upper - p.lower), out.scale_basis.push_back("range");
    else
      out.scale.push_back(1.0), out.scale_basis.push_back("1");
    out.steps.push_back(options.relative_step * out.scale.back());
  }
}

// The data's markers and sigma, or markers every 0.1 m down to the deformed
// bottom of the base run with the assumed sigma.
std::vector<MarkerLocation> set_markers(const SensitivityStudy& study, const LocalOptions& options,
                                        const SimulationResult& base_run, LocalResult& out) {
  std::vector<MarkerLocation> markers;
  if (study.has_data()) {
    markers = study.data()->markers;
    out.markers_from_data = true;
  } else {
    markers = default_markers(study.base(), summarize(base_run).bottom_z);
  }
  if (markers.empty()) throw InputError("local: no markers below the waterline");
  const Eigen::Index m = static_cast<Eigen::Index>(markers.size());
  if (study.has_data() && study.data()->sigma_given) {
    out.sigma_x = study.data()->sigma_x;
    out.sigma_y = study.data()->sigma_y;
    out.sigma_source = "data";
  } else {
    out.sigma_x = Eigen::VectorXd::Constant(m, options.default_sigma);
    out.sigma_y = out.sigma_x;
    out.sigma_source = "assumed " + format_significant(options.default_sigma * 1e3, 6) + " mm for every marker (" +
                       (study.has_data() ? "the data file gives no sigma_x/sigma_y" : "no data file") + ")";
  }
  for (const auto& marker : markers) out.marker_z.push_back(marker.z), out.marker_s.push_back(marker.s);
  return markers;
}

// Exact derivatives at the markers; ss and css from them.
void marker_sensitivities(const SensitivityStudy& study, const std::vector<MarkerLocation>& markers, LocalResult& out) {
  const int k = static_cast<int>(study.parameters().size());
  const Eigen::Index m = static_cast<Eigen::Index>(markers.size());
  const ForwardModel forward(study.base(), study.parameter_names(), markers);
  const ForwardEvaluation eval = forward.evaluate(out.values, true, DerivativeMethod::Exact);
  ++out.runs;
  out.model_x = eval.x;
  out.model_y = eval.y;
  out.dx_dp = eval.dx_dp;
  out.dy_dp = eval.dy_dp;
  out.ss_x.resize(m, k);
  out.ss_y.resize(m, k);
  out.css.resize(k);
  for (int j = 0; j < k; ++j) {
    double sum = 0.0;
    for (Eigen::Index i = 0; i < m; ++i) {
      out.ss_x(i, j) = out.scale[static_cast<std::size_t>(j)] / out.sigma_x(i) * eval.dx_dp(i, j);
      out.ss_y(i, j) = out.scale[static_cast<std::size_t>(j)] / out.sigma_y(i) * eval.dy_dp(i, j);
      sum += out.ss_x(i, j) * out.ss_x(i, j) + out.ss_y(i, j) * out.ss_y(i, j);
    }
    out.css(j) = std::sqrt(sum / double(2 * m));
  }
}

// The base values with parameter j moved by `steps` h_j.
void set_row(Eigen::MatrixXd& design, Eigen::Index row, const LocalResult& out, int j, double steps) {
  const int k = static_cast<int>(out.values.size());
  for (int i = 0; i < k; ++i) design(row, i) = out.values[static_cast<std::size_t>(i)];
  design(row, j) += steps * out.steps[static_cast<std::size_t>(j)];
}

// The runs of the scalar outputs' differences: rows 2j (+h), 2j + 1 (-h);
// where one side failed (e.g. a bound such as NR = 0 - h), a retry at +2h or
// -2h on the other for a one-sided three-point difference.
struct DifferenceRuns {
  std::vector<std::vector<double>> results;  // per row of the central design
  std::vector<int> retry_parameter;
  std::vector<double> retry_sign;
  std::vector<std::vector<double>> retries;  // per retry
};

DifferenceRuns difference_runs(const SensitivityStudy& study, const LocalOptions& options, LocalResult& out) {
  const int k = static_cast<int>(study.parameters().size());
  Eigen::MatrixXd design(2 * k, k);
  for (int j = 0; j < k; ++j)
    for (int side = 0; side < 2; ++side) set_row(design, 2 * j + side, out, j, side == 0 ? 1.0 : -1.0);
  // The design is in physical units here: evaluate without the log map.
  const ModelFunction f = [&study](const std::vector<double>& values) { return study.outputs(values); };
  SampleRunOptions run;
  run.threads = options.run.threads;
  run.progress = options.run.progress;
  auto record = [&out](const Eigen::MatrixXd& rows, Eigen::Index offset) {
    return [&out, &rows, offset](Eigen::Index row, const std::string& reason) {
      std::vector<double> values(static_cast<std::size_t>(rows.cols()));
      for (Eigen::Index c = 0; c < rows.cols(); ++c) values[static_cast<std::size_t>(c)] = rows(row, c);
      out.failures.push_back({offset + row, values, reason});
    };
  };
  DifferenceRuns d;
  run.on_failure = record(design, 0);
  d.results = run_samples(f, design, run);
  out.runs += static_cast<int>(design.rows());
  out.threads = resolved_threads(options.run.threads, static_cast<std::size_t>(design.rows()));
  for (int j = 0; j < k; ++j) {
    const bool plus = !d.results[static_cast<std::size_t>(2 * j)].empty();
    const bool minus = !d.results[static_cast<std::size_t>(2 * j + 1)].empty();
    if (plus != minus) d.retry_parameter.push_back(j), d.retry_sign.push_back(plus ? 1.0 : -1.0);
  }
  Eigen::MatrixXd retry_design(static_cast<Eigen::Index>(d.retry_parameter.size()), k);
  if (!d.retry_parameter.empty()) {
    for (std::size_t r = 0; r < d.retry_parameter.size(); ++r)
      set_row(retry_design, static_cast<Eigen::Index>(r), out, d.retry_parameter[r], 2.0 * d.retry_sign[r]);
    run.on_failure = record(retry_design, 2 * k);
    run.progress = false;
    d.retries = run_samples(f, retry_design, run);
    out.runs += static_cast<int>(retry_design.rows());
  }
  return d;
}

// dy_o/dp_j from the runs (NaN where they failed) and (scale_j / |y_o|) dy_o/dp_j.
void output_sensitivities(const DifferenceRuns& d, int n_out, LocalResult& out) {
  const int k = static_cast<int>(out.values.size());
  out.output_derivative = Eigen::MatrixXd::Constant(n_out, k, NAN);
  out.scaled_sensitivity = Eigen::MatrixXd::Constant(n_out, k, NAN);
  for (int j = 0; j < k; ++j) {
    const auto& plus = d.results[static_cast<std::size_t>(2 * j)];
    const auto& minus = d.results[static_cast<std::size_t>(2 * j + 1)];
    const double h = out.steps[static_cast<std::size_t>(j)];
    const auto it = std::find(d.retry_parameter.begin(), d.retry_parameter.end(), j);
    for (int o = 0; o < n_out; ++o) {
      double deriv = NAN;
      const double f0 = out.output_values[static_cast<std::size_t>(o)];
      if (!plus.empty() && !minus.empty()) {
        deriv = (plus[static_cast<std::size_t>(o)] - minus[static_cast<std::size_t>(o)]) / (2.0 * h);
      } else if (it != d.retry_parameter.end()) {
        const std::size_t r = static_cast<std::size_t>(it - d.retry_parameter.begin());
        const auto& one = d.retry_sign[r] > 0 ? plus : minus;
        const auto& two = d.retries[r];
        if (!two.empty())
          deriv = d.retry_sign[r] *
                  (-3.0 * f0 + 4.0 * one[static_cast<std::size_t>(o)] - two[static_cast<std::size_t>(o)]) / (2.0 * h);
      }
      out.output_derivative(o, j) = deriv;
      out.scaled_sensitivity(o, j) = f0 != 0.0 ? out.scale[static_cast<std::size_t>(j)] / std::abs(f0) * deriv : NAN;
    }
  }
}

}  // namespace

LocalResult run_local(const SensitivityStudy& study, const LocalOptions& options) {
  const auto start = Clock::now();
  check_local(study, options);
  LocalResult out;
  out.values = study.base_values();
  set_scales(study, options, out);
  // The base run: outputs, and the deformed bottom for the default markers.
  SimulationResult base_run;
  out.output_values = study.outputs(out.values, &base_run);
  out.runs = 1;
  const std::vector<MarkerLocation> markers = set_markers(study, options, base_run, out);
  marker_sensitivities(study, markers, out);
  const DifferenceRuns runs = difference_runs(study, options, out);
  output_sensitivities(runs, static_cast<int>(study.output_names().size()), out);
  std::sort(out.failures.begin(), out.failures.end(),
            [](const FailedRun& a, const FailedRun& b) { return a.row < b.row; });
  out.wall_time_s = seconds_since(start);
  return out;
}

}  // namespace ancfit

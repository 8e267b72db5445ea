// Sensitivity studies of a case: the outputs of a run, the local, one-at-a-
// time, Morris and Sobol drivers, and sensitivity.json / CSV / report.md.
#include "ancfit/sensitivity/sensitivity_study.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "ancfit/general/atomic_file.hpp"
#include "ancfit/case/case_io.hpp"
#include "ancfit/fem/element.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/plot.hpp"
#include "ancfit/model/mesh.hpp"
#include "ancfit/model/model.hpp"
#include "ancfit/case/parameters.hpp"
#include "ancfit/solvers/summary.hpp"
#include "sensitivity/gsa_detail.hpp"
#include "ancfit/version.hpp"

namespace ancfit {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string g(double v, int digits = 6) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*g", digits, v);
  return text;
}

std::string full(double v) {
  char text[64];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

// A finite number, all of `text`; InputError "<what>: expected ..." otherwise.
double parse_double(const std::string& text, const std::string& what) {
  const std::string t = trim(text);
  char* end = nullptr;
  const double v = t.empty() ? NAN : std::strtod(t.c_str(), &end);
  if (t.empty() || end != t.c_str() + t.size() || !std::isfinite(v))
    throw InputError(what + ": expected a finite number, got '" + t + "'");
  return v;
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, separator)) parts.push_back(part);
  if (!text.empty() && text.back() == separator) parts.push_back("");
  return parts;
}

std::pair<std::string, std::string> split_assignment(const std::string& text, const char* option,
                                                     const char* form) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(std::string(option) + " '" + text + "': expected " + form);
  return {trim(text.substr(0, eq)), trim(text.substr(eq + 1))};
}

int resolved_threads(int threads, std::size_t runs) {
  long t = threads > 0 ? threads : static_cast<long>(std::thread::hardware_concurrency());
  t = std::max(1L, std::min<long>(t, static_cast<long>(std::max<std::size_t>(runs, 1))));
  return static_cast<int>(t);
}

// Position of the centreline at a marker (by depth z, or by s).
Eigen::Vector3d marker_position(const SimulationResult& r, const MarkerLocation& marker) {
  const Mesh& mesh = r.model->mesh();
  if (marker.s) {
    const auto [element, xi] = mesh.locate(*marker.s);
    return centreline_position(r.coordinates.segment<kElementCoordinates>(Mesh::element_offset(element)),
                               xi, mesh.element_length(element));
  }
  return locate_depth(r.coordinates, mesh, marker.z).position;
}

json matrix_json(const Eigen::MatrixXd& m, const std::vector<std::string>& rows,
                 const std::vector<std::string>& columns) {
  json j = json::object();
  for (std::size_t o = 0; o < rows.size(); ++o) {
    json row = json::object();
    for (std::size_t p = 0; p < columns.size(); ++p)
      row[columns[p]] = finite_or_null(m(static_cast<Eigen::Index>(o), static_cast<Eigen::Index>(p)));
    j[rows[o]] = row;
  }
  return j;
}

json vector_json(const std::vector<double>& v) {
  json j = json::array();
  for (double x : v) j.push_back(finite_or_null(x));
  return j;
}

json vector_json(const Eigen::VectorXd& v) {
  json j = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) j.push_back(finite_or_null(v(i)));
  return j;
}

json failures_json(const std::vector<FailedRun>& failures) {
  json j = json::array();
  for (const FailedRun& f : failures)
    j.push_back({{"row", f.row}, {"values", vector_json(f.values)}, {"reason", f.reason}});
  return j;
}

// Keys every sensitivity.json has.
json common_json(const SensitivityStudy& study, const std::string& method,
                 const std::vector<std::string>& parameters) {
  json j;
  j["toolkit"] = std::string("ancfit ") + kVersion;
  j["method"] = method;
  j["case"] = study.base().name;
  j["case_file"] = study.base().source.string();
  j["parameters"] = parameters;
  j["outputs"] = study.output_names();
  json ranges = json::array();
  for (const StudyParameter& p : study.parameters())
    ranges.push_back({{"name", p.name},
                      {"base", get_parameter(study.base(), p.name)},
                      {"lower", p.has_range ? json(p.lower) : json(nullptr)},
                      {"upper", p.has_range ? json(p.upper) : json(nullptr)},
                      {"sampling", p.log ? "log" : "uniform"}});
  j["ranges"] = ranges;
  j["units"] = json::object();
  for (const auto& o : study.output_names())
    j["units"][o] = output_unit(o, study.has_data() && study.data()->sigma_given);
  if (study.has_data()) {
    const StudyData& d = *study.data();
    json data;
    data["file"] = d.run.source.string();
    data["sigma_given"] = d.sigma_given;
    data["weight"] = d.weight;
    data["match"] = !d.markers.empty() && d.markers.front().s ? "arc-length" : "depth";
    json z = json::array(), x = json::array(), y = json::array();
    for (const TankMarker& m : d.run.markers) z.push_back(m.z), x.push_back(m.x), y.push_back(m.y);
    data["z"] = z;
    data["x"] = x;
    data["y"] = y;
    j["data"] = data;
  } else {
    j["data"] = nullptr;
  }
  return j;
}

void add_run_counts(json& j, int runs, const std::vector<FailedRun>& failures, double wall, int threads,
                    json seed) {
  j["runs"] = runs;
  j["failed_runs"] = static_cast<int>(failures.size());
  j["failures"] = failures_json(failures);
  j["wall_time_s"] = wall;
  j["threads"] = threads;
  j["ranks"] = 1;
  j["seed"] = std::move(seed);
}

// Mean, std, min, max of each output over the successful runs.
json output_statistics(const std::vector<std::string>& names, const std::vector<std::vector<double>>& outputs) {
  json j = json::object();
  for (std::size_t o = 0; o < names.size(); ++o) {
    std::vector<double> v;
    for (const auto& y : outputs)
      if (y.size() == names.size()) v.push_back(y[o]);
    if (v.empty()) {
      j[names[o]] = nullptr;
      continue;
    }
    double mean = 0.0;
    for (double x : v) mean += x;
    mean /= double(v.size());
    j[names[o]] = {{"mean", mean},
                   {"std", finite_or_null(gsa_detail::sample_std(v))},
                   {"min", *std::min_element(v.begin(), v.end())},
                   {"max", *std::max_element(v.begin(), v.end())},
                   {"runs", v.size()}};
  }
  return j;
}

}  // namespace

// ----------------------------------------------------------------- outputs --

const std::vector<std::string>& study_output_names() {
  static const std::vector<std::string> names = {"max_abs_x",      "max_abs_y",   "s_at_max_abs_x",
                                                 "s_at_max_abs_y", "bottom_z",    "top_force_x",
                                                 "top_force_y",    "top_force_z"};
  return names;
}

std::string output_label(const std::string& o) {
  static const std::map<std::string, std::string> labels = {
      {"max_abs_x", "max |x|"},
      {"max_abs_y", "max |y|"},
      {"s_at_max_abs_x", "the arc length s of max |x|"},
      {"s_at_max_abs_y", "the arc length s of max |y|"},
      {"bottom_z", "the bottom depth z"},
      {"top_force_x", "the top reaction F_x"},
      {"top_force_y", "the top reaction F_y"},
      {"top_force_z", "the top reaction F_z"},
      {"misfit", "the misfit to the data"}};
  const auto it = labels.find(o);
  return it != labels.end() ? it->second : o;
}

std::string output_unit(const std::string& o, bool sigma_given) {
  if (o == "misfit") return sigma_given ? "" : "m^2";
  if (o.rfind("top_force", 0) == 0) return "N";
  return "m";
}

// ---------------------------------------------------------------- parsing --

StudyParameter parse_parameter_range(const std::string& text) {
  const auto [name, rest] = split_assignment(text, "--param", "NAME=LO:HI or NAME=LO:HI:log");
  const auto parts = split(rest, ':');
  if (parts.size() != 2 && parts.size() != 3)
    throw InputError("--param '" + text + "': expected NAME=LO:HI or NAME=LO:HI:log");
  StudyParameter p;
  p.name = name;
  p.lower = parse_double(parts[0], "--param " + name + ": LO");
  p.upper = parse_double(parts[1], "--param " + name + ": HI");
  p.has_range = true;
  if (parts.size() == 3) {
    const std::string mode = trim(parts[2]);
    if (mode == "log") p.log = true;
    else if (mode != "linear" && mode != "uniform")
      throw InputError("--param '" + text + "': expected 'log' (or 'linear') after LO:HI, got '" + mode + "'");
  }
  if (!(p.lower < p.upper))
    throw InputError("--param " + name + ": expected LO < HI, got " + g(p.lower) + ":" + g(p.upper));
  if (p.log && !(p.lower > 0.0))
    throw InputError("--param " + name + ": log sampling needs LO > 0, got " + g(p.lower));
  return p;
}

Sweep parse_sweep(const std::string& text) {
  const auto [name, rest] = split_assignment(text, "--sweep", "NAME=LO:HI:STEP or NAME=V1,V2,...");
  Sweep sweep;
  sweep.parameter = name;
  if (rest.find(':') != std::string::npos) {
    const auto parts = split(rest, ':');
    if (parts.size() != 3) throw InputError("--sweep '" + text + "': expected NAME=LO:HI:STEP");
    const double lo = parse_double(parts[0], "--sweep " + name + ": LO");
    const double hi = parse_double(parts[1], "--sweep " + name + ": HI");
    const double step = parse_double(parts[2], "--sweep " + name + ": STEP");
    if (!(hi > lo)) throw InputError("--sweep " + name + ": expected LO < HI, got " + g(lo) + ":" + g(hi));
    if (!(step > 0.0)) throw InputError("--sweep " + name + ": expected STEP > 0, got " + g(step));
    const double count = std::floor((hi - lo) / step + 1e-9);
    if (count > 1000) throw InputError("--sweep " + name + ": more than 1000 values; use a larger STEP");
    for (int i = 0; i <= static_cast<int>(count); ++i) {
      double v = lo + i * step;
      if (std::abs(v - hi) <= 1e-9 * step) v = hi;  // land exactly on HI
      sweep.values.push_back(v);
    }
  } else {
    for (const std::string& item : split(rest, ','))
      sweep.values.push_back(parse_double(item, "--sweep " + name + ": value"));
    if (sweep.values.empty()) throw InputError("--sweep '" + text + "': no values");
  }
  return sweep;
}

Sweep sweep_over_range(const StudyParameter& p, int points) {
  if (!p.has_range) throw InputError("oat: parameter '" + p.name + "' has no range to sweep");
  if (points < 2) throw InputError("oat: --levels must be >= 2 points per sweep, got " + std::to_string(points));
  Sweep sweep;
  sweep.parameter = p.name;
  for (int i = 0; i < points; ++i) {
    const double t = double(i) / double(points - 1);
    sweep.values.push_back(i == points - 1 ? p.upper
                           : p.log         ? std::exp(std::log(p.lower) + t * (std::log(p.upper) - std::log(p.lower)))
                                           : p.lower + t * (p.upper - p.lower));
  }
  return sweep;
}

// ------------------------------------------------------------------- data --

StudyData load_study_data(const fs::path& path, const Case& c, MatchBy match, double weight,
                          int free_parameters) {
  StudyData d;
  d.run = read_tank_run(path);
  check_tank_run_geometry(d.run, c.environment.length_in_air, c.pipe.length, free_parameters);
  d.weight = weight;
  d.sigma_given = d.run.has_sigma();
  const Eigen::Index m = static_cast<Eigen::Index>(d.run.markers.size());
  d.sigma_x = Eigen::VectorXd::Ones(m);
  d.sigma_y = Eigen::VectorXd::Ones(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    const TankMarker& tm = d.run.markers[static_cast<std::size_t>(i)];
    MarkerLocation location{tm.z, {}};
    if (match == MatchBy::ArcLength) {
      if (!tm.s)
        throw InputError(path.string() + ":" + std::to_string(tm.line) +
                         ": s: missing; matching by arc length needs an s column");
      location.s = tm.s;
    }
    d.markers.push_back(location);
    if (d.sigma_given) d.sigma_x(i) = *tm.sigma_x, d.sigma_y(i) = *tm.sigma_y;
  }
  return d;
}

// ------------------------------------------------------------------ study --

SensitivityStudy::SensitivityStudy(Case base, std::vector<StudyParameter> parameters,
                                   std::optional<StudyData> data)
    : base_(std::move(base)), parameters_(std::move(parameters)), data_(std::move(data)) {
  std::set<std::string> seen;
  for (const StudyParameter& p : parameters_) {
    get_parameter(base_, p.name);  // InputError for an unknown key or one this case does not have
    if (!seen.insert(p.name).second) throw InputError("parameter '" + p.name + "' given twice");
    if (p.has_range) {
      if (!std::isfinite(p.lower) || !std::isfinite(p.upper) || !(p.lower < p.upper))
        throw InputError("parameter '" + p.name + "': expected finite bounds with lower < upper, got [" +
                         g(p.lower) + ", " + g(p.upper) + "]");
      if (p.log && !(p.lower > 0.0))
        throw InputError("parameter '" + p.name + "': log sampling needs lower > 0, got " + g(p.lower));
    }
  }
  outputs_ = study_output_names();
  if (data_) outputs_.push_back("misfit");
}

std::vector<std::string> SensitivityStudy::parameter_names() const {
  std::vector<std::string> names;
  for (const auto& p : parameters_) names.push_back(p.name);
  return names;
}

std::vector<double> SensitivityStudy::base_values() const {
  std::vector<double> v;
  for (const auto& p : parameters_) v.push_back(get_parameter(base_, p.name));
  return v;
}

Case SensitivityStudy::case_at(const std::vector<double>& values) const {
  if (values.size() != parameters_.size())
    throw std::invalid_argument("SensitivityStudy::case_at: " + std::to_string(values.size()) +
                                " values for " + std::to_string(parameters_.size()) + " parameters");
  Case c = base_;
  for (std::size_t i = 0; i < parameters_.size(); ++i) set_parameter(c, parameters_[i].name, values[i]);
  return c;
}

std::vector<ParameterRange> SensitivityStudy::sampling_ranges(const char* method) const {
  std::vector<ParameterRange> ranges;
  for (const auto& p : parameters_) {
    if (!p.has_range)
      throw InputError(std::string(method) + ": parameter '" + p.name +
                       "' has no range (give --param NAME=LO:HI or use a fit file's bounds)");
    ranges.push_back(p.log ? ParameterRange{p.name, std::log(p.lower), std::log(p.upper)}
                           : ParameterRange{p.name, p.lower, p.upper});
  }
  return ranges;
}

std::vector<double> SensitivityStudy::physical(const std::vector<double>& row) const {
  std::vector<double> v(row);
  for (std::size_t i = 0; i < parameters_.size() && i < v.size(); ++i)
    if (parameters_[i].log) v[i] = std::exp(v[i]);
  return v;
}

std::vector<double> SensitivityStudy::outputs_of(const SimulationResult& r) const {
  if (!r.converged) throw SolverError("the solve did not converge");
  const SimulationSummary s = summarize(r);
  std::vector<double> y = {s.max_abs_x,      s.max_abs_y,           s.s_at_max_abs_x,
                           s.s_at_max_abs_y, s.bottom_z,            s.reactions.top_force[0],
                           s.reactions.top_force[1], s.reactions.top_force[2]};
  if (data_) {
    const double root_weight = std::sqrt(data_->weight);
    double misfit = 0.0;
    for (std::size_t i = 0; i < data_->markers.size(); ++i) {
      const Eigen::Vector3d p = marker_position(r, data_->markers[i]);
      const TankMarker& tm = data_->run.markers[i];
      const double rx = root_weight * (p.x() - tm.x) / data_->sigma_x(static_cast<Eigen::Index>(i));
      const double ry = root_weight * (p.y() - tm.y) / data_->sigma_y(static_cast<Eigen::Index>(i));
      misfit += rx * rx + ry * ry;
    }
    y.push_back(misfit);
  }
  return y;
}

std::vector<double> SensitivityStudy::outputs(const std::vector<double>& values, SimulationResult* result) const {
  const Case c = case_at(values);
  validate(c, c.source.empty() ? c.name : c.source.string());
  SimulationResult r = simulate(c);
  std::vector<double> y = outputs_of(r);
  if (result) *result = std::move(r);
  return y;
}

bool is_fit_file(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot open");
  for (std::string line; std::getline(in, line);) {
    const std::string t = trim(line);
    if (t.rfind("[[case]]", 0) == 0) return true;
  }
  return false;
}

SensitivityStudy make_study(const fs::path& file, const std::vector<std::string>& overrides,
                            const std::vector<StudyParameter>& params, const fs::path& data,
                            StudySource* source) {
  StudySource info;
  info.file = file;
  info.is_fit = is_fit_file(file);
  Case base;
  std::vector<StudyParameter> parameters = params;
  MatchBy match = MatchBy::Depth;
  double weight = 1.0;
  fs::path data_file = data;
  if (info.is_fit) {
    const FitSpec spec = read_fit_spec(file);
    const FitCaseSpec& first = spec.cases.front();
    std::vector<std::string> all = first.overrides;
    all.insert(all.end(), overrides.begin(), overrides.end());
    base = read_case(first.file, all);
    // The nominal point: the fit's initial values (a --set of the same key wins).
    for (const FitParameterSpec& p : spec.parameters) {
      bool overridden = false;
      for (const std::string& o : overrides) overridden |= trim(o.substr(0, o.find('='))) == p.name;
      if (!overridden) set_parameter(base, p.name, p.initial);
    }
    validate(base, first.file.string());
    info.case_file = first.file.string();
    match = spec.solver.match;
    weight = first.weight;
    if (data_file.empty()) data_file = first.data;
    if (parameters.empty())
      for (const FitParameterSpec& p : spec.parameters)
        parameters.push_back({p.name, p.lower, p.upper, true, p.transform == ParameterTransform::Log});
  } else {
    base = read_case(file, overrides);
    info.case_file = file.string();
  }
  std::optional<StudyData> study_data;
  if (!data_file.empty()) {
    study_data = load_study_data(data_file, base, match, weight, 0);
    info.data = data_file;
  }
  if (source) *source = info;
  return SensitivityStudy(std::move(base), std::move(parameters), std::move(study_data));
}

// ------------------------------------------------------------- evaluation --

std::vector<std::vector<double>> evaluate_design(const SensitivityStudy& study, const Eigen::MatrixXd& design,
                                                 Eigen::Index begin, Eigen::Index end,
                                                 const StudyRunOptions& options,
                                                 std::vector<FailedRun>* failures) {
  const ModelFunction f = [&study](const std::vector<double>& row) {
    return study.outputs(study.physical(row));
  };
  SampleRunOptions run;
  run.threads = options.threads;
  run.progress = options.progress;
  std::vector<FailedRun> found;
  run.on_failure = [&](Eigen::Index row, const std::string& reason) {
    std::vector<double> values(static_cast<std::size_t>(design.cols()));
    for (Eigen::Index c = 0; c < design.cols(); ++c) values[static_cast<std::size_t>(c)] = design(row, c);
    found.push_back({row, study.physical(values), reason});
  };
  auto results = run_samples(f, design, begin, end, run);
  std::sort(found.begin(), found.end(), [](const FailedRun& a, const FailedRun& b) { return a.row < b.row; });
  if (failures) failures->insert(failures->end(), found.begin(), found.end());
  return results;
}

// ------------------------------------------------------------------ local --

std::vector<MarkerLocation> default_markers(const Case& c, double bottom_z, double spacing) {
  std::vector<MarkerLocation> markers;
  const double deepest = std::min(bottom_z, c.pipe.length - c.environment.length_in_air) - 1e-9;
  for (int k = 1;; ++k) {
    const double z = spacing * k;
    if (z > deepest) break;
    markers.push_back({z, {}});
  }
  return markers;
}

LocalResult run_local(const SensitivityStudy& study, const LocalOptions& options) {
  const auto start = Clock::now();
  if (study.base().solver.method != SolverMethod::Steady)
    throw InputError("local: the exact derivatives are of the steady solve; set solver.method = \"steady\" "
                     "(e.g. --set solver.method=steady)");
  if (study.parameters().empty()) throw InputError("local: no parameters (give --param NAME or a fit file)");
  if (!(options.default_sigma > 0.0)) throw InputError("local: sigma must be > 0");
  if (!(options.relative_step > 0.0 && options.relative_step < 0.5))
    throw InputError("local: relative step must be in (0, 0.5)");
  const int k = static_cast<int>(study.parameters().size());
  const auto& names = study.output_names();
  const int n_out = static_cast<int>(names.size());
  LocalResult out;
  out.values = study.base_values();
  for (int j = 0; j < k; ++j) {
    const StudyParameter& p = study.parameters()[static_cast<std::size_t>(j)];
    const double v = out.values[static_cast<std::size_t>(j)];
    if (v != 0.0) out.scale.push_back(std::abs(v)), out.scale_basis.push_back("|p|");
    else if (p.has_range) out.scale.push_back(p.upper - p.lower), out.scale_basis.push_back("range");
    else out.scale.push_back(1.0), out.scale_basis.push_back("1");
    out.steps.push_back(options.relative_step * out.scale.back());
  }

  // The base run: outputs, and the deformed bottom for the default markers.
  SimulationResult base_run;
  out.output_values = study.outputs(out.values, &base_run);
  out.runs = 1;

  // Markers, sigma.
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
    out.sigma_source = "assumed " + g(options.default_sigma * 1e3) + " mm for every marker (" +
                       (study.has_data() ? "the data file gives no sigma_x/sigma_y" : "no data file") + ")";
  }
  for (const auto& marker : markers) out.marker_z.push_back(marker.z), out.marker_s.push_back(marker.s);

  // Exact derivatives at the markers.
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

  // Central differences of the scalar outputs: rows 2j (+h), 2j + 1 (-h).
  Eigen::MatrixXd design(2 * k, k);
  for (int j = 0; j < k; ++j)
    for (int side = 0; side < 2; ++side) {
      for (int i = 0; i < k; ++i) design(2 * j + side, i) = out.values[static_cast<std::size_t>(i)];
      design(2 * j + side, j) += (side == 0 ? 1.0 : -1.0) * out.steps[static_cast<std::size_t>(j)];
    }
  // The design is in physical units here: evaluate without the log map.
  const ModelFunction f = [&study](const std::vector<double>& values) { return study.outputs(values); };
  SampleRunOptions run;
  run.threads = options.run.threads;
  run.progress = options.run.progress;
  std::vector<FailedRun> failures;
  auto record = [&](const Eigen::MatrixXd& rows, Eigen::Index offset) {
    return [&failures, &rows, offset](Eigen::Index row, const std::string& reason) {
      std::vector<double> values(static_cast<std::size_t>(rows.cols()));
      for (Eigen::Index c = 0; c < rows.cols(); ++c) values[static_cast<std::size_t>(c)] = rows(row, c);
      failures.push_back({offset + row, values, reason});
    };
  };
  run.on_failure = record(design, 0);
  const auto results = run_samples(f, design, run);
  out.runs += static_cast<int>(design.rows());
  out.threads = resolved_threads(options.run.threads, static_cast<std::size_t>(design.rows()));

  // Where one side failed (e.g. a bound such as NR = 0 - h), a one-sided
  // three-point difference on the other: rows +2h or -2h.
  std::vector<int> retry_parameter;
  std::vector<double> retry_sign;
  for (int j = 0; j < k; ++j) {
    const bool plus = !results[static_cast<std::size_t>(2 * j)].empty();
    const bool minus = !results[static_cast<std::size_t>(2 * j + 1)].empty();
    if (plus != minus) retry_parameter.push_back(j), retry_sign.push_back(plus ? 1.0 : -1.0);
  }
  std::vector<std::vector<double>> retries;
  Eigen::MatrixXd retry_design(static_cast<Eigen::Index>(retry_parameter.size()), k);
  if (!retry_parameter.empty()) {
    for (std::size_t r = 0; r < retry_parameter.size(); ++r) {
      const int j = retry_parameter[r];
      for (int i = 0; i < k; ++i) retry_design(static_cast<Eigen::Index>(r), i) = out.values[static_cast<std::size_t>(i)];
      retry_design(static_cast<Eigen::Index>(r), j) += 2.0 * retry_sign[r] * out.steps[static_cast<std::size_t>(j)];
    }
    run.on_failure = record(retry_design, 2 * k);
    run.progress = false;
    retries = run_samples(f, retry_design, run);
    out.runs += static_cast<int>(retry_design.rows());
  }

  out.output_derivative = Eigen::MatrixXd::Constant(n_out, k, NAN);
  out.scaled_sensitivity = Eigen::MatrixXd::Constant(n_out, k, NAN);
  for (int j = 0; j < k; ++j) {
    const auto& plus = results[static_cast<std::size_t>(2 * j)];
    const auto& minus = results[static_cast<std::size_t>(2 * j + 1)];
    const double h = out.steps[static_cast<std::size_t>(j)];
    for (int o = 0; o < n_out; ++o) {
      double d = NAN;
      const double f0 = out.output_values[static_cast<std::size_t>(o)];
      if (!plus.empty() && !minus.empty()) {
        d = (plus[static_cast<std::size_t>(o)] - minus[static_cast<std::size_t>(o)]) / (2.0 * h);
      } else {
        const auto it = std::find(retry_parameter.begin(), retry_parameter.end(), j);
        if (it != retry_parameter.end()) {
          const std::size_t r = static_cast<std::size_t>(it - retry_parameter.begin());
          const auto& one = retry_sign[r] > 0 ? plus : minus;
          const auto& two = retries[r];
          if (!two.empty())
            d = retry_sign[r] * (-3.0 * f0 + 4.0 * one[static_cast<std::size_t>(o)] - two[static_cast<std::size_t>(o)]) /
                (2.0 * h);
        }
      }
      out.output_derivative(o, j) = d;
      out.scaled_sensitivity(o, j) =
          f0 != 0.0 ? out.scale[static_cast<std::size_t>(j)] / std::abs(f0) * d : NAN;
    }
  }
  std::sort(failures.begin(), failures.end(), [](const FailedRun& a, const FailedRun& b) { return a.row < b.row; });
  out.failures = std::move(failures);
  out.wall_time_s = seconds_since(start);
  return out;
}

// -------------------------------------------------------------------- oat --

OatResult run_oat(const SensitivityStudy& study, const std::vector<Sweep>& sweeps,
                  const StudyRunOptions& options, double ds) {
  const auto start = Clock::now();
  if (sweeps.empty()) throw InputError("oat: nothing to sweep (give --sweep NAME=LO:HI:STEP)");
  if (!(ds > 0.0)) throw InputError("oat: --ds must be > 0");
  const auto names = study.parameter_names();
  const std::vector<double> base = study.base_values();
  const int k = static_cast<int>(names.size());
  // Rows: every value of every sweep, in order.
  std::vector<std::pair<int, int>> row_of;  // (sweep, value index)
  for (std::size_t s = 0; s < sweeps.size(); ++s) {
    if (std::find(names.begin(), names.end(), sweeps[s].parameter) == names.end())
      throw std::invalid_argument("run_oat: '" + sweeps[s].parameter + "' is not a parameter of the study");
    if (sweeps[s].values.empty()) throw InputError("oat: sweep of '" + sweeps[s].parameter + "' has no values");
    for (std::size_t v = 0; v < sweeps[s].values.size(); ++v)
      row_of.emplace_back(static_cast<int>(s), static_cast<int>(v));
  }
  Eigen::MatrixXd design(static_cast<Eigen::Index>(row_of.size()), k);
  for (std::size_t r = 0; r < row_of.size(); ++r) {
    const Sweep& sweep = sweeps[static_cast<std::size_t>(row_of[r].first)];
    const auto column = std::find(names.begin(), names.end(), sweep.parameter) - names.begin();
    for (int i = 0; i < k; ++i) design(static_cast<Eigen::Index>(r), i) = base[static_cast<std::size_t>(i)];
    design(static_cast<Eigen::Index>(r), column) = sweep.values[static_cast<std::size_t>(row_of[r].second)];
  }
  // The outputs, then the profile (s, x, y, z blocks) of each run, in one vector.
  const std::size_t n_out = study.output_names().size();
  const ModelFunction f = [&study, ds](const std::vector<double>& values) {
    SimulationResult r;
    std::vector<double> y = study.outputs(values, &r);
    const Profile p = result_profile(r, ds);
    for (const auto* column : {&p.s, &p.x, &p.y, &p.z}) y.insert(y.end(), column->begin(), column->end());
    return y;
  };
  SampleRunOptions run;
  run.threads = options.threads;
  run.progress = options.progress;
  OatResult out;
  out.ds = ds;
  run.on_failure = [&](Eigen::Index row, const std::string& reason) {
    std::vector<double> values(static_cast<std::size_t>(k));
    for (int c = 0; c < k; ++c) values[static_cast<std::size_t>(c)] = design(row, c);
    out.failures.push_back({row, values, reason});
  };
  const auto results = run_samples(f, design, run);
  std::sort(out.failures.begin(), out.failures.end(),
            [](const FailedRun& a, const FailedRun& b) { return a.row < b.row; });
  out.runs = static_cast<int>(design.rows());
  out.threads = resolved_threads(options.threads, row_of.size());
  for (const Sweep& sweep : sweeps) out.sweeps.push_back({sweep.parameter, {}});
  for (std::size_t r = 0; r < row_of.size(); ++r) {
    SweepRun sr;
    sr.value = sweeps[static_cast<std::size_t>(row_of[r].first)].values[static_cast<std::size_t>(row_of[r].second)];
    const auto& y = results[r];
    sr.ok = y.size() > n_out && (y.size() - n_out) % 4 == 0;
    if (sr.ok) {
      sr.outputs.assign(y.begin(), y.begin() + static_cast<std::ptrdiff_t>(n_out));
      const std::size_t points = (y.size() - n_out) / 4;
      auto block = [&](int b) {
        const auto first = y.begin() + static_cast<std::ptrdiff_t>(n_out + b * points);
        return std::vector<double>(first, first + static_cast<std::ptrdiff_t>(points));
      };
      sr.profile.s = block(0);
      sr.profile.x = block(1);
      sr.profile.y = block(2);
      sr.profile.z = block(3);
    } else {
      for (const FailedRun& failure : out.failures)
        if (failure.row == static_cast<Eigen::Index>(r)) sr.reason = failure.reason;
    }
    out.sweeps[static_cast<std::size_t>(row_of[r].first)].runs.push_back(std::move(sr));
  }
  out.wall_time_s = seconds_since(start);
  return out;
}

// -------------------------------------------------------- morris / sobol --

namespace {

template <typename Analyse>
void analyse_or_explain(GlobalStudy& out, const char* method, const Analyse& analyse) {
  try {
    analyse();
  } catch (const SolverError& error) {
    std::string message = std::string(method) + ": " + error.what() + "; " +
                          std::to_string(out.failures.size()) + " of " + std::to_string(out.runs) +
                          " runs failed";
    if (!out.failures.empty()) message += " (first: " + out.failures.front().reason + ")";
    throw SolverError(message);
  }
}

template <typename Result>
Result run_global(const SensitivityStudy& study, const decltype(Result::options)& options,
                  const StudyRunOptions& run) {
  const auto start = Clock::now();
  Result out;
  out.options = options;
  out.seed = options.seed;
  out.design = study_design(study, options);
  out.outputs = evaluate_design(study, out.design, 0, out.design.rows(), run, &out.failures);
  out.runs = static_cast<int>(out.design.rows());
  out.threads = resolved_threads(run.threads, static_cast<std::size_t>(out.runs));
  analyse_study(study, out);
  out.wall_time_s = seconds_since(start);
  return out;
}

}  // namespace

Eigen::MatrixXd study_design(const SensitivityStudy& study, const MorrisOptions& options) {
  return morris_design(study.sampling_ranges("morris"), options);
}

Eigen::MatrixXd study_design(const SensitivityStudy& study, const SobolOptions& options) {
  return saltelli_design(study.sampling_ranges("sobol"), options);
}

void analyse_study(const SensitivityStudy& study, MorrisStudy& out) {
  out.runs = static_cast<int>(out.design.rows());
  analyse_or_explain(out, "morris", [&] {
    out.indices = morris_analyse(study.sampling_ranges("morris"), out.options, out.design, out.outputs);
  });
}

void analyse_study(const SensitivityStudy& study, SobolStudy& out) {
  out.runs = static_cast<int>(out.design.rows());
  analyse_or_explain(out, "sobol", [&] {
    out.indices = sobol_analyse(study.sampling_ranges("sobol"), out.options, out.design, out.outputs);
  });
}

MorrisStudy run_morris(const SensitivityStudy& study, const MorrisOptions& options, const StudyRunOptions& run) {
  return run_global<MorrisStudy>(study, options, run);
}

SobolStudy run_sobol(const SensitivityStudy& study, const SobolOptions& options, const StudyRunOptions& run) {
  return run_global<SobolStudy>(study, options, run);
}

// ------------------------------------------------------------------- JSON --

json study_json(const SensitivityStudy& study, const LocalResult& r) {
  const auto names = study.parameter_names();
  json j = common_json(study, "local", names);
  j["scaled_sensitivity"] = matrix_json(r.scaled_sensitivity, study.output_names(), names);
  json css = json::object();
  for (std::size_t p = 0; p < names.size(); ++p) css[names[p]] = finite_or_null(r.css(static_cast<Eigen::Index>(p)));
  j["css"] = css;
  j["derivative"] = matrix_json(r.output_derivative, study.output_names(), names);
  json values = json::object(), scale = json::object(), basis = json::object(), step = json::object();
  for (std::size_t p = 0; p < names.size(); ++p) {
    values[names[p]] = r.values[p];
    scale[names[p]] = r.scale[p];
    basis[names[p]] = r.scale_basis[p];
    step[names[p]] = r.steps[p];
  }
  j["values"] = values;
  j["scale"] = scale;
  j["scale_basis"] = basis;
  j["step"] = step;
  json outputs = json::object();
  for (std::size_t o = 0; o < study.output_names().size(); ++o)
    outputs[study.output_names()[o]] = finite_or_null(r.output_values[o]);
  j["output_values"] = outputs;
  j["sigma_source"] = r.sigma_source;
  j["sigma_given"] = r.sigma_source == "data";
  json markers;
  markers["from_data"] = r.markers_from_data;
  markers["depth"] = vector_json(r.marker_z);
  json s = json::array();
  for (const auto& v : r.marker_s) s.push_back(v ? json(*v) : json(nullptr));
  markers["s"] = s;
  markers["x"] = vector_json(r.model_x);
  markers["y"] = vector_json(r.model_y);
  markers["sigma_x"] = vector_json(r.sigma_x);
  markers["sigma_y"] = vector_json(r.sigma_y);
  json ssx = json::object(), ssy = json::object();
  for (std::size_t p = 0; p < names.size(); ++p) {
    ssx[names[p]] = vector_json(Eigen::VectorXd(r.ss_x.col(static_cast<Eigen::Index>(p))));
    ssy[names[p]] = vector_json(Eigen::VectorXd(r.ss_y.col(static_cast<Eigen::Index>(p))));
  }
  markers["ss_x"] = ssx;
  markers["ss_y"] = ssy;
  j["markers"] = markers;
  add_run_counts(j, r.runs, r.failures, r.wall_time_s, r.threads, nullptr);
  return j;
}

json study_json(const SensitivityStudy& study, const OatResult& r) {
  std::vector<std::string> swept;
  for (const auto& sweep : r.sweeps)
    if (std::find(swept.begin(), swept.end(), sweep.parameter) == swept.end()) swept.push_back(sweep.parameter);
  json j = common_json(study, "oat", swept);
  json values = json::object(), profiles = json::object(), outputs = json::object(), ok = json::object();
  json sweeps = json::array();
  for (const SweepResult& sweep : r.sweeps) {
    json v = json::array(), p = json::array(), status = json::array();
    json outs = json::object();
    for (const auto& name : study.output_names()) outs[name] = json::array();
    for (const SweepRun& run : sweep.runs) {
      v.push_back(run.value);
      status.push_back(run.ok);
      if (run.ok) {
        p.push_back({{"value", run.value}, {"s", run.profile.s}, {"x", run.profile.x},
                     {"y", run.profile.y}, {"z", run.profile.z}});
      } else {
        p.push_back({{"value", run.value}, {"failed", run.reason}});
      }
      for (std::size_t o = 0; o < study.output_names().size(); ++o)
        outs[study.output_names()[o]].push_back(run.ok ? finite_or_null(run.outputs[o]) : json(nullptr));
    }
    sweeps.push_back({{"parameter", sweep.parameter},
                      {"values", v},
                      {"ok", status},
                      {"outputs", outs},
                      {"csv", "oat_" + sweep.parameter + ".csv"}});
    values[sweep.parameter] = v;
    profiles[sweep.parameter] = p;
    outputs[sweep.parameter] = outs;
    ok[sweep.parameter] = status;
  }
  j["values"] = values;
  j["profiles"] = profiles;
  j["sweep_outputs"] = outputs;
  j["sweeps"] = sweeps;
  j["base_values"] = json::object();
  for (const auto& p : study.parameters()) j["base_values"][p.name] = get_parameter(study.base(), p.name);
  j["ds"] = r.ds;
  add_run_counts(j, r.runs, r.failures, r.wall_time_s, r.threads, nullptr);
  return j;
}

json study_json(const SensitivityStudy& study, const MorrisStudy& r) {
  const auto names = study.parameter_names();
  const auto& outs = study.output_names();
  json j = common_json(study, "morris", names);
  j["mu"] = matrix_json(r.indices.mu, outs, names);
  j["mu_star"] = matrix_json(r.indices.mu_star, outs, names);
  j["sigma"] = matrix_json(r.indices.sigma, outs, names);
  j["mu_star_conf"] = matrix_json(r.indices.mu_star_conf, outs, names);
  j["trajectories"] = r.options.trajectories;
  j["levels"] = r.options.levels;
  j["bootstrap"] = r.options.bootstrap;
  j["confidence"] = r.options.confidence;
  j["trajectories_used"] = r.indices.used;
  j["trajectories_excluded"] = r.indices.excluded;
  j["output_statistics"] = output_statistics(outs, r.outputs);
  add_run_counts(j, r.runs, r.failures, r.wall_time_s, r.threads, r.seed);
  j["ranks"] = r.ranks;
  return j;
}

json study_json(const SensitivityStudy& study, const SobolStudy& r) {
  const auto names = study.parameter_names();
  const auto& outs = study.output_names();
  json j = common_json(study, "sobol", names);
  j["S1"] = matrix_json(r.indices.S1, outs, names);
  j["S1_conf"] = matrix_json(r.indices.S1_conf, outs, names);
  j["ST"] = matrix_json(r.indices.ST, outs, names);
  j["ST_conf"] = matrix_json(r.indices.ST_conf, outs, names);
  j["base_samples"] = r.options.base_samples;
  j["bootstrap"] = r.options.bootstrap;
  j["confidence"] = r.options.confidence;
  j["base_rows_used"] = r.indices.used;
  j["base_rows_excluded"] = r.indices.excluded;
  j["output_statistics"] = output_statistics(outs, r.outputs);
  add_run_counts(j, r.runs, r.failures, r.wall_time_s, r.threads, r.seed);
  j["ranks"] = r.ranks;
  return j;
}

// ----------------------------------------------------------------- report --

namespace {

double number_at(const json& j, const std::string& a, const std::string& b) {
  if (!j.contains(a) || !j[a].contains(b) || !j[a][b].is_number()) return NAN;
  return j[a][b].get<double>();
}

std::string percent(double v) {
  const double p = 100.0 * v;
  return g(std::abs(p) >= 10.0 ? std::round(p) : std::round(p * 10.0) / 10.0, 3);
}

std::string with_unit(double v, const std::string& unit) {
  return unit.empty() ? g(v, 3) : g(v, 3) + " " + unit;
}

// `a` with enough digits to tell it from `b`.
std::string distinct(double a, double b) {
  for (int digits = 3; digits < 10; ++digits)
    if (g(a, digits) != g(b, digits)) return g(a, digits);
  return g(a, 3);
}

// Order of the parameters by decreasing value (NaN last).
std::vector<std::string> ranked(const json& row, const std::vector<std::string>& names) {
  std::vector<std::string> order = names;
  auto value = [&](const std::string& n) {
    return row.contains(n) && row[n].is_number() ? std::abs(row[n].get<double>()) : -1.0;
  };
  std::stable_sort(order.begin(), order.end(),
                   [&](const std::string& a, const std::string& b) { return value(a) > value(b); });
  return order;
}

std::string nonlinearity(double ratio) {
  // Garcia Sanchez et al. (2014) bands of sigma / mu*.
  if (!std::isfinite(ratio)) return "undetermined";
  if (ratio < 0.1) return "nearly linear";
  if (ratio < 0.5) return "monotonic";
  if (ratio < 1.0) return "almost monotonic";
  return "non-linear, non-monotonic or interacting";
}

}  // namespace

std::string study_report(const SensitivityStudy& study, const json& j) {
  const std::string method = j["method"].get<std::string>();
  const std::vector<std::string> params = j["parameters"].get<std::vector<std::string>>();
  const std::vector<std::string> outs = j["outputs"].get<std::vector<std::string>>();
  const bool sigma_given = study.has_data() && study.data()->sigma_given;
  std::ostringstream md;
  md << "# Sensitivity study (" << method << ") of `" << study.base().name << "`\n\n";
  md << "- case: `" << j["case_file"].get<std::string>() << "`";
  if (j.contains("source") && j["source"].is_string() && j["source"] != j["case_file"])
    md << " (from `" << j["source"].get<std::string>() << "`)";
  md << "\n- parameters:";
  const char* separator = " ";
  for (const auto& p : j["ranges"]) {
    if (std::find(params.begin(), params.end(), p["name"].get<std::string>()) == params.end()) continue;
    md << separator << "`" << p["name"].get<std::string>() << "` (base " << g(p["base"].get<double>());
    separator = "; ";
    if (p["lower"].is_number())
      md << ", range " << g(p["lower"].get<double>()) << " to " << g(p["upper"].get<double>())
         << (p["sampling"] == "log" ? ", sampled log-uniformly" : "");
    md << ")";
  }
  md << "\n- outputs: ";
  for (std::size_t o = 0; o < outs.size(); ++o) md << (o ? ", " : "") << "`" << outs[o] << "`";
  md << "\n";
  if (study.has_data())
    md << "- misfit to `" << study.data()->run.source.string() << "` ("
       << (sigma_given ? "weights 1/sigma from the data, dimensionless"
                       : "no sigma in the data: unweighted, in m^2")
       << ")\n";
  md << "- " << j["runs"].get<int>() << " model runs, " << j["failed_runs"].get<int>() << " failed, "
     << g(j["wall_time_s"].get<double>(), 3) << " s on " << j["threads"].get<int>() << " thread(s)";
  if (j.value("ranks", 1) > 1) md << " in each of " << j["ranks"].get<int>() << " MPI processes";
  if (j["seed"].is_number()) md << ", seed " << j["seed"].get<unsigned>();
  md << "\n";
  if (j["failed_runs"].get<int>() > 0) {
    md << "\n**" << j["failed_runs"].get<int>() << " run(s) failed** and are left out";
    if (method == "morris")
      md << " (" << j["trajectories_excluded"].get<int>() << " trajectories dropped, "
         << j["trajectories_used"].get<int>() << " used)";
    if (method == "sobol")
      md << " (" << j["base_rows_excluded"].get<int>() << " base rows dropped, " << j["base_rows_used"].get<int>()
         << " used)";
    md << ". First: " << j["failures"][0]["reason"].get<std::string>() << " (all in sensitivity.json `failures`).\n";
  }

  if (method == "sobol") {
    const double conf = j["confidence"].get<double>();
    md << "\n## Share of the variance (Sobol indices)\n\nFirst-order index S1: the share of the variance of the output "
          "that the parameter explains alone; total index ST: with all its interactions. Intervals: "
       << percent(conf) << " % bootstrap (" << j["bootstrap"].get<int>() << " resamples) over "
       << j["base_rows_used"].get<int>() << " base samples, clipped to 0–100 %.\n";
    for (const auto& o : outs) {
      md << "\n### " << output_label(o) << " (`" << o << "`)\n\n";
      bool defined = false;
      for (const auto& p : params) defined |= std::isfinite(number_at(j["S1"], o, p));
      if (!defined) {
        md << "Constant over the study: no variance to share.\n";
        continue;
      }
      double sum = 0.0;
      for (const auto& p : ranked(j["ST"][o], params)) {
        const double s1 = number_at(j["S1"], o, p), c1 = number_at(j["S1_conf"], o, p);
        const double st = number_at(j["ST"], o, p), ct = number_at(j["ST_conf"], o, p);
        if (!std::isfinite(s1)) continue;
        sum += s1;
        auto interval = [](double v, double c) {
          if (!std::isfinite(c)) return std::string();
          return " (" + percent(std::clamp(v - c, 0.0, 1.0)) + "–" + percent(std::clamp(v + c, 0.0, 1.0)) + " %)";
        };
        if (std::isfinite(c1) && s1 + c1 < 0.01 && std::isfinite(ct) && st + ct < 0.01) {
          md << "- `" << p << "` has no detectable effect on " << output_label(o) << " (S1 " << percent(s1)
             << " %, ST " << percent(st) << " %).\n";
          continue;
        }
        md << "- `" << p << "` explains " << percent(std::max(s1, 0.0)) << " %" << interval(s1, c1)
           << " of the variance of " << output_label(o) << "; with its interactions " << percent(std::max(st, 0.0))
           << " %" << interval(st, ct) << ".\n";
      }
      if (sum < 0.9)
        md << "- The first-order shares add up to " << percent(sum) << " %: the rest comes from interactions.\n";
      else
        md << "- The first-order shares add up to " << percent(sum) << " %: the parameters act nearly additively.\n";
    }
  } else if (method == "morris") {
    md << "\n## Ranking by mu* (Morris elementary effects)\n\nmu*: the mean absolute change of the output when the "
          "parameter moves across its whole range (the elementary effects scaled to the range; "
       << j["trajectories_used"].get<int>() << " trajectories, " << j["levels"].get<int>()
       << " levels; ± " << percent(j["confidence"].get<double>())
       << " % bootstrap half-width). sigma/mu* (Garcia Sanchez et al. 2014): < 0.1 nearly linear, < 0.5 "
          "monotonic, < 1 almost monotonic, larger: non-linear, non-monotonic or interacting.\n";
    for (const auto& o : outs) {
      const std::string unit = output_unit(o, sigma_given);
      md << "\n### " << output_label(o) << " (`" << o << "`)\n\n";
      const auto order = ranked(j["mu_star"][o], params);
      const double top = number_at(j["mu_star"], o, order.front());
      int rank = 0;
      for (const auto& p : order) {
        const double ms = number_at(j["mu_star"], o, p), conf = number_at(j["mu_star_conf"], o, p);
        const double mu = number_at(j["mu"], o, p), sd = number_at(j["sigma"], o, p);
        if (!std::isfinite(ms)) continue;
        md << ++rank << ". `" << p << "`: mu* = " << with_unit(ms, unit);
        if (std::isfinite(conf)) md << " ± " << g(conf, 2);
        if (!(ms > 0.01 * top) || ms == 0.0) {
          md << " — no noticeable influence\n";
          continue;
        }
        md << "; " << (mu >= 0 ? "raises" : "lowers") << " " << output_label(o)
           << (std::abs(mu) < 0.8 * ms ? " (not always in the same direction)" : "") << "; sigma/mu* = "
           << g(sd / ms, 2) << ": " << nonlinearity(sd / ms) << "\n";
      }
    }
  } else if (method == "local") {
    md << "\n## Composite scaled sensitivities\n\nss = (p / sigma) dy/dp at every marker, x and y, from the exact "
          "derivatives; css = rms of ss over the markers (PEST/UCODE). sigma: "
       << j["sigma_source"].get<std::string>()
       << ". A 1 % change of the parameter moves the markers by css/100 sigma (rms). As a rule (Hill and "
          "Tiedeman 2007) a parameter with css below 1 or below 1 % of the largest is hard to estimate from "
          "such data.\n\n| rank | parameter | value | scale | css |\n|---|---|---|---|---|\n";
    const auto order = ranked(j["css"], params);
    double top = 0.0;
    for (const auto& p : order)
      if (j["css"][p].is_number()) top = std::max(top, j["css"][p].get<double>());
    int rank = 0;
    for (const auto& p : order)
      md << "| " << ++rank << " | `" << p << "` | " << g(j["values"][p].get<double>()) << " | "
         << g(j["scale"][p].get<double>()) << " ("
         << (j["scale_basis"][p] == "|p|"     ? "the value"
             : j["scale_basis"][p] == "range" ? "range width: the value is 0"
                                              : "1: the value is 0, no range")
         << ") | "
         << (j["css"][p].is_number() ? g(j["css"][p].get<double>(), 3) : "n/a") << " |\n";
    md << "\n";
    for (const auto& p : order) {
      if (!j["css"][p].is_number()) continue;
      const double css = j["css"][p].get<double>();
      md << "- A 1 % change of `" << p << "` moves the markers by " << g(css / 100.0, 2) << " sigma (rms)";
      if (css < 1.0 || css < 0.01 * top) md << ": **hard to estimate from these markers**";
      md << ".\n";
    }
    md << "\n## Outputs\n\nScaled sensitivity (p / |y|) dy/dp by central differences: the % change of the "
          "output per 1 % change of the parameter.\n\n| output | value |";
    for (const auto& p : params) md << " `" << p << "` |";
    md << "\n|---|---|";
    for (std::size_t p = 0; p < params.size(); ++p) md << "---|";
    md << "\n";
    for (const auto& o : outs) {
      md << "| " << o << " | " << (j["output_values"][o].is_number()
                                       ? with_unit(j["output_values"][o].get<double>(), output_unit(o, sigma_given))
                                       : "n/a")
         << " |";
      for (const auto& p : params) {
        const double v = number_at(j["scaled_sensitivity"], o, p);
        md << " " << (std::isfinite(v) ? g(v, 3) : "n/a") << " |";
      }
      md << "\n";
    }
    md << "\n";
    for (const auto& o : {"max_abs_x", "max_abs_y"})
      for (const auto& p : params) {
        const double v = number_at(j["scaled_sensitivity"], o, p);
        if (std::isfinite(v) && std::abs(v) >= 0.05)
          md << "- A 1 % increase of `" << p << "` " << (v > 0 ? "increases" : "decreases") << " "
             << output_label(o) << " by " << g(std::abs(v), 2) << " %.\n";
      }
  } else if (method == "oat") {
    md << "\n## One-at-a-time sweeps\n\nThe other parameters at the base values. Profiles in `oat_<parameter>.csv`.\n";
    for (const auto& sweep : j["sweeps"]) {
      const std::string p = sweep["parameter"].get<std::string>();
      md << "\n### `" << p << "`\n\n| " << p << " |";
      for (const auto& o : outs) md << " " << o << " |";
      md << "\n|---|";
      for (std::size_t o = 0; o < outs.size(); ++o) md << "---|";
      md << "\n";
      const auto& values = sweep["values"];
      for (std::size_t v = 0; v < values.size(); ++v) {
        md << "| " << g(values[v].get<double>()) << " |";
        for (const auto& o : outs) {
          const auto& cell = sweep["outputs"][o][v];
          md << " " << (cell.is_number() ? g(cell.get<double>(), 4) : std::string("failed")) << " |";
        }
        md << "\n";
      }
      md << "\n";
      for (const auto& o : {"max_abs_x", "max_abs_y", "bottom_z"}) {
        std::vector<double> y;
        for (const auto& cell : sweep["outputs"][o])
          if (cell.is_number()) y.push_back(cell.get<double>());
        if (y.size() < 2) continue;
        bool up = true, down = true;
        for (std::size_t i = 1; i < y.size(); ++i) up &= y[i] > y[i - 1], down &= y[i] < y[i - 1];
        md << "- " << output_label(o) << " "
           << (up ? "grows monotonically" : down ? "falls monotonically" : "changes non-monotonically")
           << " from " << distinct(y.front(), y.back()) << " to " << distinct(y.back(), y.front()) << " m as `" << p
           << "` goes from " << g(values.front().get<double>()) << " to " << g(values.back().get<double>())
           << ".\n";
      }
    }
  }
  md << "\nFiles: `sensitivity.json`";
  if (method == "local") md << ", `local.csv`, `local_css.csv`, `local_outputs.csv`";
  if (method == "oat") md << ", `oat_<parameter>.csv`, `oat_outputs.csv`";
  if (method == "morris") md << ", `morris.csv`, `samples.csv`";
  if (method == "sobol") md << ", `sobol.csv`, `samples.csv`";
  md << "; plots in `plots/` (PNG and SVG).\n";
  return md.str();
}

// ---------------------------------------------------------------- writing --

namespace {

void prepare_directory(const fs::path& directory, bool force) {
  std::error_code error;
  fs::create_directories(directory, error);
  if (error) throw InputError(directory.string() + ": cannot create (" + error.message() + ")");
  if (!force && fs::exists(directory / "sensitivity.json"))
    throw InputError((directory / "sensitivity.json").string() +
                     ": exists; use --force to overwrite an earlier result");
}

void finish(const fs::path& directory, const SensitivityStudy& study, json& j, const StudyWriteOptions& options) {
  if (!options.source.empty()) j["source"] = options.source;
  write_file_atomically(directory / "report.md", study_report(study, j));
  write_file_atomically(directory / "sensitivity.json", j.dump(2) + "\n");
  if (options.plots) draw_plots("plot_sensitivity.py", directory);
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

std::string samples_csv(const SensitivityStudy& study, const GlobalStudy& r) {
  std::ostringstream csv;
  csv << "row";
  for (const auto& p : study.parameter_names()) csv << "," << p;
  for (const auto& o : study.output_names()) csv << "," << o;
  csv << ",status\n";
  for (Eigen::Index row = 0; row < r.design.rows(); ++row) {
    std::vector<double> sampling(static_cast<std::size_t>(r.design.cols()));
    for (Eigen::Index c = 0; c < r.design.cols(); ++c) sampling[static_cast<std::size_t>(c)] = r.design(row, c);
    csv << row;
    for (double v : study.physical(sampling)) csv << "," << full(v);
    const auto& y = r.outputs[static_cast<std::size_t>(row)];
    for (std::size_t o = 0; o < study.output_names().size(); ++o) csv << "," << (y.empty() ? "" : full(y[o]));
    csv << "," << (y.empty() ? "failed" : "ok") << "\n";
  }
  return csv.str();
}

std::string indices_csv(const json& j, const std::vector<std::string>& columns) {
  std::ostringstream csv;
  csv << "output,parameter";
  for (const auto& c : columns) csv << "," << c;
  csv << "\n";
  for (const auto& o : j["outputs"])
    for (const auto& p : j["parameters"]) {
      csv << o.get<std::string>() << "," << csv_field(p.get<std::string>());
      for (const auto& c : columns) {
        const auto& v = j[c][o.get<std::string>()][p.get<std::string>()];
        csv << "," << (v.is_number() ? full(v.get<double>()) : "");
      }
      csv << "\n";
    }
  return csv.str();
}

}  // namespace

json write_study_outputs(const fs::path& directory, const SensitivityStudy& study, const LocalResult& r,
                         const StudyWriteOptions& options) {
  prepare_directory(directory, options.force);
  json j = study_json(study, r);
  const auto names = study.parameter_names();
  std::ostringstream local;
  local << "depth,parameter,ss_x,ss_y,dx_dp,dy_dp,x,y,sigma_x,sigma_y,s\n";
  for (std::size_t p = 0; p < names.size(); ++p)
    for (Eigen::Index i = 0; i < r.ss_x.rows(); ++i) {
      const auto jp = static_cast<Eigen::Index>(p);
      local << full(r.marker_z[static_cast<std::size_t>(i)]) << "," << csv_field(names[p]) << ","
            << full(r.ss_x(i, jp)) << "," << full(r.ss_y(i, jp)) << "," << full(r.dx_dp(i, jp)) << ","
            << full(r.dy_dp(i, jp)) << "," << full(r.model_x(i)) << "," << full(r.model_y(i)) << ","
            << full(r.sigma_x(i)) << "," << full(r.sigma_y(i)) << ","
            << (r.marker_s[static_cast<std::size_t>(i)] ? full(*r.marker_s[static_cast<std::size_t>(i)]) : "")
            << "\n";
    }
  std::ostringstream css;
  css << "parameter,value,scale,scale_basis,css\n";
  for (std::size_t p = 0; p < names.size(); ++p)
    css << csv_field(names[p]) << "," << full(r.values[p]) << "," << full(r.scale[p]) << "," << r.scale_basis[p]
        << "," << full(r.css(static_cast<Eigen::Index>(p))) << "\n";
  std::ostringstream outputs;
  outputs << "output,parameter,value,derivative,scaled_sensitivity\n";
  for (std::size_t o = 0; o < study.output_names().size(); ++o)
    for (std::size_t p = 0; p < names.size(); ++p) {
      const double d = r.output_derivative(static_cast<Eigen::Index>(o), static_cast<Eigen::Index>(p));
      const double s = r.scaled_sensitivity(static_cast<Eigen::Index>(o), static_cast<Eigen::Index>(p));
      outputs << study.output_names()[o] << "," << csv_field(names[p]) << "," << full(r.output_values[o]) << ","
              << (std::isfinite(d) ? full(d) : "") << "," << (std::isfinite(s) ? full(s) : "") << "\n";
    }
  write_file_atomically(directory / "local.csv", local.str());
  write_file_atomically(directory / "local_css.csv", css.str());
  write_file_atomically(directory / "local_outputs.csv", outputs.str());
  finish(directory, study, j, options);
  return j;
}

json write_study_outputs(const fs::path& directory, const SensitivityStudy& study, const OatResult& r,
                         const StudyWriteOptions& options) {
  prepare_directory(directory, options.force);
  json j = study_json(study, r);
  std::map<std::string, std::string> profiles;  // per parameter (two sweeps of one parameter: one file)
  std::ostringstream outputs;
  outputs << "parameter,value";
  for (const auto& o : study.output_names()) outputs << "," << o;
  outputs << ",status\n";
  for (const SweepResult& sweep : r.sweeps) {
    std::string& csv = profiles[sweep.parameter];
    if (csv.empty()) csv = "value,s,x,y,z\n";
    for (const SweepRun& run : sweep.runs) {
      outputs << csv_field(sweep.parameter) << "," << full(run.value);
      for (std::size_t o = 0; o < study.output_names().size(); ++o)
        outputs << "," << (run.ok ? full(run.outputs[o]) : "");
      outputs << "," << (run.ok ? "ok" : "failed") << "\n";
      if (!run.ok) continue;
      for (std::size_t i = 0; i < run.profile.size(); ++i)
        csv += full(run.value) + "," + full(run.profile.s[i]) + "," + full(run.profile.x[i]) + "," +
               full(run.profile.y[i]) + "," + full(run.profile.z[i]) + "\n";
    }
  }
  for (const auto& [parameter, csv] : profiles) write_file_atomically(directory / ("oat_" + parameter + ".csv"), csv);
  write_file_atomically(directory / "oat_outputs.csv", outputs.str());
  finish(directory, study, j, options);
  return j;
}

json write_study_outputs(const fs::path& directory, const SensitivityStudy& study, const MorrisStudy& r,
                         const StudyWriteOptions& options) {
  prepare_directory(directory, options.force);
  json j = study_json(study, r);
  write_file_atomically(directory / "morris.csv", indices_csv(j, {"mu", "mu_star", "sigma", "mu_star_conf"}));
  write_file_atomically(directory / "samples.csv", samples_csv(study, r));
  finish(directory, study, j, options);
  return j;
}

json write_study_outputs(const fs::path& directory, const SensitivityStudy& study, const SobolStudy& r,
                         const StudyWriteOptions& options) {
  prepare_directory(directory, options.force);
  json j = study_json(study, r);
  write_file_atomically(directory / "sobol.csv", indices_csv(j, {"S1", "S1_conf", "ST", "ST_conf"}));
  write_file_atomically(directory / "samples.csv", samples_csv(study, r));
  finish(directory, study, j, options);
  return j;
}

}  // namespace ancfit

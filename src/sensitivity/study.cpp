// The study: what is varied (parameters and ranges), against what (the base
// case and the data), and the outputs of one run.
#include "ancfit/general/format.hpp"
#include "ancfit/sensitivity/sensitivity_study.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <set>

#include "ancfit/case/case_io.hpp"
#include "ancfit/case/parameters.hpp"
#include "ancfit/fem/element.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/model/centreline.hpp"
#include "ancfit/model/mesh.hpp"
#include "ancfit/model/model.hpp"
#include "ancfit/solvers/summary.hpp"
#include "sensitivity/study_support.hpp"

namespace ancfit {
namespace fs = std::filesystem;
using json = nlohmann::json;
using namespace study_detail;

namespace {

// Position of the centreline at a marker (by depth z, or by s).
Eigen::Vector3d marker_position(const SimulationResult& r, const MarkerLocation& marker) {
  const Mesh& mesh = r.model->mesh();
  if (marker.s) {
    const auto [element, xi] = mesh.locate(*marker.s);
    return centreline_position(r.coordinates.segment<kElementCoordinates>(Mesh::element_offset(element)), xi,
                               mesh.element_length(element));
  }
  return locate_depth(r.coordinates, mesh, marker.z).position;
}

}  // namespace

// ----------------------------------------------------------------- outputs --

const std::vector<std::string>& study_output_names() {
  static const std::vector<std::string> names = {"max_abs_x", "max_abs_y",   "s_at_max_abs_x", "s_at_max_abs_y",
                                                 "bottom_z",  "top_force_x", "top_force_y",    "top_force_z"};
  return names;
}

std::string output_label(const std::string& o) {
  static const std::map<std::string, std::string> labels = {{"max_abs_x", "max |x|"},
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
// ------------------------------------------------------------------- data --

StudyData load_study_data(const fs::path& path, const Case& c, MatchBy match, double weight, int free_parameters) {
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

SensitivityStudy::SensitivityStudy(Case base, std::vector<StudyParameter> parameters, std::optional<StudyData> data)
    : base_(std::move(base)), parameters_(std::move(parameters)), data_(std::move(data)) {
  std::set<std::string> seen;
  for (const StudyParameter& p : parameters_) {
    get_parameter(base_, p.name);  // InputError for an unknown key or one this case does not have
    if (!seen.insert(p.name).second) throw InputError("parameter '" + p.name + "' given twice");
    if (p.has_range) {
      if (!std::isfinite(p.lower) || !std::isfinite(p.upper) || !(p.lower < p.upper))
        throw InputError("parameter '" + p.name + "': expected finite bounds with lower < upper, got [" +
                         format_significant(p.lower, 6) + ", " + format_significant(p.upper, 6) + "]");
      if (p.log && !(p.lower > 0.0))
        throw InputError("parameter '" + p.name + "': log sampling needs lower > 0, got " +
                         format_significant(p.lower, 6));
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
    throw std::invalid_argument("SensitivityStudy::case_at: " + std::to_string(values.size()) + " values for " +
                                std::to_string(parameters_.size()) + " parameters");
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
  std::vector<double> y = {s.max_abs_x,
                           s.max_abs_y,
                           s.s_at_max_abs_x,
                           s.s_at_max_abs_y,
                           s.bottom_z,
                           s.reactions.top_force[0],
                           s.reactions.top_force[1],
                           s.reactions.top_force[2]};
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

std::vector<double> SensitivityStudy::outputs_from(const std::vector<double>& values, const Eigen::VectorXd* start,
                                                   Eigen::VectorXd* state) const {
  const Case c = case_at(values);
  validate(c, c.source.empty() ? c.name : c.source.string());
  auto run = [&](const Eigen::VectorXd* initial) {
    SimulateOptions options;
    options.initial = initial;
    SimulationResult r = simulate(c, options);
    std::vector<double> y = outputs_of(r);
    if (state) *state = std::move(r.coordinates);
    return y;
  };
  if (start) {
    // A parent far off (or past a turning point of its path) can fail where
    // the continuation from the straight pipe does not.
    try {
      return run(start);
    } catch (const SolverError&) {}
  }
  return run(nullptr);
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
                            const std::vector<StudyParameter>& params, const fs::path& data, StudySource* source) {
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

}  // namespace ancfit

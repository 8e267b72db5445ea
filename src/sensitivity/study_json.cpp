// sensitivity.json: a view of each method's result (interfaces.md
// "Sensitivity result", docs/sensitivity.md).
#include <algorithm>

#include "ancfit/case/parameters.hpp"
#include "ancfit/sensitivity/sensitivity_study.hpp"
#include "ancfit/version.hpp"
#include "sensitivity/gsa_detail.hpp"
#include "sensitivity/study_indices.hpp"
#include "sensitivity/study_support.hpp"

namespace ancfit {
using json = nlohmann::json;
using namespace study_detail;

namespace {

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
json common_json(const SensitivityStudy& study, const std::string& method, const std::vector<std::string>& parameters) {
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

void add_run_counts(json& j, int runs, const std::vector<FailedRun>& failures, double wall, int threads, json seed) {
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
  json j = common_json(study, "oat", swept_parameters(r));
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
        p.push_back({{"value", run.value},
                     {"s", run.profile.s},
                     {"x", run.profile.x},
                     {"y", run.profile.y},
                     {"z", run.profile.z}});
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

namespace {

// The keys Morris and Sobol share: the indices, the bootstrap, the output
// statistics and the run counts.
template <typename Result>
json global_json(const SensitivityStudy& study, const Result& r, const char* method) {
  const auto names = study.parameter_names();
  json j = common_json(study, method, names);
  for (const auto& [key, matrix] : index_matrices(r.indices))
    j[key] = matrix_json(*matrix, study.output_names(), names);
  j["bootstrap"] = r.options.bootstrap;
  j["confidence"] = r.options.confidence;
  j["output_statistics"] = output_statistics(study.output_names(), r.outputs);
  add_run_counts(j, r.runs, r.failures, r.wall_time_s, r.threads, r.seed);
  j["ranks"] = r.ranks;
  j["starts"] = r.warm_start ? "warm" : "cold";
  return j;
}

}  // namespace

json study_json(const SensitivityStudy& study, const MorrisStudy& r) {
  json j = global_json(study, r, "morris");
  j["trajectories"] = r.options.trajectories;
  j["levels"] = r.options.levels;
  j["trajectories_used"] = r.indices.used;
  j["trajectories_excluded"] = r.indices.excluded;
  return j;
}

json study_json(const SensitivityStudy& study, const SobolStudy& r) {
  json j = global_json(study, r, "sobol");
  j["base_samples"] = r.options.base_samples;
  j["base_rows_used"] = r.indices.used;
  j["base_rows_excluded"] = r.indices.excluded;
  return j;
}

}  // namespace ancfit

#include "ancfit/general/json_number.hpp"
#include "ancfit/fit/fit_report.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>

#include "ancfit/general/atomic_file.hpp"
#include "ancfit/case/case_io.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/format.hpp"
#include "ancfit/general/plot.hpp"
#include "ancfit/version.hpp"

namespace ancfit {
namespace fs = std::filesystem;
namespace {

std::string now_utc() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return text;
}

nlohmann::json mesh_error_json(const FitResult& result, std::size_t k) {
  if (k >= result.mesh_error.size()) return nullptr;
  const CaseMeshError& m = result.mesh_error[k];
  if (!m.estimated()) return {{"note", m.note}};
  return {{"max_sigma", finite_or_null(m.max_sigma)},
          {"max_m", m.max_m},
          {"elements", m.elements},
          {"compared_with_elements", m.coarse_elements},
          {"warning", m.max_sigma > kFitMeshWarning}};
}

// {"model": "none"}, or the Gaussian process's hyperparameters, bounds and sentences.
nlohmann::json discrepancy_json(const FitProblem& problem, const FitResult& result) {
  if (!result.discrepancy.on) return {{"model", "none"}};
  const DiscrepancyResult& d = result.discrepancy;
  const DiscrepancyBounds& b = d.bounds;
  return {
      {"model", "gp"},
      {"kernel", problem.spec().discrepancy.kernel == DiscrepancyKernel::Matern52 ? "matern52" : "squared-exponential"},
      {"amplitude", d.hyper.amplitude},
      {"amplitude_x", d.amplitude_x},
      {"amplitude_y", d.amplitude_y},
      {"length_scale", d.hyper.length_scale},
      {"case_correlation", d.hyper.case_correlation},
      {"estimated",
       {{"amplitude", b.estimate_amplitude},
        {"length_scale", b.estimate_length_scale},
        {"case_correlation", b.estimate_case_correlation}}},
      {"bounds",
       {{"max_amplitude", b.max_amplitude},
        {"length_scale_lower", b.length_scale_lower},
        {"length_scale_upper", b.length_scale_upper},
        {"max_case_correlation", b.max_case_correlation}}},
      {"at_bound",
       {{"amplitude", d.amplitude_at_max ? nlohmann::json("upper") : nlohmann::json()},
        {"length_scale", d.length_scale_at_lower   ? nlohmann::json("lower")
                         : d.length_scale_at_upper ? nlohmann::json("upper")
                                                   : nlohmann::json()}}},
      {"rounds", d.rounds},
      {"settled", d.settled},
      {"restricted_deviance", d.deviance},
      {"statements", d.statements}};
}

// "lower" | "upper" | null
nlohmann::json at_bound_json(const FitResult& result, int i) {
  if (i >= static_cast<int>(result.at_bound.size()) || result.at_bound[i] == AtBound::None) return nullptr;
  return to_string(result.at_bound[i]);
}

}  // namespace

std::vector<std::string> profile_likelihood_statements(const FitProblem& problem, const FitResult& result) {
  std::vector<std::string> lines;
  for (const FitResult::Profile& p : result.profiles) {
    const int j = p.parameter;
    const std::string lower = p.bounded_below ? format_significant(p.interval[0], 6)
                                              : "open below " + format_significant(p.values.front(), 6);
    const std::string upper =
        p.bounded_above ? format_significant(p.interval[1], 6) : "open above " + format_significant(p.values.back(), 6);
    std::string line =
        problem.parameters()[j].label + ": 95 % profile-likelihood interval [" + lower + ", " + upper + "]";
    const auto& ci = result.uncertainty.ci95[j];
    if (std::isfinite(ci[0]) && std::isfinite(ci[1]))
      line += " (linearized [" + format_significant(ci[0], 6) + ", " + format_significant(ci[1], 6) + "])";
    if (!p.bounded_below || !p.bounded_above)
      line +=
          "; on an open side the objective stays within the 95 % threshold up to the end of the profiled range, "
          "so the data do not bound the parameter there";
    lines.push_back(line + ".");
  }
  return lines;
}

// Sentences on the discretization error, for the report and the terminal.
std::vector<std::string> mesh_error_statements(const FitProblem& problem, const FitResult& result) {
  std::vector<std::string> lines;
  for (std::size_t k = 0; k < result.mesh_error.size() && k < problem.cases().size(); ++k) {
    const CaseMeshError& m = result.mesh_error[k];
    const std::string& name = problem.cases()[k].name;
    if (!problem.cases()[k].mesh_note.empty()) lines.push_back(name + ": " + problem.cases()[k].mesh_note);
    if (!m.estimated()) {
      lines.push_back(name + ": mesh error " + m.note);
      continue;
    }
    std::ostringstream s;
    s << name << ": mesh error up to " << format_significant(m.max_sigma, 6) << " sigma ("
      << format_significant(m.max_m, 6) << " m) at a marker on " << m.elements << " elements (against "
      << m.coarse_elements << ")";
    if (m.max_sigma > kFitMeshWarning)
      s << "; WARNING: above " << kFitMeshWarning
        << " sigma, the discretization biases the estimates: refine mesh.elements or set it to \"auto\"";
    lines.push_back(s.str());
  }
  return lines;
}

// Long by design: result.json's keys in the order interfaces.md gives them, one
// assignment each; a view of FitResult that computes nothing.
nlohmann::json fit_result_json(const FitProblem& problem, const FitResult& result) {
  const UncertaintyResult& u = result.uncertainty;
  nlohmann::json j;
  j["toolkit"] = std::string("ancfit ") + kVersion;
  j["fit"] = problem.spec().name;
  j["fit_file"] = problem.spec().source.string();
  j["converged"] = result.converged();
  j["interrupted"] = result.interrupted;
  j["message"] = result.best.message;
  j["objective"] = result.best.objective;
  j["n"] = u.n;
  j["dof"] = u.dof;
  j["sigma_convention"] = problem.sigma_given() ? "given" : "estimated";
  j["variance_factor"] = u.variance_factor;
  j["backend"] = std::string(to_string(problem.spec().solver.backend)) + " " + algorithm_name(problem.spec().solver);
  j["jacobian"] = to_string(problem.spec().solver.jacobian);
  j["failed_evaluations"] = result.failed_evaluations;
  j["wall_time_s"] = result.wall_time_s;
  nlohmann::json parameters = nlohmann::json::array();
  for (int i = 0; i < problem.num_parameters(); ++i) {
    const FreeParameter& fp = problem.parameters()[i];
    parameters.push_back(
        {{"name", fp.name},
         {"unit", fp.unit},
         {"case", fp.case_index < 0 ? nlohmann::json(nullptr) : nlohmann::json(problem.cases()[fp.case_index].name)},
         {"estimate", result.best.values[i]},
         {"std_error", finite_or_null(u.std_error(i))},
         {"ci95", {finite_or_null(u.ci95[i][0]), finite_or_null(u.ci95[i][1])}},
         {"initial", fp.initial},
         {"lower", fp.lower},
         {"upper", fp.upper},
         {"transform", fp.transform == ParameterTransform::Log ? "log" : "none"},
         {"identifiable", static_cast<bool>(u.identifiable[i])},
         {"at_bound", at_bound_json(result, i)},
         {"ci95_clipped", i < static_cast<int>(result.interval_clipped.size()) && result.interval_clipped[i]}});
  }
  j["parameters"] = parameters;
  j["adequacy"] = to_json(result.adequacy);
  j["discrepancy"] = discrepancy_json(problem, result);
  const nlohmann::json analysis = to_json(u);
  j["covariance"] = analysis.value("covariance", nlohmann::json());
  j["correlation"] = analysis.value("correlation", nlohmann::json());
  j["identifiability"] = analysis.value("identifiability", analysis);
  nlohmann::json cases = nlohmann::json::array();
  for (std::size_t k = 0; k < problem.cases().size(); ++k)
    cases.push_back({{"name", problem.cases()[k].name},
                     {"data", problem.spec().cases[k].data.string()},
                     {"data_hash", problem.cases()[k].data_hash},
                     {"weight", problem.cases()[k].weight},
                     {"objective", result.case_objective[k]},
                     {"objective_x", result.case_objective_x[k]},
                     {"objective_y", result.case_objective_y[k]},
                     {"elements", problem.cases()[k].model->base().mesh.elements},
                     {"mesh_error", mesh_error_json(result, k)}});
  // Only where mesh.elements = "auto" chose the mesh: how, and whether again at the optimum.
  for (std::size_t k = 0; k < problem.cases().size(); ++k)
    if (problem.cases()[k].auto_mesh) cases[k]["mesh_choice"] = problem.cases()[k].mesh_note;
  j["cases"] = cases;
  // Only with [[material_test]] tables: a fit without them writes what it always did.
  if (!problem.material_tests().empty()) {
    nlohmann::json tests = nlohmann::json::array();
    const MaterialSpec material = problem.material_at(result.best.values);  // its law's name
    Eigen::Index row = problem.num_residuals() - problem.num_material_residuals();
    for (std::size_t t = 0; t < problem.material_tests().size(); ++t) {
      const FitMaterialTest& test = problem.material_tests()[t];
      nlohmann::json points = nlohmann::json::array();
      const FitResult::MaterialTestModel& model = result.material_test_models[t];
      for (std::size_t i = 0; i < test.data.points.size(); ++i) {
        const MaterialTestPoint& p = test.data.points[i];
        nlohmann::json point = {{"stretch", p.stretch},
                                {"nominal_stress", p.nominal_stress},
                                {"sigma", p.sigma},
                                {"residual", result.residual(row++)}};
        if (std::isfinite(model.nominal_stress[i])) {
          point["model_stress"] = model.nominal_stress[i];
          point["lateral_stretch"] = model.lateral_stretch[i];
        } else {
          point["model_stress"] = nullptr;  // cannot happen at a point the fit evaluated
        }
        points.push_back(point);
      }
      tests.push_back({{"data", problem.spec().material_tests[t].data.string()},
                       {"data_hash", test.data_hash},
                       {"kind", to_string(test.data.test)},
                       {"law", to_string(material.model)},
                       {"weight", test.weight},
                       {"n", static_cast<int>(test.data.points.size())},
                       {"objective", result.material_test_objective[t]},
                       {"points", points}});
    }
    j["material_tests"] = tests;
  }
  nlohmann::json optima = nlohmann::json::array();
  for (const FitOptimum& o : result.distinct_optima)
    optima.push_back({{"values", o.values}, {"objective", o.objective}, {"converged", o.converged}});
  j["distinct_optima"] = optima;
  j["starts"] = static_cast<int>(result.starts.size());
  if (!result.profiles.empty()) {
    nlohmann::json profiles = nlohmann::json::array();
    for (const auto& p : result.profiles)
      profiles.push_back({{"parameter", problem.parameters()[p.parameter].label},
                          {"values", p.values},
                          {"objective", p.objective},
                          {"interval",
                           {p.bounded_below ? nlohmann::json(p.interval[0]) : nlohmann::json(nullptr),
                            p.bounded_above ? nlohmann::json(p.interval[1]) : nlohmann::json(nullptr)}}});
    j["profile_likelihood"] = profiles;
  }
  return j;
}

namespace {

// profiles.csv: every marker with the model at the best point.
std::string profiles_csv(const FitProblem& problem, const FitResult& result) {
  // With a discrepancy, its estimate and sd at each marker follow.
  const bool discrepancy = result.discrepancy.on;
  std::string csv = std::string("case,z,x_measured,y_measured,x_model,y_model,sigma_x,sigma_y") +
                    (discrepancy ? ",x_discrepancy,y_discrepancy,x_discrepancy_sd,y_discrepancy_sd" : "") + "\n";
  char line[768];
  for (std::size_t k = 0; k < problem.cases().size(); ++k) {
    const FitCase& fc = problem.cases()[k];
    const FitResult::CaseModel& model = result.case_models[k];
    for (std::size_t i = 0; i < fc.run.markers.size(); ++i) {
      const TankMarker& m = fc.run.markers[i];
      std::snprintf(line, sizeof line, "%s,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", fc.name.c_str(), m.z, m.x, m.y,
                    model.x(i), model.y(i), problem.sigma_given() ? fc.sigma_x(i) : NAN,
                    problem.sigma_given() ? fc.sigma_y(i) : NAN);
      csv += line;
      if (discrepancy) {
        const EstimatedDiscrepancy& d = result.discrepancy.cases[k];
        std::snprintf(line, sizeof line, ",%.17g,%.17g,%.17g,%.17g", d.x(i), d.y(i), d.x_sd(i), d.y_sd(i));
        csv += line;
      }
      csv += "\n";
    }
  }
  return csv;
}

// "# material test: <file> (<hash>)" lines, one per [[material_test]].
std::string material_test_provenance(const FitProblem& problem) {
  std::string lines;
  for (std::size_t t = 0; t < problem.material_tests().size(); ++t)
    lines += "# material test: " + problem.spec().material_tests[t].data.string() + " (" +
             problem.material_tests()[t].data_hash + ")\n";
  return lines;
}

// calibrated/<case>.toml: each case at the best point, with provenance.
void write_calibrated_cases(const FitProblem& problem, const FitResult& result, const fs::path& directory) {
  for (std::size_t k = 0; k < problem.cases().size(); ++k) {
    const FitCase& fc = problem.cases()[k];
    const Case calibrated = fc.model->case_at(problem.case_values(static_cast<int>(k), result.best.values));
    std::ostringstream head;
    head << "# Calibrated by ancfit " << kVersion << " on " << now_utc() << "\n"
         << "# fit file: " << problem.spec().source.string() << "\n"
         << "# case file: " << problem.spec().cases[k].file.string() << "\n"
         << "# data file: " << problem.spec().cases[k].data.string() << " (" << fc.data_hash << ")\n"
         << material_test_provenance(problem) << "# objective: " << format_significant(result.best.objective, 6)
         << " (this case " << format_significant(result.case_objective[k], 6) << "), sigma "
         << (problem.sigma_given() ? "given" : "estimated") << ", converged " << (result.converged() ? "yes" : "no")
         << "\n";
    for (std::size_t local = 0; local < fc.parameter_index.size(); ++local) {
      const int j = fc.parameter_index[local];
      head << "# fitted " << problem.parameters()[j].name << " = " << format_significant(result.best.values[j], 6)
           << " +- " << format_significant(result.uncertainty.std_error(j), 6) << " (standard error)\n";
    }
    write_file_atomically(directory / "calibrated" / (fc.name + ".toml"), head.str() + case_to_toml(calibrated));
  }
}

// report.md for a person.
std::string report_markdown(const FitProblem& problem, const FitResult& result) {
  std::ostringstream md;
  md << "# Fit `" << problem.spec().name << "`\n\n"
     << "- fit file: `" << problem.spec().source.string() << "`\n"
     << (result.interrupted ? "- **interrupted** (SIGINT or SIGTERM): the best point reached so far\n" : "") << "- "
     << (result.converged() ? "converged" : "**not converged**") << " (" << result.best.message << "); "
     << result.starts.size() << " start(s), " << result.distinct_optima.size() << " distinct optimum/optima; "
     << result.failed_evaluations << " rejected forward solves; " << format_significant(result.wall_time_s, 6) << " s\n"
     << "- objective (sum of squared weighted residuals) " << format_significant(result.best.objective, 6) << " over "
     << result.uncertainty.n << " data, " << result.uncertainty.dof << " degrees of freedom; sigma "
     << (problem.sigma_given() ? "given by the data files (weights 1/sigma)"
                               : "not given: equal weights, variance estimated as SSR/(n - p)")
     << "\n\n## Lack of fit\n\n";
  for (const auto& s : result.adequacy.statements) md << "- " << s << "\n";
  md << "\n## Estimates\n\n| parameter | unit | estimate | std. error | 95 % interval | identifiable "
        "|\n|---|---|---|---|---|---|\n";
  for (int i = 0; i < problem.num_parameters(); ++i) {
    const auto& u = result.uncertainty;
    const bool held = i < static_cast<int>(result.at_bound.size()) && result.at_bound[i] != AtBound::None;
    const std::string& unit = problem.parameters()[i].unit;
    md << "| " << problem.parameters()[i].label << " | " << (unit.empty() ? "-" : unit) << " | "
       << format_significant(result.best.values[i], 6) << " | ";
    if (held)
      md << "at its " << to_string(result.at_bound[i]) << " bound | none (held at the bound)";
    else {
      md << (std::isfinite(u.std_error(i)) ? format_significant(u.std_error(i), 6) : "not determined") << " | ";
      if (std::isfinite(u.ci95[i][0]))
        md << "[" << format_significant(u.ci95[i][0], 6) << ", " << format_significant(u.ci95[i][1], 6) << "]"
           << (result.interval_clipped[i] ? " (clipped to the bounds)" : "");
      else
        md << "unbounded";
    }
    md << " | " << (u.identifiable[i] ? "yes" : "**no**") << " |\n";
  }
  if (!result.adequacy.adequate)
    md << "\nThese intervals assume the model is exact; the lack-of-fit test says it is not, so they are too "
          "narrow.\n";
  if (!result.profiles.empty()) {
    md << "\n## Profile likelihood\n\n";
    for (const auto& line : profile_likelihood_statements(problem, result)) md << "- " << line << "\n";
  }
  if (result.discrepancy.on) {
    md << "\n## Discrepancy\n\n";
    for (const auto& line : result.discrepancy.statements) md << "- " << line << "\n";
  }
  md << "\n## Identifiability\n\n";
  for (const auto& s : result.uncertainty.statements) md << "- " << s << "\n";
  md << "\n## Objective by case\n\n| case | total | x | y |\n|---|---|---|---|\n";
  for (std::size_t k = 0; k < problem.cases().size(); ++k)
    md << "| " << problem.cases()[k].name << " | " << format_significant(result.case_objective[k], 6) << " | "
       << format_significant(result.case_objective_x[k], 6) << " | "
       << format_significant(result.case_objective_y[k], 6) << " |\n";
  if (!problem.material_tests().empty()) {
    md << "\n## Material tests\n\nFitted with the tank runs, with the first case's material "
          "(docs/calibration.md \"Material-test data\").\n\n| data | kind | points | weight | objective "
          "|\n|---|---|---|---|---|\n";
    for (std::size_t t = 0; t < problem.material_tests().size(); ++t) {
      const FitMaterialTest& test = problem.material_tests()[t];
      md << "| `" << problem.spec().material_tests[t].data.filename().string() << "` | " << to_string(test.data.test)
         << " | " << test.data.points.size() << " | " << format_significant(test.weight, 6) << " | "
         << format_significant(result.material_test_objective[t], 6) << " |\n";
    }
  }
  md << "\n## Discretization error\n\n";
  for (const auto& line : mesh_error_statements(problem, result)) md << "- " << line << "\n";
  md << "\nPlots: `plots/profiles.png`, `plots/residuals.png`, `plots/correlation.png` (and .svg).\n";
  md << "Data and model at every marker: `profiles.csv` (z, x, y and sigma in m).\n";
  return md.str();
}

}  // namespace

void write_fit_outputs(const FitProblem& problem, const FitResult& result, const fs::path& directory, bool force,
                       bool plots) {
  std::error_code error;
  fs::create_directories(directory / "calibrated", error);
  if (error) throw InputError(directory.string() + ": cannot create (" + error.message() + ")");
  if (!force && fs::exists(directory / "result.json"))
    throw InputError((directory / "result.json").string() + ": exists; use --force to overwrite an earlier result");
  const nlohmann::json json = fit_result_json(problem, result);

  const std::string csv = profiles_csv(problem, result);
  write_calibrated_cases(problem, result, directory);
  const std::string report = report_markdown(problem, result);

  write_file_atomically(directory / "profiles.csv", csv);
  write_file_atomically(directory / "report.md", report);
  write_file_atomically(directory / "result.json", json.dump(2) + "\n");

  if (plots) draw_plots("plot_fit.py", directory);
}

}  // namespace ancfit

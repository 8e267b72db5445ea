// Validation on held-out runs (include/ancfit/fit/validation.hpp).
#include "ancfit/general/json_number.hpp"
#include "ancfit/fit/validation.hpp"

#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <numbers>
#include <sstream>

#include "ancfit/general/atomic_file.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/format.hpp"
#include "ancfit/general/plot.hpp"
#include "ancfit/version.hpp"

namespace ancfit {
namespace {

// Two-sided standard normal quantiles of the central 50, 90 and 95 % bands.
constexpr double kZ50 = 0.6744897501960817, kZ90 = 1.6448536269514722, kZ95 = 1.959963984540054;

std::string rounded(double v, int digits = 4) { return format_significant(v, digits); }

// The fit file without case k.
FitSpec without_case(const FitSpec& spec, int k) {
  FitSpec out = spec;
  out.cases.erase(out.cases.begin() + k);
  return out;
}

// The full problem's parameter values and covariance for case k predicted
// from the fit of the others (header).
struct PredictedParameters {
  std::vector<double> values;
  Eigen::MatrixXd covariance;
  std::vector<std::string> notes;
};

PredictedParameters parameters_for(const FitProblem& full, int k, const FitProblem& training, const FitResult& fit) {
  const int p = full.num_parameters(), q = training.num_parameters();
  // Training case t is full case t (t < k) or t + 1.
  const auto full_case = [k](int t) { return t < k ? t : t + 1; };
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(p, q);  // full = A training (+ the per-case spread)
  Eigen::VectorXd spread = Eigen::VectorXd::Zero(p);
  PredictedParameters out;
  out.values.assign(p, 0.0);
  for (int j = 0; j < p; ++j) {
    const FreeParameter& fp = full.parameters()[j];
    std::vector<int> sources;
    for (int i = 0; i < q; ++i) {
      const FreeParameter& tp = training.parameters()[i];
      if (tp.name != fp.name) continue;
      if (fp.case_index < 0 || fp.case_index == k || full_case(tp.case_index) == fp.case_index) sources.push_back(i);
    }
    if (sources.empty()) continue;  // cannot happen: every full parameter has a training one
    const double m = static_cast<double>(sources.size());
    double mean = 0.0;
    for (int i : sources) mean += fit.best.values[i] / m, a(j, i) = 1.0 / m;
    out.values[j] = mean;
    if (fp.case_index == k && sources.size() > 1) {
      // The spread between cases, tau^2, by moments: the sample variance
      // s^2 of the m estimates less what their own noise puts into it,
      // (1 / (m - 1)) sum_t Var(theta_t - mean) from the fit's covariance
      // (not their standard errors: those hold the noise shared through the
      // common parameters, which moves every estimate alike).  A new case
      // adds tau^2 and the mean's share tau^2 / m; the mean's estimation
      // error is A Sigma A^T's.
      double s2 = 0.0, noise = 0.0;
      for (int i : sources) s2 += (fit.best.values[i] - mean) * (fit.best.values[i] - mean) / (m - 1.0);
      for (int i : sources) {
        double v = fit.uncertainty.covariance(i, i);
        for (int l : sources) v += -2.0 * fit.uncertainty.covariance(i, l) / m;
        for (int l : sources)
          for (int o : sources) v += fit.uncertainty.covariance(l, o) / (m * m);
        noise += std::isfinite(v) ? v / (m - 1.0) : 0.0;
      }
      const double tau2 = std::max(0.0, s2 - noise);
      spread(j) = tau2 * (1.0 + 1.0 / m);
      out.notes.push_back(fp.label + " = " + rounded(mean, 6) + ", the mean of the other cases' " + fp.name +
                          " (their spread between cases " + rounded(std::sqrt(tau2), 3) + " in the band, from " +
                          std::to_string(sources.size()) + " cases" +
                          (sources.size() == 2 ? ": one degree of freedom, a rough estimate" : "") + ")");
    } else if (fp.case_index == k) {
      out.notes.push_back(fp.label + " = " + rounded(mean, 6) + ", from the one other case: the spread of " + fp.name +
                          " over cases is unknown and left out of the band (too narrow)");
    }
  }
  Eigen::MatrixXd sigma = fit.uncertainty.covariance;
  for (int i = 0; i < q; ++i) {
    if (std::isfinite(sigma(i, i))) continue;
    out.notes.push_back(training.parameters()[i].label +
                        (fit.uncertainty.held.size() > static_cast<std::size_t>(i) && fit.uncertainty.held[i]
                             ? " is at a bound in the fit of the other cases"
                             : " is not determined by the other cases") +
                        ": its uncertainty is left out of the band (too narrow)");
  }
  sigma = sigma.unaryExpr([](double v) { return std::isfinite(v) ? v : 0.0; });
  out.covariance = a * sigma * a.transpose();
  out.covariance.diagonal() += spread;
  return out;
}

}  // namespace

MarkerPrediction predict_markers(const FitProblem& problem, int k, const std::vector<double>& values,
                                 const Eigen::MatrixXd& covariance, const Eigen::VectorXd& extra_variance_x,
                                 const Eigen::VectorXd& extra_variance_y) {
  const FitCase& fc = problem.cases()[k];
  const std::vector<double> local = problem.case_values(k, values);
  const ForwardEvaluation eval = fc.model->evaluate(local, true, DerivativeMethod::Exact);
  const Eigen::Index n = eval.x.size(), m = static_cast<Eigen::Index>(fc.parameter_index.size());
  Eigen::MatrixXd local_covariance(m, m);
  for (Eigen::Index a = 0; a < m; ++a)
    for (Eigen::Index b = 0; b < m; ++b) {
      const double c = covariance(fc.parameter_index[a], fc.parameter_index[b]);
      local_covariance(a, b) = std::isfinite(c) ? c : 0.0;
    }
  MarkerPrediction out;
  out.x = eval.x;
  out.y = eval.y;
  out.x_parameter_sd =
      (eval.dx_dp * local_covariance).cwiseProduct(eval.dx_dp).rowwise().sum().cwiseMax(0.0).cwiseSqrt();
  out.y_parameter_sd =
      (eval.dy_dp * local_covariance).cwiseProduct(eval.dy_dp).rowwise().sum().cwiseMax(0.0).cwiseSqrt();
  out.x_sd = (out.x_parameter_sd.array().square() + extra_variance_x.head(n).array()).sqrt();
  out.y_sd = (out.y_parameter_sd.array().square() + extra_variance_y.head(n).array()).sqrt();
  return out;
}

PredictionScores score_prediction(const Eigen::VectorXd& measured_x, const Eigen::VectorXd& measured_y,
                                  const MarkerPrediction& prediction) {
  PredictionScores s;
  double in50 = 0, in90 = 0, in95 = 0, log_density = 0, squares = 0;
  const auto score = [&](double measured, double predicted, double sd) {
    const double z = (measured - predicted) / sd;
    in50 += std::abs(z) <= kZ50;
    in90 += std::abs(z) <= kZ90;
    in95 += std::abs(z) <= kZ95;
    log_density += -0.5 * std::log(2.0 * std::numbers::pi * sd * sd) - 0.5 * z * z;
    squares += z * z;
    ++s.n;
  };
  for (Eigen::Index i = 0; i < measured_x.size(); ++i) {
    score(measured_x(i), prediction.x(i), prediction.x_sd(i));
    score(measured_y(i), prediction.y(i), prediction.y_sd(i));
  }
  if (s.n == 0) return s;
  s.coverage50 = in50 / s.n;
  s.coverage90 = in90 / s.n;
  s.coverage95 = in95 / s.n;
  s.log_score = log_density / s.n;
  s.rms_standardized = std::sqrt(squares / s.n);
  return s;
}

// Long by design: the folds in order (refit without a case, predict it, score
// it), each step reading the one before; the parts are parameters_for,
// predict_markers and score_prediction.
Validation validate_fit(const FitSpec& spec, const ValidationOptions& options) {
  if (spec.cases.size() < 2)
    throw InputError(spec.source.string() +
                     ": case: validate needs at least two [[case]] tables (it fits all "
                     "but one and predicts that one), got " +
                     std::to_string(spec.cases.size()));
  if (!spec.material_tests.empty())
    throw InputError(spec.source.string() +
                     ": material_test: validate holds out tank runs; fit the material "
                     "tests elsewhere or remove the [[material_test]] tables");
  const auto started = std::chrono::steady_clock::now();
  Validation v;
  v.name = spec.name;
  v.fit_file = spec.source;
  const FitProblem full(spec);
  v.sigma_given = full.sigma_given();
  double in50 = 0, in90 = 0, in95 = 0, log_density = 0, squares = 0;
  int total = 0;
  for (int k = 0; k < static_cast<int>(spec.cases.size()); ++k) {
    const FitCase& fc = full.cases()[k];
    if (!options.quiet)
      std::cerr << "validate: case " << k + 1 << "/" << spec.cases.size() << " (" << fc.name
                << ") held out: fitting the others\n";
    const FitProblem training(without_case(spec, k));
    FitOptions fit_options;
    fit_options.quiet = true;
    const FitResult fit = run_fit(training, fit_options);
    const PredictedParameters predicted = parameters_for(full, k, training, fit);

    HeldOutCase h;
    h.name = fc.name;
    h.index = k;
    h.training_converged = fit.converged();
    h.training_objective = fit.best.objective;
    h.training_adequacy = fit.adequacy;
    h.notes = predicted.notes;
    for (int j : fc.parameter_index) {
      h.labels.push_back(full.parameters()[j].label);
      h.values.push_back(predicted.values[j]);
      h.sds.push_back(std::sqrt(std::max(0.0, predicted.covariance(j, j))));
    }
    const Eigen::Index n = static_cast<Eigen::Index>(fc.run.markers.size());
    h.x_measured.resize(n);
    h.y_measured.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      h.z.push_back(fc.run.markers[i].z);
      h.x_measured(i) = fc.run.markers[i].x;
      h.y_measured(i) = fc.run.markers[i].y;
    }
    // The noise: the run's sigma, or the fit's estimated variance over the weight.
    const double estimated = full.sigma_given() ? 1.0 : fit.uncertainty.variance_factor / fc.weight;
    h.noise_sd_x =
        full.sigma_given() ? Eigen::VectorXd(fc.sigma_x) : Eigen::VectorXd::Constant(n, std::sqrt(estimated));
    h.noise_sd_y =
        full.sigma_given() ? Eigen::VectorXd(fc.sigma_y) : Eigen::VectorXd::Constant(n, std::sqrt(estimated));
    full.reset_warm_starts();
    // A new case's discrepancy: mean 0 and its prior variance, at the
    // settings the fit of the others estimated.  Conditioning on the others'
    // residuals through the correlation between cases was measured worse on
    // the misspecified twin (mean coverage 0.83 against 0.89: its lift error
    // has opposite signs at the end rpm, the correlation assumes one sign),
    // so the band does not lean on that assumption.
    Eigen::VectorXd extra_x = h.noise_sd_x.array().square(), extra_y = h.noise_sd_y.array().square();
    if (fit.discrepancy.on) {
      extra_x.array() += fit.discrepancy.amplitude_x * fit.discrepancy.amplitude_x;
      extra_y.array() += fit.discrepancy.amplitude_y * fit.discrepancy.amplitude_y;
      h.notes.push_back("the band includes the discrepancy's prior variance (amplitude x " +
                        rounded(fit.discrepancy.amplitude_x, 3) + " m, y " + rounded(fit.discrepancy.amplitude_y, 3) +
                        " m, from the fit of the others; its mean is taken as 0)");
    }
    h.prediction = predict_markers(full, k, predicted.values, predicted.covariance, extra_x, extra_y);
    h.scores = score_prediction(h.x_measured, h.y_measured, h.prediction);
    const double c = h.scores.n;
    in50 += h.scores.coverage50 * c, in90 += h.scores.coverage90 * c, in95 += h.scores.coverage95 * c;
    log_density += h.scores.log_score * c, squares += h.scores.rms_standardized * h.scores.rms_standardized * c;
    total += h.scores.n;
    if (!h.training_converged) v.notes.push_back("the fit without " + fc.name + " did not converge");
    if (h.scores.coverage95 < kValidationCoverage) v.failing_cases.push_back(fc.name);
    if (!options.quiet)
      std::cerr << "validate: " << fc.name << ": 95 % band covers " << rounded(100.0 * h.scores.coverage95, 3)
                << " % of " << h.scores.n << " data, log score " << rounded(h.scores.log_score, 4) << "\n";
    v.cases.push_back(std::move(h));
  }
  v.overall.n = total;
  v.overall.coverage50 = in50 / total;
  v.overall.coverage90 = in90 / total;
  v.overall.coverage95 = in95 / total;
  v.overall.log_score = log_density / total;
  v.overall.rms_standardized = std::sqrt(squares / total);
  v.carries = v.failing_cases.empty();
  std::ostringstream s;
  if (v.carries) {
    s << "The calibration carries to runs it has not seen: with each case held out in turn, the 95 % band of "
         "the fit of the others covers "
      << rounded(100.0 * v.overall.coverage95, 3) << " % of the held-out data (at least "
      << rounded(100.0 * kValidationCoverage, 3) << " % in every case; 50 % band "
      << rounded(100.0 * v.overall.coverage50, 3) << " %).";
  } else {
    std::string names;
    for (const auto& name : v.failing_cases) names += (names.empty() ? "" : ", ") + name;
    s << "The calibration does not carry to runs it has not seen: held out, " << names
      << (v.failing_cases.size() == 1 ? " falls" : " fall") << " outside the band of the fit of the others (95 % "
      << "band covers " << rounded(100.0 * v.overall.coverage95, 3) << " % overall, RMS standardized error "
      << rounded(v.overall.rms_standardized, 3)
      << ").  What the other cases determine does not hold for these: a parameter that differs between cases "
         "(scope = \"per-case\"), physics the fit does not free, or a [discrepancy] model.";
  }
  v.verdict = s.str();
  v.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return v;
}

namespace {

nlohmann::json scores_json(const PredictionScores& s) {
  return {{"n", s.n},
          {"coverage_50", s.coverage50},
          {"coverage_90", s.coverage90},
          {"coverage_95", s.coverage95},
          {"log_score", finite_or_null(s.log_score)},
          {"rms_standardized_error", finite_or_null(s.rms_standardized)}};
}

}  // namespace

nlohmann::json validation_json(const Validation& v) {
  nlohmann::json cases = nlohmann::json::array();
  for (const HeldOutCase& h : v.cases) {
    nlohmann::json parameters = nlohmann::json::array();
    for (std::size_t j = 0; j < h.labels.size(); ++j)
      parameters.push_back({{"name", h.labels[j]}, {"value", h.values[j]}, {"sd", finite_or_null(h.sds[j])}});
    nlohmann::json standardized_x = nlohmann::json::array(), standardized_y = nlohmann::json::array();
    for (Eigen::Index i = 0; i < h.x_measured.size(); ++i) {
      standardized_x.push_back(finite_or_null((h.x_measured(i) - h.prediction.x(i)) / h.prediction.x_sd(i)));
      standardized_y.push_back(finite_or_null((h.y_measured(i) - h.prediction.y(i)) / h.prediction.y_sd(i)));
    }
    cases.push_back({{"case", h.name},
                     {"parameters", parameters},
                     {"scores", scores_json(h.scores)},
                     {"standardized_errors", {{"x", standardized_x}, {"y", standardized_y}}},
                     {"training",
                      {{"converged", h.training_converged},
                       {"objective", h.training_objective},
                       {"adequacy", to_json(h.training_adequacy)}}},
                     {"notes", h.notes}});
  }
  return {{"toolkit", std::string("ancfit ") + kVersion},
          {"name", v.name},
          {"fit_file", v.fit_file.string()},
          {"sigma_convention", v.sigma_given ? "given" : "estimated"},
          {"minimum_coverage_95", kValidationCoverage},
          {"cases", cases},
          {"overall", scores_json(v.overall)},
          {"carries", v.carries},
          {"failing_cases", v.failing_cases},
          {"verdict", v.verdict},
          {"notes", v.notes},
          {"wall_time_s", v.wall_time_s}};
}

std::string validation_markdown(const Validation& v) {
  std::ostringstream md;
  md << "# Validation of `" << v.name << "` on held-out runs\n\n- fit file: `" << v.fit_file.string() << "`\n"
     << "- each case held out in turn: the fit of the others, then the case predicted with its band (the "
        "parameters' uncertainty, a per-case parameter's spread over cases, the noise)\n\n"
     << "| held out | 50 % band | 90 % band | 95 % band | log score | RMS std. error | fit of the others |\n"
     << "|---|---|---|---|---|---|---|\n";
  const auto row = [&](const std::string& name, const PredictionScores& s, const std::string& training) {
    md << "| " << name << " | " << rounded(100.0 * s.coverage50, 3) << " % | " << rounded(100.0 * s.coverage90, 3)
       << " % | " << rounded(100.0 * s.coverage95, 3) << " % | " << rounded(s.log_score) << " | "
       << rounded(s.rms_standardized, 3) << " | " << training << " |\n";
  };
  for (const HeldOutCase& h : v.cases)
    row(h.name, h.scores,
        std::string(h.training_converged ? "converged" : "**not converged**") + ", lack of fit " +
            (h.training_adequacy.adequate ? "none detected" : "**inadequate**"));
  row("**all**", v.overall, "");
  md << "\n## Verdict\n\n" << v.verdict << "\n\n## Predicted parameters\n\n";
  for (const HeldOutCase& h : v.cases) {
    md << "- " << h.name << ":";
    for (std::size_t j = 0; j < h.labels.size(); ++j)
      md << (j ? "," : "") << " " << h.labels[j] << " = " << rounded(h.values[j], 6) << " +- " << rounded(h.sds[j], 3);
    md << "\n";
    for (const auto& note : h.notes) md << "  - " << note << "\n";
  }
  if (!v.notes.empty()) {
    md << "\n## Notes\n\n";
    for (const auto& note : v.notes) md << "- " << note << "\n";
  }
  md << "\nPlot: `plots/validation.png` (and .svg): each held-out run against its 95 % band.\n";
  return md.str();
}

void write_validation(const Validation& v, const std::filesystem::path& directory, bool plots) {
  std::error_code error;
  std::filesystem::create_directories(directory, error);
  if (error) throw InputError(directory.string() + ": cannot create (" + error.message() + ")");
  std::string csv = "case,z,x_measured,y_measured,x_predicted,y_predicted,x_sd,y_sd\n";
  char line[512];
  for (const HeldOutCase& h : v.cases)
    for (Eigen::Index i = 0; i < h.x_measured.size(); ++i) {
      std::snprintf(line, sizeof line, "%s,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", h.name.c_str(), h.z[i],
                    h.x_measured(i), h.y_measured(i), h.prediction.x(i), h.prediction.y(i), h.prediction.x_sd(i),
                    h.prediction.y_sd(i));
      csv += line;
    }
  write_file_atomically(directory / "predictions.csv", csv);
  write_file_atomically(directory / "report.md", validation_markdown(v));
  write_file_atomically(directory / "validation.json", validation_json(v).dump(2) + "\n");
  if (plots) draw_plots("plot_validation.py", directory);
}

}  // namespace ancfit

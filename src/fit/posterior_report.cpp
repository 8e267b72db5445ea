// The files of `ancfit posterior` (posterior.hpp): chains.csv,
// posterior.json, predictive.csv, report.md and the plots.
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ancfit/general/json_number.hpp"
#include "ancfit/fit/posterior.hpp"
#include "ancfit/general/atomic_file.hpp"
#include "ancfit/general/format.hpp"
#include "ancfit/general/plot.hpp"
#include "ancfit/version.hpp"

namespace ancfit {
namespace fs = std::filesystem;
namespace {

nlohmann::json pair_json(const std::array<double, 2>& a) { return {finite_or_null(a[0]), finite_or_null(a[1])}; }

// The linearization against the posterior, in SE: the shift of the mean
// and the ratio of the spreads.  "agrees" when the shift is under 0.25 SE
// and sd/SE within 15 % of 1 (allowing a few Monte-Carlo errors of a run of
// ESS ~ 400); otherwise "differs".
struct Agreement {
  double shift = 0, ratio = 0;
  bool agrees = false;
};
Agreement agreement(const PosteriorParameter& s) {
  Agreement a;
  a.shift = (s.mean - s.estimate) / s.std_error;
  a.ratio = s.sd / s.std_error;
  a.agrees = std::abs(a.shift) < 0.25 && std::abs(a.ratio - 1.0) < 0.15;
  return a;
}

std::string chains_csv(const FitProblem& problem, const PosteriorResult& r) {
  std::string out = "iteration,walker,log_posterior";
  for (const std::string& label : r.labels) (out += ',') += label;
  out += "\n";
  for (long i = r.burn_in; i < r.completed; ++i) {
    const EnsembleState& s = r.states[i];
    for (int k = 0; k < r.walkers; ++k) {
      const Eigen::VectorXd q = s.positions.row(k).transpose();
      const Eigen::VectorXd p = parameter_values(problem, q);
      out += std::to_string(s.iteration) + "," + std::to_string(k) + "," +
             format_exact(parameter_log_posterior(problem, q, s.log_density(k)));
      for (Eigen::Index j = 0; j < p.size(); ++j) (out += ',') += format_exact(p(j));
      out += "\n";
    }
  }
  return out;
}

std::string predictive_csv(const FitProblem& problem, const PosteriorResult& r) {
  std::string out =
      "case,z,x_measured,y_measured,sigma_x,sigma_y,x_model_q025,x_model_q50,x_model_q975,y_model_q025,"
      "y_model_q50,y_model_q975,x_predictive_q025,x_predictive_q975,y_predictive_q025,y_predictive_q975\n";
  for (const PredictiveMarker& m : r.predictive) {
    out += problem.cases()[m.case_index].name;
    for (double v :
         {m.z, m.x_measured, m.y_measured, m.sigma_x, m.sigma_y, m.x_model[0], m.x_model[1], m.x_model[2], m.y_model[0],
          m.y_model[1], m.y_model[2], m.x_predictive[0], m.x_predictive[1], m.y_predictive[0], m.y_predictive[1]})
      (out += ',') += format_exact(v);
    out += "\n";
  }
  return out;
}

nlohmann::json posterior_json(const FitProblem& problem, const PosteriorResult& r) {
  nlohmann::json j;
  j["toolkit"] = std::string("ancfit ") + kVersion;
  j["fit"] = problem.spec().name;
  j["fit_file"] = problem.spec().source.string();
  j["sampler"] = "affine-invariant ensemble, stretch move a = 2, red-blue halves (Goodman & Weare 2010)";
  j["coordinates"] = "optimizer's (log p for transform = \"log\"), with the Jacobian term; values in p";
  j["likelihood"] = r.sigma_convention == "given" ? "Gaussian, sigma from the tank runs: log L = -SSR/2"
                                                  : "Gaussian, sigma^2 = SSR_opt/(n - p) fixed at the optimum: "
                                                    "log L = -SSR/(2 variance_factor)";
  j["sigma_convention"] = r.sigma_convention;
  j["variance_factor"] = r.variance_factor;
  j["walkers"] = r.walkers;
  j["steps"] = r.steps;
  j["completed"] = r.completed;
  j["burn_in"] = r.burn_in;
  j["samples"] = (r.completed - r.burn_in) * r.walkers;
  j["seed"] = r.seed;
  j["resumed_iterations"] = r.resumed;
  j["interrupted"] = r.interrupted;
  j["acceptance"] = finite_or_null(r.acceptance);
  j["failed_evaluations"] = r.failed_evaluations;
  j["trusted"] = r.trusted;
  if (r.suggested_steps > 0) j["suggested_steps"] = r.suggested_steps;
  j["verdict"] = r.trusted ? "trusted: N >= 50 tau and split R-hat <= 1.01 for every parameter" : "too short to trust";
  j["warnings"] = r.warnings;
  j["fit_converged"] = r.fit.converged();
  j["fit_objective"] = r.fit.best.objective;
  j["adequacy"] = to_json(r.fit.adequacy);
  nlohmann::json parameters = nlohmann::json::array();
  for (std::size_t i = 0; i < r.parameters.size(); ++i) {
    const PosteriorParameter& s = r.parameters[i];
    const FreeParameter& fp = problem.parameters()[i];
    const FitParameterSpec* spec = nullptr;
    for (const FitParameterSpec& c : problem.spec().parameters)
      if (c.name == fp.name) spec = &c;
    nlohmann::json prior = {{"kind", "uniform"}, {"lower", fp.lower}, {"upper", fp.upper}};
    if (spec && spec->prior == ParameterPrior::Normal)
      prior = {{"kind", "normal"},
               {"mean", spec->prior_mean},
               {"sd", spec->prior_sd},
               {"lower", fp.lower},
               {"upper", fp.upper}};
    parameters.push_back(
        {{"name", fp.name},
         {"label", s.label},
         {"case", fp.case_index < 0 ? nlohmann::json(nullptr) : nlohmann::json(problem.cases()[fp.case_index].name)},
         {"prior", prior},
         {"mean", finite_or_null(s.mean)},
         {"sd", finite_or_null(s.sd)},
         {"median", finite_or_null(s.median)},
         {"credible95", pair_json(s.credible95)},
         {"mcse", finite_or_null(s.mcse)},
         {"tau", finite_or_null(s.tau)},
         {"tau_windowed", s.tau_windowed},
         {"ess", finite_or_null(s.ess)},
         {"rhat", finite_or_null(s.rhat)},
         {"linearized",
          {{"estimate", finite_or_null(s.estimate)},
           {"std_error", finite_or_null(s.std_error)},
           {"ci95", pair_json(s.ci95)},
           {"shift_in_se", finite_or_null(agreement(s).shift)},
           {"sd_over_se", finite_or_null(agreement(s).ratio)},
           {"agrees", agreement(s).agrees}}}});
  }
  j["parameters"] = parameters;
  j["predictive"] = {
      {"file", "predictive.csv"}, {"samples", r.predictive_evaluations}, {"failed", r.predictive_failures}};
  j["wall_time_s"] = r.wall_time_s;
  return j;
}

std::string report_md(const FitProblem& problem, const PosteriorResult& r) {
  std::ostringstream m;
  const auto g = [](double v, int digits = 5) { return format_significant(v, digits); };
  m << "# Posterior of '" << problem.spec().name << "'\n\n";
  m << "**" << (r.trusted ? "Trusted" : "Too short to trust") << "**: " << r.walkers << " walkers, " << r.completed
    << " of " << r.steps << " iterations, burn-in " << r.burn_in << ", " << (r.completed - r.burn_in) * r.walkers
    << " samples, acceptance " << g(r.acceptance, 3) << ", seed " << r.seed << ".\n\n";
  m << "Likelihood: Gaussian, sigma " << r.sigma_convention
    << (r.sigma_convention == "given"
            ? " (log L = -SSR/2)"
            : " (sigma^2 = SSR_opt/(n - p) = " + g(r.variance_factor) + " fixed at the optimum)")
    << ".  Sampler: affine-invariant ensemble (stretch move, a = 2), in the optimizer's coordinates.\n\n";
  m << "| parameter | prior | posterior mean | sd | 95 % credible | linearized estimate | SE | 95 % CI | sd/SE "
       "| tau | ESS | R-hat |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < r.parameters.size(); ++i) {
    const PosteriorParameter& s = r.parameters[i];
    const FreeParameter& fp = problem.parameters()[i];
    std::string prior = "uniform [" + g(fp.lower) + ", " + g(fp.upper) + "]";
    for (const FitParameterSpec& c : problem.spec().parameters)
      if (c.name == fp.name && c.prior == ParameterPrior::Normal)
        prior = "normal(" + g(c.prior_mean) + ", " + g(c.prior_sd) + ") in [" + g(fp.lower) + ", " + g(fp.upper) + "]";
    m << "| " << s.label << " | " << prior << " | " << g(s.mean) << " | " << g(s.sd, 3) << " | [" << g(s.credible95[0])
      << ", " << g(s.credible95[1]) << "] | " << g(s.estimate) << " | " << g(s.std_error, 3) << " | [" << g(s.ci95[0])
      << ", " << g(s.ci95[1]) << "] | " << g(s.sd / s.std_error, 3) << " | " << g(s.tau, 3) << " | " << g(s.ess, 4)
      << " | " << g(s.rhat, 4) << " |\n";
  }
  m << "\n";
  for (const PosteriorParameter& s : r.parameters) {
    const Agreement a = agreement(s);
    m << "- " << s.label << ": the posterior mean is " << g(a.shift, 2)
      << " SE from the estimate and sd/SE = " << g(a.ratio, 3) << ": the linearization "
      << (a.agrees ? "agrees with the posterior" : "DIFFERS from the posterior")
      << (!r.trusted ? " (but the run is too short to trust: compare after a longer one)"
          : a.agrees ? ""
                     : " (trust the credible interval)")
      << ".\n";
  }
  m << "\n(Agreement: a shift under 0.25 SE and sd/SE within 15 % of 1.)  The chains are in chains.csv (after "
       "burn-in), the bands of the x and y profiles "
       "over the markers in predictive.csv ("
    << r.predictive_evaluations << " samples).\n";
  m << "\n## Lack of fit (of the fit the chains start from)\n\n";
  for (const std::string& line : r.fit.adequacy.statements) m << "- " << line << "\n";
  if (!r.fit.adequacy.adequate)
    m << "\nThe posterior, like the linearized intervals, assumes the model is exact: its credible intervals are "
         "too narrow too.\n";
  if (!r.warnings.empty()) {
    m << "\n## Warnings\n\n";
    for (const std::string& w : r.warnings) m << "- " << w << "\n";
  }
  m << "\n_ancfit " << kVersion << ", " << g(r.wall_time_s, 3) << " s_\n";
  return m.str();
}

}  // namespace

void write_posterior_outputs(const FitProblem& problem, const PosteriorResult& result, const fs::path& directory,
                             bool plots) {
  fs::create_directories(directory);
  write_file_atomically(directory / "chains.csv", chains_csv(problem, result));
  write_file_atomically(directory / "predictive.csv", predictive_csv(problem, result));
  write_file_atomically(directory / "report.md", report_md(problem, result));
  // Last: posterior.json is the file a finished run is known by.
  write_file_atomically(directory / "posterior.json", posterior_json(problem, result).dump(2) + "\n");
  if (plots) draw_plots("plot_posterior.py", directory);
}

}  // namespace ancfit

// What `ancfit design` leaves on disk (design_study.hpp): design.json,
// design.csv, report.md and the plot of the predicted standard errors.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "ancfit/general/json_number.hpp"
#include "ancfit/fit/design_study.hpp"
#include "ancfit/general/atomic_file.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/format.hpp"
#include "ancfit/general/plot.hpp"

namespace ancfit {
namespace {

constexpr const char* kAssumptions =
    "Each candidate is judged by the covariance the fit would have with that run added: information J^T J "
    "of the weighted residuals from the exact Jacobian of the forward model, the candidate measured at the "
    "markers of the fit case it is made from, with the same sigma and case weight, and the fit's variance "
    "factor. D: log det of the predicted covariance; A: the sum of the squared standard errors relative to the "
    "parameters' scales (trace_relative: no parameter's unit dominates; the raw trace, in mixed units, is "
    "listed beside it); lower is better.";

nlohmann::json numbers(const Eigen::VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(finite_or_null(v(i)));
  return a;
}

nlohmann::json uncertainty_json(const PredictedUncertainty& u) {
  return {{"log_det", finite_or_null(u.log_det)},
          {"trace", finite_or_null(u.trace)},
          {"std_error", numbers(u.std_error)},
          {"determined", u.determined}};
}

// A CSV cell: quoted when it holds a comma, a quote or a line break.
std::string cell(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char ch : text) quoted += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return quoted + "\"";
}

std::string exact_or_empty(double v) { return std::isfinite(v) ? format_exact(v) : std::string(v > 0 ? "inf" : "nan"); }

std::string shown(double v, int digits = 4) {
  if (std::isnan(v)) return "failed";
  if (!std::isfinite(v)) return "inf";
  return format_significant(v, digits);
}

std::vector<int> by_rank_d(const DesignStudy& s) {
  std::vector<int> order(s.results.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return s.results[a].rank_d < s.results[b].rank_d; });
  return order;
}

}  // namespace

nlohmann::json design_json(const DesignStudy& s) {
  nlohmann::json parameters = nlohmann::json::array();
  for (std::size_t j = 0; j < s.labels.size(); ++j)
    parameters.push_back({{"name", s.labels[j]},
                          {"estimate", s.estimate(j)},
                          {"fit_std_error", finite_or_null(s.fit_std_error(j))},
                          {"current_std_error", finite_or_null(s.current.std_error(j))},
                          {"scale", s.scale(j)}});
  nlohmann::json grids = nlohmann::json::array();
  for (const CandidateGrid& g : s.grids) grids.push_back({{"key", g.key}, {"spec", g.spec}, {"values", g.values}});
  nlohmann::json candidates = nlohmann::json::array();
  for (std::size_t c = 0; c < s.candidates.size(); ++c) {
    const DesignCandidate& d = s.candidates[c];
    const DesignCandidateResult& r = s.results[c];
    nlohmann::json overrides = nlohmann::json::object();
    for (std::size_t g = 0; g < s.grids.size(); ++g) overrides[s.grids[g].key] = d.values[g];
    nlohmann::json entry = uncertainty_json(r.uncertainty);
    entry["index"] = c + 1;
    entry["label"] = d.label;
    entry["case"] = d.case_name;
    entry["overrides"] = overrides;
    entry["trace_relative"] = finite_or_null(r.trace_relative);
    entry["rank_d"] = r.rank_d;
    entry["rank_a"] = r.rank_a;
    entry["greedy_step"] = r.greedy_step ? nlohmann::json(r.greedy_step) : nlohmann::json();
    entry["failed"] = r.failed;
    if (r.failed) entry["failure"] = r.failure;
    candidates.push_back(entry);
  }
  nlohmann::json greedy = nlohmann::json::array();
  for (std::size_t i = 0; i < s.greedy.size(); ++i) {
    nlohmann::json step = uncertainty_json(s.greedy[i].uncertainty);
    step["step"] = i + 1;
    step["candidate"] = s.greedy[i].candidate + 1;
    step["label"] = s.candidates[s.greedy[i].candidate].label;
    greedy.push_back(step);
  }
  nlohmann::json best = nlohmann::json::object();
  for (std::size_t j = 0; j < s.labels.size(); ++j)
    best[s.labels[j]] = s.best_per_parameter[j] >= 0 ? nlohmann::json(s.best_per_parameter[j] + 1) : nlohmann::json();
  nlohmann::json out = {{"name", s.name},
                        {"fit_file", s.fit_file.string()},
                        {"method", s.method},
                        {"sigma_convention", s.sigma_given ? "given" : "estimated"},
                        {"variance_factor", finite_or_null(s.variance_factor)},
                        {"fit_converged", s.fit_converged},
                        {"objective", s.objective},
                        {"adequacy", to_json(s.adequacy)},
                        {"parameters", parameters},
                        {"grids", grids},
                        {"current", uncertainty_json(s.current)},
                        {"candidates", candidates},
                        {"greedy", greedy},
                        {"best_per_parameter", best},
                        {"criteria", kAssumptions},
                        {"duplicates_removed", s.duplicates_removed},
                        {"forward_solves", s.forward_solves},
                        {"failed_solves", s.failed_solves},
                        {"threads", s.threads},
                        {"notes", s.notes},
                        {"wall_time_s", s.wall_time_s}};
  if (s.posterior) {
    nlohmann::json lines = s.posterior->lines;
    out["posterior"] = {
        {"chains", s.posterior->chains.string()},      {"iterations", s.posterior->iterations},
        {"chain_length", s.posterior->chain_length},   {"burn_in", s.posterior->burn_in},
        {"burn_in_from", s.posterior->burn_in_source}, {"rows_after_burn_in", s.posterior->rows_after_burn_in},
        {"samples", s.posterior->values.size()},       {"sample_lines", lines}};
  }
  return out;
}

std::string design_csv(const DesignStudy& s) {
  std::ostringstream csv;
  csv << "candidate,case";
  for (const CandidateGrid& g : s.grids) csv << "," << cell(g.key);
  for (const std::string& label : s.labels) csv << "," << cell("se_" + label);
  csv << ",log_det,trace,trace_relative,rank_d,rank_a,greedy_step\n";
  for (std::size_t c = 0; c < s.candidates.size(); ++c) {
    const DesignCandidate& d = s.candidates[c];
    const DesignCandidateResult& r = s.results[c];
    csv << c + 1 << "," << cell(d.case_name);
    for (double v : d.values) csv << "," << format_exact(v);
    for (Eigen::Index j = 0; j < r.uncertainty.std_error.size(); ++j)
      csv << "," << exact_or_empty(r.uncertainty.std_error(j));
    csv << "," << exact_or_empty(r.uncertainty.log_det) << "," << exact_or_empty(r.uncertainty.trace) << ","
        << exact_or_empty(r.trace_relative) << "," << r.rank_d << "," << r.rank_a << ","
        << (r.greedy_step ? std::to_string(r.greedy_step) : std::string()) << "\n";
  }
  return csv.str();
}

std::string design_markdown(const DesignStudy& s) {
  std::ostringstream md;
  md << "# Next tank run: " << s.name << "\n\n"
     << "Fit `" << s.fit_file.string() << "`" << (s.fit_converged ? "" : " (NOT converged)") << ", sigma "
     << (s.sigma_given ? "given" : "estimated (variance factor " + shown(s.variance_factor) + ")") << "; "
     << s.candidates.size() << " candidate runs";
  if (s.duplicates_removed) md << " (" << s.duplicates_removed << " duplicates dropped)";
  md << ", ";
  if (s.method == "linearized")
    md << "linearized at the estimate.\n\n";
  else
    md << "criteria averaged over " << s.samples.size() << " posterior samples of `" << s.posterior->chains.string()
       << "` (burn-in " << s.posterior->burn_in << " of " << s.posterior->chain_length << " iterations, from "
       << s.posterior->burn_in_source << ").\n\n";
  md << "## Lack of fit\n\n";
  for (const auto& line : s.adequacy.statements) md << "- " << line << "\n";
  if (!s.adequacy.adequate)
    md << "\nThe predicted standard errors below assume the model is exact; it is not, so they are too small "
          "and the ranking favours runs where the model looks good.\n";
  md << "\n" << kAssumptions << "\n\n## Now\n\n| parameter | estimate | fit SE | current SE |\n|---|---|---|---|\n";
  for (std::size_t j = 0; j < s.labels.size(); ++j)
    md << "| " << s.labels[j] << " | " << shown(s.estimate(j), 6) << " | " << shown(s.fit_std_error(j)) << " | "
       << shown(s.current.std_error(j)) << " |\n";
  md << "\nlog det " << shown(s.current.log_det, 6) << ", trace " << shown(s.current.trace, 4) << "\n\n";

  const std::vector<int> order = by_rank_d(s);
  const std::size_t shown_rows = std::min<std::size_t>(order.size(), 15);
  md << "## Ranking (D-optimal; the " << shown_rows << " best of " << order.size()
     << ", all in design.csv)\n\n| rank D | rank A | candidate |";
  for (const std::string& label : s.labels) md << " SE " << label << " |";
  md << " log det | trace |\n|---|---|---|";
  for (std::size_t j = 0; j < s.labels.size(); ++j) md << "---|";
  md << "---|---|\n";
  for (std::size_t i = 0; i < shown_rows; ++i) {
    const int c = order[i];
    const DesignCandidateResult& r = s.results[c];
    md << "| " << r.rank_d << " | " << r.rank_a << " | " << s.candidates[c].label << " |";
    for (Eigen::Index j = 0; j < r.uncertainty.std_error.size(); ++j)
      md << " " << shown(r.uncertainty.std_error(j)) << " |";
    md << " " << shown(r.uncertainty.log_det, 6) << " | " << shown(r.uncertainty.trace) << " |\n";
  }
  md << "\n## Best per parameter\n\n";
  for (std::size_t j = 0; j < s.labels.size(); ++j) {
    const int c = s.best_per_parameter[j];
    md << "- " << s.labels[j] << ": ";
    if (c < 0) {
      md << "no candidate determines it\n";
      continue;
    }
    const double now = s.current.std_error(j), then = s.results[c].uncertainty.std_error(j);
    md << s.candidates[c].label << " (SE " << shown(now) << " -> " << shown(then);
    if (std::isfinite(now) && now > 0) md << ", " << shown(100.0 * (1.0 - then / now), 3) << " % smaller";
    md << ")\n";
  }
  md << "\n## Greedy choice of " << s.greedy.size() << " run" << (s.greedy.size() == 1 ? "" : "s")
     << " (each adds the candidate that lowers log det most)\n\n| step | candidate |";
  for (const std::string& label : s.labels) md << " SE " << label << " |";
  md << " log det |\n|---|---|";
  for (std::size_t j = 0; j < s.labels.size(); ++j) md << "---|";
  md << "---|\n";
  for (std::size_t i = 0; i < s.greedy.size(); ++i) {
    const GreedyStep& g = s.greedy[i];
    md << "| " << i + 1 << " | " << s.candidates[g.candidate].label << " |";
    for (Eigen::Index j = 0; j < g.uncertainty.std_error.size(); ++j)
      md << " " << shown(g.uncertainty.std_error(j)) << " |";
    md << " " << shown(g.uncertainty.log_det, 6) << " |\n";
  }
  if (!s.notes.empty()) {
    md << "\n## Notes\n\n";
    for (const std::string& n : s.notes) md << "- " << n << "\n";
  }
  md << "\n"
     << s.forward_solves << " forward solves (" << s.failed_solves << " failed) on " << s.threads << " threads, "
     << shown(s.wall_time_s, 3) << " s with the fit.\n";
  return md.str();
}

void write_design(const DesignStudy& s, const std::filesystem::path& directory, bool plots) {
  std::error_code error;
  std::filesystem::create_directories(directory, error);
  if (error) throw InputError(directory.string() + ": cannot create (" + error.message() + ")");
  write_file_atomically(directory / "design.json", design_json(s).dump(2) + "\n");
  write_file_atomically(directory / "design.csv", design_csv(s));
  write_file_atomically(directory / "report.md", design_markdown(s));
  if (plots) draw_plots("plot_design.py", directory);
}

}  // namespace ancfit

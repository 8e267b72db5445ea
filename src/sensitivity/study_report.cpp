// report.md: the study's result in plain words, a view of the typed result
// (as sensitivity.json and the CSV tables are).  Numbers are
// format_significant (printf "%.<digits>g"): 6 digits for parameter values,
// 3 for indices and outputs, 2 for intervals and ratios, 4 in the sweep
// tables.  An index that is not finite (null in sensitivity.json) is left
// out or written "n/a".
#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "ancfit/case/parameters.hpp"
#include "ancfit/general/format.hpp"
#include "ancfit/sensitivity/sensitivity_study.hpp"
#include "sensitivity/study_support.hpp"

namespace ancfit {

namespace {

// The value, or NaN when it is not finite (what sensitivity.json writes null for).
double defined(double v) { return std::isfinite(v) ? v : NAN; }

double at(const Eigen::MatrixXd& m, std::size_t row, std::size_t column) {
  return defined(m(static_cast<Eigen::Index>(row), static_cast<Eigen::Index>(column)));
}

std::vector<double> row_of(const Eigen::MatrixXd& m, std::size_t row) {
  std::vector<double> v(static_cast<std::size_t>(m.cols()));
  for (std::size_t p = 0; p < v.size(); ++p) v[p] = at(m, row, p);
  return v;
}

std::string percent(double v) {
  const double p = 100.0 * v;
  return format_significant(std::abs(p) >= 10.0 ? std::round(p) : std::round(p * 10.0) / 10.0, 3);
}

std::string with_unit(double v, const std::string& unit) {
  return unit.empty() ? format_significant(v, 3) : format_significant(v, 3) + " " + unit;
}

// `a` with enough digits to tell it from `b`.
std::string distinct(double a, double b) {
  for (int digits = 3; digits < 10; ++digits)
    if (format_significant(a, digits) != format_significant(b, digits)) return format_significant(a, digits);
  return format_significant(a, 3);
}

// Indices of `values` by decreasing |value| (not finite last, ties in order).
std::vector<std::size_t> ranked(const std::vector<double>& values) {
  std::vector<std::size_t> order(values.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto magnitude = [&](std::size_t i) { return std::isfinite(values[i]) ? std::abs(values[i]) : -1.0; };
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return magnitude(a) > magnitude(b); });
  return order;
}

std::size_t output_index(const SensitivityStudy& study, const std::string& name) {
  const auto& names = study.output_names();
  return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
}

bool sigma_given(const SensitivityStudy& study) { return study.has_data() && study.data()->sigma_given; }

std::string nonlinearity(double ratio) {
  // Garcia Sanchez et al. (2014) bands of sigma / mu*.
  if (!std::isfinite(ratio)) return "undetermined";
  if (ratio < 0.1) return "nearly linear";
  if (ratio < 0.5) return "monotonic";
  if (ratio < 1.0) return "almost monotonic";
  return "non-linear, non-monotonic or interacting";
}

// What the header says of a study, whatever its method.
struct ReportRuns {
  std::string method;
  std::vector<std::string> parameters;  // the reported ones, in order
  int runs = 0;
  const std::vector<FailedRun>& failures;
  double wall_time_s = 0.0;
  int threads = 1, ranks = 1;
  std::optional<unsigned> seed;  // morris and sobol
  std::string dropped;           // " (... dropped, ... used)" after failed global runs
  std::string source;            // the file the study was made from, when given
};

void report_parameters(std::ostringstream& md, const SensitivityStudy& study, const ReportRuns& run) {
  md << "\n- parameters:";
  const char* separator = " ";
  for (const StudyParameter& p : study.parameters()) {
    if (std::find(run.parameters.begin(), run.parameters.end(), p.name) == run.parameters.end()) continue;
    md << separator << "`" << p.name << "` (base " << format_significant(get_parameter(study.base(), p.name), 6);
    separator = "; ";
    if (p.has_range)
      md << ", range " << format_significant(p.lower, 6) << " to " << format_significant(p.upper, 6)
         << (p.log ? ", sampled log-uniformly" : "");
    md << ")";
  }
}

// The case, parameters, outputs, data and run counts.
void report_header(std::ostringstream& md, const SensitivityStudy& study, const ReportRuns& run) {
  const std::string case_file = study.base().source.string();
  md << "# Sensitivity study (" << run.method << ") of `" << study.base().name << "`\n\n";
  md << "- case: `" << case_file << "`";
  if (!run.source.empty() && run.source != case_file) md << " (from `" << run.source << "`)";
  report_parameters(md, study, run);
  md << "\n- outputs: ";
  const auto& outs = study.output_names();
  for (std::size_t o = 0; o < outs.size(); ++o) md << (o ? ", " : "") << "`" << outs[o] << "`";
  md << "\n";
  if (study.has_data())
    md << "- misfit to `" << study.data()->run.source.string() << "` ("
       << (sigma_given(study) ? "weights 1/sigma from the data, dimensionless"
                              : "no sigma in the data: unweighted, in m^2")
       << ")\n";
  const int failed = static_cast<int>(run.failures.size());
  md << "- " << run.runs << " model runs, " << failed << " failed, " << format_significant(run.wall_time_s, 3)
     << " s on " << run.threads << " thread(s)";
  if (run.ranks > 1) md << " in each of " << run.ranks << " MPI processes";
  if (run.seed) md << ", seed " << *run.seed;
  md << "\n";
  if (failed > 0)
    md << "\n**" << failed << " run(s) failed** and are left out" << run.dropped
       << ". First: " << run.failures.front().reason << " (all in sensitivity.json `failures`).\n";
}

// " (a–b %)": the interval v ± c clipped to [0, 1], empty when c is not finite.
std::string sobol_interval(double v, double c) {
  if (!std::isfinite(c)) return std::string();
  return " (" + percent(std::clamp(v - c, 0.0, 1.0)) + "–" + percent(std::clamp(v + c, 0.0, 1.0)) + " %)";
}

void sobol_output(std::ostringstream& md, const SensitivityStudy& study, const SobolResult& r, std::size_t o) {
  const std::string& output = study.output_names()[o];
  const auto params = study.parameter_names();
  md << "\n### " << output_label(output) << " (`" << output << "`)\n\n";
  bool any = false;
  for (std::size_t p = 0; p < params.size(); ++p) any |= std::isfinite(at(r.S1, o, p));
  if (!any) {
    md << "Constant over the study: no variance to share.\n";
    return;
  }
  double sum = 0.0;
  for (std::size_t p : ranked(row_of(r.ST, o))) {
    const double s1 = at(r.S1, o, p), c1 = at(r.S1_conf, o, p);
    const double st = at(r.ST, o, p), ct = at(r.ST_conf, o, p);
    if (!std::isfinite(s1)) continue;
    sum += s1;
    if (std::isfinite(c1) && s1 + c1 < 0.01 && std::isfinite(ct) && st + ct < 0.01) {
      md << "- `" << params[p] << "` has no detectable effect on " << output_label(output) << " (S1 " << percent(s1)
         << " %, ST " << percent(st) << " %).\n";
      continue;
    }
    // The estimate shown clipped as its interval is; one outside [0, 1] is said raw.
    const auto share = [](double v) {
      const std::string shown = percent(std::clamp(v, 0.0, 1.0)) + " %";
      return v < 0.0 || v > 1.0 ? shown + " (estimate " + percent(v) + " %, outside 0–100 %)" : shown;
    };
    md << "- `" << params[p] << "` explains " << share(s1) << sobol_interval(s1, c1) << " of the variance of "
       << output_label(output) << "; with its interactions " << share(st) << sobol_interval(st, ct) << ".";
    // S1 <= ST holds for the true indices; estimates that break it are noise.
    if (s1 > st && std::isfinite(c1) && std::isfinite(ct) && s1 - st > 0.01)
      md << "  **S1 above ST** (" << percent(s1) << " % > " << percent(st)
         << " %), which the true indices cannot be: the estimates are still noise at this N.";
    md << "\n";
  }
  if (sum < 0.9)
    md << "- The first-order shares add up to " << percent(sum) << " %: the rest comes from interactions.\n";
  else
    md << "- The first-order shares add up to " << percent(sum) << " %: the parameters act nearly additively.\n";
}

void sobol_section(std::ostringstream& md, const SensitivityStudy& study, const SobolStudy& r) {
  md << "\n## Share of the variance (Sobol indices)\n\nFirst-order index S1: the share of the variance of the output "
        "that the parameter explains alone; total index ST: with all its interactions. Intervals: "
     << percent(r.options.confidence) << " % bootstrap (" << r.options.bootstrap << " resamples) over "
     << r.indices.used << " base samples, clipped to 0–100 %.\n";
  // Jansen/Saltelli estimators converge as 1/sqrt(N): say when N is too small
  // to read the shares (an interval wider than +-10 points).
  double widest = 0.0;
  for (const Eigen::MatrixXd* conf : {&r.indices.S1_conf, &r.indices.ST_conf})
    for (Eigen::Index k = 0; k < conf->size(); ++k)
      if (std::isfinite(conf->data()[k])) widest = std::max(widest, conf->data()[k]);
  if (widest > 0.1)
    md << "\n**Too few samples to read the shares:** the widest interval is +-" << percent(widest)
       << " points at N = " << r.indices.used << "; it narrows as 1/sqrt(N), so about " <<
        [&] {
          // Sobol's --samples is a power of 2 (the balanced sequence).
          const double needed = r.indices.used * (widest / 0.1) * (widest / 0.1);
          long samples = 1;
          while (samples < needed) samples *= 2;
          return samples;
        }()
       << " base samples (--samples) would bring it to +-10.\n";
  for (std::size_t o = 0; o < study.output_names().size(); ++o) sobol_output(md, study, r.indices, o);
}

void morris_output(std::ostringstream& md, const SensitivityStudy& study, const MorrisResult& r, std::size_t o) {
  const std::string& output = study.output_names()[o];
  const auto params = study.parameter_names();
  const std::string unit = output_unit(output, sigma_given(study));
  md << "\n### " << output_label(output) << " (`" << output << "`)\n\n";
  const auto order = ranked(row_of(r.mu_star, o));
  const double top = at(r.mu_star, o, order.front());
  int rank = 0;
  for (std::size_t p : order) {
    const double ms = at(r.mu_star, o, p), conf = at(r.mu_star_conf, o, p);
    const double mu = at(r.mu, o, p), sd = at(r.sigma, o, p);
    if (!std::isfinite(ms)) continue;
    md << ++rank << ". `" << params[p] << "`: mu* = " << with_unit(ms, unit);
    if (std::isfinite(conf)) md << " ± " << format_significant(conf, 2);
    if (!(ms > 0.01 * top) || ms == 0.0) {
      md << " — no noticeable influence\n";
      continue;
    }
    md << "; " << (mu >= 0 ? "raises" : "lowers") << " " << output_label(output)
       << (std::abs(mu) < 0.8 * ms ? " (not always in the same direction)" : "")
       << "; sigma/mu* = " << format_significant(sd / ms, 2) << ": " << nonlinearity(sd / ms) << "\n";
  }
}

void morris_section(std::ostringstream& md, const SensitivityStudy& study, const MorrisStudy& r) {
  md << "\n## Ranking by mu* (Morris elementary effects)\n\nmu*: the mean absolute change of the output when the "
        "parameter moves across its whole range (the elementary effects scaled to the range; "
     << r.indices.used << " trajectories, " << r.options.levels << " levels; ± " << percent(r.options.confidence)
     << " % bootstrap half-width). sigma/mu* (Garcia Sanchez et al. 2014): < 0.1 nearly linear, < 0.5 "
        "monotonic, < 1 almost monotonic, larger: non-linear, non-monotonic or interacting.\n";
  for (std::size_t o = 0; o < study.output_names().size(); ++o) morris_output(md, study, r.indices, o);
}

std::string scale_basis_words(const std::string& basis) {
  return basis == "|p|"     ? "the value"
         : basis == "range" ? "range width: the value is 0"
                            : "1: the value is 0, no range";
}

// The css table and a sentence per parameter.
void local_css(std::ostringstream& md, const SensitivityStudy& study, const LocalResult& r) {
  const auto params = study.parameter_names();
  std::vector<double> css(params.size());
  for (std::size_t p = 0; p < css.size(); ++p) css[p] = defined(r.css(static_cast<Eigen::Index>(p)));
  md << "\n## Composite scaled sensitivities\n\nss = (p / sigma) dy/dp at every marker, x and y, from the exact "
        "derivatives; css = rms of ss over the markers (PEST/UCODE). sigma: "
     << r.sigma_source
     << ". A 1 % change of the parameter moves the markers by css/100 sigma (rms). As a rule (Hill and "
        "Tiedeman 2007) a parameter with css below 1 or below 1 % of the largest is hard to estimate from "
        "such data.\n\n| rank | parameter | value | scale | css |\n|---|---|---|---|---|\n";
  const auto order = ranked(css);
  double top = 0.0;
  for (std::size_t p : order)
    if (std::isfinite(css[p])) top = std::max(top, css[p]);
  int rank = 0;
  for (std::size_t p : order)
    md << "| " << ++rank << " | `" << params[p] << "` | " << format_significant(r.values[p], 6) << " | "
       << format_significant(r.scale[p], 6) << " (" << scale_basis_words(r.scale_basis[p]) << ") | "
       << (std::isfinite(css[p]) ? format_significant(css[p], 3) : "n/a") << " |\n";
  md << "\n";
  for (std::size_t p : order) {
    if (!std::isfinite(css[p])) continue;
    md << "- A 1 % change of `" << params[p] << "` moves the markers by " << format_significant(css[p] / 100.0, 2)
       << " sigma (rms)";
    if (css[p] < 1.0 || css[p] < 0.01 * top) md << ": **hard to estimate from these markers**";
    md << ".\n";
  }
}

// The scaled sensitivities of the outputs: a table and the sentences on max |x| and max |y|.
void local_outputs(std::ostringstream& md, const SensitivityStudy& study, const LocalResult& r) {
  const auto params = study.parameter_names();
  const auto& outs = study.output_names();
  md << "\n## Outputs\n\nScaled sensitivity (p / |y|) dy/dp by central differences: the % change of the "
        "output per 1 % change of the parameter.\n\n| output | value |";
  for (const auto& p : params) md << " `" << p << "` |";
  md << "\n|---|---|";
  for (std::size_t p = 0; p < params.size(); ++p) md << "---|";
  md << "\n";
  for (std::size_t o = 0; o < outs.size(); ++o) {
    const double value = defined(r.output_values[o]);
    md << "| " << outs[o] << " | "
       << (std::isfinite(value) ? with_unit(value, output_unit(outs[o], sigma_given(study))) : "n/a") << " |";
    for (std::size_t p = 0; p < params.size(); ++p) {
      const double v = at(r.scaled_sensitivity, o, p);
      md << " " << (std::isfinite(v) ? format_significant(v, 3) : "n/a") << " |";
    }
    md << "\n";
  }
  md << "\n";
  for (const char* output : {"max_abs_x", "max_abs_y"})
    for (std::size_t p = 0; p < params.size(); ++p) {
      const double v = at(r.scaled_sensitivity, output_index(study, output), p);
      if (std::isfinite(v) && std::abs(v) >= 0.05)
        md << "- A 1 % increase of `" << params[p] << "` " << (v > 0 ? "increases" : "decreases") << " "
           << output_label(output) << " by " << format_significant(std::abs(v), 2) << " %.\n";
    }
}

// The sweep's output `o` at run `v`, NaN when the run failed or is not finite.
double sweep_output(const SweepResult& sweep, std::size_t v, std::size_t o) {
  return sweep.runs[v].ok ? defined(sweep.runs[v].outputs[o]) : NAN;
}

void oat_sweep(std::ostringstream& md, const SensitivityStudy& study, const SweepResult& sweep) {
  const auto& outs = study.output_names();
  const std::string& p = sweep.parameter;
  md << "\n### `" << p << "`\n\n| " << p << " |";
  for (const auto& o : outs) md << " " << o << " |";
  md << "\n|---|";
  for (std::size_t o = 0; o < outs.size(); ++o) md << "---|";
  md << "\n";
  for (std::size_t v = 0; v < sweep.runs.size(); ++v) {
    md << "| " << format_significant(sweep.runs[v].value, 6) << " |";
    for (std::size_t o = 0; o < outs.size(); ++o) {
      const double cell = sweep_output(sweep, v, o);
      md << " " << (std::isfinite(cell) ? format_significant(cell, 4) : std::string("failed")) << " |";
    }
    md << "\n";
  }
  md << "\n";
  for (const char* output : {"max_abs_x", "max_abs_y", "bottom_z"}) {
    std::vector<double> y;
    for (std::size_t v = 0; v < sweep.runs.size(); ++v) {
      const double cell = sweep_output(sweep, v, output_index(study, output));
      if (std::isfinite(cell)) y.push_back(cell);
    }
    if (y.size() < 2) continue;
    bool up = true, down = true;
    for (std::size_t i = 1; i < y.size(); ++i) up &= y[i] > y[i - 1], down &= y[i] < y[i - 1];
    md << "- " << output_label(output) << " "
       << (up     ? "grows monotonically"
           : down ? "falls monotonically"
                  : "changes non-monotonically")
       << " from " << distinct(y.front(), y.back()) << " to " << distinct(y.back(), y.front()) << " m as `" << p
       << "` goes from " << format_significant(sweep.runs.front().value, 6) << " to "
       << format_significant(sweep.runs.back().value, 6) << ".\n";
  }
}

void oat_section(std::ostringstream& md, const SensitivityStudy& study, const OatResult& r) {
  md << "\n## One-at-a-time sweeps\n\nThe other parameters at the base values. Profiles in `oat_<parameter>.csv`.\n";
  for (const SweepResult& sweep : r.sweeps) oat_sweep(md, study, sweep);
}

template <typename Result>
std::string dropped(const Result& r, const char* what) {
  if (r.failures.empty()) return std::string();
  std::ostringstream text;
  text << " (" << r.indices.excluded << " " << what << " dropped, " << r.indices.used << " used)";
  return text.str();
}

// The header, the method's section and the list of files.
template <typename Result, typename Section>
std::string report(const SensitivityStudy& study, const ReportRuns& run, const Result& r, Section section,
                   const char* files) {
  std::ostringstream md;
  report_header(md, study, run);
  section(md, study, r);
  md << "\nFiles: `sensitivity.json`" << files << "; plots in `plots/` (PNG and SVG).\n";
  return md.str();
}

void local_section(std::ostringstream& md, const SensitivityStudy& study, const LocalResult& r) {
  local_css(md, study, r);
  local_outputs(md, study, r);
}

}  // namespace

std::string study_report(const SensitivityStudy& study, const LocalResult& r, const std::string& source) {
  const ReportRuns run{
      "local", study.parameter_names(), r.runs, r.failures, r.wall_time_s, r.threads, 1, std::nullopt, "", source};
  return report(study, run, r, local_section, ", `local.csv`, `local_css.csv`, `local_outputs.csv`");
}

std::string study_report(const SensitivityStudy& study, const OatResult& r, const std::string& source) {
  const ReportRuns run{
      "oat", study_detail::swept_parameters(r), r.runs, r.failures, r.wall_time_s, r.threads, 1, std::nullopt, "",
      source};
  return report(study, run, r, oat_section, ", `oat_<parameter>.csv`, `oat_outputs.csv`");
}

std::string study_report(const SensitivityStudy& study, const MorrisStudy& r, const std::string& source) {
  const ReportRuns run{"morris", study.parameter_names(),    r.runs, r.failures, r.wall_time_s, r.threads, r.ranks,
                       r.seed,   dropped(r, "trajectories"), source};
  return report(study, run, r, morris_section, ", `morris.csv`, `samples.csv`");
}

std::string study_report(const SensitivityStudy& study, const SobolStudy& r, const std::string& source) {
  const ReportRuns run{"sobol", study.parameter_names(), r.runs, r.failures, r.wall_time_s, r.threads, r.ranks,
                       r.seed,  dropped(r, "base rows"), source};
  return report(study, run, r, sobol_section, ", `sobol.csv`, `samples.csv`");
}

}  // namespace ancfit

// report.md: the study's result in plain words.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "ancfit/sensitivity/sensitivity_study.hpp"
#include "sensitivity/study_support.hpp"

namespace ancfit {
using json = nlohmann::json;
using namespace study_detail;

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

// The case, parameters, outputs, data and run counts.
void report_header(std::ostringstream& md, const SensitivityStudy& study, const json& j,
                   const std::vector<std::string>& params, const std::vector<std::string>& outs) {
  const bool sigma_given = study.has_data() && study.data()->sigma_given;
  const std::string method = j["method"].get<std::string>();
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
}

void sobol_section(std::ostringstream& md, const SensitivityStudy&, const json& j,
                   const std::vector<std::string>& params, const std::vector<std::string>& outs) {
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
}

void morris_section(std::ostringstream& md, const SensitivityStudy& study, const json& j,
                    const std::vector<std::string>& params, const std::vector<std::string>& outs) {
  const bool sigma_given = study.has_data() && study.data()->sigma_given;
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
}

void local_section(std::ostringstream& md, const SensitivityStudy& study, const json& j,
                   const std::vector<std::string>& params, const std::vector<std::string>& outs) {
  const bool sigma_given = study.has_data() && study.data()->sigma_given;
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
}

void oat_section(std::ostringstream& md, const SensitivityStudy&, const json& j,
                 const std::vector<std::string>&, const std::vector<std::string>& outs) {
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

}  // namespace

std::string study_report(const SensitivityStudy& study, const json& j) {
  const std::string method = j["method"].get<std::string>();
  const std::vector<std::string> params = j["parameters"].get<std::vector<std::string>>();
  const std::vector<std::string> outs = j["outputs"].get<std::vector<std::string>>();
  std::ostringstream md;
  report_header(md, study, j, params, outs);
  if (method == "sobol") sobol_section(md, study, j, params, outs);
  else if (method == "morris") morris_section(md, study, j, params, outs);
  else if (method == "local") local_section(md, study, j, params, outs);
  else if (method == "oat") oat_section(md, study, j, params, outs);
  md << "\nFiles: `sensitivity.json`";
  if (method == "local") md << ", `local.csv`, `local_css.csv`, `local_outputs.csv`";
  if (method == "oat") md << ", `oat_<parameter>.csv`, `oat_outputs.csv`";
  if (method == "morris") md << ", `morris.csv`, `samples.csv`";
  if (method == "sobol") md << ", `sobol.csv`, `samples.csv`";
  md << "; plots in `plots/` (PNG and SVG).\n";
  return md.str();
}

}  // namespace ancfit

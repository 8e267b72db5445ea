// The candidate runs of `ancfit design` (design_candidates.hpp).
#include "ancfit/fit/design_candidates.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "ancfit/case/case_io.hpp"
#include "ancfit/case/parameters.hpp"
#include "ancfit/data/tank_data.hpp"
#include "ancfit/problem/fit_problem.hpp"
#include "ancfit/general/csv.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/format.hpp"

namespace ancfit {
namespace {

constexpr const char* kExpected = "expected KEY=lo:hi:step or KEY=a,b,c";

[[noreturn]] void fail(const std::string& spec, const std::string& what) {
  throw InputError("--candidate " + spec + ": " + what);
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::stringstream stream(text);
  std::string part;
  while (std::getline(stream, part, separator)) parts.push_back(std::string(trim_cell(part)));
  if (!text.empty() && text.back() == separator) parts.emplace_back();
  return parts;
}

double number(const std::string& spec, const std::string& cell, const char* what) {
  double value = 0.0;
  switch (read_cell_number(cell, value)) {
    case CellNumber::Finite:
      return value;
    case CellNumber::Empty:
      fail(spec, std::string(what) + " is missing (" + kExpected + ")");
    default:
      fail(spec, std::string(what) + ": expected a finite number, got " + shown_cell(cell));
  }
}

std::string resolve_alias(const std::string& key) {
  for (const auto& [alias, dotted] : kCandidateAliases)
    if (key == alias) return dotted;
  return key;
}

// Everything a candidate's information depends on, as text: equal texts
// give equal information.
std::string identity_of(const Case& c, const FitCase& fc) {
  Case unnamed = c;
  unnamed.name.clear();
  std::ostringstream text;
  text << case_to_toml(unnamed) << "\nweight " << format_exact(fc.weight) << "\nparameters";
  for (int j : fc.parameter_index) text << " " << j;
  for (const MarkerLocation& m : fc.model->markers())
    text << "\nmarker " << format_exact(m.z) << " " << (m.s ? format_exact(*m.s) : std::string("-"));
  for (Eigen::Index i = 0; i < fc.sigma_x.size(); ++i)
    text << "\nsigma " << format_exact(fc.sigma_x(i)) << " " << format_exact(fc.sigma_y(i));
  return text.str();
}

}  // namespace

CandidateGrid parse_candidate_grid(const std::string& spec) {
  const auto equals = spec.find('=');
  if (equals == std::string::npos) fail(spec, std::string(kExpected) + ", got no '='");
  CandidateGrid grid;
  grid.spec = spec;
  const std::string spelled(trim_cell(spec.substr(0, equals)));
  if (spelled.empty()) fail(spec, std::string(kExpected) + ", got no KEY");
  grid.key = resolve_alias(spelled);
  if (!is_parameter(grid.key)) {
    std::string known = "rpm (= drive.rpm)";
    for (const std::string& path : parameter_paths()) known += ", " + path;
    fail(spec, spelled + ": not a numeric case key (expected one of " + known + ")");
  }
  const std::string values = spec.substr(equals + 1);
  if (std::string(trim_cell(values)).empty()) fail(spec, std::string(kExpected) + ", got no values");
  if (values.find(':') != std::string::npos) {
    const std::vector<std::string> parts = split(values, ':');
    if (parts.size() != 3)
      fail(spec, "expected lo:hi:step (three numbers), got " + std::to_string(parts.size()) + " parts");
    const double lo = number(spec, parts[0], "lo"), hi = number(spec, parts[1], "hi"),
                 step = number(spec, parts[2], "step");
    if (lo > hi)
      fail(spec, "expected lo <= hi in KEY=lo:hi:step, got lo " + format_number(lo) + " > hi " + format_number(hi));
    if (!(step > 0.0)) fail(spec, "expected step > 0 in KEY=lo:hi:step, got " + format_number(step));
    const double intervals = (hi - lo) / step;
    if (!(intervals < kMaxGridPoints))
      fail(spec, "expected at most " + std::to_string(kMaxGridPoints) + " values, got " +
                     format_significant(std::floor(intervals) + 1.0, 6));
    // lo + i step (not a running sum: no drift); hi itself when the last
    // point falls within 1e-9 step of it (0.1:0.3:0.1 ends at 0.3, not
    // 0.30000000000000004).
    const int n = static_cast<int>(std::floor(intervals + 1e-9)) + 1;
    for (int i = 0; i < n; ++i) {
      double v = lo + i * step;
      if (std::abs(v - hi) <= 1e-9 * step) v = hi;
      grid.values.push_back(v);
    }
  } else {
    const std::vector<std::string> parts = split(values, ',');
    if (static_cast<int>(parts.size()) > kMaxGridPoints)
      fail(spec, "expected at most " + std::to_string(kMaxGridPoints) + " values, got " + std::to_string(parts.size()));
    for (const std::string& part : parts) grid.values.push_back(number(spec, part, "a value"));
  }
  std::vector<double> sorted = grid.values;
  std::sort(sorted.begin(), sorted.end());
  if (const auto twice = std::adjacent_find(sorted.begin(), sorted.end()); twice != sorted.end())
    fail(spec, "the value " + format_number(*twice) + " is listed twice (expected distinct values)");
  return grid;
}

std::vector<DesignCandidate> make_design_candidates(const FitProblem& problem, const std::vector<CandidateGrid>& grids,
                                                    int* removed_duplicates) {
  if (grids.empty()) throw InputError("--candidate: expected at least one, e.g. --candidate rpm=150:350:25");
  std::set<std::string> keys;
  for (const CandidateGrid& g : grids) {
    if (!keys.insert(g.key).second)
      throw InputError("--candidate " + g.spec + ": " + g.key +
                       " is given by two --candidate options "
                       "(expected one grid per key; list the values in one)");
    for (const FreeParameter& p : problem.parameters())
      if (p.name == g.key)
        throw InputError("--candidate " + g.spec + ": " + g.key + " is a free parameter of the fit " +
                         problem.spec().source.string() +
                         " (expected a condition of the run, e.g. drive.rpm or environment.current_speed)");
  }
  long total = static_cast<long>(problem.cases().size());
  for (const CandidateGrid& g : grids) {
    total *= static_cast<long>(g.values.size());
    if (total > kMaxDesignCandidates)
      throw InputError("--candidate: expected at most " + std::to_string(kMaxDesignCandidates) +
                       " candidate runs (cases times grid points), got more");
  }

  std::vector<DesignCandidate> candidates;
  std::set<std::string> seen;
  int duplicates = 0;
  std::vector<std::size_t> point(grids.size(), 0);
  for (std::size_t k = 0; k < problem.cases().size(); ++k) {
    const FitCase& fc = problem.cases()[k];
    std::fill(point.begin(), point.end(), 0);
    while (true) {
      DesignCandidate c;
      c.case_index = static_cast<int>(k);
      c.case_name = fc.name;
      c.run_case = fc.model->base();
      // The grid point first, then the case it is made from: "lab-225rpm:
      // drive.rpm=350" read as a 225 rpm run.
      std::ostringstream label;
      std::string specs;
      for (std::size_t g = 0; g < grids.size(); ++g) {
        const double v = grids[g].values[point[g]];
        c.values.push_back(v);
        label << (g ? ", " : "") << grids[g].key << "=" << format_number(v);
        specs += (g ? " " : "") + grids[g].key + "=" + format_number(v);
      }
      label << " (otherwise as " << fc.name << ")";
      c.label = label.str();
      const std::string where = "--candidate " + specs + " (case " + fc.name + ")";
      try {
        for (std::size_t g = 0; g < grids.size(); ++g) set_parameter(c.run_case, grids[g].key, c.values[g]);
      } catch (const InputError& e) {
        throw InputError(where + ": " + e.what());
      }
      validate(c.run_case, where);
      TankRun run = fc.run;
      try {
        check_tank_run_geometry(run, c.run_case.environment.length_in_air, c.run_case.pipe.length,
                                static_cast<int>(fc.parameter_index.size()));
      } catch (const InputError& e) {
        throw InputError(where + ": the markers of " + fc.run.source.string() +
                         " do not fit the candidate's pipe: " + e.what());
      }
      if (seen.insert(identity_of(c.run_case, fc)).second)
        candidates.push_back(std::move(c));
      else
        ++duplicates;
      // The next point: the last grid fastest.
      std::size_t g = grids.size();
      while (g > 0 && ++point[g - 1] == grids[g - 1].values.size()) point[--g] = 0;
      if (g == 0) break;
    }
  }
  if (removed_duplicates) *removed_duplicates = duplicates;
  return candidates;
}

}  // namespace ancfit

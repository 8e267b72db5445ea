// The --param and --sweep strings of `ancfit sensitivity`.
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "ancfit/general/errors.hpp"
#include "ancfit/general/format.hpp"
#include "ancfit/sensitivity/sensitivity_study.hpp"
#include "sensitivity/study_support.hpp"

namespace ancfit {
using namespace study_detail;

namespace {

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

std::pair<std::string, std::string> split_assignment(const std::string& text, const char* option, const char* form) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError(std::string(option) + " '" + text + "': expected " + form);
  return {trim(text.substr(0, eq)), trim(text.substr(eq + 1))};
}

}  // namespace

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
    if (mode == "log")
      p.log = true;
    else if (mode != "linear" && mode != "uniform")
      throw InputError("--param '" + text + "': expected 'log' (or 'linear') after LO:HI, got '" + mode + "'");
  }
  if (!(p.lower < p.upper))
    throw InputError("--param " + name + ": expected LO < HI, got " + format_significant(p.lower, 6) + ":" +
                     format_significant(p.upper, 6));
  if (p.log && !(p.lower > 0.0))
    throw InputError("--param " + name + ": log sampling needs LO > 0, got " + format_significant(p.lower, 6));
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
    if (!(hi > lo))
      throw InputError("--sweep " + name + ": expected LO < HI, got " + format_significant(lo, 6) + ":" +
                       format_significant(hi, 6));
    if (!(step > 0.0)) throw InputError("--sweep " + name + ": expected STEP > 0, got " + format_significant(step, 6));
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

}  // namespace ancfit

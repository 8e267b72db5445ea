// The shipped files the tests read, and options that keep a test quiet:
// declared once for every test file (and unity-safe: no test file defines
// its own).
#pragma once

#include <string>

namespace ancfit::test {

inline const std::string kSource = ANCFIT_SOURCE_DIR;

inline std::string tank_case_file(int rpm) {
  return kSource + "/experiments/osaka/table52_" + std::to_string(rpm) + "rpm.toml";
}

// The tank case most tests run.
inline const std::string kTankCase = tank_case_file(250);

// FitOptions, LawComparisonOptions, ... with nothing on the terminal.
template <typename Options>
Options quiet() {
  Options o;
  o.quiet = true;
  return o;
}

}  // namespace ancfit::test

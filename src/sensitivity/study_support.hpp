// Small helpers of the sensitivity-study sources (study.cpp, local.cpp,
// oat.cpp, global_study.cpp, the JSON, CSV and report writers); private to
// src/sensitivity/.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "ancfit/general/json_number.hpp"
#include "ancfit/sensitivity/sensitivity_study.hpp"

namespace ancfit::study_detail {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

using ancfit::finite_or_null;

inline std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

// The swept parameters of an OAT study, each once, in the order of the sweeps.
inline std::vector<std::string> swept_parameters(const OatResult& r) {
  std::vector<std::string> names;
  for (const auto& sweep : r.sweeps)
    if (std::find(names.begin(), names.end(), sweep.parameter) == names.end()) names.push_back(sweep.parameter);
  return names;
}

// The worker threads a pool of `threads` (0: all cores) uses for `runs` runs.
inline int resolved_threads(int threads, std::size_t runs) {
  long t = threads > 0 ? threads : static_cast<long>(std::thread::hardware_concurrency());
  t = std::max(1L, std::min<long>(t, static_cast<long>(std::max<std::size_t>(runs, 1))));
  return static_cast<int>(t);
}

}  // namespace ancfit::study_detail

// The candidate runs of `ancfit design` (docs/calibration.md, "Designing the
// next run"): grids over case keys from `--candidate KEY=lo:hi:step` or
// `--candidate KEY=a,b,c`, and the runs they make, each a case of the fit
// with one point of the grids written in.
//
// * Several grids: the candidates are their cartesian product (every
//   combination), the first grid varying slowest.
// * Keys: any numeric case key (parameters.hpp) that is not a free parameter
//   of the fit (the fit would overwrite it); `rpm` is accepted for
//   `drive.rpm`, the spelling (kCandidateAliases).
// * A candidate run is fit case k with the grid point set on top of the
//   case's file, its `set` overrides and the mesh the fit uses; it has the
//   markers of case k's measured run (same depths, or arc lengths), the same
//   sigma per marker and the same case weight, and case k's per-case
//   parameters.  Candidates identical in everything (the same case text but
//   for the name, markers, sigma, weight and parameters: e.g. the demo's three
//   Table 5.2 cases differ only in rpm, so with an rpm grid they coincide)
//   are kept once, the first in case order.
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "ancfit/case/case.hpp"

namespace ancfit {

class FitProblem;

// Spellings accepted for a case key: {alias, dotted key}.
inline const std::array<std::pair<const char*, const char*>, 1> kCandidateAliases = {{{"rpm", "drive.rpm"}}};

inline constexpr int kMaxGridPoints = 1000;          // per --candidate
inline constexpr long kMaxDesignCandidates = 10000;  // product of the grids times the cases

struct CandidateGrid {
  std::string spec;  // as given, for messages
  std::string key;   // dotted case key (alias resolved)
  std::vector<double> values;
};

// Parses one --candidate value.  lo:hi:step gives lo, lo + step, ... up to
// hi (hi included when within 1e-9 step of a grid point, and then exactly
// hi); a,b,c gives the values as listed.  Throws InputError "--candidate
// SPEC: ..." naming what was expected: KEY=lo:hi:step or KEY=a,b,c, a
// numeric case key, finite numbers, lo <= hi, step > 0, at most
// kMaxGridPoints values, no value twice.
CandidateGrid parse_candidate_grid(const std::string& spec);

struct DesignCandidate {
  int case_index = 0;  // the fit case it is made from
  std::string case_name;
  std::vector<double> values;  // one per grid, in grid order
  std::string label;           // "drive.rpm=300, environment.current_speed=0.2 (otherwise as osaka-250rpm)"
  Case run_case;               // the case with the grid point written in
};

// Every case of `problem` times every point of the grids (case slowest),
// duplicates removed (above).  Each candidate case is validated.  Throws
// InputError for a key the fit frees, an impossible value (naming the
// option, the case and the key) or markers the candidate's pipe does not
// reach (a candidate changing length_in_air or pipe.length); a key listed by
// two --candidate options; more than kMaxDesignCandidates candidates.
// `removed_duplicates` (when not null) gets how many were dropped.
std::vector<DesignCandidate> make_design_candidates(const FitProblem& problem, const std::vector<CandidateGrid>& grids,
                                                    int* removed_duplicates = nullptr);

}  // namespace ancfit

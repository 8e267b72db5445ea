// What a fit leaves on disk (interfaces.md "Fit result"): result.json,
// profiles.csv, calibrated/<case>.toml with provenance, report.md, plots.
#pragma once

#include <filesystem>
#include <string>
#include <vector>
#include <nlohmann/json.hpp>

#include "ancfit/fit/fit_solve.hpp"
#include "ancfit/general/file_hash.hpp"  // file_hash, of the data files

namespace ancfit {

nlohmann::json fit_result_json(const FitProblem& problem, const FitResult& result);

// Writes every output into `directory` (created), each file atomically.
// Throws InputError when result.json exists and `force` is false.
void write_fit_outputs(const FitProblem& problem, const FitResult& result, const std::filesystem::path& directory,
                       bool force, bool plots);

// One line per case on its estimated mesh error (with a WARNING above
// kFitMeshWarning sigma) and on how "auto" chose its mesh.
std::vector<std::string> mesh_error_statements(const FitProblem& problem, const FitResult& result);
// One sentence per profiled parameter (fit --profile-likelihood): its 95 %
// profile-likelihood interval beside the linearized one; a side where the
// objective stays within the chi-square threshold over the whole profiled
// range is "open" at the range's end.  Empty without profiles.
std::vector<std::string> profile_likelihood_statements(const FitProblem& problem, const FitResult& result);

}  // namespace ancfit

// The CSV tables of a study (docs/sensitivity.md): views of each method's
// typed result, by file name; private to src/sensitivity/.
#pragma once

#include <map>
#include <string>

#include "ancfit/sensitivity/sensitivity_study.hpp"

namespace ancfit {

// File name in the result directory -> content.
using CsvTables = std::map<std::string, std::string>;

CsvTables study_tables(const SensitivityStudy& study, const LocalResult& result);
CsvTables study_tables(const SensitivityStudy& study, const OatResult& result);
CsvTables study_tables(const SensitivityStudy& study, const MorrisStudy& result);
CsvTables study_tables(const SensitivityStudy& study, const SobolStudy& result);

}  // namespace ancfit

// Reading and validating case files (TOML), and `--set KEY=VALUE` overrides.
//
// Every key is checked: unknown keys, wrong types, missing required values and
// impossible values are InputError naming the file and the dotted key.  Units
// in the file are SI except `drive.rpm` (rev/min).  Relative paths
// (hydro.table) are resolved against the directory of the file.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "ancfit/case/case.hpp"

namespace ancfit {

// Reads `path`, applies `overrides` ("dotted.key=value", value in TOML syntax;
// a bare word is taken as a string) in order, validates, returns the case.
Case read_case(const std::filesystem::path& path, const std::vector<std::string>& overrides = {});

// Same, from text; `source` names the text in messages and anchors relative
// paths.
Case parse_case(const std::string& toml_text, const std::filesystem::path& source,
                const std::vector<std::string>& overrides = {});

// Checks the physical consistency of a case built in code (read_case already
// does this, and also that the files it names exist; this does not look at
// files).  Throws InputError "<where>: <key>: expected ...".
void validate(const Case& c, const std::string& where);

// A complete case file for `c`: every key, materials in their canonical
// parameter set (hookean: youngs_modulus, poisson_ratio; hyperelastic: c10,
// [c01,] bulk_modulus), numbers with %.17g, so that parse_case() of the text
// gives back the same Case (hydro.table is written as an absolute path).
std::string case_to_toml(const Case& c);

// Every dotted key a case file (and `--set`) accepts, in file order; the keys
// of the [[load]] tables are written "load.<index>.<key>".
std::vector<std::string> case_keys();

}  // namespace ancfit

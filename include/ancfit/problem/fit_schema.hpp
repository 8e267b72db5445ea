// The fit-file schema: one declaration per fit-file key.
//
// Each key of a fit file (fits/*.toml, fit_spec.hpp) is declared once, in
// src/problem/fit_schema.cpp with the case schema's builder and vocabulary
// (KeyListBuilder, KeyDeclaration, KeyBound of case/key_declaration.hpp;
// KeyValue of case/schema.hpp): its table and name, type, unit,
// default, allowed values and a one-line meaning.  The reader
// (fit_spec.cpp) accepts exactly the declared keys of each table, suggests
// the closest declared one for any other, and takes defaults, bounds and
// choices from here; `ancfit check --fit-keys` and the key reference
// docs/fit-keys.md come from the same list.  Keys whose value depends on
// other keys (solver.algorithm on the backend, discrepancy.case_correlation
// a number or "estimated", ...) are declared here too and read by hand.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ancfit/case/schema.hpp"
#include "ancfit/problem/fit_spec.hpp"

namespace ancfit {

// A table of a fit file: [solver], or [[case]] repeated.
struct FitTable {
  std::string name;
  bool repeatable = false;  // an array of tables, [[name]]
  bool required = false;    // at least one (repeatable tables only)
  std::string doc;          // one line
};

// table: "" at the top level, else a FitTable's name.
struct FitKey : KeyDeclaration {
  bool array = false;  // an array of `type` values (case.set)
  bool required = false;
  // The value a file without the key reads; null: required, or no value
  // (the key is optional and has no effect unless given).
  std::optional<KeyValue> default_value;
  // The reference's default when default_value does not say it ("-": none).
  std::string default_text;
  // The reference's "allowed" when the bound and choices do not say it.
  std::string allowed_text;
  // Said after the bound in the "expected ..." of a value outside it.
  std::string bound_note;
  // Read by its own code in fit_spec.cpp (its value depends on other keys or
  // takes more than one type), not by the reader's typed helpers from this
  // declaration alone.
  bool by_hand = false;
  // The value read into a FitSpec (of a repeatable table: its first entry);
  // Choice keys by their spelling.  Null when no single field holds it.
  std::function<KeyValue(const FitSpec&)> get;

  // "solver.backend", "name", "case.<index>.weight".
  std::string dotted() const;
};

// The tables, in the order of the reference.
const std::vector<FitTable>& fit_tables();
const FitTable* find_fit_table(std::string_view name);

// Every key, table by table in the order of fit_tables() (the top level first).
const std::vector<FitKey>& fit_schema();

// The declaration of table.name, or null.
const FitKey* find_fit_key(std::string_view table, std::string_view name);
// The same for a key the reader reads: undeclared is a logic_error.
const FitKey& fit_key(std::string_view table, std::string_view name);

// The names a table accepts, in declaration order: its keys, and at the top
// level ("") the tables too.
const std::vector<std::string>& fit_key_names(std::string_view table);

// solver.algorithm by backend: Ceres' trust-region strategies (in
// TrustRegion's order) and the NLopt algorithms, each list's first the
// default.  solver.local_algorithm takes the local ones of the second.
const std::vector<std::string>& ceres_algorithms();
const std::vector<std::string>& nlopt_algorithms();

// The key reference (docs/fit-keys.md) in Markdown.
std::string fit_keys_markdown();

}  // namespace ancfit

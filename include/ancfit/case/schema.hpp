// The case schema: one declaration per case-file key.
//
// Each key is declared once, in src/case/schema.cpp: its table and name, type,
// unit, allowed values and a one-line meaning, and (for the keys stored as
// one field of a Case) how to get and set it.  The reader, the validator, the
// writer, `--set`, the fit's parameter paths, `ancfit check` and the key
// reference docs/case-keys.md all come from this list.  Keys whose reading
// needs more than one value (the material's parameter sets, a name-or-number
// reference frequency, "auto" elements, [[load]] tables) are declared here
// too and read by hand in case_reader.cpp (written by hand in case_writer.cpp).
#pragma once

#include <array>
#include <functional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "ancfit/case/case.hpp"
#include "ancfit/case/key_declaration.hpp"

namespace ancfit {

// The value of a plain key: Choice keys by their spelling.
using KeyValue = std::variant<double, int, bool, std::string, std::vector<std::array<double, 2>>, Vec3>;

// How a key is read, written and validated.
enum class KeyHandling {
  Generic,     // through get/set and the bound
  ReadByHand,  // read by case_reader.cpp; written and validated through get and the bound
  ByHand,      // read, written and validated by hand (the schema documents it)
};

// table "load": each [[load]] table.
struct CaseKey : KeyDeclaration {
  KeyHandling handling = KeyHandling::Generic;
  // The default as the reference shows it; empty: the value in Case{}.
  std::string default_text;
  // Plain keys (not ByHand): the field of the Case.
  std::function<KeyValue(const Case&)> get;
  std::function<void(Case&, const KeyValue&)> set;
  // When the key means something for a case (written and validated only
  // then); null: always.  `write_if` narrows the writing further.
  std::function<bool(const Case&)> applies;
  std::function<bool(const Case&)> write_if;
  bool written = true;     // false: an input alias (material.shear_modulus)
  bool parameter = false;  // a number that fits and sensitivity studies may vary

  // "pipe.length", "name", "load.<index>.force".
  std::string dotted() const;
  bool applies_to(const Case& c) const { return !applies || applies(c); }
};

// Every key, in file order (the order case_to_toml writes them).
const std::vector<CaseKey>& case_schema();

// The declaration of table.name, or null.
const CaseKey* find_case_key(std::string_view table, std::string_view name);

// The spelling of an enum value of a Choice key ("material", "model", 2 ->
// "mooney-rivlin").
const std::string& choice_name(std::string_view table, std::string_view name, int value);

// The key reference (docs/case-keys.md) in Markdown.
std::string case_keys_markdown();

}  // namespace ancfit

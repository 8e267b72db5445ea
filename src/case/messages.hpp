// Private to the library (src/; the fit reader in src/problem/ shares its
// key suggestions): where a value came from and what was expected.
//
// Every message of the case reader, the overrides and the validator has the
// form "<origin>: expected <what>, got <value>", where the origin is
// "case.toml:12: pipe.length", "case.toml: --set pipe.length" or, for a key
// the file does not give, "case.toml: pipe.length".
#pragma once

#include <toml++/toml.h>

#include <cstddef>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "ancfit/case/schema.hpp"

namespace ancfit::case_detail {

// "\"text\"", cut after 60 characters.
std::string in_quotes(std::string_view text);

// What a TOML value is, for the "got ..." half of a message.
std::string describe(const toml::node& node);

// " (did you mean X?)" for the closest candidate within two edits, else "".
std::string suggestion(std::string_view wrong, const std::vector<std::string>& candidates);

std::vector<std::string> split_dotted(std::string_view dotted);
std::optional<std::size_t> parse_index(std::string_view text);
std::string join(std::string_view prefix, std::string_view key);

// The node at a dotted key ("load.1.s"), or null.
const toml::node* find_node(const toml::table& root, std::string_view dotted);

class Origins {
 public:
  Origins(std::string file, const toml::table* root, std::set<std::string> overridden)
      : file_(std::move(file)), root_(root), overridden_(std::move(overridden)) {}

  const std::string& file() const { return file_; }
  std::string of(const std::string& key) const;
  // When the node is at hand (its copy may live outside the root).
  std::string of(const std::string& key, const toml::node* node) const;

 private:
  std::string file_;
  const toml::table* root_;
  std::set<std::string> overridden_;
};

[[noreturn]] void fail(const std::string& origin, std::string_view expected, std::string_view got);

using OriginOf = std::function<std::string(const std::string& key)>;

// One rule per call: `ok` or an InputError "<origin of key>: expected ..., got ...".
class Checker {
 public:
  explicit Checker(OriginOf origin_of) : origin_of_(std::move(origin_of)) {}

  void require(bool ok, const std::string& key, std::string_view expected, std::string_view got) const;
  // The schema's bound of a number (`integer`: written as one).
  void bound(const KeyBound& bound, double v, bool integer, const std::string& key) const;
  void finite(double v, const std::string& key) const { bound({KeyBound::Kind::Finite}, v, false, key); }
  void positive(double v, const std::string& key) const { bound({KeyBound::Kind::Positive}, v, false, key); }
  void non_negative(double v, const std::string& key) const { bound({KeyBound::Kind::NonNegative}, v, false, key); }
  void integer_in(int v, int lo, int hi, const std::string& key) const {
    bound({KeyBound::Kind::IntegerRange, double(lo), double(hi)}, v, true, key);
  }

 private:
  OriginOf origin_of_;
};

// Keys of a table by its top-level name (empty for unknown names and for
// "name"), and the top-level names, from the schema.
const std::vector<std::string>& keys_of_table(std::string_view table);
const std::vector<std::string>& top_level_keys();
bool contains(const std::vector<std::string>& keys, std::string_view key);

// The dotted key of an override if it names a known case key ("load.01.s"
// comes back as "load.1.s"), else nothing.
std::optional<std::string> canonical_case_key(std::string_view dotted);

// Applies one "KEY=VALUE" to the tree, creating tables (and a [[load]] one
// past the end) as needed; returns the canonical key it set.
std::string apply_override(toml::table& root, const std::string& assignment, const std::string& file);

// Range and consistency checks of a case read or built in code; with
// `check_files`, also that the files it names exist.
void validate_case(const Case& c, const OriginOf& origin_of, bool check_files);

}  // namespace ancfit::case_detail

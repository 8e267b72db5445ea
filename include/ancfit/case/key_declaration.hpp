// What every key of a schema declares, for the case schema (schema.hpp) and
// the fit-file schema (problem/fit_schema.hpp) alike: the key's table and
// name, type, unit, allowed range and meaning; the ranges a number may be
// held to; and the one builder both schemas declare their keys with, table
// by table, in the order of their references.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace ancfit {

enum class KeyType { Number, Integer, Boolean, String, Choice, Path, NumberPairs, Vector3 };

// The range a reader checks.  `expected()` is the "expected ..." half of
// the message, `text()` the same for the key reference.
struct KeyBound {
  enum class Kind {
    None,
    Finite,
    Positive,
    NonNegative,
    HalfOpen,        // [lo, hi)
    Closed,          // [lo, hi]
    Open,            // (lo, hi)
    OpenClosed,      // (lo, hi]
    IntegerRange,    // lo..hi
    IntegerAtLeast,  // >= lo
  };
  Kind kind = Kind::None;
  double lo = 0.0, hi = 0.0;

  bool admits(double value) const;
  std::string expected() const;
  std::string text() const;
};

// The bounds by name, for the declarations.
namespace bounds {
inline constexpr KeyBound finite{KeyBound::Kind::Finite};
inline constexpr KeyBound positive{KeyBound::Kind::Positive};
inline constexpr KeyBound non_negative{KeyBound::Kind::NonNegative};
constexpr KeyBound half_open(double lo, double hi) { return {KeyBound::Kind::HalfOpen, lo, hi}; }
constexpr KeyBound closed(double lo, double hi) { return {KeyBound::Kind::Closed, lo, hi}; }
constexpr KeyBound open(double lo, double hi) { return {KeyBound::Kind::Open, lo, hi}; }
constexpr KeyBound open_closed(double lo, double hi) { return {KeyBound::Kind::OpenClosed, lo, hi}; }
constexpr KeyBound integers(double lo, double hi) { return {KeyBound::Kind::IntegerRange, lo, hi}; }
constexpr KeyBound at_least(double lo) { return {KeyBound::Kind::IntegerAtLeast, lo}; }
}  // namespace bounds

// The fields every schema's key has (CaseKey and FitKey derive from it).
struct KeyDeclaration {
  std::string table;  // "" at the top level
  std::string name;
  KeyType type = KeyType::Number;
  std::string unit;  // SI, "" for a pure number or a word
  KeyBound bound;
  std::string doc;                   // one line
  std::vector<std::string> choices;  // Choice keys, in the order of their enum
};

// Keys added table by table (set `table`, then add its keys).  The keys are
// kept in place: a declaration may hold on to the reference add() returns
// while it adds more (at most kCapacity keys).
template <class Key>
struct KeyListBuilder {
  static constexpr std::size_t kCapacity = 128;
  KeyListBuilder() { keys.reserve(kCapacity); }
  std::vector<Key> keys;
  std::string table;

  Key& add(std::string name, KeyType type, std::string unit, KeyBound bound, std::string doc) {
    if (keys.size() == kCapacity) throw std::logic_error("schema: raise KeyListBuilder::kCapacity");
    Key& key = keys.emplace_back();
    key.table = table;
    key.name = std::move(name);
    key.type = type;
    key.unit = std::move(unit);
    key.bound = bound;
    key.doc = std::move(doc);
    return key;
  }
};

}  // namespace ancfit

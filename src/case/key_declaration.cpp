// The ranges of the schemas' keys (include/ancfit/case/key_declaration.hpp).
#include "ancfit/case/key_declaration.hpp"

#include <cmath>
#include <string>

#include "ancfit/general/format.hpp"

namespace ancfit {

using Kind = KeyBound::Kind;

bool KeyBound::admits(double v) const {
  switch (kind) {
    case Kind::None:
      return true;
    case Kind::Finite:
      return std::isfinite(v);
    case Kind::Positive:
      return std::isfinite(v) && v > 0;
    case Kind::NonNegative:
      return std::isfinite(v) && v >= 0;
    case Kind::HalfOpen:
      return std::isfinite(v) && v >= lo && v < hi;
    case Kind::Closed:
      return std::isfinite(v) && v >= lo && v <= hi;
    case Kind::Open:
      return std::isfinite(v) && v > lo && v < hi;
    case Kind::OpenClosed:
      return std::isfinite(v) && v > lo && v <= hi;
    case Kind::IntegerRange:
      return v >= lo && v <= hi;
    case Kind::IntegerAtLeast:
      return v >= lo;
  }
  return true;
}

// The message's half says what text() says, with its noun.
std::string KeyBound::expected() const {
  switch (kind) {
    case Kind::None:
      return "a value";
    case Kind::Finite:
      return "a finite number";
    case Kind::Positive:
    case Kind::NonNegative:
      return "a number " + text();
    case Kind::IntegerRange:
      return "an integer in " + text();
    case Kind::IntegerAtLeast:
      return "an integer " + text();
    case Kind::HalfOpen:
    case Kind::Closed:
    case Kind::Open:
    case Kind::OpenClosed:
      return "a number in " + text();
  }
  return "";
}

std::string KeyBound::text() const {
  const bool integer = kind == Kind::IntegerRange || kind == Kind::IntegerAtLeast;
  const auto shown = [integer](double v) {
    return integer ? std::to_string(static_cast<long long>(v)) : format_number(v);
  };
  const std::string a = shown(lo), b = shown(hi);
  switch (kind) {
    case Kind::None:
      return "";
    case Kind::Finite:
      return "finite";
    case Kind::Positive:
      return "> 0";
    case Kind::NonNegative:
      return ">= 0";
    case Kind::HalfOpen:
      return "[" + a + ", " + b + ")";
    case Kind::Closed:
    case Kind::IntegerRange:
      return "[" + a + ", " + b + "]";
    case Kind::Open:
      return "(" + a + ", " + b + ")";
    case Kind::OpenClosed:
      return "(" + a + ", " + b + "]";
    case Kind::IntegerAtLeast:
      return ">= " + a;
  }
  return "";
}

}  // namespace ancfit

// A double as a JSON value: JSON has no infinity or NaN, so a non-finite
// number is written null (the interfaces' convention for "unbounded" or
// "undefined", interfaces.md).
#pragma once

#include <cmath>

#include <nlohmann/json.hpp>

namespace ancfit {

inline nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

}  // namespace ancfit

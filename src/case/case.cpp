// Names of the case enums as they appear in case files, and rpm -> rad/s.
#include "ancfit/case/case.hpp"

#include <numbers>

namespace ancfit {

const char* to_string(MaterialModel model) {
  switch (model) {
    case MaterialModel::Hookean: return "hookean";
    case MaterialModel::NeoHookean: return "neo-hookean";
    case MaterialModel::MooneyRivlin: return "mooney-rivlin";
  }
  return "unknown";
}

const char* to_string(ElementFormulation element) {
  switch (element) {
    case ElementFormulation::ElasticLine: return "elastic-line";
    case ElementFormulation::Continuum: return "continuum";
  }
  return "?";
}

const char* to_string(EndCondition end) {
  switch (end) {
    case EndCondition::Clamped: return "clamped";
    case EndCondition::Pinned: return "pinned";
    case EndCondition::Guided: return "guided";
    case EndCondition::Free: return "free";
  }
  return "unknown";
}

double DriveSpec::omega() const { return rpm * 2.0 * std::numbers::pi / 60.0; }

}  // namespace ancfit

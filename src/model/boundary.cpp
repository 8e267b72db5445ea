#include "ancfit/model/boundary.hpp"

#include "ancfit/fem/element.hpp"

namespace ancfit {
namespace {

// Local coordinate indices within a node: r 0-2, r_x 3-5, r_y 6-8, r_z 9-11.
std::vector<int> held_coordinates(EndCondition condition, bool top) {
  switch (condition) {
    case EndCondition::Clamped:
      return {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
    case EndCondition::Pinned:
      return top ? std::vector<int>{0, 1, 2, 7} : std::vector<int>{0, 1, 2};
    case EndCondition::Guided:
      // x, y of r and of r_x, and z of r_y and r_z: the section may not tilt
      // against the held axis (docs/model-notes.md, "End conditions").
      return {0, 1, 3, 4, 8, 11};
    case EndCondition::Free:
      return {};
  }
  return {};
}

}  // namespace

Constraints::Constraints(const BoundarySpec& spec, int num_nodes) : full_to_free_(kCoordinatesPerNode * num_nodes, 0) {
  for (int local : held_coordinates(spec.top, true)) full_to_free_[local] = -1;
  const int last = kCoordinatesPerNode * (num_nodes - 1);
  for (int local : held_coordinates(spec.bottom, false)) full_to_free_[last + local] = -1;
  for (int i = 0; i < static_cast<int>(full_to_free_.size()); ++i) {
    if (full_to_free_[i] < 0) {
      prescribed_.push_back(i);
    } else {
      full_to_free_[i] = static_cast<int>(free_to_full_.size());
      free_to_full_.push_back(i);
    }
  }
}

}  // namespace ancfit

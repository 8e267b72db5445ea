// End conditions as prescribed single nodal coordinates (model.md §7).
//
// Prescribed coordinates are eliminated from the unknowns: no multipliers,
// no drift.  Per end:
//   clamped  r, r_x, r_y, r_z (all 12; at the driven top, turned by omega t)
//   pinned   r; at the top also the y-component of r_y, which holds the twist
//            (the joint transmits the drive torque) and leaves the section
//            free to tilt
//   guided   x, y of r and x, y of r_x, z of r_y and r_z: the guide pipe
//            holds the position in the plane and the direction of the axis,
//            both as the centreline tangent r_x and as the section normal
//            (holding r_x alone lets the section tilt against it by shear,
//            which releases the end moment as the mesh is refined: +2.3 % at
//            64 elements on the clamped-guided check); the pipe slides in z
//            and spins freely about it
//   free     nothing
#pragma once

#include <vector>

#include "ancfit/case/case.hpp"

namespace ancfit {

class Constraints {
 public:
  Constraints(const BoundarySpec& spec, int num_nodes);

  int num_free() const { return static_cast<int>(free_to_full_.size()); }
  int num_coordinates() const { return static_cast<int>(full_to_free_.size()); }
  // Index among the unknowns, or -1 when prescribed.
  int free_index(int full) const { return full_to_free_[full]; }
  bool prescribed(int full) const { return full_to_free_[full] < 0; }
  const std::vector<int>& free_to_full() const { return free_to_full_; }
  const std::vector<int>& prescribed_coordinates() const { return prescribed_; }

 private:
  std::vector<int> full_to_free_, free_to_full_, prescribed_;
};

}  // namespace ancfit

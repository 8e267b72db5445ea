// Discretization error of a steady solution, estimated a posteriori from a
// second solve on a coarser mesh (Richardson): for an element whose error
// falls as h^p,
//   u_n - u  ~  (u_n - u_m) / ((n / m)^p - 1),   m < n elements,
// with p = 4 for the elastic-line element and 2 for the continuum element
// (docs/element.md measures both).  Where the mesh is pre-asymptotic and the
// error falls faster, the estimate is high: it errs on the safe side.
#pragma once

#include <string>
#include <vector>

#include "ancfit/case/case.hpp"

namespace ancfit {

struct SimulationResult;

// The order p of the element's error in the deflection.
double element_order(ElementFormulation element);

// mesh.elements = "auto" tries 6, 8, 12, 16, 24, 32, 48, ... (steps of 4/3
// and 3/2, so that every estimate compares with the mesh tried before).
int next_auto_mesh(int elements);
// The coarser mesh an estimate at `elements` compares with: the auto
// sequence's member at or below elements * 3/4, at least 2 (so no estimate
// is possible below 3 elements: the result is not smaller than `elements`).
int coarser_mesh(int elements);

struct MeshErrorEstimate {
  int elements = 0, coarse_elements = 0;
  double order = 0.0;
  // m: the largest estimated error of the lateral position (x, y) along the
  // pipe, compared at equal arc length, and of the two peaks.
  double profile = 0.0;
  double max_abs_x = 0.0, max_abs_y = 0.0;
  double peak = 0.0;  // m: the largest lateral deflection of the finer solution
  // profile / peak; 0 for a straight pipe.
  double relative() const { return peak > 0.0 ? profile / peak : 0.0; }
  // Turning points each mesh's damping path passed (steady_solver.hpp).  When
  // they differ the two solutions may lie on different branches of the
  // steady states (the 1423 m pipe: 0 on 32 elements, 10 on 60, 12 on 90),
  // and their difference is not a discretization error: no estimate.
  int turning_points = 0, coarse_turning_points = 0;
  bool same_branch() const { return turning_points == coarse_turning_points; }
  // Why the estimate cannot be trusted (empty when same_branch()).
  std::string branch_note() const;
};

// Compares two steady solutions of the same case on two meshes.
MeshErrorEstimate compare_meshes(const SimulationResult& fine, const SimulationResult& coarse);

// Richardson factor 1 / ((n/m)^p - 1) of the difference u_n - u_m; at least
// 1 (the difference itself) when m < kAsymptoticElements: so coarse a mesh
// is not yet in the range where the error falls as h^p (the tank case at 6
// against 4 elements: the h^4 extrapolation gave 0.57 of the true error).
inline constexpr int kAsymptoticElements = 6;
double richardson_factor(int elements, int coarse_elements, double order);

}  // namespace ancfit

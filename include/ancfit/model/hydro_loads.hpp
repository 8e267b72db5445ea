// The hydrodynamic force and the added mass of the water, integrated over
// each element's submerged part (reference s beyond the waterline; the
// element's quadrature is split there).
#pragma once

#include <vector>

#include "ancfit/fem/element.hpp"
#include "ancfit/model/hydrodynamics.hpp"
#include "ancfit/model/mesh.hpp"

namespace ancfit {

class HydroLoads {
 public:
  // `force` may be null (hydro.model = "none"): then only the added mass.
  HydroLoads(const Mesh& mesh, const HydroForce* force, double added_mass_per_length, double length_in_air);

  // Adds factor * (generalized hydrodynamic force) at (e, edot) to `force`;
  // d/de to *stiffness and d/dedot to *damping (of the force, so an external
  // force enters the residual with a minus sign).  edot may be null (steady).
  void add_force(int element, const ElementVector& e, const ElementVector* edot, double factor, ElementVector& force,
                 ElementMatrix* stiffness, ElementMatrix* damping) const;

  // Added mass of the element at e: rho_w C_a A_o (I - t t^T) on the
  // centreline only (spinning the section accelerates no water).
  void add_added_mass(int element, const ElementVector& e, ElementMatrix& mass) const;

  bool has_force() const { return force_ != nullptr; }

 private:
  struct Station {
    double xi, weight;  // weight in m of reference length
  };
  const Mesh& mesh_;
  const HydroForce* force_;
  double added_mass_per_length_;
  std::vector<std::vector<Station>> stations_;  // per element, submerged part only
};

}  // namespace ancfit

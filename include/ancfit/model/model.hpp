// The discrete model of one validated case: mesh, section, material, internal
// damping, end conditions, loads and mass.  Built once; solvers only read it.
// It reads no file itself when given the case's inputs already read (the
// force table), so that a fit or a study building many models reads once.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "ancfit/model/boundary.hpp"
#include "ancfit/case/case.hpp"
#include "ancfit/model/damping.hpp"
#include "ancfit/model/hydro_loads.hpp"
#include "ancfit/model/hydrodynamics.hpp"
#include "ancfit/fem/internal_forces.hpp"
#include "ancfit/model/loads.hpp"
#include "ancfit/model/material.hpp"
#include "ancfit/model/mesh.hpp"
#include "ancfit/fem/section.hpp"

namespace ancfit {

using MassBlocks = Eigen::Matrix<double, kElementBlocks, kElementBlocks>;

class Model {
 public:
  // `table`: the case's force table (read_case_force_table), null unless
  // hydro.model = "table".
  Model(const Case& c, std::shared_ptr<const ForceTable> table);
  // Reads the case's force table first (for callers that build one model).
  explicit Model(const Case& c);
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;

  const Case& spec() const { return case_; }
  const Mesh& mesh() const { return mesh_; }
  const AnnulusSection& section() const { return section_; }
  const MaterialLaw& material() const { return *material_; }
  const DampingParameters& damping() const { return damping_; }
  const Constraints& constraints() const { return constraints_; }
  const ExternalLoads& loads() const { return *loads_; }
  // The internal forces of element k (elements of equal length share one).
  const ElementInternalForces& internal_forces(int element) const {
    return *internal_forces_[element_forces_[element]];
  }
  // Hydrodynamic force (null for hydro.model = "none") and its integration
  // with the added mass over the submerged part.
  const HydroForce* hydro_force() const { return hydro_force_.get(); }
  // The force table the model was built with (null unless hydro.model = "table"),
  // for a model of a modified case without reading it again.
  const std::shared_ptr<const ForceTable>& force_table() const { return force_table_; }
  const HydroLoads& hydro_loads() const { return *hydro_loads_; }
  // Mass of element k as m (x) I_3: structure (with rotary inertia) plus the
  // bore water of its submerged part on the centreline.
  const MassBlocks& element_mass(int element) const { return element_mass_[element]; }
  // Drive speed about +z, rad/s.
  double omega() const { return case_.drive.omega(); }

  // All coordinates with the prescribed ones at their values at time t (the
  // top gradients turned about +z by omega t); free ones at the reference.
  Eigen::VectorXd prescribed_state(double time) const { return state_at_phase(omega() * time); }
  // The reference coordinates with every section (and so the driven top)
  // turned about +z by `phase`: the same straight pipe at another material phase.
  Eigen::VectorXd state_at_phase(double phase) const;

 private:
  Case case_;
  Mesh mesh_;
  AnnulusSection section_;
  std::unique_ptr<MaterialLaw> material_;
  DampingParameters damping_;
  Constraints constraints_;
  std::unique_ptr<ExternalLoads> loads_;
  std::vector<std::unique_ptr<ElementInternalForces>> internal_forces_;
  std::vector<std::size_t> element_forces_;  // per element, its entry in internal_forces_
  std::vector<MassBlocks> element_mass_;
  std::shared_ptr<const ForceTable> force_table_;
  std::unique_ptr<HydroForce> hydro_force_;
  std::unique_ptr<HydroLoads> hydro_loads_;
};

// The spin operator G of the relative equilibrium: G (r, r_x, r_y, r_z) =
// (0, 0, r_z, -r_y) per node, so that edot = omega G e.
Eigen::VectorXd spin_operator(const Eigen::VectorXd& e);
ElementMatrix element_spin_operator();

}  // namespace ancfit

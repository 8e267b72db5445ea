#include "ancfit/model/model.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "ancfit/data/force_table_reader.hpp"
#include "ancfit/fem/quadrature.hpp"

namespace ancfit {

Model::Model(const Case& c) : Model(c, read_case_force_table(c)) {}

Model::Model(const Case& c, std::shared_ptr<const ForceTable> table)
    : case_(c),
      mesh_(c.pipe.length, c.mesh.elements, c.environment.length_in_air, c.mesh.grading),
      section_(c.pipe.outer_diameter, c.pipe.inner_diameter, c.mesh.radial_points, c.mesh.angular_points),
      material_(make_material(c.material)),
      damping_(damping_parameters(c)),
      constraints_(c.boundary, mesh_.num_nodes()),
      force_table_(std::move(table)) {
  loads_ = std::make_unique<ExternalLoads>(case_, mesh_, section_);
  const ViscousLaw viscous =
      make_viscous_law(material_->moduli(), damping_.gamma_d, damping_.gamma_s, damping_.gamma_b);
  const ElementQuadratureOptions quadrature{c.mesh.axial_points, c.material.locking_cure, c.mesh.element};
  const double bore_mass_per_length = c.pipe.flooded ? c.environment.water_density * section_.inner_area() : 0.0;
  for (int element = 0; element < mesh_.num_elements(); ++element) {
    const double h = mesh_.element_length(element);
    // One set of internal forces per distinct element length (one on an
    // equal mesh; a graded mesh has its lengths in pairs).
    if (internal_forces_.empty() || internal_forces_.back()->length() != h) {
      bool found = false;
      for (std::size_t k = 0; k < internal_forces_.size() && !found; ++k)
        if (internal_forces_[k]->length() == h) element_forces_.push_back(k), found = true;
      if (!found) {
        internal_forces_.push_back(
            std::make_unique<ElementInternalForces>(h, section_, *material_, viscous, quadrature));
        element_forces_.push_back(internal_forces_.size() - 1);
      }
    } else {
      element_forces_.push_back(internal_forces_.size() - 1);
    }
    MassBlocks m = element_mass_blocks(h, c.pipe.density, section_.area(), section_.second_moment(), 0.0);
    // Bore water below the waterline: centreline mass over the submerged part.
    const double element_start = mesh_.node_s(element);
    const double start = std::max(element_start, c.environment.length_in_air);
    const double end = mesh_.node_s(element + 1);
    if (bore_mass_per_length > 0.0 && end > start) {
      for (const auto& q : gauss_legendre(4, start, end)) {
        const ShapeValues n = shape_values((q.x - element_start) / h, 0.0, 0.0, h);
        m += q.weight * bore_mass_per_length * n * n.transpose();
      }
    }
    element_mass_.push_back(m);
  }

  hydro_force_ = make_hydro_force(case_, force_table_);
  const double added_mass_per_length =
      c.environment.water_density * c.hydro.added_mass_coefficient * section_.outer_area();
  hydro_loads_ =
      std::make_unique<HydroLoads>(mesh_, hydro_force_.get(), added_mass_per_length, c.environment.length_in_air);
}

Eigen::VectorXd Model::state_at_phase(double phase) const {
  Eigen::VectorXd state = mesh_.reference_coordinates();
  if (phase == 0.0) return state;
  // Section gradients turned about +z; r and r_x = +z are unchanged.
  const double c = std::cos(phase), s = std::sin(phase);
  for (int node = 0; node < mesh_.num_nodes(); ++node)
    for (int gradient : {6, 9}) {
      const Eigen::Index o = Mesh::node_offset(node) + gradient;
      const Eigen::Vector3d g = state.segment<3>(o);
      state.segment<3>(o) << c * g.x() - s * g.y(), s * g.x() + c * g.y(), g.z();
    }
  return state;
}

Eigen::VectorXd spin_operator(const Eigen::VectorXd& e) {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(e.size());
  for (Eigen::Index node = 0; node < e.size() / kCoordinatesPerNode; ++node) {
    const Eigen::Index o = node * kCoordinatesPerNode;
    g.segment<3>(o + 6) = e.segment<3>(o + 9);
    g.segment<3>(o + 9) = -e.segment<3>(o + 6);
  }
  return g;
}

ElementMatrix element_spin_operator() {
  ElementMatrix g = ElementMatrix::Zero();
  for (int node = 0; node < 2; ++node) {
    const int o = node * kCoordinatesPerNode;
    g.block<3, 3>(o + 6, o + 9).setIdentity();
    g.block<3, 3>(o + 9, o + 6) = -Eigen::Matrix3d::Identity();
  }
  return g;
}

}  // namespace ancfit

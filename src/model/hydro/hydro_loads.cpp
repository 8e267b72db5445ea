#include "ancfit/model/hydro_loads.hpp"

#include <algorithm>

#include "ancfit/fem/quadrature.hpp"

namespace ancfit {

HydroLoads::HydroLoads(const Mesh& mesh, const HydroForce* force, double added_mass_per_length, double length_in_air)
    : mesh_(mesh), force_(force), added_mass_per_length_(added_mass_per_length) {
  stations_.resize(mesh.num_elements());
  for (int element = 0; element < mesh.num_elements(); ++element) {
    const double h = mesh.element_length(element), element_start = mesh.node_s(element);
    const double start = std::max(element_start, length_in_air), end = mesh.node_s(element + 1);
    if (end <= start) continue;
    // 4 points on the submerged part: the force law is not polynomial, and
    // this matches the element's own axial rule in accuracy.
    for (const auto& q : gauss_legendre(4, start, end))
      stations_[element].push_back({(q.x - element_start) / h, q.weight});
  }
}

void HydroLoads::add_force(int element, const ElementVector& e, const ElementVector* edot, double factor,
                           ElementVector& force, ElementMatrix* stiffness, ElementMatrix* damping) const {
  if (!force_ || factor == 0.0) return;
  const double h = mesh_.element_length(element);
  const auto nodal = nodal_matrix(e);
  for (const Station& station : stations_[element]) {
    const ShapeValues n = shape_values(station.xi, 0.0, 0.0, h);
    const ShapeValues nx = shape_gradients(station.xi, 0.0, 0.0, h).col(0);
    const Eigen::Vector3d r_x = nodal * nx;
    const Eigen::Vector3d velocity = edot ? Eigen::Vector3d(nodal_matrix(*edot) * n) : Eigen::Vector3d::Zero();
    Eigen::Matrix3d d_tangent, d_velocity;
    const bool jacobians = stiffness || damping;
    const Eigen::Vector3d f =
        force_->force(r_x, velocity, jacobians ? &d_tangent : nullptr, jacobians ? &d_velocity : nullptr);
    const double w = factor * station.weight;
    // On the centreline (y = z = 0) only the position and r_x blocks have
    // shape values; the section-gradient blocks are skipped.
    for (int k = 0; k < kElementBlocks; ++k) {
      if (n(k) == 0.0) continue;
      force.segment<3>(3 * k) += (w * n(k)) * f;
      for (int l = 0; l < kElementBlocks && jacobians; ++l) {
        if (n(l) == 0.0 && nx(l) == 0.0) continue;
        if (stiffness) stiffness->block<3, 3>(3 * k, 3 * l) += (w * n(k) * nx(l)) * d_tangent;
        if (damping && edot) damping->block<3, 3>(3 * k, 3 * l) += (w * n(k) * n(l)) * d_velocity;
      }
    }
  }
}

void HydroLoads::add_added_mass(int element, const ElementVector& e, ElementMatrix& mass) const {
  if (added_mass_per_length_ == 0.0) return;
  const double h = mesh_.element_length(element);
  const auto nodal = nodal_matrix(e);
  for (const Station& station : stations_[element]) {
    const ShapeValues n = shape_values(station.xi, 0.0, 0.0, h);
    const Eigen::Vector3d t = (nodal * shape_gradients(station.xi, 0.0, 0.0, h).col(0)).normalized();
    const Eigen::Matrix3d normal = Eigen::Matrix3d::Identity() - t * t.transpose();
    const double w = added_mass_per_length_ * station.weight;
    for (int k = 0; k < kElementBlocks; ++k)
      for (int l = 0; l < kElementBlocks; ++l) mass.block<3, 3>(3 * k, 3 * l) += (w * n(k) * n(l)) * normal;
  }
}

}  // namespace ancfit

#include "ancfit/assembly.hpp"

#include <algorithm>

namespace ancfit {

SteadyAssembler::SteadyAssembler(const Model& model) : model_(model) {
  const Constraints& constraints = model.constraints();
  const int elements = model.mesh().num_elements();
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<std::size_t>(elements) * kElementCoordinates * kElementCoordinates);
  for (int element = 0; element < elements; ++element) {
    const int offset = static_cast<int>(Mesh::element_offset(element));
    for (int b = 0; b < kElementCoordinates; ++b)
      for (int a = 0; a < kElementCoordinates; ++a) {
        const int row = constraints.free_index(offset + a), col = constraints.free_index(offset + b);
        if (row >= 0 && col >= 0) triplets.emplace_back(row, col, 0.0);
      }
  }
  pattern_.resize(constraints.num_free(), constraints.num_free());
  pattern_.setFromTriplets(triplets.begin(), triplets.end());
  pattern_.makeCompressed();

  // Where each element entry lands in the compressed value array.
  scatter_.assign(static_cast<std::size_t>(elements) * kElementCoordinates * kElementCoordinates, -1);
  const int* outer = pattern_.outerIndexPtr();
  const int* inner = pattern_.innerIndexPtr();
  for (int element = 0; element < elements; ++element) {
    const int offset = static_cast<int>(Mesh::element_offset(element));
    for (int b = 0; b < kElementCoordinates; ++b) {
      const int col = constraints.free_index(offset + b);
      if (col < 0) continue;
      for (int a = 0; a < kElementCoordinates; ++a) {
        const int row = constraints.free_index(offset + a);
        if (row < 0) continue;
        const int* found = std::lower_bound(inner + outer[col], inner + outer[col + 1], row);
        scatter_[(static_cast<std::size_t>(element) * kElementCoordinates + b) * kElementCoordinates + a] =
            static_cast<int>(found - inner);
      }
    }
  }
}

void SteadyAssembler::scatter(int element, const ElementMatrix& block,
                              Eigen::SparseMatrix<double>& target) const {
  double* values = target.valuePtr();
  const int* map = scatter_.data() +
                   static_cast<std::size_t>(element) * kElementCoordinates * kElementCoordinates;
  const double* source = block.data();  // column-major, as the map
  for (int i = 0; i < kElementCoordinates * kElementCoordinates; ++i)
    if (map[i] >= 0) values[map[i]] += source[i];
}

void SteadyAssembler::evaluate(const Eigen::VectorXd& e, double factor, Eigen::VectorXd& residual,
                               Eigen::SparseMatrix<double>* jacobian) const {
  const Mesh& mesh = model_.mesh();
  const double omega = factor * model_.omega();
  const bool spinning = omega != 0.0;
  const ElementMatrix spin = element_spin_operator();

  residual.setZero(e.size());
  if (jacobian) {
    if (jacobian->nonZeros() != pattern_.nonZeros()) *jacobian = pattern_;
    std::fill(jacobian->valuePtr(), jacobian->valuePtr() + jacobian->nonZeros(), 0.0);
  }
  ElementVector force, spin_rate;
  ElementMatrix stiffness, damping;
  for (int element = 0; element < mesh.num_elements(); ++element) {
    const ElementVector element_e = e.segment<kElementCoordinates>(Mesh::element_offset(element));
    force.setZero();
    if (jacobian) stiffness.setZero(), damping.setZero();
    if (spinning) spin_rate.noalias() = omega * (spin * element_e);
    model_.internal_forces().add(element_e, spinning ? &spin_rate : nullptr, force,
                                 jacobian ? &stiffness : nullptr,
                                 jacobian && spinning ? &damping : nullptr);
    if (spinning) {
      // omega^2 M G^2 e: the section's centripetal inertia; M = m (x) I_3.
      const MassBlocks& m = model_.element_mass(element);
      const ElementVector g2e = spin * (spin * element_e);
      const NodalMatrix inertia = omega * omega * nodal_matrix(g2e) * m;
      force += Eigen::Map<const ElementVector>(inertia.data());
      if (jacobian) {
        stiffness.noalias() += omega * damping * spin;
        stiffness.noalias() += omega * omega * expand_blocks(m) * spin * spin;
      }
    }
    residual.segment<kElementCoordinates>(Mesh::element_offset(element)) += force;
    if (jacobian) scatter(element, stiffness, *jacobian);
  }

  residual.noalias() -= factor * model_.loads().constant_force();
  Eigen::VectorXd external = Eigen::VectorXd::Zero(e.size());
  const ElementJacobianSink sink = [&](int element, const ElementMatrix& block) {
    scatter(element, -block, *jacobian);
  };
  model_.loads().add_configuration_dependent(e, factor, external, jacobian ? &sink : nullptr);
  residual -= external;
}

}  // namespace ancfit

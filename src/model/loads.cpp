#include "ancfit/model/loads.hpp"

#include <algorithm>

#include "ancfit/fem/quadrature.hpp"

namespace ancfit {
namespace {

Eigen::Vector3d to_vector(const Vec3& v) { return {v[0], v[1], v[2]}; }

Eigen::Matrix3d cross_matrix(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

}  // namespace

ExternalLoads::ExternalLoads(const Case& c, const Mesh& mesh, const AnnulusSection& section)
    : mesh_(mesh), constant_(Eigen::VectorXd::Zero(mesh.num_coordinates())) {
  const double g = c.environment.gravity, rho_w = c.environment.water_density;
  const double length = mesh.length(), waterline = c.environment.length_in_air;
  // A waterline at or below the bottom: a pipe entirely in air.
  const double submerged_length = std::max(0.0, length - waterline);
  const Eigen::Vector3d down(0.0, 0.0, 1.0);

  const double pipe_weight_per_length = c.pipe.density * section.area() * g;
  const double bore_weight_per_length = c.pipe.flooded ? rho_w * section.inner_area() * g : 0.0;
  const double buoyancy_per_length = rho_w * section.outer_area() * g;
  add_distributed(pipe_weight_per_length * down, 0.0, length);
  if (submerged_length > 0.0) add_distributed((bore_weight_per_length - buoyancy_per_length) * down, waterline, length);

  dry_weight_ = pipe_weight_per_length * length;
  submerged_weight_ = dry_weight_ + (bore_weight_per_length - buoyancy_per_length) * submerged_length;
  const double basis = c.bottom_reaction.basis == WeightBasis::DryWeight ? dry_weight_ : submerged_weight_;
  bottom_reaction_ = c.bottom_reaction.nr_percent / 100.0 * basis;
  add_point(-bottom_reaction_ * down, length);

  for (const LoadSpec& load : c.loads) {
    if (load.kind == LoadKind::Distributed) {
      add_distributed(to_vector(load.force), load.s_from, load.s_to);
    } else {
      add_point(to_vector(load.force), load.s);
      const Eigen::Vector3d moment = to_vector(load.moment);
      if (moment.squaredNorm() > 0.0) {
        const auto [element, xi] = mesh.locate(load.s);
        moments_.push_back({element, xi, moment});
      }
    }
  }
}

void ExternalLoads::add_distributed(const Eigen::Vector3d& force_per_length, double s_from, double s_to) {
  for (int element = 0; element < mesh_.num_elements(); ++element) {
    const double h = mesh_.element_length(element), element_start = mesh_.node_s(element);
    const double start = std::max(s_from, element_start);
    const double end = std::min(s_to, mesh_.node_s(element + 1));
    if (end <= start) continue;
    // Shape functions are cubic in xi: 2 Gauss points on the overlap are exact.
    for (const auto& q : gauss_legendre(2, start, end)) {
      const ShapeValues n = shape_values((q.x - element_start) / h, 0.0, 0.0, h);
      for (int k = 0; k < kElementBlocks; ++k)
        constant_.segment<3>(Mesh::element_offset(element) + 3 * k) += q.weight * n(k) * force_per_length;
    }
  }
}

void ExternalLoads::add_point(const Eigen::Vector3d& force, double s) {
  const auto [element, xi] = mesh_.locate(s);
  const ShapeValues n = shape_values(xi, 0.0, 0.0, mesh_.element_length(element));
  for (int k = 0; k < kElementBlocks; ++k) constant_.segment<3>(Mesh::element_offset(element) + 3 * k) += n(k) * force;
}

void ExternalLoads::add_configuration_dependent(const Eigen::VectorXd& e, double factor, Eigen::VectorXd& force,
                                                const ElementJacobianSink* jacobian) const {
  for (const PointMoment& m : moments_) {
    const ShapeGradients nd = shape_gradients(m.xi, 0.0, 0.0, mesh_.element_length(m.element));
    const ElementVector element_e = e.segment<kElementCoordinates>(Mesh::element_offset(m.element));
    const Eigen::Matrix3d gradients = nodal_matrix(element_e) * nd;  // [r_x r_y r_z]
    const Eigen::Matrix3d half_cross = 0.5 * factor * cross_matrix(m.moment);
    // Q_k = sum_i Nd(k, i) (1/2 M x g_i)
    const NodalMatrix q = half_cross * gradients * nd.transpose();
    force.segment<kElementCoordinates>(Mesh::element_offset(m.element)) += Eigen::Map<const ElementVector>(q.data());
    if (jacobian) {
      const Eigen::Matrix<double, kElementBlocks, kElementBlocks> nn = nd * nd.transpose();
      ElementMatrix block;
      for (int k = 0; k < kElementBlocks; ++k)
        for (int l = 0; l < kElementBlocks; ++l) block.block<3, 3>(3 * k, 3 * l) = nn(k, l) * half_cross;
      (*jacobian)(m.element, block);
    }
  }
}

}  // namespace ancfit

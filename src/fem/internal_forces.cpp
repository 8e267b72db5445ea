#include "ancfit/fem/internal_forces.hpp"

#include <array>

#include "ancfit/fem/quadrature.hpp"

namespace ancfit {
namespace {

using Matrix3 = Eigen::Matrix3d;

// Voigt component -> tensor index pair.
constexpr int kPair[6][2] = {{0, 0}, {1, 1}, {2, 2}, {1, 2}, {0, 2}, {0, 1}};
// The beam components integrated over the volume: xx, xz, xy.
constexpr std::array<int, 3> kBeamComponents = {0, 4, 5};
constexpr std::array<int, 6> kAllComponents = {0, 1, 2, 3, 4, 5};

template <int Rows>
using Operator = Eigen::Matrix<double, Rows, kElementCoordinates>;
template <int Rows>
using VectorR = Eigen::Matrix<double, Rows, 1>;
template <int Rows>
using MatrixR = Eigen::Matrix<double, Rows, Rows>;

// B = dE/de for the selected Voigt components, from D = [r_x r_y r_z].
// The same function with Ddot in place of D gives d(B edot)/de.
template <int Rows>
Operator<Rows> strain_operator(const ShapeGradients& nd, const Matrix3& d,
                               const std::array<int, Rows>& components) {
  Operator<Rows> b;
  for (int row = 0; row < Rows; ++row) {
    const int i = kPair[components[row]][0], j = kPair[components[row]][1];
    for (int k = 0; k < kElementBlocks; ++k) {
      if (i == j)
        b.template block<1, 3>(row, 3 * k) = nd(k, i) * d.col(i).transpose();
      else
        b.template block<1, 3>(row, 3 * k) =
            (nd(k, i) * d.col(j) + nd(k, j) * d.col(i)).transpose();
    }
  }
  return b;
}

template <int Rows>
VectorR<Rows> green_strain(const Matrix3& d, const std::array<int, Rows>& components) {
  VectorR<Rows> strain;
  for (int row = 0; row < Rows; ++row) {
    const int i = kPair[components[row]][0], j = kPair[components[row]][1];
    strain(row) = i == j ? 0.5 * (d.col(i).squaredNorm() - 1.0) : d.col(i).dot(d.col(j));
  }
  return strain;
}

template <int Rows>
Matrix3 stress_tensor(const VectorR<Rows>& stress, const std::array<int, Rows>& components) {
  Matrix3 s = Matrix3::Zero();
  for (int row = 0; row < Rows; ++row) {
    const int i = kPair[components[row]][0], j = kPair[components[row]][1];
    s(i, j) += stress(row);
    if (i != j) s(j, i) += stress(row);
  }
  return s;
}

struct Accumulator {
  NodalMatrix force = NodalMatrix::Zero();
  Eigen::Matrix<double, kElementBlocks, kElementBlocks> geometric =
      Eigen::Matrix<double, kElementBlocks, kElementBlocks>::Zero();
  ElementMatrix material = ElementMatrix::Zero();
  ElementMatrix damping = ElementMatrix::Zero();
};

// One quadrature point: elastic stress/tangent given, viscous stress from the
// strain rate B edot.  Q += w B^T S is accumulated as w D S Nd^T.
template <int Rows>
void accumulate_point(const ShapeGradients& nd, const Matrix3& d, const Matrix3* d_rate,
                      const std::array<int, Rows>& components, const VectorR<Rows>& elastic_stress,
                      const MatrixR<Rows>& elastic_tangent, const MatrixR<Rows>* viscous,
                      const ElementVector* edot, double weight, bool want_jacobians,
                      Accumulator& acc) {
  const Operator<Rows> b = strain_operator<Rows>(nd, d, components);
  VectorR<Rows> stress = elastic_stress;
  if (viscous && edot) stress.noalias() += *viscous * (b * *edot);
  const Matrix3 s = stress_tensor<Rows>(stress, components);
  acc.force.noalias() += weight * (d * s * nd.transpose());
  if (!want_jacobians) return;
  acc.geometric.noalias() += weight * (nd * s * nd.transpose());
  acc.material.noalias() += b.transpose() * ((weight * elastic_tangent) * b);
  if (viscous) {
    const Operator<Rows> weighted_viscous_b = (weight * *viscous) * b;
    acc.damping.noalias() += b.transpose() * weighted_viscous_b;
    if (d_rate) {
      const Operator<Rows> b_rate = strain_operator<Rows>(nd, *d_rate, components);
      acc.material.noalias() += b.transpose() * ((weight * *viscous) * b_rate);
    }
  }
}

// Embeds the 3 beam components into a 6-vector / 6x6 matrix.
Vector6 embed_beam(const VectorR<3>& beam) {
  Vector6 full = Vector6::Zero();
  for (int row = 0; row < 3; ++row) full(kBeamComponents[row]) = beam(row);
  return full;
}
Matrix6 embed_beam(const MatrixR<3>& beam) {
  Matrix6 full = Matrix6::Zero();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) full(kBeamComponents[r], kBeamComponents[c]) = beam(r, c);
  return full;
}

}  // namespace

ViscousLaw make_viscous_law(const SmallStrainModuli& moduli, double gamma_d, double gamma_s,
                            double gamma_b) {
  ViscousLaw law;
  // S_visc = 2 mu gamma_d dev(Edot) + K gamma_s tr(Edot) I
  law.full = isotropic_voigt_matrix(moduli.bulk * gamma_s - 2.0 / 3.0 * moduli.shear * gamma_d,
                                    moduli.shear * gamma_d);
  law.beam_normal = moduli.youngs * gamma_b;
  law.beam_shear = moduli.shear * gamma_d;
  return law;
}

ElementInternalForces::ElementInternalForces(double length, const AnnulusSection& section,
                                             const MaterialLaw& material,
                                             const ViscousLaw& viscous,
                                             const ElementQuadratureOptions& options)
    : material_(material),
      viscous_(viscous),
      locking_cure_(options.locking_cure),
      beam_normal_modulus_(material.moduli().youngs),
      beam_shear_modulus_(material.moduli().shear) {
  for (const auto& axial : gauss_legendre(options.axial_points, 0.0, 1.0)) {
    const double axial_weight = axial.weight * length;
    for (const auto& p : section.points())
      volume_points_.push_back(
          {shape_gradients(axial.x, p.y, p.z, length), axial_weight * p.weight});
    centreline_points_.push_back(
        {shape_gradients(axial.x, 0.0, 0.0, length), axial_weight * section.area()});
  }
}

void ElementInternalForces::add(const ElementVector& e, const ElementVector* edot,
                                ElementVector& force, ElementMatrix* stiffness,
                                ElementMatrix* damping) const {
  const auto nodal = nodal_matrix(e);
  const bool want_jacobians = stiffness || damping;
  const bool viscous_on = edot && viscous_.active();
  const ElementVector* rate = viscous_on ? edot : nullptr;
  Accumulator acc;

  const MatrixR<3> beam_elastic =
      Eigen::Vector3d(beam_normal_modulus_, beam_shear_modulus_, beam_shear_modulus_).asDiagonal();
  const MatrixR<3> beam_viscous =
      Eigen::Vector3d(viscous_.beam_normal, viscous_.beam_shear, viscous_.beam_shear).asDiagonal();
  const MatrixR<6> centre_viscous = viscous_.full - embed_beam(beam_viscous);

  auto velocity_gradient = [&](const ShapeGradients& nd) -> Matrix3 {
    return nodal_matrix(*edot) * nd;
  };

  if (locking_cure_) {
    for (const Point& p : volume_points_) {
      const Matrix3 d = nodal * p.gradients;
      const VectorR<3> strain = green_strain<3>(d, kBeamComponents);
      Matrix3 d_rate;
      if (rate && want_jacobians) d_rate = velocity_gradient(p.gradients);
      accumulate_point<3>(p.gradients, d, rate && want_jacobians ? &d_rate : nullptr,
                          kBeamComponents, beam_elastic * strain, beam_elastic,
                          rate ? &beam_viscous : nullptr, rate, p.weight, want_jacobians, acc);
    }
    for (const Point& p : centreline_points_) {
      const Matrix3 d = nodal * p.gradients;
      const Vector6 strain = green_strain<6>(d, kAllComponents);
      Vector6 stress;
      Matrix6 tangent;
      material_.stress(strain, stress, want_jacobians ? &tangent : nullptr);
      const VectorR<3> beam_strain = green_strain<3>(d, kBeamComponents);
      stress -= embed_beam(VectorR<3>(beam_elastic * beam_strain));
      if (want_jacobians) tangent -= embed_beam(beam_elastic);
      Matrix3 d_rate;
      if (rate && want_jacobians) d_rate = velocity_gradient(p.gradients);
      accumulate_point<6>(p.gradients, d, rate && want_jacobians ? &d_rate : nullptr,
                          kAllComponents, stress, tangent, rate ? &centre_viscous : nullptr, rate,
                          p.weight, want_jacobians, acc);
    }
  } else {
    for (const Point& p : volume_points_) {
      const Matrix3 d = nodal * p.gradients;
      const Vector6 strain = green_strain<6>(d, kAllComponents);
      Vector6 stress;
      Matrix6 tangent;
      material_.stress(strain, stress, want_jacobians ? &tangent : nullptr);
      Matrix3 d_rate;
      if (rate && want_jacobians) d_rate = velocity_gradient(p.gradients);
      accumulate_point<6>(p.gradients, d, rate && want_jacobians ? &d_rate : nullptr,
                          kAllComponents, stress, tangent, rate ? &viscous_.full : nullptr, rate,
                          p.weight, want_jacobians, acc);
    }
  }

  force += Eigen::Map<const ElementVector>(acc.force.data());
  if (stiffness) *stiffness += acc.material + expand_blocks(acc.geometric);
  if (damping) *damping += acc.damping;
}

double ElementInternalForces::strain_energy(const ElementVector& e) const {
  const auto nodal = nodal_matrix(e);
  double energy = 0.0;
  auto beam_energy = [&](const Matrix3& d) {
    const VectorR<3> strain = green_strain<3>(d, kBeamComponents);
    return 0.5 * (beam_normal_modulus_ * strain(0) * strain(0) +
                  beam_shear_modulus_ * (strain(1) * strain(1) + strain(2) * strain(2)));
  };
  if (locking_cure_) {
    for (const Point& p : volume_points_) energy += p.weight * beam_energy(nodal * p.gradients);
    for (const Point& p : centreline_points_) {
      const Matrix3 d = nodal * p.gradients;
      energy += p.weight * (material_.energy(green_strain<6>(d, kAllComponents)) - beam_energy(d));
    }
  } else {
    for (const Point& p : volume_points_)
      energy += p.weight * material_.energy(green_strain<6>(nodal * p.gradients, kAllComponents));
  }
  return energy;
}

}  // namespace ancfit

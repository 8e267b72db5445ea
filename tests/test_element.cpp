// The element in isolation: mass matrix, generalized gravity, Jacobians
// against central differences, rigid motion.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <random>

#include "ancfit/general/random.hpp"
#include "ancfit/fem/element.hpp"
#include "ancfit/fem/internal_forces.hpp"
#include "ancfit/model/mesh.hpp"
#include "ancfit/fem/quadrature.hpp"
#include "support.hpp"

using namespace ancfit;

namespace {

// Both element formulations, with the locking cure on and off.
const std::vector<std::pair<bool, ElementFormulation>> kVariants = {{true, ElementFormulation::ElasticLine},
                                                                    {false, ElementFormulation::ElasticLine},
                                                                    {true, ElementFormulation::Continuum},
                                                                    {false, ElementFormulation::Continuum}};

ElementVector reference_element(double length) {
  Mesh mesh(length, 1, 0.0);
  return mesh.reference_coordinates();
}

// A reference element moved, turned and strained by a few per cent.
ElementVector deformed_element(double length, unsigned seed, double amplitude = 0.03) {
  ancfit::SplitMix64 draws(seed);
  ElementVector e = reference_element(length);
  for (int i = 0; i < kElementCoordinates; ++i)
    e(i) += amplitude * (2.0 * draws.uniform() - 1.0) * (i % 12 < 3 ? length : 1.0);
  return e;
}

ElementVector random_rate(unsigned seed) {
  ancfit::SplitMix64 draws(seed);
  ElementVector v;
  for (int i = 0; i < kElementCoordinates; ++i) v(i) = (2.0 * draws.uniform() - 1.0);
  return v;
}

struct LawCase {
  std::unique_ptr<MaterialLaw> law;
  const char* name;
};

std::vector<LawCase> all_laws() {
  std::vector<LawCase> laws;
  laws.push_back({make_hookean(0.64e9, 0.46), "hookean"});
  const SmallStrainModuli m = moduli_from_youngs_poisson(0.64e9, 0.46);
  laws.push_back({make_mooney_rivlin(m.shear / 2.0, 0.0, m.bulk), "neo-hookean"});
  laws.push_back({make_mooney_rivlin(0.35 * m.shear, 0.15 * m.shear, 50.0 * m.shear), "mooney-rivlin"});
  return laws;
}

double relative_error(const ElementMatrix& a, const ElementMatrix& b) { return (a - b).norm() / b.norm(); }

}  // namespace

TEST_CASE("gauss-legendre rules integrate polynomials of degree 2n-1 exactly", "[quadrature]") {
  for (int n = 1; n <= 8; ++n) {
    double integral = 0.0;
    for (const auto& q : gauss_legendre(n, 0.0, 2.0)) integral += q.weight * std::pow(q.x, 2 * n - 1);
    CHECK(integral == Approx(std::pow(2.0, 2 * n) / (2 * n)).epsilon(1e-13));
  }
}

TEST_CASE("annulus quadrature gives the closed-form area and second moment", "[quadrature]") {
  const AnnulusSection section(0.01905, 0.01588, 2, 8);
  double area = 0.0, iy = 0.0, iz = 0.0, iyz = 0.0;
  for (const auto& p : section.points()) {
    area += p.weight;
    iy += p.weight * p.y * p.y;
    iz += p.weight * p.z * p.z;
    iyz += p.weight * p.y * p.z;
  }
  const double pi = std::numbers::pi;
  CHECK(area == Approx(pi / 4 * (0.01905 * 0.01905 - 0.01588 * 0.01588)).epsilon(1e-14));
  const double i_exact = pi / 64 * (std::pow(0.01905, 4) - std::pow(0.01588, 4));
  CHECK(iy == Approx(i_exact).epsilon(1e-13));
  CHECK(iz == Approx(i_exact).epsilon(1e-13));
  CHECK(std::abs(iyz) < 1e-12 * i_exact);
}

TEST_CASE("mass matrix matches the closed form", "[element][mass]") {
  const double length = 0.7, density = 2160.0, area = 1.3e-4, inertia = 2.1e-9;
  const auto m = element_mass_blocks(length, density, area, inertia, 0.0);
  // Hermite beam entries (rho A l x 13/35, 11 l/210, 9/70, ...) and the
  // linear-gradient entries rho I l / 3, rho I l / 6.
  const double ral = density * area * length, ril = density * inertia * length;
  CHECK(m(0, 0) == Approx(13.0 / 35.0 * ral).epsilon(1e-13));
  CHECK(m(0, 1) == Approx(11.0 / 210.0 * length * ral).epsilon(1e-13));
  CHECK(m(0, 4) == Approx(9.0 / 70.0 * ral).epsilon(1e-13));
  CHECK(m(1, 1) == Approx(length * length / 105.0 * ral).epsilon(1e-13));
  CHECK(m(2, 2) == Approx(ril / 3.0).epsilon(1e-13));
  CHECK(m(2, 6) == Approx(ril / 6.0).epsilon(1e-13));
  CHECK(m(3, 7) == Approx(ril / 6.0).epsilon(1e-13));
  CHECK(std::abs(m(0, 2)) < 1e-15 * ral);
  // Total mass: a rigid translation t has kinetic form t^T M t = rho A l |t|^2.
  Eigen::Matrix<double, 8, 1> translation;
  translation << 1, 0, 0, 0, 1, 0, 0, 0;
  CHECK(translation.dot(m * translation) == Approx(ral).epsilon(1e-13));
  // Spin about the axis at unit rate: r_y, r_z turn, kinetic form = rho J l.
  const ElementMatrix full = expand_blocks(m);
  ElementVector e = reference_element(length);
  const ElementVector rate = spin_operator(e);
  CHECK(rate.dot(full * rate) == Approx(density * 2.0 * inertia * length).epsilon(1e-13));
}

TEST_CASE("generalized gravity of the element is the Hermite load vector", "[element][loads]") {
  ancfit::Case c = test::bare_pipe(1);
  c.environment.gravity = 9.81;
  const Model model(c);
  const double w = c.pipe.density * test::area(c) * 9.81, l = c.pipe.length;
  const Eigen::VectorXd& q = model.loads().constant_force();
  CHECK(q(2) == Approx(w * l / 2).epsilon(1e-13));         // r1_z
  CHECK(q(5) == Approx(w * l * l / 12).epsilon(1e-13));    // r1_x (z)
  CHECK(q(14) == Approx(w * l / 2).epsilon(1e-13));        // r2_z
  CHECK(q(17) == Approx(-w * l * l / 12).epsilon(1e-13));  // r2_x (z)
  CHECK(q.segment<3>(6).norm() == 0.0);                    // no force on r_y
}

TEST_CASE("elastic force is the gradient of the strain energy", "[element][jacobian]") {
  const double length = 0.2;
  const AnnulusSection section(0.01905, 0.01588, 2, 8);
  for (const auto& law : all_laws()) {
    for (auto [cure, element] : kVariants) {
      const ElementInternalForces forces(length, section, *law.law, ViscousLaw{}, {5, cure, element});
      const ElementVector e = deformed_element(length, 7);
      ElementVector q = ElementVector::Zero();
      forces.add(e, nullptr, q, nullptr, nullptr);
      ElementVector numeric;
      for (int i = 0; i < kElementCoordinates; ++i) {
        const double h = 1e-6 * (i % 12 < 3 ? length : 1.0);
        ElementVector plus = e, minus = e;
        plus(i) += h;
        minus(i) -= h;
        numeric(i) = (forces.strain_energy(plus) - forces.strain_energy(minus)) / (2 * h);
      }
      INFO(law.name << " cure " << cure << " " << to_string(element));
      CHECK((q - numeric).norm() / q.norm() < 3e-9);  // measured 2.5e-10 (was 1e-6; ~eps/h, round-off)
    }
  }
}

TEST_CASE("stiffness and damping Jacobians match central differences", "[element][jacobian]") {
  const double length = 0.2;
  const AnnulusSection section(0.01905, 0.01588, 2, 8);
  for (const auto& law : all_laws()) {
    const ViscousLaw viscous = make_viscous_law(law.law->moduli(), 0.004, 0.007, 0.005);
    for (auto [cure, element] : kVariants) {
      const ElementInternalForces forces(length, section, *law.law, viscous, {5, cure, element});
      const ElementVector e = deformed_element(length, 11);
      const ElementVector rate = random_rate(3);
      ElementVector q = ElementVector::Zero();
      ElementMatrix stiffness = ElementMatrix::Zero(), damping = ElementMatrix::Zero();
      forces.add(e, &rate, q, &stiffness, &damping);
      ElementMatrix numeric_stiffness, numeric_damping;
      for (int i = 0; i < kElementCoordinates; ++i) {
        const double h = 1e-6 * (i % 12 < 3 ? length : 1.0);
        ElementVector plus = e, minus = e, q_plus = ElementVector::Zero(), q_minus = ElementVector::Zero();
        plus(i) += h;
        minus(i) -= h;
        forces.add(plus, &rate, q_plus, nullptr, nullptr);
        forces.add(minus, &rate, q_minus, nullptr, nullptr);
        numeric_stiffness.col(i) = (q_plus - q_minus) / (2 * h);
        ElementVector rate_plus = rate, rate_minus = rate;
        rate_plus(i) += 1e-3;
        rate_minus(i) -= 1e-3;
        q_plus.setZero();
        q_minus.setZero();
        forces.add(e, &rate_plus, q_plus, nullptr, nullptr);
        forces.add(e, &rate_minus, q_minus, nullptr, nullptr);
        numeric_damping.col(i) = (q_plus - q_minus) / 2e-3;
      }
      INFO(law.name << " cure " << cure << " " << to_string(element) << ": stiffness error "
                    << relative_error(stiffness, numeric_stiffness) << ", damping error "
                    << relative_error(damping, numeric_damping));
      // Measured 1.1e-10 and 8.9e-13 (each was 1e-6; the round-off of the differences).
      CHECK(relative_error(stiffness, numeric_stiffness) < 2e-9);
      CHECK(relative_error(damping, numeric_damping) < 1e-11);
    }
  }
}

TEST_CASE("rigid motion gives zero elastic and viscous force", "[element][rigid]") {
  const double length = 0.2;
  const AnnulusSection section(0.01905, 0.01588, 2, 8);
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  const Eigen::Vector3d translation(0.4, -1.2, 2.5), angular_velocity(0.7, -0.2, 1.9);
  const ElementVector reference = reference_element(length);
  ElementVector moved, rate;
  for (int k = 0; k < kElementBlocks; ++k) {
    const Eigen::Vector3d v = reference.segment<3>(3 * k);
    const bool position = k % 4 == 0;
    moved.segment<3>(3 * k) = rotation * v + (position ? translation : Eigen::Vector3d::Zero());
    // Velocity of a rigid motion: omega x (R v) for gradients, plus a
    // translation rate for positions.
    rate.segment<3>(3 * k) = angular_velocity.cross(Eigen::Vector3d(rotation * v)) +
                             (position ? Eigen::Vector3d(0.1, 0.2, -0.3) : Eigen::Vector3d::Zero());
  }
  for (const auto& law : all_laws()) {
    const ViscousLaw viscous = make_viscous_law(law.law->moduli(), 0.01, 0.01, 0.01);
    for (auto [cure, element] : kVariants) {
      const ElementInternalForces forces(length, section, *law.law, viscous, {5, cure, element});
      ElementVector q = ElementVector::Zero();
      forces.add(moved, &rate, q, nullptr, nullptr);
      // Round-off scale: the force of a unit strain, E A (a non-objective
      // strain measure would give forces of order E A for this rotation).
      const double scale = law.law->moduli().youngs * section.area();
      INFO(law.name << " cure " << cure << " " << to_string(element) << ": |Q| = " << q.norm() << " N");
      CHECK(q.norm() < 1e-13 * scale);
    }
  }
}

TEST_CASE("closed-form section sums equal the point-by-point sums", "[element][jacobian]") {
  // The same discrete model two ways (BeamMoments): force, stiffness,
  // damping and energy agree to round-off.  Measured below 1e-15.
  const double length = 0.2;
  const AnnulusSection section(0.01905, 0.01588, 2, 8);
  for (const auto& law : all_laws()) {
    const ViscousLaw viscous = make_viscous_law(law.law->moduli(), 0.004, 0.007, 0.005);
    for (ElementFormulation element : {ElementFormulation::ElasticLine, ElementFormulation::Continuum}) {
      ElementQuadratureOptions closed{5, true, element};
      ElementQuadratureOptions points = closed;
      points.closed_form_section = false;
      const ElementInternalForces a(length, section, *law.law, viscous, closed);
      const ElementInternalForces b(length, section, *law.law, viscous, points);
      const ElementVector e = deformed_element(length, 5, 0.2);
      const ElementVector rate = random_rate(9);
      ElementVector qa = ElementVector::Zero(), qb = ElementVector::Zero();
      ElementMatrix ka = ElementMatrix::Zero(), kb = ElementMatrix::Zero();
      ElementMatrix ca = ElementMatrix::Zero(), cb = ElementMatrix::Zero();
      a.add(e, &rate, qa, &ka, &ca);
      b.add(e, &rate, qb, &kb, &cb);
      INFO(law.name << " " << to_string(element) << ": force " << (qa - qb).norm() / qb.norm() << ", stiffness "
                    << relative_error(ka, kb) << ", damping " << relative_error(ca, cb));
      // Measured below 1e-15 (the constant tensors, 2026-12-15).
      CHECK((qa - qb).norm() < 1e-14 * qb.norm());
      CHECK(relative_error(ka, kb) < 1e-14);
      CHECK(relative_error(ca, cb) < 1e-14);
      CHECK(a.strain_energy(e) == Approx(b.strain_energy(e)).epsilon(1e-14));
    }
  }
}

TEST_CASE("one ring of section points: the closed form still equals the point-by-point sums", "[element][jacobian]") {
  // radial_points = 1 puts every point at one radius: 1, y^2 and z^2 are
  // dependent there and the moment matrix singular (it threw, exit 4; then
  // it fell back to the points).  The beam tensor needs no factor of it.
  const double length = 0.2;
  const AnnulusSection ring(0.01905, 0.01588, 1, 8);
  const auto law = make_hookean(0.64e9, 0.46);
  ElementQuadratureOptions closed{5, true, ElementFormulation::ElasticLine};
  ElementQuadratureOptions points = closed;
  points.closed_form_section = false;
  const ElementInternalForces a(length, ring, *law, ViscousLaw{}, closed);
  const ElementInternalForces b(length, ring, *law, ViscousLaw{}, points);
  const ElementVector e = deformed_element(length, 5, 0.2);
  ElementVector qa = ElementVector::Zero(), qb = ElementVector::Zero();
  ElementMatrix ka = ElementMatrix::Zero(), kb = ElementMatrix::Zero();
  a.add(e, nullptr, qa, &ka, nullptr);
  b.add(e, nullptr, qb, &kb, nullptr);
  INFO("force " << (qa - qb).norm() / qb.norm() << ", stiffness " << relative_error(ka, kb));
  CHECK((qa - qb).norm() < 1e-14 * qb.norm());  // measured 4.5e-16
  CHECK(relative_error(ka, kb) < 1e-14);        // measured 3.2e-16
}

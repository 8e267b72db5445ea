// Elastic and viscous (Kelvin–Voigt) generalized forces of one element, with
// their exact Jacobians, free of Poisson and volumetric locking.
//
// The continuum force is Q = integral B(e)^T S dV, B = dE/de (Voigt), with a
// Green strain E in the material axes of the straight reference element:
// E = (D^T D - I)/2 of D = [r_x r_y r_z] in the thesis' continuum element,
// or the elastic-line interpolation of the same 24 coordinates (default:
// curvature from r_xx, transverse and shear strains tied at the nodes;
// docs/element.md).  The 24-DOF element cannot let r_y, r_z vary
// across the section, so a plain 3D law is too stiff in bending by
// (lambda + 2 mu)/E.  The cure (docs/locking.md): the strain energy is split as
//   integral_V W_beam(E) dV + integral_L A [W(E_c) - W_beam(E_c)] dx,
// W_beam = E_Y/2 E_xx^2 + mu/2 (gamma_xy^2 + gamma_xz^2) Poisson-free, E_c the
// strain on the centreline: the variation of the strain across the section
// (bending, torsion) sees Young's modulus and the shear modulus, the mean state
// the full finite-strain law with all its couplings.  The viscous law is split
// the same way.  With `locking_cure = false` the whole law is integrated over
// the volume (the locked element, for comparison).
#pragma once

#include <memory>
#include <vector>

#include "ancfit/fem/element.hpp"
#include "ancfit/fem/element_formulation.hpp"
#include "ancfit/fem/material.hpp"
#include "ancfit/fem/section.hpp"

namespace ancfit {

// Linear viscous law S_visc = D_visc Edot (Voigt), and its Poisson-free beam
// part: (normal, shear) coefficients used for the variation across the section.
struct ViscousLaw {
  Matrix6 full = Matrix6::Zero();
  double beam_normal = 0.0;  // E_Y gamma_b
  double beam_shear = 0.0;   // mu gamma_d
  bool active() const { return beam_normal != 0.0 || beam_shear != 0.0 || full.any(); }
};

// The law for the small-strain moduli and dissipation factors gamma_d
// (deviatoric), gamma_s (volumetric), gamma_b (bending).
ViscousLaw make_viscous_law(const SmallStrainModuli& moduli, double gamma_d, double gamma_s, double gamma_b);

struct ElementQuadratureOptions {
  int axial_points = 5;
  bool locking_cure = true;
  ElementFormulation formulation = ElementFormulation::ElasticLine;  // case.hpp
  // With the locking cure: the beam part's section sums as moment matrices of
  // the strain monomials, gathered over the element into one constant
  // tensor (the same discrete model as summing the section points one by
  // one, to round-off; false: point by point, the reference of the tests
  // and of tools/bench/bench_element_kernel).
  bool closed_form_section = true;
};

class ElementInternalForces {
 public:
  ElementInternalForces(double length, const AnnulusSection& section, const MaterialLaw& material,
                        const ViscousLaw& viscous, const ElementQuadratureOptions& options);
  ~ElementInternalForces();
  ElementInternalForces(const ElementInternalForces&) = delete;
  ElementInternalForces& operator=(const ElementInternalForces&) = delete;

  // Adds the internal force at coordinates e and velocities edot (may be
  // null: no viscous force) to Q, dQ/de to *stiffness and dQ/dedot to
  // *damping when those are not null.
  void add(const ElementVector& e, const ElementVector* edot, ElementVector& force, ElementMatrix* stiffness,
           ElementMatrix* damping) const;

  // Elastic strain energy at e (for tests: Q is its gradient).
  double strain_energy(const ElementVector& e) const;

  double length() const { return length_; }  // reference element length, m

  // The strain interpolation, in internal_forces.cpp: each component at each
  // axial station is a quadratic form of the nodal vectors, a polynomial in
  // the section coordinates.
  struct Component;
  struct Station;
  struct SectionPoint;
  struct BeamMoments;
  struct BeamTensor;

 private:
  void build_beam_tensor(const ViscousLaw& viscous);

  double length_;
  const MaterialLaw& material_;
  ViscousLaw viscous_;
  bool locking_cure_;
  bool closed_form_section_;
  double beam_normal_modulus_, beam_shear_modulus_;
  double area_;
  std::vector<Station> stations_;
  std::vector<SectionPoint> section_points_;
  std::unique_ptr<BeamTensor> beam_tensor_;  // with the cure, in closed form
};

}  // namespace ancfit

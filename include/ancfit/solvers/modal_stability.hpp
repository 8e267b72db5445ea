// Linear stability of a relative equilibrium by its eigenvalues
// (docs/model-notes.md, "Stability by eigenvalues").
//
// In the frame that turns with the material, e = Phi(omega t) q, the
// equations of motion are autonomous (the section and the material are
// axisymmetric), and the relative equilibrium q* is a fixed point.  Small
// motions u about it obey
//   M u'' + (C + 2 omega M G) u' + J u = 0,
// with J = dR/de the steady solver's own Jacobian (K + omega C G + omega^2 M
// G^2), C = dF/dedot at edot = omega G q* (internal damping and
// hydrodynamics) and M the mass with the water's added mass, all on the free
// coordinates.  The state is stable when every root lambda of
// det(lambda^2 M + lambda D + J) = 0 has a negative real part.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <string>
#include <vector>

namespace ancfit {

class Model;

struct ModalStabilityOptions {
  // Up to this many free coordinates n, every root is computed (a dense
  // 2n x 2n eigenvalue solve, LAPACK dgeev: about 3 s at n = 712, 40 s at
  // 1424 on one core).  Above it, the `slowest_roots` roots of smallest
  // modulus by shift-invert Arnoldi (Spectra) on the banded LU of J: every
  // root inside the disc |lambda| <= ModalStability::coverage.
  int max_dense_coordinates = 800;
  // Above it: this many slowest roots; 0: as many as reach 1.1 |omega| (the
  // modes that internal damping can whirl lie below the spin), from 40 and
  // at most max_slowest_roots and a quarter of the 2 n roots.
  int slowest_roots = 0;
  int max_slowest_roots = 500;
  int reported = 6;  // rightmost eigenvalues kept in the result
  // |Re lambda| <= relative_tolerance |lambda| counts as on the axis: the
  // dense solve resolves real parts to about 1e-12 |lambda| (measured on an
  // undamped spinning pipe, whose roots are exactly imaginary).
  double relative_tolerance = 1e-9;
};

struct ModalStability {
  bool computed = false;
  std::string reason;  // when not computed: why
  // "unstable" (a root with Re > 0), else "stable" or "marginal" (a root on
  // the axis) when the roots computed are all of them or reach the spin
  // |omega|, else "undetermined" (stable as far as computed).
  std::string verdict;
  bool covers_spin = false;  // every root with |lambda| <= |omega| computed
  bool all_roots = false;    // true: every root (dense); false: the slowest ones
  int free_coordinates = 0;
  int roots = 0;                                // roots computed (2 n when all_roots)
  double coverage = 0.0;                        // 1/s, largest |lambda| computed (every root within it is)
  int unstable_eigenvalues = 0;                 // Re lambda above the tolerance (a complex pair counts 2)
  std::vector<std::complex<double>> rightmost;  // 1/s, by real part, largest first
  // The root of smallest modulus, 1/s: a real one near 0 says a fold of the
  // path (J singular) is near.
  std::complex<double> slowest;
  // Largest backward error of the reported eigenpairs (dense: the six
  // rightmost; Arnoldi: all of its roots),
  // |P(lambda) u| / ((|lambda|^2 |M| + |lambda| |D| + |J|) |u|), P the pencil.
  double backward_error = 0.0;
};

// M, D = C + 2 omega M G and J of the linearized motion about `steady`,
// dense, free x free (the pencil P(lambda) = lambda^2 M + lambda D + J).
struct LinearizedMotion {
  Eigen::MatrixXd mass, damping, stiffness;
};
LinearizedMotion linearize_relative_equilibrium(const Model& model, const Eigen::VectorXd& steady);

// The eigenvalues of the relative equilibrium `steady` (all coordinates, a
// converged steady solution of the model at its full loads).
ModalStability relative_equilibrium_stability(const Model& model, const Eigen::VectorXd& steady,
                                              const ModalStabilityOptions& options = {});

}  // namespace ancfit

#include "ancfit/solvers/modal_stability.hpp"

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <Spectra/GenEigsSolver.h>
#include <algorithm>
#include <cmath>
#include <memory>

#include "ancfit/general/random.hpp"
#include "ancfit/model/assembly.hpp"
#include "ancfit/model/model.hpp"
#include "ancfit/solvers/banded_lu.hpp"

extern "C" {
void dgeev_(const char* jobvl, const char* jobvr, const int* n, double* a, const int* lda, double* wr, double* wi,
            double* vl, const int* ldvl, double* vr, const int* ldvr, double* work, const int* lwork, int* info);
}

namespace ancfit {
namespace {

using Complex = std::complex<double>;

// slowest_roots = 0: the first count, and the margin past the spin to reach.
constexpr int kFirstSlowestRoots = 40;
constexpr double kSpinCoverage = 1.1;

// The linearized motion as sparse matrices on the free coordinates.
struct SparseMotion {
  Eigen::SparseMatrix<double> mass, damping, stiffness;
};

// The spin operator G on the free coordinates: (G q)_{r_y} = q_{r_z},
// (G q)_{r_z} = -q_{r_y}, with the prescribed ones (u = 0 there) dropped.
Eigen::SparseMatrix<double> free_spin_operator(const Constraints& constraints) {
  const int n = constraints.num_free();
  std::vector<Eigen::Triplet<double>> entries;
  for (int row = 0; row < n; ++row) {
    const int full = constraints.free_to_full()[row];
    const int within = full % kCoordinatesPerNode;
    int partner = -1;
    double sign = 0.0;
    if (within >= 6 && within < 9) partner = full + 3, sign = 1.0;
    if (within >= 9) partner = full - 3, sign = -1.0;
    if (partner >= 0 && !constraints.prescribed(partner))
      entries.emplace_back(row, constraints.free_index(partner), sign);
  }
  Eigen::SparseMatrix<double> g(n, n);
  g.setFromTriplets(entries.begin(), entries.end());
  return g;
}

SparseMotion linearize(const Model& model, const Eigen::VectorXd& steady) {
  const double omega = model.omega();
  const Assembler assembler(model);
  Eigen::VectorXd residual;
  SparseMotion motion;
  Eigen::SparseMatrix<double> velocity_matrix;
  assembler.steady(steady, LoadLevel{}, residual, &motion.stiffness);
  // The transient iteration matrix with c_velocity = 1, c_position = 0 is
  // M + C at the relative equilibrium's velocities.  The added mass's
  // dependence on the tangent drops out: the centreline's acceleration is zero.
  const Eigen::VectorXd velocity = omega * spin_operator(steady);
  const Eigen::VectorXd acceleration = omega * spin_operator(velocity);
  assembler.transient(steady, velocity, acceleration, 1.0, 1.0, 0.0, residual, &velocity_matrix);
  assembler.mass(steady, motion.mass);
  const Eigen::SparseMatrix<double> gyroscopic = motion.mass * free_spin_operator(model.constraints());
  motion.damping = velocity_matrix - motion.mass + 2.0 * omega * gyroscopic;
  return motion;
}

// Eigenvalues of a dense real matrix by LAPACK's dgeev (balanced Hessenberg
// QR); `a` is overwritten.
std::vector<Complex> eigenvalues(Eigen::MatrixXd& a) {
  const int n = static_cast<int>(a.rows());
  std::vector<double> wr(n), wi(n);
  int info = 0, lwork = -1, one = 1;
  double query = 0.0, none = 0.0;
  dgeev_("N", "N", &n, a.data(), &n, wr.data(), wi.data(), &none, &one, &none, &one, &query, &lwork, &info);
  lwork = static_cast<int>(query);
  std::vector<double> work(std::max(lwork, 1));
  dgeev_("N", "N", &n, a.data(), &n, wr.data(), wi.data(), &none, &one, &none, &one, work.data(), &lwork, &info);
  if (info != 0) return {};
  std::vector<Complex> values(n);
  for (int i = 0; i < n; ++i) values[i] = Complex(wr[i], wi[i]);
  return values;
}

double pencil_scale(const SparseMotion& motion, Complex lambda) {
  return std::norm(lambda) * motion.mass.norm() + std::abs(lambda) * motion.damping.norm() + motion.stiffness.norm();
}

Eigen::VectorXcd apply_pencil(const SparseMotion& motion, Complex lambda, const Eigen::VectorXcd& u) {
  return (lambda * lambda) * (motion.mass.cast<Complex>() * u) + lambda * (motion.damping.cast<Complex>() * u) +
         motion.stiffness.cast<Complex>() * u;
}

// Backward error of lambda as an eigenvalue of the pencil, from two steps
// of inverse iteration on P(lambda) (P is singular to round-off there).
double backward_error(const SparseMotion& motion, Complex lambda) {
  const Eigen::MatrixXcd pencil = (lambda * lambda) * Eigen::MatrixXd(motion.mass).cast<Complex>() +
                                  lambda * Eigen::MatrixXd(motion.damping).cast<Complex>() +
                                  Eigen::MatrixXd(motion.stiffness).cast<Complex>();
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(pencil);
  SplitMix64 start_draws(7);
  Eigen::VectorXcd u(pencil.rows());
  for (Eigen::Index i = 0; i < u.size(); ++i)
    u(i) = Complex(start_draws.standard_normal(), start_draws.standard_normal());
  for (int step = 0; step < 2; ++step) u = lu.solve(u).normalized();
  return apply_pencil(motion, lambda, u).norm() / pencil_scale(motion, lambda);
}

// Every root: mu = 1/lambda of  mu^2 J u + mu D u + M u = 0, whose largest
// mu (the slow modes, the ones that can whirl) the dense solve resolves best.
// Empty when J is singular or dgeev fails (`why` says which).
std::vector<Complex> all_roots(const SparseMotion& motion, std::string& why) {
  const Eigen::Index n = motion.mass.rows();
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu{Eigen::MatrixXd(motion.stiffness)};
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  companion.topRightCorner(n, n).setIdentity();
  companion.bottomLeftCorner(n, n) = -lu.solve(Eigen::MatrixXd(motion.mass));
  companion.bottomRightCorner(n, n) = -lu.solve(Eigen::MatrixXd(motion.damping));
  if (!companion.allFinite()) {
    why = "the Jacobian is singular: a zero root (a turning point of the path)";
    return {};
  }
  const std::vector<Complex> mu = eigenvalues(companion);
  if (mu.empty()) why = "LAPACK dgeev did not converge";
  std::vector<Complex> lambda;
  for (const Complex& m : mu) lambda.push_back(1.0 / m);
  return lambda;
}

// The inverse of the first-order form x' = A x, x = (u, u'), for Spectra:
// A^-1 (a, b) = (-J^-1 (D a + M b), a), with J's banded LU.
class InverseFirstOrder {
 public:
  using Scalar = double;
  InverseFirstOrder(const SparseMotion& motion, const BandedLU& lu) : motion_(motion), lu_(lu) {}
  Eigen::Index rows() const { return 2 * motion_.mass.rows(); }
  Eigen::Index cols() const { return rows(); }
  void perform_op(const double* in, double* out) const {
    const Eigen::Index n = motion_.mass.rows();
    const Eigen::Map<const Eigen::VectorXd> a(in, n), b(in + n, n);
    Eigen::MatrixXd rhs = -(motion_.damping * a + motion_.mass * b);
    lu_.solve_in_place(rhs);
    Eigen::Map<Eigen::VectorXd>(out, n) = rhs.col(0);
    Eigen::Map<Eigen::VectorXd>(out + n, n) = a;
  }

 private:
  const SparseMotion& motion_;
  const BandedLU& lu_;
};

// The `count` roots of smallest modulus by shift-invert Arnoldi, with their
// backward errors (from Spectra's Ritz vectors).
std::vector<Complex> slowest_roots(const SparseMotion& motion, int count, std::string& why,
                                   std::vector<double>& errors) {
  BandedLU lu(motion.stiffness);
  if (!lu.factorize(motion.stiffness)) {
    why = "the Jacobian is singular: a zero root (a turning point of the path)";
    return {};
  }
  InverseFirstOrder op(motion, lu);
  const Eigen::Index size = op.rows();
  // Kelvin-Voigt material gives a cluster of many equal real roots at
  // -1/gamma (coordinates whose inertia is negligible beside their viscous
  // force), which Arnoldi cannot split: when the disc reaches into it the
  // iteration stalls.  Then fewer roots, a quarter fewer each time, until they
  // converge.
  std::unique_ptr<Spectra::GenEigsSolver<InverseFirstOrder>> arnoldi;
  for (Eigen::Index nev = std::min<Eigen::Index>(count, size - 2);; nev = nev * 3 / 4) {
    const Eigen::Index ncv = std::min<Eigen::Index>(size, std::max<Eigen::Index>(2 * nev + 1, 40));
    arnoldi = std::make_unique<Spectra::GenEigsSolver<InverseFirstOrder>>(op, nev, ncv);
    arnoldi->init();
    arnoldi->compute(Spectra::SortRule::LargestMagn, 300, 1e-10);
    if (arnoldi->info() == Spectra::CompInfo::Successful) break;
    if (nev == 1) {
      why = "the Arnoldi iteration (Spectra) did not converge, even on the slowest root";
      return {};
    }
  }
  const Eigen::VectorXcd mu = arnoldi->eigenvalues();
  const Eigen::MatrixXcd vectors = arnoldi->eigenvectors();
  // A complex root comes with its conjugate; one whose partner fell just
  // outside the count is dropped, so that the set is a whole disc.
  const auto paired = [&](Eigen::Index k) {
    if (mu(k).imag() == 0.0) return true;
    for (Eigen::Index j = 0; j < mu.size(); ++j)
      if (j != k && std::abs(mu(j) - std::conj(mu(k))) <= 1e-8 * std::abs(mu(k))) return true;
    return false;
  };
  std::vector<Complex> lambda;
  for (Eigen::Index k = 0; k < mu.size(); ++k) {
    if (!paired(k)) continue;
    const Complex l = 1.0 / mu(k);
    const Eigen::VectorXcd u = vectors.col(k).head(motion.mass.rows()).normalized();
    lambda.push_back(l);
    errors.push_back(apply_pencil(motion, l, u).norm() / pencil_scale(motion, l));
  }
  return lambda;
}

// True when every prescribed section-gradient component has its partner
// under G prescribed too (clamped, guided, free, a pinned bottom): only then
// are the constraints, and so the motion in the turning frame, autonomous.
// A pinned top holds r_y's y component alone, a constraint that turns with
// the frame.
bool constraints_turn_with_material(const Constraints& constraints) {
  for (int full : constraints.prescribed_coordinates()) {
    const int within = full % kCoordinatesPerNode;
    if (within < 6) continue;
    const int partner = within < 9 ? full + 3 : full - 3;
    if (!constraints.prescribed(partner)) return false;
  }
  return true;
}

}  // namespace

LinearizedMotion linearize_relative_equilibrium(const Model& model, const Eigen::VectorXd& steady) {
  const SparseMotion motion = linearize(model, steady);
  return {Eigen::MatrixXd(motion.mass), Eigen::MatrixXd(motion.damping), Eigen::MatrixXd(motion.stiffness)};
}

ModalStability relative_equilibrium_stability(const Model& model, const Eigen::VectorXd& steady,
                                              const ModalStabilityOptions& options) {
  ModalStability result;
  const int n = model.constraints().num_free();
  result.free_coordinates = n;
  if (!constraints_turn_with_material(model.constraints())) {
    result.reason =
        "the end conditions hold one of a section's two gradients and not the other "
        "(a pinned top): the motion about the state is periodic, not constant, in the "
        "turning frame";
    return result;
  }
  result.all_roots = n <= options.max_dense_coordinates;
  const SparseMotion motion = linearize(model, steady);
  std::vector<double> errors;  // of the Arnoldi roots, in their order
  std::vector<Complex> lambda;
  if (result.all_roots) {
    lambda = all_roots(motion, result.reason);
  } else {
    // Internal damping whirls the modes below the spin: with slowest_roots
    // = 0, as many roots as reach past it (the count scaled up by the
    // coverage still missing), up to max_slowest_roots.
    const double spin = std::abs(model.omega());
    int count = options.slowest_roots > 0 ? options.slowest_roots : kFirstSlowestRoots;
    for (;;) {
      errors.clear();
      result.reason.clear();
      lambda = slowest_roots(motion, count, result.reason, errors);
      if (options.slowest_roots > 0 || lambda.empty() || count >= options.max_slowest_roots) break;
      double reached = 0.0;
      for (const Complex& l : lambda) reached = std::max(reached, std::abs(l));
      if (reached >= kSpinCoverage * spin) break;
      const double wanted = count * std::clamp(1.2 * kSpinCoverage * spin / std::max(reached, 1e-300), 1.25, 16.0);
      // Beyond a quarter of the space Arnoldi is no cheaper than the dense solve, and less accurate.
      const int cap = std::min<int>(options.max_slowest_roots, static_cast<int>(motion.mass.rows() / 2));
      const int next = std::min(cap, static_cast<int>(std::ceil(wanted)));
      // A count the cluster at -1/gamma cut short does not grow by asking for more.
      if (static_cast<int>(lambda.size()) < count * 3 / 4 || next <= count) break;
      count = next;
    }
  }
  if (lambda.empty()) {
    // A singular J is a root at zero: a verdict of its own.
    if (result.reason.rfind("the Jacobian is singular", 0) == 0) {
      result.computed = true;
      result.verdict = "marginal";
    }
    return result;
  }
  result.computed = true;
  result.roots = static_cast<int>(lambda.size());
  for (double e : errors) result.backward_error = std::max(result.backward_error, e);
  const auto by_modulus = [](const Complex& a, const Complex& b) { return std::abs(a) < std::abs(b); };
  result.slowest = *std::min_element(lambda.begin(), lambda.end(), by_modulus);
  result.coverage = std::abs(*std::max_element(lambda.begin(), lambda.end(), by_modulus));
  std::sort(lambda.begin(), lambda.end(), [](const Complex& a, const Complex& b) { return a.real() > b.real(); });
  bool all_left = true;
  for (const Complex& l : lambda) {
    const double tolerance = options.relative_tolerance * std::abs(l);
    if (l.real() > tolerance) ++result.unstable_eigenvalues;
    if (l.real() >= -tolerance) all_left = false;
  }
  result.covers_spin = result.all_roots || result.coverage >= std::abs(model.omega());
  result.verdict = result.unstable_eigenvalues > 0 ? "unstable"
                   : !result.covers_spin           ? "undetermined"
                   : all_left                      ? "stable"
                                                   : "marginal";
  const std::size_t kept = std::min<std::size_t>(lambda.size(), std::max(options.reported, 0));
  result.rightmost.assign(lambda.begin(), lambda.begin() + static_cast<std::ptrdiff_t>(kept));
  // Inverse iteration costs a complex LU each: the six rightmost at most.
  if (result.all_roots)
    for (std::size_t k = 0; k < std::min<std::size_t>(result.rightmost.size(), 6); ++k)
      result.backward_error = std::max(result.backward_error, backward_error(motion, result.rightmost[k]));
  return result;
}

}  // namespace ancfit

#include "ancfit/solvers/modal_stability.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>

#include "ancfit/model/assembly.hpp"
#include "ancfit/model/model.hpp"

extern "C" {
void dgeev_(const char* jobvl, const char* jobvr, const int* n, double* a, const int* lda,
            double* wr, double* wi, double* vl, const int* ldvl, double* vr, const int* ldvr,
            double* work, const int* lwork, int* info);
}

namespace ancfit {
namespace {

using Complex = std::complex<double>;

// The spin operator G on the free coordinates: (G q)_{r_y} = q_{r_z},
// (G q)_{r_z} = -q_{r_y}, with the prescribed ones (u = 0 there) dropped.
Eigen::MatrixXd free_spin_operator(const Constraints& constraints) {
  const int n = constraints.num_free();
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(n, n);
  for (int row = 0; row < n; ++row) {
    const int full = constraints.free_to_full()[row];
    const int within = full % kCoordinatesPerNode;
    int partner = -1;
    double sign = 0.0;
    if (within >= 6 && within < 9) partner = full + 3, sign = 1.0;
    if (within >= 9) partner = full - 3, sign = -1.0;
    if (partner >= 0 && !constraints.prescribed(partner))
      g(row, constraints.free_index(partner)) = sign;
  }
  return g;
}

// Eigenvalues of a dense real matrix by LAPACK's dgeev (balanced Hessenberg
// QR); `a` is overwritten.
std::vector<Complex> eigenvalues(Eigen::MatrixXd& a) {
  const int n = static_cast<int>(a.rows());
  std::vector<double> wr(n), wi(n);
  int info = 0, lwork = -1, one = 1;
  double query = 0.0, none = 0.0;
  dgeev_("N", "N", &n, a.data(), &n, wr.data(), wi.data(), &none, &one, &none, &one, &query,
         &lwork, &info);
  lwork = static_cast<int>(query);
  std::vector<double> work(std::max(lwork, 1));
  dgeev_("N", "N", &n, a.data(), &n, wr.data(), wi.data(), &none, &one, &none, &one, work.data(),
         &lwork, &info);
  if (info != 0) return {};
  std::vector<Complex> values(n);
  for (int i = 0; i < n; ++i) values[i] = Complex(wr[i], wi[i]);
  return values;
}

// Backward error of lambda as an eigenvalue of the pencil, from two steps
// of inverse iteration on P(lambda) (P is singular to round-off there).
double backward_error(const Eigen::MatrixXd& mass, const Eigen::MatrixXd& damping,
                      const Eigen::MatrixXd& jacobian, Complex lambda) {
  const Eigen::MatrixXcd pencil = (lambda * lambda) * mass.cast<Complex>() +
                                  lambda * damping.cast<Complex>() + jacobian.cast<Complex>();
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(pencil);
  std::mt19937 generator(7);
  std::normal_distribution<double> normal;
  Eigen::VectorXcd u(pencil.rows());
  for (Eigen::Index i = 0; i < u.size(); ++i) u(i) = Complex(normal(generator), normal(generator));
  for (int step = 0; step < 2; ++step) u = lu.solve(u).normalized();
  const double scale = std::norm(lambda) * mass.norm() + std::abs(lambda) * damping.norm() +
                       jacobian.norm();
  return (pencil * u).norm() / scale;
}

}  // namespace

LinearizedMotion linearize_relative_equilibrium(const Model& model, const Eigen::VectorXd& steady) {
  const double omega = model.omega();
  const Assembler assembler(model);
  Eigen::VectorXd residual;
  Eigen::SparseMatrix<double> jacobian, velocity_matrix, mass;
  assembler.steady(steady, LoadLevel{}, residual, &jacobian);
  // The transient iteration matrix with c_velocity = 1, c_position = 0 is
  // M + C at the relative equilibrium's velocities.  The added mass's
  // dependence on the tangent drops out: the centreline's acceleration is zero.
  const Eigen::VectorXd velocity = omega * spin_operator(steady);
  const Eigen::VectorXd acceleration = omega * spin_operator(velocity);
  assembler.transient(steady, velocity, acceleration, 1.0, 1.0, 0.0, residual, &velocity_matrix);
  assembler.mass(steady, mass);
  LinearizedMotion motion;
  motion.mass = mass;
  motion.stiffness = jacobian;
  motion.damping = Eigen::MatrixXd(velocity_matrix) - motion.mass +
                   2.0 * omega * motion.mass * free_spin_operator(model.constraints());
  return motion;
}

ModalStability relative_equilibrium_stability(const Model& model, const Eigen::VectorXd& steady,
                                              const ModalStabilityOptions& options) {
  ModalStability result;
  const Constraints& constraints = model.constraints();
  const int n = constraints.num_free();
  result.free_coordinates = n;
  if (n > options.max_free_coordinates) {
    result.reason = std::to_string(n) + " free coordinates, more than the dense eigenvalue solve's " +
                    std::to_string(options.max_free_coordinates);
    return result;
  }
  const LinearizedMotion motion = linearize_relative_equilibrium(model, steady);
  const Eigen::MatrixXd& mass = motion.mass;
  const Eigen::MatrixXd& damping = motion.damping;
  const Eigen::MatrixXd& jacobian = motion.stiffness;

  // Slow modes are what can whirl; in mu = 1/lambda they are the largest,
  // which the dense solve resolves best:  mu^2 J u + mu D u + M u = 0.
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(jacobian);
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  companion.topRightCorner(n, n).setIdentity();
  companion.bottomLeftCorner(n, n) = -lu.solve(mass);
  companion.bottomRightCorner(n, n) = -lu.solve(damping);
  if (!companion.allFinite()) {
    result.computed = true;
    result.verdict = "marginal";
    result.reason = "the Jacobian is singular: a zero eigenvalue (a turning point of the path)";
    return result;
  }
  const std::vector<Complex> mu = eigenvalues(companion);
  if (mu.empty()) {
    result.reason = "LAPACK dgeev did not converge";
    return result;
  }
  std::vector<Complex> lambda;
  lambda.reserve(mu.size());
  for (const Complex& m : mu) lambda.push_back(1.0 / m);
  result.slowest = *std::min_element(lambda.begin(), lambda.end(), [](const Complex& a, const Complex& b) {
    return std::abs(a) < std::abs(b);
  });
  std::sort(lambda.begin(), lambda.end(),
            [](const Complex& a, const Complex& b) { return a.real() > b.real(); });

  bool all_left = true;
  for (const Complex& l : lambda) {
    const double tolerance = options.relative_tolerance * std::abs(l);
    if (l.real() > tolerance) ++result.unstable_eigenvalues;
    if (l.real() >= -tolerance) all_left = false;
  }
  result.computed = true;
  result.verdict = result.unstable_eigenvalues > 0 ? "unstable" : all_left ? "stable" : "marginal";
  const std::size_t kept = std::min<std::size_t>(lambda.size(), std::max(options.reported, 0));
  result.rightmost.assign(lambda.begin(), lambda.begin() + static_cast<std::ptrdiff_t>(kept));
  for (const Complex& l : result.rightmost)
    result.backward_error = std::max(result.backward_error, backward_error(mass, damping, jacobian, l));
  return result;
}

}  // namespace ancfit

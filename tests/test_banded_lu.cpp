// The banded LU of the solvers (src/solvers/band_lapack.hpp) against
// LAPACK's dgbtrf / dgbtrs (the liblapack.so.3 this build found): bitwise
// the same pivots, factors and solutions, plain and transposed, signed zeros
// included, for the bands LAPACK factorizes unblocked (ku <= 64 or kl < 32:
// every ancfit mesh has kl, ku <= 23).  And BandedLU, equilibrated, solves.
#include <catch2/catch.hpp>

#include <Eigen/SparseCore>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "ancfit/solvers/banded_lu.hpp"
#include "solvers/band_lapack.hpp"

extern "C" {
void dgbtrf_(const int* m, const int* n, const int* kl, const int* ku, double* ab, const int* ldab,
             int* ipiv, int* info);
void dgbtrs_(const char* trans, const int* n, const int* kl, const int* ku, const int* nrhs,
             const double* ab, const int* ldab, const int* ipiv, double* b, const int* ldb, int* info);
}

namespace {

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// One random banded system: entries over six decades, some zeros (structural
// and in the right-hand sides), and on every third a small diagonal, so that
// the pivoting interchanges rows.
void compare_with_lapack(std::mt19937_64& rng, int n, int kl, int ku, int nrhs, bool zeros) {
  std::normal_distribution<double> normal;
  const int ldab = 2 * kl + ku + 1;
  std::vector<double> ab(static_cast<std::size_t>(ldab) * n, 0.0);
  for (int j = 0; j < n; ++j)
    for (int i = std::max(0, j - ku); i <= std::min(n - 1, j + kl); ++i)
      ab[static_cast<std::size_t>(j) * ldab + kl + ku + i - j] =
          zeros && (i + j) % 3 == 0 ? 0.0
                                    : normal(rng) * std::pow(10.0, std::round(normal(rng) * 2)) *
                                          (i == j && j % 3 == 0 ? 1e-3 : 1.0);
  std::vector<double> lapack = ab, ours = ab;
  std::vector<int> lapack_pivots(n), our_pivots(n);
  int info = 0;
  dgbtrf_(&n, &n, &kl, &ku, lapack.data(), &ldab, lapack_pivots.data(), &info);
  const int our_info = ancfit::band_lapack::factorize(n, kl, ku, ours.data(), ldab, our_pivots.data());
  INFO("n " << n << " kl " << kl << " ku " << ku);
  REQUIRE(our_info == info);
  REQUIRE(our_pivots == lapack_pivots);
  REQUIRE(same_bits(ours, lapack));
  if (info != 0) return;
  std::vector<double> b(static_cast<std::size_t>(n) * nrhs);
  for (std::size_t k = 0; k < b.size(); ++k) b[k] = zeros && k % 5 == 0 ? 0.0 : normal(rng);
  for (const bool transpose : {false, true}) {
    std::vector<double> x_lapack = b, x_ours = b;
    const char trans = transpose ? 'T' : 'N';
    dgbtrs_(&trans, &n, &kl, &ku, &nrhs, lapack.data(), &ldab, lapack_pivots.data(), x_lapack.data(), &n, &info);
    ancfit::band_lapack::solve(transpose, n, kl, ku, nrhs, ours.data(), ldab, our_pivots.data(), x_ours.data(), n);
    INFO("transpose " << transpose);
    CHECK(same_bits(x_ours, x_lapack));
  }
}

}  // namespace

TEST_CASE("the banded LU is bitwise LAPACK's dgbtrf and dgbtrs", "[solver][lu]") {
  std::mt19937_64 rng(20261215);
  for (int trial = 0; trial < 2000; ++trial)
    compare_with_lapack(rng, 1 + trial % 200, trial % 32, (trial * 7) % 65, 1 + trial % 4, trial % 4 == 0);
  // The tank case's band on a mesh as long as the 1423 m pipe's.
  compare_with_lapack(rng, 2846 * 12, 23, 23, 1, false);
  compare_with_lapack(rng, 2846 * 12, 23, 23, 2, true);
}

TEST_CASE("BandedLU solves an equilibrated banded system and its transpose", "[solver][lu]") {
  // Rows and columns scaled over twelve decades, as positions and gradients
  // of long elements are.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  const int n = 120, kl = 23, ku = 23;
  std::vector<Eigen::Triplet<double>> entries;
  for (int j = 0; j < n; ++j)
    for (int i = std::max(0, j - ku); i <= std::min(n - 1, j + kl); ++i)
      entries.emplace_back(i, j, (normal(rng) + (i == j ? 10.0 : 0.0)) * std::pow(10.0, i % 4 * 3 - j % 4 * 3));
  Eigen::SparseMatrix<double> a(n, n);
  a.setFromTriplets(entries.begin(), entries.end());
  ancfit::BandedLU lu(a);
  CHECK(lu.lower_bandwidth() == kl);
  CHECK(lu.upper_bandwidth() == ku);
  REQUIRE(lu.factorize(a));
  Eigen::VectorXd x(n);
  for (int i = 0; i < n; ++i) x(i) = normal(rng);
  const Eigen::VectorXd b = a * x, bt = a.transpose() * x;
  const Eigen::VectorXd solution = lu.solve(b), solution_t = lu.solve(bt, true);
  CHECK((a * solution - b).norm() <= 1e-10 * b.norm());
  CHECK((a.transpose() * solution_t - bt).norm() <= 1e-10 * bt.norm());
}

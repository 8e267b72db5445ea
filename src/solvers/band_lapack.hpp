// LAPACK's banded LU (dgbtf2 / dgbtrs of reference LAPACK 3.10 with the
// BLAS they call: idamax, dswap, dscal, dger, dtbsv, dgemv, in the order of
// operations of ATLAS's, the liblapack.so.3 of Debian 12), transcribed
// operation for operation, so that `ancfit simulate` starts
// without liblapack and its libraries (libatlas, libgfortran, ...:
// docs/performance.md, "Start-up").  Band storage as LAPACK's: column-major
// ab(ldab, n), A(i, j) at ab[kl + ku + i - j + j * ldab] (0-based), ldab >=
// 2 kl + ku + 1.
//
// dgbtrf calls dgbtf2 itself unless ku > 64 and kl >= 32 (ilaenv's block
// size 32 for ku > 64, else 1): the steady and transient Jacobians have kl,
// ku <= 23 (an element couples 24 coordinates), so these are bitwise the
// factors and solutions of dgbtrf / dgbtrs, signed zeros included
// (tests/test_banded_lu.cpp compares them); for wider bands the factorization is the
// same, rounded otherwise than LAPACK's blocked one.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>

namespace ancfit::band_lapack {

// dgbtf2(n, n, kl, ku, ab, ldab, ipiv, info): LU with partial pivoting;
// ipiv 1-based as LAPACK's.  Returns info: 0, or the first j (1-based) with
// a zero pivot (the factorization is then completed, as LAPACK's).
inline int factorize(int n, int kl, int ku, double* ab, int ldab, int* ipiv) {
  const auto at = [&](int i, int j) -> double& {  // AB(i, j), 1-based as in LAPACK
    return ab[static_cast<std::size_t>(j - 1) * ldab + (i - 1)];
  };
  const int kv = ku + kl;
  // The fill-in elements in columns ku+2 .. kv.
  for (int j = ku + 2; j <= std::min(kv, n); ++j)
    for (int i = kv - j + 2; i <= kl; ++i) at(i, j) = 0.0;
  int ju = 1;  // the last column touched by the row interchanges so far
  int info = 0;
  for (int j = 1; j <= n; ++j) {
    if (j + kv <= n)
      for (int i = 1; i <= kl; ++i) at(i, j + kv) = 0.0;
    const int km = std::min(kl, n - j);
    // idamax(km + 1, AB(kv+1, j), 1): the first largest |entry|.
    int jp = 1;
    double largest = std::abs(at(kv + 1, j));
    for (int i = 2; i <= km + 1; ++i)
      if (std::abs(at(kv + i, j)) > largest) {
        largest = std::abs(at(kv + i, j));
        jp = i;
      }
    ipiv[j - 1] = jp + j - 1;
    if (at(kv + jp, j) == 0.0) {
      if (info == 0) info = j;
      continue;
    }
    ju = std::max(ju, std::min(j + ku + jp - 1, n));
    // Rows j and j+jp-1 of columns j..ju: along the band, stride ldab - 1.
    if (jp != 1)
      for (int k = 0; k <= ju - j; ++k)
        std::swap(ab[static_cast<std::size_t>(j - 1) * ldab + (kv + jp - 1) + static_cast<std::size_t>(k) * (ldab - 1)],
                  ab[static_cast<std::size_t>(j - 1) * ldab + kv + static_cast<std::size_t>(k) * (ldab - 1)]);
    if (km == 0) continue;
    // dscal(km, 1 / AB(kv+1, j), AB(kv+2, j), 1)
    const double reciprocal = 1.0 / at(kv + 1, j);
    for (int i = 1; i <= km; ++i) at(kv + 1 + i, j) *= reciprocal;
    // dger(km, ju - j, -1, AB(kv+2, j), 1, AB(kv, j+1), ldab-1, AB(kv+1, j+1), ldab-1):
    // per column c, temp = -y(c), a(i, c) = a(i, c) + x(i) * temp.
    const double* x = &at(kv + 2, j);
    for (int c = 0; c < ju - j; ++c) {
      const double y = ab[static_cast<std::size_t>(j) * ldab + (kv - 1) + static_cast<std::size_t>(c) * (ldab - 1)];
      const double temp = -1.0 * y;
      double* column = &ab[static_cast<std::size_t>(j) * ldab + kv + static_cast<std::size_t>(c) * (ldab - 1)];
      for (int i = 0; i < km; ++i) column[i] = column[i] + x[i] * temp;
    }
  }
  return info;
}

// dgbtrs(trans, n, kl, ku, nrhs, ab, ldab, ipiv, b, ldb): solves A X = B
// (transpose: A^T X = B) with the factors of factorize().
inline void solve(bool transpose, int n, int kl, int ku, int nrhs, const double* ab, int ldab,
                  const int* ipiv, double* b, int ldb) {
  const auto at = [&](int i, int j) {  // AB(i, j), 1-based
    return ab[static_cast<std::size_t>(j - 1) * ldab + (i - 1)];
  };
  const auto rhs = [&](int r) { return b + static_cast<std::size_t>(r) * ldb - 1; };  // B(., r+1), 1-based rows
  const int kd = ku + kl + 1;  // the row of the diagonal
  const int k = kl + ku;       // the upper bandwidth of U
  if (!transpose) {
    // L: the interchanges and dger(lm, nrhs, -1, AB(kd+1, j), 1, B(j, 1), ldb, B(j+1, 1), ldb).
    if (kl > 0)
      for (int j = 1; j <= n - 1; ++j) {
        const int lm = std::min(kl, n - j);
        const int l = ipiv[j - 1];
        for (int r = 0; r < nrhs; ++r) {
          double* x = rhs(r);
          if (l != j) std::swap(x[l], x[j]);
        }
        for (int r = 0; r < nrhs; ++r) {
          double* x = rhs(r);
          const double temp = -1.0 * x[j];
          for (int i = 1; i <= lm; ++i) x[j + i] = x[j + i] + at(kd + i, j) * temp;
        }
      }
    // U: dtbsv('Upper', 'No transpose', 'Non-unit', n, kl+ku, AB, ldab, B(1, r), 1)
    // (zeros not skipped, as ATLAS's: the sign of a zero solution component).
    for (int r = 0; r < nrhs; ++r) {
      double* x = rhs(r);
      for (int j = n; j >= 1; --j) {
        const int l = k + 1 - j;
        x[j] = x[j] / at(k + 1, j);
        const double temp = x[j];
        for (int i = j - 1; i >= std::max(1, j - k); --i) x[i] = x[i] - temp * at(l + i, j);
      }
    }
    return;
  }
  // U^T: dtbsv('Upper', 'Transpose', 'Non-unit', ...).
  for (int r = 0; r < nrhs; ++r) {
    double* x = rhs(r);
    for (int j = 1; j <= n; ++j) {
      double temp = x[j];
      const int l = k + 1 - j;
      for (int i = std::max(1, j - k); i <= j - 1; ++i) temp = temp - at(l + i, j) * x[i];
      x[j] = temp / at(k + 1, j);
    }
  }
  // L^T: dgemv('Transpose', lm, nrhs, -1, B(j+1, 1), ldb, AB(kd+1, j), 1, 1, B(j, 1), ldb)
  // (per right-hand side temp = sum_i B(j+i) AB(kd+i, j) in order of i, begun
  // with the first product as ATLAS's, B(j) = B(j) + (-1) temp), then the
  // interchange.
  if (kl > 0)
    for (int j = n - 1; j >= 1; --j) {
      const int lm = std::min(kl, n - j);
      for (int r = 0; r < nrhs; ++r) {
        double* x = rhs(r);
        double temp = x[j + 1] * at(kd + 1, j);
        for (int i = 2; i <= lm; ++i) temp = temp + x[j + i] * at(kd + i, j);
        x[j] = x[j] + -1.0 * temp;
      }
      const int l = ipiv[j - 1];
      for (int r = 0; r < nrhs; ++r) {
        double* x = rhs(r);
        if (l != j) std::swap(x[l], x[j]);
      }
    }
}

}  // namespace ancfit::band_lapack

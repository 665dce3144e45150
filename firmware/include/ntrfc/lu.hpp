// Gaussian elimination with partial pivoting on a fixed-size square matrix: factor once, then
// solve A x = b and A^T x = b. Work is fixed by N (no data-dependent iteration); a zero pivot
// makes factor() return false. And a fixed-size Cholesky factorisation of a symmetric positive
// definite matrix (FixedCholesky), for the redundant arms' J J^T: Eigen's LLT computes an L1
// norm besides, about as much work again as the factor itself on a 6x6.
#pragma once

#include <array>
#include <cmath>

#include <Eigen/Core>

namespace ntrfc {

template <class Scalar, int N>
class FixedLu {
 public:
  using Mat = Eigen::Matrix<Scalar, N, N>;
  using V = Eigen::Matrix<Scalar, N, 1>;

  /// P A = L U with L unit lower triangular; false if a pivot is exactly zero.
  bool factor(const Mat& A) {
    lu_ = A;
    for (int i = 0; i < N; ++i) perm_[static_cast<size_t>(i)] = i;
#pragma GCC unroll 8
    for (int k = 0; k < N; ++k) {
      int p = k;
      Scalar best = abs(lu_(k, k));
      for (int i = k + 1; i < N; ++i) {
        const Scalar a = abs(lu_(i, k));
        if (a > best) { best = a; p = i; }
      }
      if (best == Scalar(0)) return ok_ = false;
      if (p != k) {
        lu_.row(k).swap(lu_.row(p));
        const int t = perm_[static_cast<size_t>(k)];
        perm_[static_cast<size_t>(k)] = perm_[static_cast<size_t>(p)];
        perm_[static_cast<size_t>(p)] = t;
      }
      const Scalar inv = Scalar(1) / lu_(k, k);
#pragma GCC unroll 8
      for (int i = k + 1; i < N; ++i) {
        const Scalar l = lu_(i, k) * inv;
        lu_(i, k) = l;
#pragma GCC unroll 8
        for (int j = k + 1; j < N; ++j) lu_(i, j) -= l * lu_(k, j);
      }
    }
    return ok_ = true;
  }

  bool ok() const { return ok_; }

  /// x = A^-1 b.
  V solve(const V& b) const {
    V x;
    for (int i = 0; i < N; ++i) x(i) = b(perm_[static_cast<size_t>(i)]);
#pragma GCC unroll 8
    for (int i = 1; i < N; ++i)
#pragma GCC unroll 8
      for (int j = 0; j < i; ++j) x(i) -= lu_(i, j) * x(j);
#pragma GCC unroll 8
    for (int i = N - 1; i >= 0; --i) {
#pragma GCC unroll 8
      for (int j = i + 1; j < N; ++j) x(i) -= lu_(i, j) * x(j);
      x(i) /= lu_(i, i);
    }
    return x;
  }

  /// x = A^-T b  (A^T = U^T L^T P).
  V solve_transpose(const V& b) const {
    V y = b;
#pragma GCC unroll 8
    for (int i = 0; i < N; ++i) {  // U^T y = b
#pragma GCC unroll 8
      for (int j = 0; j < i; ++j) y(i) -= lu_(j, i) * y(j);
      y(i) /= lu_(i, i);
    }
#pragma GCC unroll 8
    for (int i = N - 2; i >= 0; --i)  // L^T z = y
#pragma GCC unroll 8
      for (int j = i + 1; j < N; ++j) y(i) -= lu_(j, i) * y(j);
    V x;
    for (int i = 0; i < N; ++i) x(perm_[static_cast<size_t>(i)]) = y(i);
    return x;
  }

 private:
  static Scalar abs(Scalar a) { return a < Scalar(0) ? -a : a; }
  Mat lu_ = Mat::Zero();
  std::array<int, N> perm_{};
  bool ok_ = false;
};

/// A = L L^T for a symmetric positive definite A (its lower triangle is read); then A x = b.
/// Fixed work; a pivot that is not positive (or not finite) makes factor() return false.
template <class Scalar, int N>
class FixedCholesky {
 public:
  using Mat = Eigen::Matrix<Scalar, N, N>;
  using V = Eigen::Matrix<Scalar, N, 1>;

  bool factor(const Mat& A) {
    using std::sqrt;
    ok_ = true;
#pragma GCC unroll 8
    for (int j = 0; j < N; ++j) {
      Scalar d = A(j, j);
#pragma GCC unroll 8
      for (int k = 0; k < j; ++k) d -= l_(j, k) * l_(j, k);
      if (!(d > Scalar(0))) {
        ok_ = false;
        d = Scalar(1);  // keep going with fixed work; the result is not used
      }
      const Scalar ljj = sqrt(d), inv = Scalar(1) / ljj;
      l_(j, j) = ljj;
      inv_diag_(j) = inv;
#pragma GCC unroll 8
      for (int i = j + 1; i < N; ++i) {
        Scalar a = A(i, j);
#pragma GCC unroll 8
        for (int k = 0; k < j; ++k) a -= l_(i, k) * l_(j, k);
        l_(i, j) = a * inv;
      }
    }
    return ok_;
  }

  bool ok() const { return ok_; }

  /// x = A^-1 b: L y = b, then L^T x = y.
  V solve(const V& b) const {
    V y;
#pragma GCC unroll 8
    for (int i = 0; i < N; ++i) {
      Scalar a = b(i);
#pragma GCC unroll 8
      for (int k = 0; k < i; ++k) a -= l_(i, k) * y(k);
      y(i) = a * inv_diag_(i);
    }
    V x;
#pragma GCC unroll 8
    for (int i = N - 1; i >= 0; --i) {
      Scalar a = y(i);
#pragma GCC unroll 8
      for (int k = i + 1; k < N; ++k) a -= l_(k, i) * x(k);
      x(i) = a * inv_diag_(i);
    }
    return x;
  }

 private:
  Mat l_ = Mat::Zero();
  V inv_diag_ = V::Ones();
  bool ok_ = false;
};

}  // namespace ntrfc

// Resolved rate, continuous through singularities: thetadot = J^-1 xdot in the regular workspace,
// damped least squares ramping in as the smallest singular value falls below a threshold.
//
//   G = J J^T (6x6)
//   sigma_min estimated by inverse iteration on G (fixed count, warm-started tick to tick)
//   lambda^2 = 0                                         if sigma_min >= eps
//            = (1 - (sigma_min / eps)^2) lambda_max^2     otherwise          (continuous at eps)
//   N = 6, lambda = 0: LU with partial pivoting of J (Gaussian elimination, as the paper)
//   otherwise:         thetadot = J^T (G + lambda^2 I)^-1 xdot   (Cholesky)  = the damped
//                      pseudoinverse; for N > 6 with lambda = 0 the minimum-norm solution
//
// At lambda = 0 both branches are the same solution (J^T (J J^T)^-1 = J^-1 for a square J), so
// switching between them is not a discontinuity. Then the whole vector is scaled down, if
// needed, so that no joint exceeds its rate limit: the Cartesian direction is kept.
//
// Fixed work per call: one 6x6 Cholesky for the estimate, `kInverseIterations` triangular solve
// pairs, one power-iteration step for sigma_max, then one LU or one more Cholesky. The first call
// after reset() runs `kInitialIterations` instead, to converge from a cold start.
#pragma once

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "ntrfc/serial_chain.hpp"

namespace ntrfc {

template <class Scalar>
struct ResolvedRateParams {
  Scalar sigma_threshold = Scalar(0.04);  ///< eps: damping starts below this sigma_min
  Scalar lambda_max = Scalar(0.04);       ///< damping at sigma_min = 0
};

template <class Scalar>
struct ResolvedRateTelemetry {
  Scalar sigma_min = Scalar(0);  ///< estimate of the smallest singular value of J
  Scalar sigma_max = Scalar(0);  ///< estimate of the largest
  Scalar condition = Scalar(0);  ///< sigma_max / sigma_min (max() if sigma_min is 0)
  Scalar lambda = Scalar(0);     ///< damping used
  Scalar rate_scale = Scalar(1); ///< factor applied for the joint-rate limits (1: none)
};

template <class Scalar, int N>
class ResolvedRate {
  static_assert(N >= 6, "resolved rate needs at least six joints for a six-dof twist");

 public:
  static constexpr int kInverseIterations = 2;       ///< per call, warm-started
  static constexpr int kInitialIterations = 12;      ///< on the first call after reset()
  using Mat6 = Eigen::Matrix<Scalar, 6, 6>;
  using V6 = Vec<Scalar, 6>;

  explicit ResolvedRate(const ResolvedRateParams<Scalar>& p = {}) : p_(p) { reset(); }

  void set_params(const ResolvedRateParams<Scalar>& p) { p_ = p; }
  const ResolvedRateParams<Scalar>& params() const { return p_; }

  /// Forget the warm-start vectors (e.g. at enable).
  void reset() {
    v_min_.setConstant(Scalar(1) / std::sqrt(Scalar(6)));
    v_max_ = v_min_;
    warm_ = false;
  }

  /// thetadot for the twist xdot (same frame and reference point as J). `max_rate` per joint
  /// (> 0). Returns false only if the result is not finite.
  bool solve(const Jacobian<Scalar, N>& J, const V6& xdot, const Joints<Scalar, N>& max_rate,
             Joints<Scalar, N>& thetadot) {
    const Mat6 G = J * J.transpose();
    estimate_singular_values(G);

    const Scalar eps = p_.sigma_threshold;
    Scalar lambda2 = Scalar(0);
    if (tel_.sigma_min < eps) {
      const Scalar r = tel_.sigma_min / eps;
      lambda2 = (Scalar(1) - r * r) * p_.lambda_max * p_.lambda_max;
    }
    tel_.lambda = std::sqrt(lambda2);

    if (N == 6 && lambda2 == Scalar(0)) {
      const Eigen::PartialPivLU<Eigen::Matrix<Scalar, 6, 6>> lu(J.template leftCols<6>());
      thetadot.template head<6>() = lu.solve(xdot);
    } else {
      const Eigen::LLT<Mat6> llt(G + lambda2 * Mat6::Identity());
      thetadot = J.transpose() * llt.solve(xdot);
    }

    // Joint-rate limits: scale the whole vector.
    Scalar scale = Scalar(1);
    for (int i = 0; i < N; ++i) {
      const Scalar a = std::abs(thetadot(i));
      if (a * scale > max_rate(i)) scale = max_rate(i) / a;
    }
    thetadot *= scale;
    tel_.rate_scale = scale;
    return all_finite(thetadot);
  }

  const ResolvedRateTelemetry<Scalar>& telemetry() const { return tel_; }

 private:
  void estimate_singular_values(const Mat6& G) {
    // A floor keeps G + mu I positive definite at an exact singularity.
    const Scalar mu = p_.sigma_threshold * p_.sigma_threshold * Scalar(1e-4);
    const Eigen::LLT<Mat6> llt(G + mu * Mat6::Identity());
    V6 v = v_min_;
    const int iterations = warm_ ? kInverseIterations : kInitialIterations;
    for (int k = 0; k < iterations; ++k) {
      V6 y = llt.solve(v);
      const Scalar n = y.norm();
      if (!(n > Scalar(0)) || !is_finite(n)) break;
      v = y / n;
    }
    const Scalar lmin = v.dot(G * v);  // Rayleigh quotient >= lambda_min(G)
    v_min_ = v;
    for (int k = 0; k < (warm_ ? 1 : kInitialIterations); ++k) {
      const V6 w = G * v_max_;
      const Scalar wn = w.norm();
      if (wn > Scalar(0) && is_finite(wn)) v_max_ = w / wn;
    }
    warm_ = true;
    const Scalar lmax = v_max_.dot(G * v_max_);
    tel_.sigma_min = std::sqrt(lmin > Scalar(0) ? lmin : Scalar(0));
    tel_.sigma_max = std::sqrt(lmax > Scalar(0) ? lmax : Scalar(0));
    tel_.condition = tel_.sigma_min > Scalar(0) ? tel_.sigma_max / tel_.sigma_min
                                                : std::numeric_limits<Scalar>::max();
  }

  ResolvedRateParams<Scalar> p_;
  ResolvedRateTelemetry<Scalar> tel_;
  V6 v_min_, v_max_;
  bool warm_ = false;
};

}  // namespace ntrfc

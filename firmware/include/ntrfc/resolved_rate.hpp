// Resolved rate, continuous through singularities: thetadot = J^-1 xdot in the regular workspace,
// damped least squares ramping in as the smallest singular value falls below a threshold.
//
//   sigma_min estimated by inverse iteration (fixed count, warm-started tick to tick):
//     N = 6: on J^T J through the LU of J (Gaussian elimination with partial pivoting), so the
//            regular-workspace solve reuses the same factorisation;
//     N > 6: on G = J J^T through its Cholesky factor (with a tiny floor).
//   lambda^2 = 0                                         if sigma_min >= eps
//            = (1 - (sigma_min / eps)^2) lambda_max^2     otherwise          (continuous at eps)
//   N = 6, lambda = 0: thetadot = J^-1 xdot from the LU (Gaussian elimination, as the paper)
//   otherwise:         thetadot = J^T (J J^T + lambda^2 I)^-1 xdot (Cholesky) = the damped
//                      pseudoinverse; for N > 6 with lambda = 0 the minimum-norm solution
//
// At lambda = 0 both branches are the same solution (J^T (J J^T)^-1 = J^-1 for a square J), so
// switching between them is not a discontinuity. Then the whole vector is scaled down, if
// needed, so that no joint exceeds its rate limit: the Cartesian direction is kept.
//
// Fixed work per call: one factorisation, `kInverseIterations` solve pairs, one power-iteration
// step for sigma_max (telemetry), and in the singular neighbourhood one 6x6 Cholesky more. The
// first call after reset() iterates `kInitialIterations` times, to converge from a cold start.
#pragma once

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include "ntrfc/lu.hpp"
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
  static constexpr int kInverseIterations = 1;       ///< per call, warm-started
  static constexpr int kInitialIterations = 12;      ///< on the first call after reset()
  using Mat6 = Eigen::Matrix<Scalar, 6, 6>;
  using V6 = Vec<Scalar, 6>;
  using VN = Joints<Scalar, N>;

  explicit ResolvedRate(const ResolvedRateParams<Scalar>& p = {}) : p_(p) { reset(); }

  void set_params(const ResolvedRateParams<Scalar>& p) { p_ = p; }
  const ResolvedRateParams<Scalar>& params() const { return p_; }

  /// Forget the warm-start vectors (e.g. at enable).
  void reset() {
    v_min_.setConstant(Scalar(1) / scalar_sqrt(Scalar(N)));
    v_max_ = v_min_;
    u_min_.setConstant(Scalar(1) / scalar_sqrt(Scalar(6)));
    warm_ = false;
  }

  /// thetadot for the twist xdot (same frame and reference point as J). `max_rate` per joint
  /// (> 0). Returns false only if the result is not finite.
  bool solve(const Jacobian<Scalar, N>& J, const V6& xdot, const Joints<Scalar, N>& max_rate,
             Joints<Scalar, N>& thetadot) {
    const bool lu_ok = estimate_singular_values(J);

    const Scalar eps = p_.sigma_threshold;
    Scalar lambda2 = Scalar(0);
    if (tel_.sigma_min < eps) {
      const Scalar r = tel_.sigma_min / eps;
      lambda2 = (Scalar(1) - r * r) * p_.lambda_max * p_.lambda_max;
    }
    tel_.lambda = scalar_sqrt(lambda2);

    if constexpr (N == 6) {
      if (lambda2 == Scalar(0) && lu_ok) {
        thetadot = lu_.solve(xdot);
        return finish(max_rate, thetadot);
      }
    }
    const Mat6 G = J * J.transpose();
    const Eigen::LLT<Mat6> llt(G + lambda2 * Mat6::Identity());
    thetadot = J.transpose() * llt.solve(xdot);
    return finish(max_rate, thetadot);
  }

  const ResolvedRateTelemetry<Scalar>& telemetry() const { return tel_; }

 private:
  bool finish(const Joints<Scalar, N>& max_rate, Joints<Scalar, N>& thetadot) {
    tel_.rate_scale = scale_to_rate_limits<Scalar, N>(thetadot, max_rate);
    return all_finite(thetadot);
  }

  /// Updates the sigma_min / sigma_max estimates and their warm-start vectors. For N = 6 also
  /// factors J (returns whether the LU succeeded, i.e. no zero pivot).
  bool estimate_singular_values(const Jacobian<Scalar, N>& J) {
    const int iterations = warm_ ? kInverseIterations : kInitialIterations;
    bool lu_ok = false;
    Scalar smin = Scalar(0);
    if constexpr (N == 6) {
      // Inverse iteration on J^T J through the LU of J: v <- (J^T J)^-1 v, normalised.
      lu_ok = lu_.factor(J);
      VN v = v_min_;
      bool finite = lu_ok;
      for (int k = 0; k < iterations && finite; ++k) {
        const VN y = lu_.solve(lu_.solve_transpose(v));
        const Scalar n = y.norm();
        finite = n > Scalar(0) && is_finite(n);
        if (finite) v = y / n;
      }
      if (finite) v_min_ = v;
      smin = finite ? (J * v_min_).norm() : Scalar(0);  // ||J v|| >= sigma_min
    } else {
      // Inverse iteration on G = J J^T through its Cholesky factor; a floor keeps it positive
      // definite at an exact singularity.
      const Mat6 G = J * J.transpose();
      const Scalar mu = p_.sigma_threshold * p_.sigma_threshold * Scalar(1e-4);
      const Eigen::LLT<Mat6> llt(G + mu * Mat6::Identity());
      V6 v = u_min_;
      for (int k = 0; k < iterations; ++k) {
        const V6 y = llt.solve(v);
        const Scalar n = y.norm();
        if (!(n > Scalar(0)) || !is_finite(n)) break;
        v = y / n;
      }
      u_min_ = v;
      const Scalar l = v.dot(G * v);  // Rayleigh quotient >= lambda_min(G)
      smin = scalar_sqrt(l > Scalar(0) ? l : Scalar(0));
    }
    // Power iteration on J^T J for sigma_max (telemetry: the condition number).
    for (int k = 0; k < (warm_ ? 1 : kInitialIterations); ++k) {
      const VN w = J.transpose() * (J * v_max_);
      const Scalar wn = w.norm();
      if (wn > Scalar(0) && is_finite(wn)) v_max_ = w / wn;
    }
    warm_ = true;
    tel_.sigma_min = smin;
    tel_.sigma_max = (J * v_max_).norm();
    tel_.condition = smin > Scalar(0) ? tel_.sigma_max / smin : std::numeric_limits<Scalar>::max();
    return lu_ok;
  }

  ResolvedRateParams<Scalar> p_;
  ResolvedRateTelemetry<Scalar> tel_;
  FixedLu<Scalar, 6> lu_;
  VN v_min_ = VN::Zero(), v_max_ = VN::Zero();  ///< right singular vector estimates (N = 6)
  V6 u_min_ = V6::Constant(Scalar(1) / scalar_sqrt(Scalar(6)));  ///< left, for N > 6
  bool warm_ = false;
};

}  // namespace ntrfc

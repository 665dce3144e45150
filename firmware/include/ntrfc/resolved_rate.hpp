// Resolved rate, continuous through singularities: thetadot = J^-1 xdot in the regular workspace,
// damped least squares ramping in as the smallest singular value falls below a threshold.
//
//   sigma_min estimated by inverse iteration (fixed count, warm-started tick to tick):
//     N = 6: on J^T J through the LU of J (Gaussian elimination with partial pivoting), so the
//            regular-workspace solve reuses the same factorisation;
//     N > 6: on G = J J^T through its Cholesky factor (G + a tiny floor where G is singular),
//            which the undamped solve reuses.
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
// Redundant arms (N > 6) take a secondary joint rate z (joint-limit avoidance, see
// joint_limit_rate below) projected into the null space of the damped pseudoinverse:
//   thetadot += g (z - J^T (J J^T + lambda^2 I)^-1 J z)    (one more solve through the same LLT)
// exactly the null space of J where lambda = 0, damped near singularities like the task itself
// (continuous in J), and nothing where z = 0. g = min(1, f / gate) gates it with the task's own
// speed f (its fastest joint as a fraction of that joint's rate limit): an arm the operator does
// not move does not move itself (no self-motion, so no drift of the tool at rest), and once the
// task moves faster than `gate` the push is whole. g is continuous in f.
//
// Fixed work per call: one factorisation, `kInverseIterations` solve pairs, one power-iteration
// step for sigma_max (telemetry), and in the singular neighbourhood one 6x6 Cholesky more (N > 6:
// two where G itself is not positive definite); J J^T is formed once a call. The
// first call after reset() iterates `kInitialIterations` times, to converge from a cold start.
#pragma once

#include <cmath>
#include <limits>
#include <type_traits>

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
    u_max_ = u_min_;
    warm_ = false;
  }

  /// thetadot for the twist xdot (same frame and reference point as J). `max_rate` per joint
  /// (> 0). `null_rate` (N > 6 only; nullptr: none) is projected into J's null space and added.
  /// Returns false only if the result is not finite (N > 6: or J J^T + lambda^2 I is not positive definite).
  bool solve(const Jacobian<Scalar, N>& J, const V6& xdot, const Joints<Scalar, N>& max_rate,
             Joints<Scalar, N>& thetadot, const Joints<Scalar, N>* null_rate = nullptr, Scalar gate = Scalar(0)) {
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
      const Mat6 G = J * J.transpose();
      const Eigen::LLT<Mat6> llt(G + lambda2 * Mat6::Identity());
      thetadot = J.transpose() * llt.solve(xdot);
    } else {
      // G = J J^T as estimate_singular_values() formed it this call (a fixed Cholesky: Eigen's
      // LLT computes an L1 norm besides). Undamped, G's own factor from the estimate is the one.
      FixedCholesky<Scalar, 6> damped;
      const bool reuse = lambda2 == Scalar(0) && g_factored_;
      if (!reuse && !damped.factor(G_ + lambda2 * Mat6::Identity())) return false;  // not positive definite: no rate
      const FixedCholesky<Scalar, 6>& llt = reuse ? g_chol_ : damped;
      thetadot = J.transpose() * llt.solve(xdot);
      if (null_rate) {
        Scalar f = Scalar(0);  // the task's speed: its fastest joint, as a fraction of its limit
        for (int i = 0; i < N; ++i) {
          const Scalar r = (thetadot(i) < Scalar(0) ? -thetadot(i) : thetadot(i)) / max_rate(i);
          if (r > f) f = r;
        }
        const Scalar g = gate > Scalar(0) ? (f >= gate ? Scalar(1) : f / gate) : Scalar(1);
        if (g > Scalar(0)) thetadot += g * (*null_rate - J.transpose() * llt.solve(J * *null_rate));
      }
    }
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
      // Inverse iteration on G = J J^T through its Cholesky factor (kept for an undamped solve);
      // where G is not positive definite (an exact singularity) through G + mu I, a floor.
      G_ = J * J.transpose();
      const Mat6& G = G_;
      g_factored_ = g_chol_.factor(G);
      if (!g_factored_) {
        const Scalar mu = p_.sigma_threshold * p_.sigma_threshold * Scalar(1e-4);
        g_chol_.factor(G + mu * Mat6::Identity());
      }
      const FixedCholesky<Scalar, 6>& llt = g_chol_;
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
    // Power iteration for sigma_max (telemetry: the condition number): on J^T J for N = 6, on
    // the smaller G = J J^T (already formed) for N > 6.
    Scalar smax = Scalar(0);
    if constexpr (N == 6) {
      for (int k = 0; k < (warm_ ? 1 : kInitialIterations); ++k) {
        const VN w = J.transpose() * (J * v_max_);
        const Scalar wn = w.norm();
        if (wn > Scalar(0) && is_finite(wn)) v_max_ = w / wn;
      }
      smax = (J * v_max_).norm();
    } else {
      // |G u| for the unit u of the last step: <= lambda_max(G), and no less than u's Rayleigh
      // quotient (one 6x6 product fewer than forming that).
      Scalar l = Scalar(0);
      for (int k = 0; k < (warm_ ? 1 : kInitialIterations); ++k) {
        const V6 w = G_ * u_max_;
        const Scalar wn = w.norm();
        if (wn > Scalar(0) && is_finite(wn)) {
          u_max_ = w / wn;
          l = wn;
        }
      }
      smax = scalar_sqrt(l);
    }
    warm_ = true;
    tel_.sigma_min = smin;
    tel_.sigma_max = smax;
    tel_.condition = smin > Scalar(0) ? tel_.sigma_max / smin : std::numeric_limits<Scalar>::max();
    return lu_ok;
  }

  ResolvedRateParams<Scalar> p_;
  ResolvedRateTelemetry<Scalar> tel_;
  FixedLu<Scalar, 6> lu_;
  VN v_min_ = VN::Zero(), v_max_ = VN::Zero();  ///< right singular vector estimates (N = 6)
  V6 u_min_ = V6::Constant(Scalar(1) / scalar_sqrt(Scalar(6)));  ///< left, for N > 6
  V6 u_max_ = u_min_;
  struct None {};
  std::conditional_t<(N > 6), Mat6, None> G_{};  ///< N > 6: J J^T of this call
  std::conditional_t<(N > 6), FixedCholesky<Scalar, 6>, None> g_chol_{};  ///< ... its factor (or G + mu I's)
  bool g_factored_ = false;  ///< g_chol_ is G's own factor
  bool warm_ = false;
};

/// Joint-limit avoidance for a redundant arm: what the null space should do.
template <class Scalar>
struct NullSpaceParams {
  Scalar gain = Scalar(0);          ///< fraction of each joint's rate limit at full push; 0: off
  Scalar zone_rad = Scalar(0.5);    ///< the push starts this far from a limit (rad or m)
  Scalar margin_rad = Scalar(0.1);  ///< ... and is full this far from it
  /// The push is gated by the task's speed: whole once the task's fastest joint moves faster
  /// than this fraction of its rate limit, proportionally less below, nothing at rest.
  Scalar gate_rate_fraction = Scalar(0.01);
};

/// z = -grad H(q), H = sum_i h_i(q_i): per joint, with d_lo = q - lower, d_hi = upper - q and the
/// ramp s(d) = clamp((zone - d) / (zone - margin), 0, 1),
///   z_i = gain * max_rate_i * (s(d_lo)^2 - s(d_hi)^2)
/// (h_i' = -z_i: a cost that is flat in the middle of the range and rises as a cubic towards each
/// limit). Continuous and once differentiable in q, bounded by gain * max_rate, and exactly 0 for
/// every joint farther than `zone` from both of its limits: an arm at rest there does not move.
template <class Scalar, int N>
Joints<Scalar, N> joint_limit_rate(const Joints<Scalar, N>& q, const Joints<Scalar, N>& lower,
                                   const Joints<Scalar, N>& upper, const Joints<Scalar, N>& max_rate,
                                   const NullSpaceParams<Scalar>& p) {
  const Scalar width = p.zone_rad - p.margin_rad;
  auto ramp = [&](Scalar d) {
    const Scalar r = (p.zone_rad - d) / width;
    return r <= Scalar(0) ? Scalar(0) : r >= Scalar(1) ? Scalar(1) : r;
  };
  Joints<Scalar, N> z;
  for (int i = 0; i < N; ++i) {
    const Scalar lo = ramp(q(i) - lower(i)), hi = ramp(upper(i) - q(i));
    z(i) = p.gain * max_rate(i) * (lo * lo - hi * hi);
  }
  return z;
}

}  // namespace ntrfc

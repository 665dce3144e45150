// The wrench conditioning of force/moment accommodation, in the sensor frame {S}:
//
//   F_S (raw, on the arm) - payload(theta_A)     [kinematics policy: gravity, optional inertia]
//     - bias                                     tare on command, at the current pose
//     -> first-order low-pass                    off by default
//     -> continuous deadband per axis            force (N) and moment (N m) half-widths
//   then the kinematics policy transforms it to {M} and the law applies K_F.
//
// The tare averages a fixed number of ticks (bounded); the output keeps running meanwhile and
// the new bias takes effect when the average is complete.
#pragma once

#include <cmath>
#include <cstdint>

#include "ntrfc/deadband.hpp"
#include "ntrfc/types.hpp"

namespace ntrfc {

template <class Scalar, int NCart>
struct FmaParams {
  Cartesian<Scalar, NCart> deadband_S = Cartesian<Scalar, NCart>::Zero();  ///< half-widths in {S}
  Scalar lpf_cutoff_hz = Scalar(0);  ///< first-order low-pass corner; 0 turns it off

  bool valid() const {
    if (!all_finite(deadband_S) || !is_finite(lpf_cutoff_hz) || lpf_cutoff_hz < Scalar(0)) return false;
    for (int i = 0; i < NCart; ++i) {
      if (deadband_S(i) < Scalar(0)) return false;
    }
    return true;
  }
};

template <class Scalar, int NCart>
class WrenchConditioner {
 public:
  using Wrench = Cartesian<Scalar, NCart>;

  /// dt_s > 0 and valid params, else false (and nothing changes).
  bool configure(const FmaParams<Scalar, NCart>& p, Scalar dt_s) {
    if (!p.valid() || !(dt_s > Scalar(0))) return false;
    p_ = p;
    if (p.lpf_cutoff_hz > Scalar(0)) {
      const Scalar tau = Scalar(1) / (Scalar(2) * Scalar(3.14159265358979323846) * p.lpf_cutoff_hz);
      alpha_ = dt_s / (tau + dt_s);
    } else {
      alpha_ = Scalar(1);
    }
    reset();
    return true;
  }

  /// Clears the filter (the next sample initialises it) and any tare in progress; keeps the bias.
  void reset() {
    filtered_.setZero();
    primed_ = false;
    tare_left_ = 0;
  }

  /// Start a tare: the next `ticks` payload-compensated readings are averaged into the bias.
  void request_tare(std::uint16_t ticks) {
    tare_total_ = ticks > 0 ? ticks : 1;
    tare_left_ = tare_total_;
    tare_sum_.setZero();
  }
  bool taring() const { return tare_left_ > 0; }
  const Wrench& bias() const { return bias_; }
  void set_bias(const Wrench& b) { bias_ = b; }

  /// One tick: payload-compensated F_S in, conditioned wrench in {S} out.
  Wrench step(const Wrench& F_S_compensated) {
    if (tare_left_ > 0) {
      tare_sum_ += F_S_compensated;
      if (--tare_left_ == 0) bias_ = tare_sum_ / static_cast<Scalar>(tare_total_);
    }
    const Wrench x = F_S_compensated - bias_;
    if (!primed_) {
      filtered_ = x;
      primed_ = true;
    } else {
      filtered_ += alpha_ * (x - filtered_);
    }
    return shrink_deadband<Scalar, NCart>(filtered_, p_.deadband_S);
  }

 private:
  FmaParams<Scalar, NCart> p_{};
  Scalar alpha_ = Scalar(1);
  Wrench bias_ = Wrench::Zero();
  Wrench filtered_ = Wrench::Zero();
  Wrench tare_sum_ = Wrench::Zero();
  std::uint16_t tare_left_ = 0, tare_total_ = 1;
  bool primed_ = false;
};

}  // namespace ntrfc

// The safety supervisor: one state machine over the whole board, called once per tick before
// the controller step. It watches every input and the devices' status, applies the protective
// limits, and decides what the controller may do this tick:
//
//   disabled --enable()--> enabling --drives_enabled()--> enabled <--> holding
//        ^                                                   |            |
//        +----------------- reset() ---------- fault <-------+------------+
//   any state --estop--> emergency stop --(released, reset())--> disabled
//
//   enabled    the operator's command passes (rate-of-change limited in the controller)
//   holding    a recoverable condition (master link lost, CAN error-passive): the operator's
//              command ramps to zero within `hold_ramp_s` (default 0.1 s) and the NTRFC keeps
//              running, so in contact the FMA relieves the force and in free space the arm
//              stops; back to enabled when the condition clears
//   fault, emergency stop
//              the controller holds theta_C where it is (no step, no integration, zero rate from
//              this tick) and the board sends quick stop to the amplifiers. Leaving takes an
//              explicit reset() (refused while the cause is still present) and a new enable();
//              never a timeout.
//
// Every transition has a reason, is counted per reason and is kept in a small ring for the
// board's log and telemetry. Static memory, bounded work, no exceptions.
#pragma once

#include <array>
#include <cstdint>
#include <limits>

#include "ntrfc/types.hpp"

namespace ntrfc {

enum class SupervisorState : std::uint8_t { kDisabled = 0, kEnabling, kEnabled, kHolding, kFault, kEmergencyStop };

enum class StopReason : std::uint8_t {
  kNone = 0,
  // operator and board
  kEnableRequested,
  kDrivesEnabled,
  kDisableRequested,
  kReset,
  kRecovered,
  kEmergencyStop,
  // recoverable (holding)
  kMasterTimeout,
  kCanErrorPassive,
  // faults
  kNonFiniteInput,
  kFtStale,
  kFtFrozen,
  kFtSaturated,
  kFtFault,
  kServoHeartbeatLost,
  kServoEmcy,
  kServoFollowingError,
  kServoUnexpectedState,
  kServoFault,
  kCanBusOff,
  kDeadlineOverruns,
  kJointPositionLimit,
  kJointVelocityLimit,
  kContactForceLimit,
  kContactMomentLimit,
  kNumericSaturation,
  kCount
};

constexpr const char* to_string(SupervisorState s) {
  switch (s) {
    case SupervisorState::kDisabled: return "disabled";
    case SupervisorState::kEnabling: return "enabling";
    case SupervisorState::kEnabled: return "enabled";
    case SupervisorState::kHolding: return "holding";
    case SupervisorState::kFault: return "fault";
    case SupervisorState::kEmergencyStop: return "emergency stop";
  }
  return "?";
}

constexpr const char* to_string(StopReason r) {
  switch (r) {
    case StopReason::kNone: return "none";
    case StopReason::kEnableRequested: return "enable requested";
    case StopReason::kDrivesEnabled: return "drives enabled";
    case StopReason::kDisableRequested: return "disable requested";
    case StopReason::kReset: return "reset";
    case StopReason::kRecovered: return "condition cleared";
    case StopReason::kEmergencyStop: return "emergency stop input";
    case StopReason::kMasterTimeout: return "master link timeout";
    case StopReason::kCanErrorPassive: return "CAN error-passive";
    case StopReason::kNonFiniteInput: return "NaN or Inf in an input";
    case StopReason::kFtStale: return "F/T sensor stale";
    case StopReason::kFtFrozen: return "F/T sensor frozen";
    case StopReason::kFtSaturated: return "F/T sensor saturated";
    case StopReason::kFtFault: return "F/T sensor fault";
    case StopReason::kServoHeartbeatLost: return "servo heartbeat lost";
    case StopReason::kServoEmcy: return "servo EMCY";
    case StopReason::kServoFollowingError: return "servo following error";
    case StopReason::kServoUnexpectedState: return "servo unexpected CiA 402 state";
    case StopReason::kServoFault: return "servo fault";
    case StopReason::kCanBusOff: return "CAN bus-off";
    case StopReason::kDeadlineOverruns: return "control deadline overruns";
    case StopReason::kJointPositionLimit: return "joint position limit";
    case StopReason::kJointVelocityLimit: return "joint velocity limit";
    case StopReason::kContactForceLimit: return "contact force limit";
    case StopReason::kContactMomentLimit: return "contact moment limit";
    case StopReason::kNumericSaturation: return "fixed-point saturation in the controller";
    case StopReason::kCount: break;
  }
  return "?";
}

/// Device and bus conditions as the board reads them this tick (already reduced to flags).
enum class LinkStatus : std::uint8_t { kOk = 0, kStale, kFault };
enum class ServoCondition : std::uint8_t {
  kOk = 0, kNotEnabled, kHeartbeatLost, kEmcy, kUnexpectedState, kOtherFault, kBusOff
};
enum class BusCondition : std::uint8_t { kErrorActive = 0, kErrorPassive, kBusOff };

template <class Scalar, int NCart, int NJoint>
struct SupervisorLimits {
  using CartVec = Cartesian<Scalar, NCart>;
  using JointVec = Joints<Scalar, NJoint>;
  static constexpr Scalar kBig = std::numeric_limits<Scalar>::max();

  Scalar dt_s = Scalar(0.001);
  Scalar hold_ramp_s = Scalar(0.1);          ///< master lost: the command reaches zero within this
  /// After the drives are enabled the operator's command ramps up from zero at the hold ramp's
  /// rate (a soft start); false: at once (a simulated operator that ramps by itself).
  bool soft_start = true;
  std::uint16_t master_timeout_ticks = 20;   ///< stale for longer than this (or the link's fault): holding
  std::uint16_t ft_stale_ticks = 5;          ///< F/T not OK (stale) for longer than this: fault
  std::uint16_t ft_frozen_ticks = 500;       ///< 0.5 s without change on an axis while moving (0: not watched, a noiseless simulated sensor)
  Scalar ft_frozen_motion = Scalar(0.01);    ///< |thetadot_A| above which the arm "moves" (rad/s, m/s)
  CartVec ft_range = CartVec::Constant(kBig);  ///< |F_S(i)| at or beyond: saturated
  std::uint16_t overruns_in_row = 3;         ///< deadline overruns in a row: fault
  JointVec theta_min = JointVec::Constant(-kBig), theta_max = JointVec::Constant(kBig);
  Scalar theta_margin = Scalar(0.02);        ///< measured beyond a limit by more than this: fault
  JointVec thetadot_max = JointVec::Constant(kBig);  ///< measured above 1.5 x this: fault
  JointVec following_error_max = JointVec::Constant(kBig);  ///< |theta_C - theta_A|
  Scalar contact_force_max = kBig;           ///< |F_M| over the force axes (N)
  Scalar contact_moment_max = kBig;          ///< |F_M| over the moment axes (N m)
};

template <class Scalar, int NCart, int NJoint>
struct SupervisorInputs {
  Cartesian<Scalar, NCart> xdot_C = Cartesian<Scalar, NCart>::Zero();
  Cartesian<Scalar, NCart> F_S = Cartesian<Scalar, NCart>::Zero();
  Cartesian<Scalar, NCart> F_M = Cartesian<Scalar, NCart>::Zero();  ///< last tick's, from the controller
  Joints<Scalar, NJoint> theta_A = Joints<Scalar, NJoint>::Zero();
  Joints<Scalar, NJoint> thetadot_A = Joints<Scalar, NJoint>::Zero();
  Joints<Scalar, NJoint> theta_C = Joints<Scalar, NJoint>::Zero();  ///< last tick's command
  LinkStatus master = LinkStatus::kOk;
  LinkStatus ft = LinkStatus::kOk;
  ServoCondition servo = ServoCondition::kOk;
  BusCondition bus = BusCondition::kErrorActive;
  bool overran = false;         ///< the last tick missed its deadline
  bool estop = false;           ///< emergency-stop input asserted
  std::uint32_t saturations = 0;  ///< results the controller's last step saturated (fixed point)
};

template <class Scalar, int NCart, int NJoint>
class Supervisor {
 public:
  using Limits = SupervisorLimits<Scalar, NCart, NJoint>;
  using Inputs = SupervisorInputs<Scalar, NCart, NJoint>;
  using CartVec = Cartesian<Scalar, NCart>;

  struct Transition {
    SupervisorState from, to;
    StopReason reason;
    std::uint32_t tick;
  };
  static constexpr int kLog = 16;

  explicit Supervisor(const Limits& limits = Limits()) : lim_(limits) {}

  /// Operator/board requests. enable() from disabled; drives_enabled() once the amplifiers
  /// report operation enabled and the controller is armed; reset() from fault or emergency stop.
  bool enable() { return state_ == SupervisorState::kDisabled && go(SupervisorState::kEnabling, StopReason::kEnableRequested); }
  bool drives_enabled() {
    if (state_ != SupervisorState::kEnabling) return false;
    gain_ = lim_.soft_start ? Scalar(0) : Scalar(1);
    return go(SupervisorState::kEnabled, StopReason::kDrivesEnabled);
  }
  void disable() {
    if (state_ == SupervisorState::kEnabled || state_ == SupervisorState::kHolding || state_ == SupervisorState::kEnabling)
      go(SupervisorState::kDisabled, StopReason::kDisableRequested);
  }
  /// Refused while the last cause is still present (checked on the next update()).
  bool reset() {
    if (state_ != SupervisorState::kFault && state_ != SupervisorState::kEmergencyStop) return false;
    if (estop_input_ || cause_present_) return false;
    clear_watchdogs();
    return go(SupervisorState::kDisabled, StopReason::kReset);
  }

  /// One tick, before the controller step. Returns the operator command the controller gets
  /// this tick (ramped to zero while holding, zero when stopped).
  CartVec update(const Inputs& in) {
    ++tick_;
    estop_input_ = in.estop;
    const StopReason fault = check_faults(in);
    cause_present_ = fault != StopReason::kNone;
    if (in.estop && state_ != SupervisorState::kEmergencyStop) go(SupervisorState::kEmergencyStop, StopReason::kEmergencyStop);
    const bool active = state_ == SupervisorState::kEnabled || state_ == SupervisorState::kHolding ||
                        state_ == SupervisorState::kEnabling;
    if (active && fault != StopReason::kNone) go(SupervisorState::kFault, fault);

    const StopReason hold = check_hold(in);
    if (state_ == SupervisorState::kEnabled && hold != StopReason::kNone) go(SupervisorState::kHolding, hold);
    else if (state_ == SupervisorState::kHolding && hold == StopReason::kNone) go(SupervisorState::kEnabled, StopReason::kRecovered);

    // The command: full while enabled, ramped down while holding, zero otherwise.
    const Scalar step = lim_.dt_s / lim_.hold_ramp_s;
    if (state_ == SupervisorState::kEnabled) {
      gain_ = gain_ + step > Scalar(1) ? Scalar(1) : gain_ + step;  // ramps back up after a hold
    } else if (state_ == SupervisorState::kHolding) {
      gain_ = gain_ - step < Scalar(0) ? Scalar(0) : gain_ - step;
    } else {
      gain_ = Scalar(0);
    }
    if (state_ != SupervisorState::kEnabled && state_ != SupervisorState::kHolding) return CartVec::Zero();
    return all_finite(in.xdot_C) ? CartVec(in.xdot_C * gain_) : CartVec::Zero();
  }

  /// True when the controller must hold theta_C (fault, emergency stop, disabled, enabling).
  bool stop_motion() const { return state_ != SupervisorState::kEnabled && state_ != SupervisorState::kHolding; }
  /// True in the states whose reaction includes a quick stop to the amplifiers.
  bool quick_stop() const { return state_ == SupervisorState::kFault || state_ == SupervisorState::kEmergencyStop; }

  SupervisorState state() const { return state_; }
  StopReason last_reason() const { return last_reason_; }
  std::uint32_t count(StopReason r) const { return counts_[static_cast<std::size_t>(r)]; }
  std::uint32_t transitions() const { return n_transitions_; }
  /// The k-th most recent transition (k = 0: the last), k < min(kLog, transitions()).
  const Transition& recent(int k) const {
    return log_[static_cast<std::size_t>((n_transitions_ - 1 - static_cast<std::uint32_t>(k)) % kLog)];
  }
  std::uint32_t tick() const { return tick_; }
  const Limits& limits() const { return lim_; }

 private:
  bool go(SupervisorState to, StopReason why) {
    log_[n_transitions_ % kLog] = {state_, to, why, tick_};
    ++n_transitions_;
    ++counts_[static_cast<std::size_t>(why)];
    state_ = to;
    last_reason_ = why;
    return true;
  }

  void clear_watchdogs() {
    ft_bad_ = 0;
    overruns_ = 0;
    frozen_ = 0;
  }

  StopReason check_faults(const Inputs& in) {
    if (!all_finite(in.xdot_C) || !all_finite(in.F_S) || !all_finite(in.theta_A) || !all_finite(in.thetadot_A))
      return StopReason::kNonFiniteInput;
    // A fixed-point scalar has no NaN: a saturated result is its fault signal.
    if (in.saturations > 0) return StopReason::kNumericSaturation;
    switch (in.servo) {
      case ServoCondition::kHeartbeatLost: return StopReason::kServoHeartbeatLost;
      case ServoCondition::kEmcy: return StopReason::kServoEmcy;
      case ServoCondition::kUnexpectedState: return StopReason::kServoUnexpectedState;
      case ServoCondition::kOtherFault: return StopReason::kServoFault;
      case ServoCondition::kBusOff: return StopReason::kCanBusOff;
      default: break;
    }
    if (in.bus == BusCondition::kBusOff) return StopReason::kCanBusOff;
    overruns_ = in.overran ? static_cast<std::uint16_t>(overruns_ < 0xFFFF ? overruns_ + 1 : overruns_) : 0;
    if (overruns_ >= lim_.overruns_in_row) return StopReason::kDeadlineOverruns;
    // F/T: fault bits, stale, saturated, frozen.
    if (in.ft == LinkStatus::kFault) return StopReason::kFtFault;
    ft_bad_ = in.ft == LinkStatus::kStale ? static_cast<std::uint16_t>(ft_bad_ < 0xFFFF ? ft_bad_ + 1 : ft_bad_) : 0;
    if (ft_bad_ > lim_.ft_stale_ticks) return StopReason::kFtStale;
    for (int i = 0; i < NCart; ++i) {
      const Scalar a = in.F_S(i) < Scalar(0) ? -in.F_S(i) : in.F_S(i);
      if (a >= lim_.ft_range(i)) return StopReason::kFtSaturated;
    }
    if (check_frozen(in)) return StopReason::kFtFrozen;
    // Joints: position beyond the limits, velocity well beyond, following error. Written so that
    // a limit left at its default (the scalar's largest value) never overflows a fixed-point
    // scalar: the margin moves to the measured side, the factor becomes a division.
    for (int j = 0; j < NJoint; ++j) {
      if (in.theta_A(j) + lim_.theta_margin < lim_.theta_min(j) || in.theta_A(j) - lim_.theta_margin > lim_.theta_max(j))
        return StopReason::kJointPositionLimit;
      const Scalar v = in.thetadot_A(j) < Scalar(0) ? -in.thetadot_A(j) : in.thetadot_A(j);
      if (v / Scalar(1.5) > lim_.thetadot_max(j)) return StopReason::kJointVelocityLimit;
      const Scalar e = in.theta_C(j) - in.theta_A(j);
      if ((e < Scalar(0) ? -e : e) > lim_.following_error_max(j)) return StopReason::kServoFollowingError;
    }
    // Contact wrench (protective stop), watched only where a limit is set.
    const int nf = NCart < 3 ? NCart : 3;
    if (lim_.contact_force_max < Limits::kBig && exceeds(in.F_M, 0, nf, lim_.contact_force_max)) return StopReason::kContactForceLimit;
    if (lim_.contact_moment_max < Limits::kBig && exceeds(in.F_M, nf, NCart, lim_.contact_moment_max))
      return StopReason::kContactMomentLimit;
    return StopReason::kNone;
  }

  /// |v(from..to)| > limit, as |v / limit|^2 > 1: no square of a force (a fixed-point scalar's
  /// range is a few thousand).
  static bool exceeds(const CartVec& v, int from, int to, Scalar limit) {
    Scalar sq = Scalar(0);
    for (int i = from; i < to; ++i) {
      const Scalar q = v(i) / limit;
      sq += q * q;
    }
    return sq > Scalar(1);
  }

  /// An axis that has not changed for ft_frozen_ticks while some joint moves faster than
  /// ft_frozen_motion (a real sensor's noise always changes the counts).
  bool check_frozen(const Inputs& in) {
    bool moving = false;
    for (int j = 0; j < NJoint; ++j) {
      const Scalar v = in.thetadot_A(j) < Scalar(0) ? -in.thetadot_A(j) : in.thetadot_A(j);
      moving = moving || v > lim_.ft_frozen_motion;
    }
    bool any_still = false;
    for (int i = 0; i < NCart; ++i) any_still = any_still || in.F_S(i) == last_F_S_(i);
    last_F_S_ = in.F_S;
    frozen_ = moving && any_still ? static_cast<std::uint16_t>(frozen_ < 0xFFFF ? frozen_ + 1 : frozen_) : 0;
    return lim_.ft_frozen_ticks > 0 && frozen_ >= lim_.ft_frozen_ticks;
  }

  StopReason check_hold(const Inputs& in) {
    // kFault: the link device has already timed out (it counts its own silence); kStale (no
    // command yet, or a stale one) is counted here.
    master_bad_ = in.master == LinkStatus::kStale ? static_cast<std::uint16_t>(master_bad_ < 0xFFFF ? master_bad_ + 1 : master_bad_) : 0;
    if (in.master == LinkStatus::kFault || master_bad_ > lim_.master_timeout_ticks) return StopReason::kMasterTimeout;
    if (in.bus == BusCondition::kErrorPassive) return StopReason::kCanErrorPassive;
    return StopReason::kNone;
  }

  Limits lim_;
  SupervisorState state_ = SupervisorState::kDisabled;
  StopReason last_reason_ = StopReason::kNone;
  std::array<std::uint32_t, static_cast<std::size_t>(StopReason::kCount)> counts_{};
  std::array<Transition, kLog> log_{};
  std::uint32_t n_transitions_ = 0, tick_ = 0;
  std::uint16_t master_bad_ = 0, ft_bad_ = 0, overruns_ = 0, frozen_ = 0;
  CartVec last_F_S_ = CartVec::Constant(std::numeric_limits<Scalar>::max());
  Scalar gain_ = Scalar(0);
  bool estop_input_ = false, cause_present_ = false;
};

}  // namespace ntrfc

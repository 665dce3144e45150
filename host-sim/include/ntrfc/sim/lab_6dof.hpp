// The 6-dof host-sim board: the MuJoCo laboratory, its HAL devices, the firmware's supervisor
// and controller, and one supervised control tick, as a board runs it:
//
//   read master, F/T, joints -> Supervisor::update -> NtrfcController::step (held when the
//   supervisor stops) -> quick stop to the amps on a fault, else the command -> force reflection
//   -> the physics over one period
//
// Faults are injected through `faults` (fault-injection tests); the run stays deterministic.
#pragma once

#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "ntrfc/controller.hpp"
#include "ntrfc/hal/supervisor_inputs.hpp"
#include "ntrfc/serial_chain_kinematics.hpp"
#include "ntrfc/sim/devices_6dof.hpp"
#include "ntrfc/supervisor.hpp"

namespace ntrfc::sim {

/// What a fault-injection test can break, each from the tick it is set.
struct SimFaults6 {
  bool master_silent = false;        ///< no new master command (the link goes stale)
  bool ft_silent = false;            ///< no new F/T sample (stale)
  bool ft_frozen = false;            ///< the F/T repeats its last sample
  double ft_offset_N = 0;            ///< added to F_S on X (a large value saturates)
  bool ft_nan = false;               ///< the F/T sends NaN
  bool servo_heartbeat_lost = false;
  bool servo_emcy = false;
  bool servo_bus_off = false;
  bool servo_unexpected_state = false;  ///< a drive leaves operation enabled by itself
  bool can_error_passive = false;       ///< the bus degrades (recoverable: holding)
  double encoder_offset_rad = 0;        ///< added to joint 5's reading (a glitch beyond its limit)
  double velocity_gain = 1;             ///< joint 1's velocity reading multiplied (a glitch)
  int brake_joint = -1;              ///< a seized joint (following error in motion)
  bool overrun = false;              ///< every tick misses its deadline
  bool estop = false;                ///< the emergency-stop input
};

template <class S>
class Lab6 {
 public:
  using Kin = SerialChainKinematics<S, 6>;
  using Controller = NtrfcController<S, Kin>;
  using Sup = Supervisor<S, 6, 6>;

  explicit Lab6(const Scenario6& s) : s_(s), master_(s_), ft_(plant_), amps_(plant_, s.servo_mode) {
    error_ = plant_.load(s_);
    if (!error_.empty()) return;
    const SerialChainConfig<S, 6> kin = lab_kinematics<S>(s_);
    ctl_ = std::make_unique<Controller>(Kin(kin));
    typename Controller::Params p;
    p.dt_s = static_cast<S>(s_.dt_s());
    for (int i = 0; i < 3; ++i) {
      const size_t k = static_cast<size_t>(i);
      p.law.K_F(i) = static_cast<S>(s_.K_F_lin_m_per_Ns[k]);
      p.law.K_F(3 + i) = static_cast<S>(s_.K_F_ang_rad_per_Nms[k]);
      p.fma.deadband_S(i) = static_cast<S>(s_.deadband_N);
      p.fma.deadband_S(3 + i) = static_cast<S>(s_.deadband_Nm);
    }
    p.fma.lpf_cutoff_hz = static_cast<S>(s_.lowpass_hz);
    typename Sup::Limits lim;
    for (int i = 0; i < 6; ++i) {
      const size_t k = static_cast<size_t>(i);
      p.servo.kP(i) = static_cast<S>(s_.kP_Nm_per_rad[k]);
      p.servo.kD(i) = static_cast<S>(s_.kD_Nms_per_rad[k]);
      p.theta_min(i) = lim.theta_min(i) = kin.chain.joints[k].lower;
      p.theta_max(i) = lim.theta_max(i) = kin.chain.joints[k].upper;
      p.thetadot_max(i) = lim.thetadot_max(i) = static_cast<S>(s_.velocity_limit_rad_s[k]);
      lim.following_error_max(i) = static_cast<S>(s_.sup_following_error_deg * 3.14159265358979323846 / 180.0);
      lim.ft_range(i) = static_cast<S>(i < 3 ? s_.ft_range_N : s_.ft_range_Nm);
    }
    if (ctl_->configure(p) != ConfigStatus::kOk) {
      error_ = "the controller refused its parameters";
      return;
    }
    const double ticks_per_ms = s_.control_rate_hz * 1e-3;
    lim.dt_s = static_cast<S>(s_.dt_s());
    lim.hold_ramp_s = static_cast<S>(s_.hold_ramp_ms * 1e-3);
    lim.master_timeout_ticks = static_cast<std::uint16_t>(std::lround(s_.master_timeout_ms * ticks_per_ms));
    lim.ft_stale_ticks = static_cast<std::uint16_t>(s_.ft_stale_ticks);
    lim.ft_frozen_ticks = static_cast<std::uint16_t>(std::lround(s_.ft_frozen_ms * ticks_per_ms));
    lim.overruns_in_row = static_cast<std::uint16_t>(s_.overruns_in_row);
    lim.contact_force_max = static_cast<S>(s_.contact_force_max_N);
    lim.contact_moment_max = static_cast<S>(s_.contact_moment_max_Nm);
    sup_ = Sup(lim);

    // Bring-up: devices configured and active, the controller armed at the measured position,
    // the supervisor enabled once the drives are (they already hold the arm).
    hal::JointState<S, 6> st;
    if (!master_.configure() || !ft_.configure() || !amps_.configure() || amps_.read_state(st) != hal::DeviceStatus::kOk ||
        !ctl_->reset(st.theta_A) || !master_.activate() || !ft_.activate() || !amps_.activate()) {
      error_ = "the devices or the controller did not start";
      return;
    }
    out_.theta_C = st.theta_A;
    sup_.enable();
    sup_.drives_enabled();
    if (s_.tare) ctl_->request_tare(200);
  }

  const std::string& error() const { return error_; }

  /// One control period and the physics over it.
  void tick() {
    typename Controller::Inputs in;
    hal::DeviceStatus ms = master_.read_rate(in.xdot_C);
    if (faults.master_silent) {
      ms = hal::DeviceStatus::kStale;
      in.xdot_C = last_xdot_C_;
    }
    last_xdot_C_ = in.xdot_C;
    hal::DeviceStatus fs = ft_.read_wrench(in.F_S);
    if (faults.ft_silent) {
      fs = hal::DeviceStatus::kStale;
      in.F_S = last_F_S_;
    } else if (faults.ft_frozen) {
      in.F_S = last_F_S_;
    }
    in.F_S(0) += static_cast<S>(faults.ft_offset_N);
    if (faults.ft_nan) in.F_S(2) = std::numeric_limits<S>::quiet_NaN();
    last_F_S_ = in.F_S;
    hal::JointState<S, 6> st;
    const hal::DeviceStatus js = amps_.read_state(st);
    st.theta_A(4) += static_cast<S>(faults.encoder_offset_rad);
    st.thetadot_A(0) *= static_cast<S>(faults.velocity_gain);
    in.theta_A = st.theta_A;
    in.thetadot_A = st.thetadot_A;
    if (faults.brake_joint >= 0 && !braked_) {
      plant_.set_brake(faults.brake_joint, true);
      braked_ = true;
    }

    typename Sup::Inputs si = hal::supervisor_inputs(in, out_, ms, fs);
    si.servo = faults.servo_heartbeat_lost ? ServoCondition::kHeartbeatLost
               : faults.servo_emcy         ? ServoCondition::kEmcy
               : faults.servo_bus_off      ? ServoCondition::kBusOff
               : faults.servo_unexpected_state ? ServoCondition::kUnexpectedState
               : js != hal::DeviceStatus::kOk ? ServoCondition::kOtherFault
                                              : ServoCondition::kOk;
    si.bus = faults.can_error_passive ? BusCondition::kErrorPassive : BusCondition::kErrorActive;
    si.overran = faults.overrun;
    si.estop = faults.estop;
    in.xdot_C = sup_.update(si);

    in.master_ok = true;  // the supervisor owns the master's validity (it ramps the command down)
    in.ft_ok = fs == hal::DeviceStatus::kOk;
    in.joints_ok = js == hal::DeviceStatus::kOk;
    in.hold = sup_.stop_motion();
    ctl_->step(in, out_);
    xdot_C_used_ = in.xdot_C.template cast<double>();
    if (sup_.quick_stop()) {
      if (!stop_tick_) stop_tick_ = ticks_ + 1;
      plant_.quick_stop();
    } else {
      hal::JointCommand<S, 6> cmd;
      cmd.theta_C = out_.theta_C;
      cmd.thetadot_C = out_.thetadot_C;
      cmd.effort = out_.effort;
      amps_.write_command(cmd);
    }
    master_.write_reflection(out_.F_M);
    ++ticks_;

    master_.advance(s_.dt_s());
    const int sub = std::max(1, static_cast<int>(std::llround(s_.dt_s() / s_.physics_step_s)));
    for (int j = 0; j < sub; ++j) plant_.step();
  }

  /// Fault cleared by the operator: reset, then enable again (the drives are still holding).
  bool reset_and_enable() {
    if (braked_ && faults.brake_joint < 0) {
      for (int j = 0; j < 6; ++j) plant_.set_brake(j, false);
      braked_ = false;
    }
    if (!sup_.reset()) return false;
    hal::JointState<S, 6> st;
    if (amps_.read_state(st) != hal::DeviceStatus::kOk || !ctl_->reset(st.theta_A)) return false;
    plant_.release_quick_stop(st.theta_A.template cast<double>());
    stop_tick_ = 0;
    return sup_.enable() && sup_.drives_enabled();
  }

  SimFaults6 faults;

  ArmPlant6& plant() { return plant_; }
  const Sup& supervisor() const { return sup_; }
  const typename Controller::Outputs& last() const { return out_; }
  const SimMaster6<S>& master() const { return master_; }
  /// The operator command the controller got this tick (after the supervisor).
  const Vec<double, 6>& xdot_C() const { return xdot_C_used_; }
  std::uint64_t ticks() const { return ticks_; }
  /// The tick (1-based) on which the supervisor first sent the quick stop; 0: never.
  std::uint64_t stop_tick() const { return stop_tick_; }

 private:
  Scenario6 s_;
  ArmPlant6 plant_;
  SimMaster6<S> master_;
  SimForceTorque6<S> ft_;
  SimServoAmps6<S> amps_;
  std::unique_ptr<Controller> ctl_;
  Sup sup_;
  typename Controller::Outputs out_{};
  Cartesian<S, 6> last_xdot_C_ = Cartesian<S, 6>::Zero(), last_F_S_ = Cartesian<S, 6>::Zero();
  Vec<double, 6> xdot_C_used_ = Vec<double, 6>::Zero();
  std::uint64_t ticks_ = 0, stop_tick_ = 0;
  bool braked_ = false;
  std::string error_;
};

}  // namespace ntrfc::sim

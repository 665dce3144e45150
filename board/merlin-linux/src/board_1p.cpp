#include "ntrfc/board/board_1p.hpp"

#include "ntrfc/hal/supervisor_inputs.hpp"

#include <cmath>

namespace ntrfc::board {

const char* to_string(BoardPhase p) {
  switch (p) {
    case BoardPhase::kBringUp: return "bring-up";
    case BoardPhase::kEnabling: return "enabling";
    case BoardPhase::kRunning: return "running";
    case BoardPhase::kStopping: return "stopping";
    case BoardPhase::kStopped: return "stopped";
    case BoardPhase::kFault: return "fault";
  }
  return "?";
}

namespace {

constexpr std::uint32_t kStdMask = 0x7FFu | hal::CanFrame::kExtendedFlag | hal::CanFrame::kRtrFlag;

void add(DeviceFilters& d, std::uint32_t id, std::uint32_t mask = kStdMask) {
  if (d.n < d.f.size()) d.f[d.n++] = {id, mask};
}

std::array<hal::Cia402DriveConfig, 1> drives_of(const BoardConfig& c) {
  return {hal::Cia402DriveConfig{c.joints[0].node, c.joints[0].counts_per_unit(), c.joints[0].zero_counts}};
}

hal::Cia402MasterConfig master_config_of(const BoardConfig& c) {
  hal::Cia402MasterConfig m;
  m.period_ms = static_cast<std::uint8_t>(std::lround(1000.0 / c.control_rate_hz));
  m.heartbeat_producer_ms = static_cast<std::uint16_t>(c.heartbeat_producer_ms);
  m.heartbeat_timeout_ticks = static_cast<std::uint16_t>(c.ticks(c.heartbeat_timeout_ms));
  m.response_timeout_ticks = static_cast<std::uint16_t>(c.ticks(c.response_timeout_ms));
  return m;
}

hal::ati::Calibration calibration_of(const BoardConfig& c) {
  hal::ati::Calibration cal;
  cal.matrix = c.ft_matrix;
  cal.counts_per_force = c.ft_counts_per_force;
  cal.counts_per_torque = c.ft_counts_per_torque;
  return cal;
}

Board1P::Controller::Params params_of(const BoardConfig& c) {
  Board1P::Controller::Params p;
  p.dt_s = c.period_s();
  p.law.K_F(0) = c.k_F[0];
  p.law.rate_scale(0) = c.rate_scale[0];
  p.fma.deadband_S(0) = c.deadband[0];
  p.fma.lpf_cutoff_hz = c.lpf_cutoff_hz;
  p.servo.kP(0) = c.kP[0];
  p.servo.kD(0) = c.kD[0];
  p.theta_min(0) = c.joints[0].min;
  p.theta_max(0) = c.joints[0].max;
  p.thetadot_max(0) = c.joints[0].max_rate;
  p.thetaddot_max(0) = c.thetaddot_max;
  p.xddot_M_max(0) = c.xddot_max;
  return p;
}

Board1P::Sup::Limits supervisor_limits_of(const BoardConfig& c) {
  Board1P::Sup::Limits l;
  l.dt_s = c.period_s();
  l.hold_ramp_s = c.hold_ramp_ms * 1e-3;
  l.master_timeout_ticks = static_cast<std::uint16_t>(c.ticks(c.master_timeout_ms));
  l.ft_stale_ticks = static_cast<std::uint16_t>(c.ft_stale_ticks);
  l.ft_frozen_ticks = static_cast<std::uint16_t>(c.ticks(c.ft_frozen_ms));
  l.ft_range(0) = c.ft_range;
  l.overruns_in_row = static_cast<std::uint16_t>(c.overruns_in_row);
  l.theta_min(0) = c.joints[0].min;
  l.theta_max(0) = c.joints[0].max;
  l.thetadot_max(0) = c.joints[0].max_rate;
  l.following_error_max(0) = c.following_error_max;
  l.contact_force_max = c.contact_force_max;
  return l;
}

ServoCondition servo_condition_of(const hal::ServoAmplifiers<double, 1>& a) {
  if (a.phase() != hal::ServoPhase::kFault) return a.phase() == hal::ServoPhase::kEnabled ? ServoCondition::kOk : ServoCondition::kNotEnabled;
  switch (a.fault()) {
    case hal::ServoFault::kHeartbeatLost: return ServoCondition::kHeartbeatLost;
    case hal::ServoFault::kEmcy: return ServoCondition::kEmcy;
    case hal::ServoFault::kUnexpectedState: return ServoCondition::kUnexpectedState;
    case hal::ServoFault::kBusOff: return ServoCondition::kBusOff;
    default: return ServoCondition::kOtherFault;
  }
}

}  // namespace

DeviceFilters amp_filters(const BoardConfig& c) {
  DeviceFilters d;
  for (const auto& j : c.joints)
    for (std::uint32_t base : {hal::cia301::kEmcyBase, hal::cia301::kTpdo1Base, hal::cia301::kSdoTxBase, hal::cia301::kHeartbeatBase})
      add(d, base + j.node);
  return d;
}

DeviceFilters ft_filters(const BoardConfig& c) {
  DeviceFilters d;
  add(d, static_cast<std::uint32_t>(c.ft_base_id) << 4, kStdMask & ~0xFu);
  return d;
}

DeviceFilters master_filters(const BoardConfig& c) {
  DeviceFilters d;
  add(d, c.master_base_id);
  add(d, c.master_base_id + 1);
  if (c.master_station_control) add(d, c.master_base_id + 3);
  return d;
}

Board1P::Board1P(const BoardConfig& config, Buses buses)
    : config_(config),
      buses_(buses),
      amps_(buses.amps, drives_of(config), master_config_of(config), config.velocity_window),
      ft6_(buses.ft, config.ft_base_id, calibration_of(config), static_cast<std::uint16_t>(config.ft_stale_ticks)),
      ft_(ft6_, config.ft_axis),
      cal_reader_(buses.ft, config.ft_base_id, static_cast<std::uint16_t>(config.ticks(config.response_timeout_ms))),
      master6_(buses.master, config.master_base_id, static_cast<std::uint16_t>(config.ticks(config.master_timeout_ms))),
      master_(master6_, config.master_axis),
      tick_(controller_, master_, ft_, amps_),
      sup_(supervisor_limits_of(config)) {
  if (controller_.configure(params_of(config_)) != ConfigStatus::kOk) {
    fail("controller refused the configuration (ntrfc/servo_pd/joint limits)");
    return;
  }
  amps_.bring_up();
  if (config_.ft_calibration_from_bus) cal_reader_.start();
  else calibrated_ = true;
}

void Board1P::fail(const std::string& why) {
  if (phase_ != BoardPhase::kFault) fault_reason_ = why;
  phase_ = BoardPhase::kFault;
  phase_ticks_ = 0;
}

void Board1P::tick() {
  ++ticks_;
  ++phase_ticks_;
  switch (phase_) {
    case BoardPhase::kBringUp: bring_up(); break;
    case BoardPhase::kEnabling: enabling(); break;
    case BoardPhase::kRunning: running(); break;
    case BoardPhase::kStopping: stopping(); break;
    case BoardPhase::kStopped: break;
    case BoardPhase::kFault:
      // Station control after a supervisor stop: the quick stop is held until the operator's
      // reset (or a stop request). Otherwise the amplifiers hold their quick stop briefly, then
      // disable and NMT stop.
      if (resettable_ && !stop_requested_) {
        fault_wait();
        break;
      }
      if (!shut_down_) {
        amps_.service();
        if (phase_ticks_ > config_.ticks(50)) {
          amps_.shutdown();
          shut_down_ = true;
        }
      }
      break;
  }
}

void Board1P::drain_master() {
  // Keep the master link's queue short and its timeout current while the loop is not running.
  Cartesian<Scalar, 6> xdot;
  master6_.read_rate(xdot);
}

void Board1P::bring_up() {
  amps_.service();
  drain_master();
  if (!calibrated_) {
    using R = hal::ati::AtiCalibrationReader::Result;
    const R r = cal_reader_.poll();
    if (r == R::kDone) {
      ft6_.set_calibration(cal_reader_.calibration());
      calibrated_ = true;
    } else if (r != R::kBusy) {
      return fail(std::string("F/T sensor: calibration read-out ") + (r == R::kTimeout ? "timed out" : "gave a bad calibration") +
                  " at step " + std::to_string(cal_reader_.step()));
    }
  }
  if (amps_.phase() == hal::ServoPhase::kFault)
    return fail(std::string("servo amplifiers: ") + hal::to_string(amps_.fault()) + " (joint " + std::to_string(amps_.fault_joint()) + ")");
  if (stop_requested_) {
    amps_.shutdown();
    phase_ = BoardPhase::kStopped;
    return;
  }
  // Configured, calibrated, and a few cycles of TPDOs so that the actual position is known.
  if (amps_.phase() == hal::ServoPhase::kConfigured && calibrated_ && amps_.master().tpdo_count(0) >= 3) {
    if (config_.ft_tare) ft6_.tare();
    amps_.enable();
    phase_ = BoardPhase::kEnabling;
    phase_ticks_ = 0;
  }
}

void Board1P::enabling() {
  if (amps_.phase() == hal::ServoPhase::kEnabled) {
    // Arm the controller at the measured position (read_state consumes this period's TPDO),
    // then keep the drives on their actual position until the first step.
    if (!tick_.start()) return fail("control tick refused to start (a device did not configure or the joints did not read)");
    hal::JointCommand<Scalar, 1> hold;
    hold.theta_C = controller_.theta_C();
    amps_.write_command(hold);
    out_.theta_C = controller_.theta_C();
    sup_.enable();
    sup_.drives_enabled();
    phase_ = BoardPhase::kRunning;
    phase_ticks_ = 0;
    return;
  }
  amps_.service();
  drain_master();
  if (amps_.phase() == hal::ServoPhase::kFault)
    fail(std::string("servo amplifiers: ") + hal::to_string(amps_.fault()) + " while enabling");
}

hal::DeviceStatus Board1P::step_supervised() {
  // Read every device (the same order as ControlTick), then let the supervisor decide.
  Controller::Inputs in;
  const hal::DeviceStatus ms = master_.read_rate(in.xdot_C);
  const hal::DeviceStatus fs = ft_.read_wrench(in.F_S);
  hal::JointState<Scalar, 1> st;
  const hal::DeviceStatus js = amps_.read_state(st);
  in.theta_A = st.theta_A;
  in.thetadot_A = st.thetadot_A;

  Sup::Inputs si = hal::supervisor_inputs(in, out_, ms, fs);
  si.servo = servo_condition_of(amps_);
  const hal::CanBusState bus = buses_.amps.state();
  si.bus = bus == hal::CanBusState::kBusOff ? BusCondition::kBusOff
           : bus == hal::CanBusState::kErrorPassive ? BusCondition::kErrorPassive : BusCondition::kErrorActive;
  si.overran = overran_;
  si.estop = config_.master_station_control && master6_.estop(static_cast<std::uint16_t>(config_.ticks(config_.master_control_timeout_ms)));
  in.xdot_C = sup_.update(si);

  // The supervisor owns the master link's validity (it ramps the command down); the controller
  // still holds on a stale joint or F/T reading, and holds theta_C when the supervisor stops.
  in.master_ok = true;
  in.ft_ok = fs == hal::DeviceStatus::kOk;
  in.joints_ok = js == hal::DeviceStatus::kOk;
  in.hold = sup_.stop_motion();
  controller_.step(in, out_);
  if (sup_.quick_stop()) return hal::DeviceStatus::kFault;
  hal::JointCommand<Scalar, 1> cmd;
  cmd.theta_C = out_.theta_C;
  cmd.thetadot_C = out_.thetadot_C;
  cmd.effort = out_.effort;
  amps_.write_command(cmd);
  return hal::DeviceStatus::kOk;
}

void Board1P::running() {
  const bool stopped = step_supervised() == hal::DeviceStatus::kFault;
  ++running_ticks_;
  if (stopped) {
    // Controlled stop: theta_C held (this tick's step integrated nothing), quick stop now.
    amps_.quick_stop();
    stop_tick_ = ticks_;
    resettable_ = config_.master_station_control;
    resets_seen_ = master6_.reset_requests();  // only a request made after the stop counts
    return fail(std::string("supervisor: ") + to_string(sup_.last_reason()));
  }
  const auto& out = out_;
  if (out.status != StepStatus::kRunning) {
    ++held_steps_;  // an input was stale or invalid: the step held theta_C and measured nothing
  } else {
    f_ring_[valid_steps_ % f_ring_.size()] = out.F_M(0);
    ++valid_steps_;
    xdot_C_ = out.xdot_M(0) + out.xdot_F(0);  // s xdot_C: the operator's part of the sum (a held step has none)
  }
  if (config_.master_reflect) {
    Cartesian<Scalar, 6> F = Cartesian<Scalar, 6>::Zero();
    F(config_.master_axis < 3 ? config_.master_axis : 0) = out.F_M(0);
    master6_.write_reflection(F);
  }
  const bool time_up = config_.duration_s > 0 && static_cast<double>(running_ticks_) * config_.period_s() >= config_.duration_s;
  if (stop_requested_ || time_up) {
    amps_.quick_stop();
    phase_ = BoardPhase::kStopping;
    phase_ticks_ = 0;
  }
}

void Board1P::fault_wait() {
  // Keep reading the devices so that the supervisor sees whether the cause is still there (the
  // step holds theta_C), and keep the quick stop (or the fault reset) going to the drives.
  step_supervised();
  hal::JointCommand<Scalar, 1> none;
  amps_.write_command(none);
  if (master6_.reset_requests() != resets_seen_) {
    resets_seen_ = master6_.reset_requests();
    reset_pending_ = true;
  }
  if (!reset_pending_) return;
  if (amps_.phase() == hal::ServoPhase::kFault) {
    amps_.fault_reset();  // the drives first: the supervisor sees their fault as a present cause
    return;
  }
  if (amps_.phase() == hal::ServoPhase::kResetting) return;
  reset_pending_ = false;
  if (!sup_.reset() || !amps_.enable()) {
    ++resets_refused_;
    return;
  }
  ++resets_;
  resettable_ = false;
  fault_reason_.clear();
  stop_tick_ = 0;
  phase_ = BoardPhase::kEnabling;
  phase_ticks_ = 0;
}

void Board1P::stopping() {
  amps_.service();
  if (phase_ticks_ >= config_.ticks(20)) {
    tick_.stop();  // deactivate: disable voltage
    amps_.shutdown();
    phase_ = BoardPhase::kStopped;
  }
}

double Board1P::mean_F_M(int window) const {
  const std::uint64_t n = valid_steps_ < static_cast<std::uint64_t>(window) ? valid_steps_ : static_cast<std::uint64_t>(window);
  if (window <= 0 || n == 0 || n > f_ring_.size()) return NAN;
  double sum = 0;
  for (std::uint64_t k = 1; k <= n; ++k) sum += f_ring_[(valid_steps_ - k) % f_ring_.size()];
  return sum / static_cast<double>(n);
}

}  // namespace ntrfc::board

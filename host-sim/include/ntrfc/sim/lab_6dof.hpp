// The 6-dof host-sim board: the MuJoCo laboratory behind its HAL devices (devices_6dof.hpp), the
// firmware's controller on the lab's kinematics, and the one board runtime that runs them
// (hal/board_runtime.hpp): each tick() is the runtime's tick, then the master and the physics over
// one period. A supervisor stop holds the quick stop and waits for the operator's reset
// (request_reset()), as a lab's station would.
//
// Fault injection wraps the devices in the HAL's decorators (FaultSwitches, set by a campaign);
// a seized joint is the plant's own fault (set_brake). The run stays deterministic.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>

#include "ntrfc/config/controller_setup.hpp"
#include "ntrfc/controller.hpp"
#include "ntrfc/hal/board_runtime.hpp"
#include "ntrfc/hal/fault_devices.hpp"
#include "ntrfc/serial_chain_kinematics.hpp"
#include "ntrfc/sim/devices_6dof.hpp"
#include "ntrfc/supervisor.hpp"

namespace ntrfc::sim {

/// N: the arm's joints, 6 or 7 (the scenario's arm must have them).
template <class S, int N = 6>
class Lab6 {
 public:
  static constexpr int kJoints = N;
  using Kin = SerialChainKinematics<S, N>;
  using Controller = NtrfcController<S, Kin>;
  using Runtime = hal::BoardRuntime<Controller>;
  using Sup = typename Runtime::Sup;

  /// `faults`: wrap every device in its fault decorator, switched by the campaign (or nullptr).
  explicit Lab6(const Scenario6& s, const hal::FaultSwitches* faults = nullptr)
      : s_(s),
        faults_(faults ? faults : &no_faults_),
        master_(s_),
        ft_(plant_),
        amps_(plant_, s.servo_mode),
        faulty_(master_, ft_, amps_, nullptr, *faults_),
        ctl_(Kin(lab_kinematics<S, N>(s_))),
        runtime_(ctl_,
                 faults ? typename Runtime::Devices{faulty_.master, faulty_.ft, faulty_.amps, &faulty_.bus}
                        : typename Runtime::Devices{master_, ft_, amps_, nullptr},
                 limits(s_), options(s_)) {
    if (s_.joint_count() != N) {
      error_ = "the arm has " + std::to_string(s_.joint_count()) + " joints, this laboratory " + std::to_string(N);
      return;
    }
    error_ = plant_.load(s_);
    if (!error_.empty()) return;
    if (ctl_.configure(params(s_)) != ConfigStatus::kOk) {
      error_ = "the controller refused its parameters";
      return;
    }
    // Bring-up and enabling: the simulated devices are ready at once (three ticks, no time passes).
    for (int k = 0; k < 8 && runtime_.phase() != hal::RuntimePhase::kRunning; ++k) runtime_.tick();
    if (runtime_.phase() != hal::RuntimePhase::kRunning) error_ = std::string("the board did not start: ") + runtime_.fault_reason().c_str();
  }

  const std::string& error() const { return error_; }

  /// One control period and the physics over it.
  void tick() {
    runtime_.tick(hal::TickContext{faults_->overrun});
    master_.advance(s_.dt_s());
    const int sub = std::max(1, static_cast<int>(std::llround(s_.dt_s() / s_.physics_step_s)));
    for (int j = 0; j < sub; ++j) plant_.step();
  }

  /// The operator's reset after a supervisor stop (the runtime refuses it while the cause is there).
  void request_reset() { runtime_.request_reset(); }
  /// A seized joint (the plant's own fault): joint `j` held by a brake, or released.
  void set_brake(int j, bool on) { plant_.set_brake(j, on); }

  Runtime& runtime() { return runtime_; }
  ArmPlant6& plant() { return plant_; }
  const Sup& supervisor() const { return runtime_.supervisor(); }
  const typename Controller::Outputs& last() const { return runtime_.last().out; }
  const SimMaster6<S>& master() const { return master_; }
  /// The operator command the controller got this tick (after the supervisor).
  Vec<double, 6> xdot_C() const { return runtime_.last().in.xdot_C.template cast<double>(); }
  std::uint64_t ticks() const { return runtime_.ticks(); }
  /// The tick on which the supervisor sent the quick stop; 0: none since the last reset.
  std::uint64_t stop_tick() const { return runtime_.stop_tick(); }

 private:
  static typename Controller::Params params(const Scenario6& s) {
    if (s.joint_count() != N) return {};  // refused in the constructor
    return config::controller_params<typename Controller::Params, 6, N>(board_config_of(s));
  }

  static typename Sup::Limits limits(const Scenario6& s) {
    if (s.joint_count() != N) return {};  // refused in the constructor
    return config::supervisor_limits<typename Sup::Limits, 6, N>(board_config_of(s));
  }

  static hal::RuntimeOptions options(const Scenario6& s) {
    hal::RuntimeOptions o;
    o.wait_for_reset = true;
    const config::BoardConfig c = board_config_of(s);
    o.controller_tare_ticks = static_cast<std::uint16_t>(c.ft_tare ? c.ft_tare_ticks : 0);
    return o;
  }

  Scenario6 s_;
  hal::FaultSwitches no_faults_;
  const hal::FaultSwitches* faults_;
  ArmPlant6 plant_;
  SimMaster6<S> master_;
  SimForceTorque6<S> ft_;
  SimServoAmps6<S, N> amps_;
  hal::FaultDecorators<S, 6, N> faulty_;
  Controller ctl_;
  Runtime runtime_;
  std::string error_;
};

}  // namespace ntrfc::sim

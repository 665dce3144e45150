// The 1P laboratory in-process: the paper's 1P device and its environment (Plant1P) behind the
// HAL's mock hardware (an effort-mode amplifier, a perfect force sensor, the scripted operator),
// the firmware's controller, and the one board runtime that runs them. The scenario runner, the
// tuner, the benchmarks and the allocation test all use it.
#pragma once

#include <cmath>
#include <cstdint>

#include "ntrfc/controller.hpp"
#include "ntrfc/hal/board_runtime.hpp"
#include "ntrfc/hal/clock.hpp"
#include "ntrfc/identity_kinematics.hpp"
#include "ntrfc/sim/devices_1p.hpp"
#include "ntrfc/sim/scenario_1p.hpp"

namespace ntrfc::sim {

template <class Scalar>
NtrfcParams<Scalar, 1, 1> controller_params_1p(const Scenario1P& s) {
  NtrfcParams<Scalar, 1, 1> p;
  p.dt_s = static_cast<Scalar>(s.dt_s());
  p.law.K_F(0) = static_cast<Scalar>(s.k_F);
  p.law.law = s.law;
  p.law.boost = static_cast<Scalar>(s.boost);
  p.law.boost_rate(0) = static_cast<Scalar>(s.boost_rate_mps);
  p.law.tau_d_s = static_cast<Scalar>(s.tau_d_s);
  p.law.damping_cap = static_cast<Scalar>(s.damping_cap);
  p.fma.deadband_S(0) = static_cast<Scalar>(s.deadband_N);
  p.servo.kP(0) = static_cast<Scalar>(s.kP);
  p.servo.kD(0) = static_cast<Scalar>(s.kD);
  return p;
}

template <class Scalar>
class Lab1P {
 public:
  using Controller = NtrfcController<Scalar, IdentityKinematics<Scalar, 1>>;
  using Runtime = hal::BoardRuntime<Controller>;

  /// Brings the board up (the simulated devices are ready at once: three ticks, no time passes);
  /// ok() says whether it runs.
  explicit Lab1P(const Scenario1P& s)
      : s_(s),
        plant_(s.plant, s.plant_step_s),
        master_(clock_, s.op),
        ft_(plant_),
        amps_(plant_, s.kP, s.kD),
        configured_(controller_.configure(controller_params_1p<Scalar>(s)) == ConfigStatus::kOk),
        runtime_(controller_, {master_, ft_, amps_}, limits(s)) {
    plant_.set_state(s.initial_L_A_m, 0.0);
    if (!configured_) runtime_.fail("the controller refused the scenario's parameters");
    for (int k = 0; k < 8 && runtime_.phase() != hal::RuntimePhase::kRunning && !runtime_.done(); ++k) runtime_.tick();
  }

  bool ok() const { return runtime_.phase() == hal::RuntimePhase::kRunning; }
  /// The control tick at t = k dt (k: the periods run so far); the plant does not move.
  void control() {
    clock_.set_ns(static_cast<std::uint64_t>(std::llround(t_s() * 1e9)));
    runtime_.tick();
  }
  /// The plant over one period under the amplifier's force.
  void advance() {
    plant_.advance(amps_.f_A_N(), s_.dt_s());
    ++k_;
  }
  void tick() {
    control();
    advance();
  }

  double t_s() const { return static_cast<double>(k_) * s_.dt_s(); }
  Plant1P& plant() { return plant_; }
  Runtime& runtime() { return runtime_; }
  const typename Controller::Outputs& out() const { return runtime_.last().out; }
  double f_A_N() const { return amps_.f_A_N(); }

 private:
  /// The supervisor with its defaults (no protective limits: the paper's runs go where they go),
  /// but for two: no frozen-sensor watchdog (the simulated sensor is perfect, with no noise, and
  /// reads exactly 0 in free motion) and no soft start (the paper's operator ramps by itself; a
  /// step input stays a step).
  static typename Runtime::Sup::Limits limits(const Scenario1P& s) {
    typename Runtime::Sup::Limits l;
    l.dt_s = static_cast<Scalar>(s.dt_s());
    l.ft_frozen_ticks = 0;
    l.soft_start = false;
    return l;
  }

  Scenario1P s_;
  Plant1P plant_;
  hal::ManualClock clock_;
  ScriptedMaster1P<Scalar> master_;
  PlantForceSensor1P<Scalar> ft_;
  PlantEffortAmps1P<Scalar> amps_;
  Controller controller_;
  bool configured_;
  Runtime runtime_;
  long k_ = 0;
};

}  // namespace ntrfc::sim

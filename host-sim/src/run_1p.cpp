#include "ntrfc/sim/run_1p.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ntrfc/controller.hpp"
#include "ntrfc/fixed.hpp"
#include "ntrfc/hal/control_tick.hpp"
#include "ntrfc/identity_kinematics.hpp"
#include "ntrfc/sim/devices_1p.hpp"

namespace ntrfc::sim {
namespace {

template <class Scalar>
NtrfcParams<Scalar, 1, 1> controller_params(const Scenario1P& s) {
  NtrfcParams<Scalar, 1, 1> p;
  p.dt_s = static_cast<Scalar>(s.dt_s());
  p.law.K_F(0) = static_cast<Scalar>(s.k_F);
  p.fma.deadband_S(0) = static_cast<Scalar>(s.deadband_N);
  p.servo.kP(0) = static_cast<Scalar>(s.kP);
  p.servo.kD(0) = static_cast<Scalar>(s.kD);
  return p;
}

template <class Scalar>
Summary1P run(const Scenario1P& s, Trace1P* trace, std::vector<double>& f_M) {
  using Controller = NtrfcController<Scalar, IdentityKinematics<Scalar, 1>>;
  Summary1P sum;
  Plant1P plant(s.plant, s.plant_step_s);
  plant.set_state(s.initial_L_A_m, 0.0);
  SimClock clock;
  ScriptedMaster1P<Scalar> master(clock, s.op);
  PlantForceSensor1P<Scalar> ft(plant);
  PlantActuator1P<Scalar> actuator(plant);

  reset_fixed_overflows();
  Controller controller;
  if (controller.configure(controller_params<Scalar>(s)) != ConfigStatus::kOk) return sum;
  hal::ControlTick<Controller, Scalar> tick(controller, master, ft, actuator);
  if (!tick.start()) return sum;

  const double dt = s.dt_s();
  const long n = std::lround(s.duration_s / dt);
  f_M.clear();
  f_M.reserve(static_cast<size_t>(n));
  long i_contact = -1;
  for (long k = 0; k < n; ++k) {
    clock.t_s = static_cast<double>(k) * dt;
    const double f = plant.contact_force();
    const auto& out = tick.tick();
    if (out.status != StepStatus::kRunning) ++sum.held_ticks;
    if (i_contact < 0 && plant.in_contact()) i_contact = k;
    f_M.push_back(f);
    sum.max_pull_N = std::max(sum.max_pull_N, f);
    if (trace) {
      trace->t_s.push_back(clock.t_s);
      trace->xdot_C.push_back(s.op.at(clock.t_s));
      trace->xdot_F.push_back(static_cast<double>(out.xdot_F(0)));
      trace->xdot_M.push_back(static_cast<double>(out.xdot_M(0)));
      trace->L_C.push_back(static_cast<double>(out.theta_C(0)));
      trace->L_A.push_back(plant.L_A());
      trace->f_M.push_back(f);
      trace->f_A.push_back(actuator.f_A_N());
      trace->contact.push_back(plant.in_contact() ? 1 : 0);
    }
    plant.advance(actuator.f_A_N(), dt);
  }
  tick.stop();
  sum.fixed_overflows = fixed_overflows();

  // Steady state of Eq. 8, with the shrinking deadband shifting the force by its half-width.
  const double q = s.op.rate_mps / s.k_F;
  sum.f_Mss_theory_N = q + std::copysign(s.deadband_N, q);
  sum.x_ss_theory_m = -sum.f_Mss_theory_N / s.plant.k_E;
  sum.L_A_final_m = plant.L_A();
  sum.separations = plant.separations();
  sum.contacted = i_contact >= 0;
  if (!sum.contacted) return sum;
  sum.t_contact_s = static_cast<double>(i_contact) * dt;
  const auto i0 = static_cast<size_t>(i_contact);
  sum.metrics = response_metrics(f_M, dt, i0);
  sum.f_Mss_N = sum.metrics.final_value;
  sum.x_ss_m = plant.x();
  sum.stable = decays(f_M, i0, sum.f_Mss_theory_N);
  return sum;
}

template <class Scalar>
std::vector<double> free_step(const Scenario1P& s, double step_m, double duration_s) {
  using Controller = NtrfcController<Scalar, IdentityKinematics<Scalar, 1>>;
  Scenario1P free = s;
  free.plant.L_0 = std::numeric_limits<double>::infinity();  // no environment
  Plant1P plant(free.plant, free.plant_step_s);
  plant.set_state(0.0, 0.0);
  Controller c;
  std::vector<double> y;
  if (c.configure(controller_params<Scalar>(free)) != ConfigStatus::kOk || !c.reset(Joints<Scalar, 1>::Zero()))
    return y;
  const double dt = s.dt_s();
  const long n = std::lround(duration_s / dt);
  typename Controller::Inputs in;
  typename Controller::Outputs out;
  in.master_ok = in.ft_ok = in.joints_ok = true;
  for (long k = 0; k < n; ++k) {
    in.xdot_C(0) = static_cast<Scalar>(k == 0 ? step_m / dt : 0.0);
    in.theta_A(0) = static_cast<Scalar>(plant.L_A());
    in.thetadot_A(0) = static_cast<Scalar>(plant.Ldot_A());
    y.push_back(plant.L_A());
    c.step(in, out);
    plant.advance(static_cast<double>(out.effort(0)), dt);
  }
  return y;
}

/// Calls f with a value of the scenario's scalar type (its value is not used).
template <class Fn>
auto with_scalar(ScalarKind k, Fn&& f) {
  switch (k) {
    case ScalarKind::kFloat: return f(float{});
    case ScalarKind::kQ20: return f(Q20{});
    case ScalarKind::kQ16: return f(Q16{});
    case ScalarKind::kDouble: break;
  }
  return f(double{});
}

}  // namespace

std::vector<double> free_motion_step_firmware(const Scenario1P& s, double step_m, double duration_s) {
  return with_scalar(s.scalar, [&](auto x) { return free_step<decltype(x)>(s, step_m, duration_s); });
}

Summary1P run_1p_force(const Scenario1P& s, std::vector<double>& f_M) {
  return with_scalar(s.scalar, [&](auto x) { return run<decltype(x)>(s, nullptr, f_M); });
}

Summary1P run_1p(const Scenario1P& s, Trace1P* trace) {
  std::vector<double> f_M;
  return with_scalar(s.scalar, [&](auto x) { return run<decltype(x)>(s, trace, f_M); });
}

}  // namespace ntrfc::sim

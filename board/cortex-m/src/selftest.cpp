// ntrfc-cm-selftest: the firmware core on the target, checked against the host.
//   1p      the paper's 1P closed loop, the plant compiled in (plant_1p_lite.hpp) behind the HAL's
//           mock hardware, the one board runtime (hal::BoardRuntime) ticked by SysTick at 1 kHz:
//           the steady contact force must be within 0.5% of xdot_C / k_F, with no held tick, no
//           overrun, and the board still running (no supervisor stop)
//   6dof    the 6-dof step on the recorded inputs of vectors/step6_vectors.hpp: every output
//           within 1e-3 of its full scale of the double core's, the same status every tick
//   fault   executes an undefined instruction: the HardFault handler must report (exit 3)
//   assert  indexes an Eigen vector out of range: the failure handler must report (exit 2)
// The mode is the last word of the semihosting command line (qemu-run MACHINE IMAGE MODE).
// Each self-test is a template on the scalar: a new scalar is one more line in kModes.
#include <cstdint>

#include "ntrfc/cm/plant_1p_lite.hpp"
#include "ntrfc/cm/runtime.hpp"
#include "ntrfc/controller.hpp"
#include "ntrfc/fixed.hpp"
#include "ntrfc/hal/board_runtime.hpp"
#include "ntrfc/hal/clock.hpp"
#include "ntrfc/hal/mock/plant_1p_devices.hpp"
#include "ntrfc/identity_kinematics.hpp"
#include "step6_setting.hpp"
#include "step6_vectors.hpp"

namespace {

using namespace ntrfc;
using cm::Line;

// --- the 1P closed loop -----------------------------------------------------------------------

// The paper's scenario (host-sim/scenarios/1p_paper.toml), with the unilateral wall.
constexpr double kDt = 0.001;          // s, 1 kHz
constexpr int kTicks1P = 5000;         // 5 s
constexpr int kWindow1P = 500;         // the steady value: mean of the last 0.5 s
constexpr double kRate = 0.1;          // m/s after the ramp
constexpr double kRampS = 1.0;         // s
constexpr double kKF = -0.0225;        // m/(N s)
constexpr double kKP = 500, kKD = 75;  // N/m, N s/m
constexpr double kForceTolerance = 0.005;

// The board: the HAL's mock hardware for the 1P (the same devices host-sim's 1P laboratory runs)
// on the plant compiled in, the controller, and the one board runtime.
template <class Scalar>
struct Loop1P {
  using Controller = NtrfcController<Scalar, IdentityKinematics<Scalar, 1>>;
  using Runtime = hal::BoardRuntime<Controller>;
  cm::Plant1PLite plant{cm::Plant1PLiteParams{}, 1e-4};  // 10 plant steps per tick, as host-sim
  int k = 0;
  hal::ManualClock clock;
  hal::mock::ScriptedMaster1P<Scalar> master{clock, hal::mock::RateProfile{kRate, kRampS, 0.0, 0.0}};
  hal::mock::PlantForceSensor1P<Scalar, cm::Plant1PLite> sensor{plant};
  hal::mock::PlantEffortAmps1P<Scalar, cm::Plant1PLite> amps{plant, kKP, kKD};
  Controller controller;
  Runtime runtime{controller, {master, sensor, amps}, limits()};
  int contact_tick = -1, held = 0, overruns = 0;
  double sum = 0, lo = 1e9, hi = -1e9;
  volatile bool done = false;
  bool last_overran = false;

  // As host-sim's 1P laboratory: no protective limits, no frozen-sensor watchdog (the plant's
  // sensor is perfect: exactly 0 in free motion), no soft start (the operator ramps).
  static typename Runtime::Sup::Limits limits() {
    typename Runtime::Sup::Limits l;
    l.dt_s = static_cast<Scalar>(kDt);
    l.ft_frozen_ticks = 0;
    l.soft_start = false;
    return l;
  }

  // The SysTick handler: one control period, then the plant moves on by one period.
  void on_tick() {
    if (done) return;
    const double f = plant.contact_force();
    clock.set_ns(static_cast<std::uint64_t>(k) * 1000000ULL);
    runtime.tick(hal::TickContext{last_overran});
    if (runtime.last().out.status != StepStatus::kRunning) ++held;
    if (contact_tick < 0 && plant.in_contact()) contact_tick = k;
    if (k >= kTicks1P - kWindow1P) {
      sum += f;
      lo = f < lo ? f : lo;
      hi = f > hi ? f : hi;
    }
    plant.advance(amps.f_A_N(), kDt);
    if (++k == kTicks1P) done = true;
    last_overran = cm::systick_pending();  // the next tick came due while this one ran
    if (last_overran) ++overruns;
  }
};

template <class Loop>
Loop* g_loop = nullptr;
template <class Loop>
void loop_tick() {
  g_loop<Loop>->on_tick();
}

double absd(double x) { return x < 0 ? -x : x; }

template <class Scalar>
int selftest_1p(const char* scalar) {
  using L = Loop1P<Scalar>;
  static L loop;
  typename L::Controller::Params p;
  p.dt_s = static_cast<Scalar>(kDt);
  p.law.K_F(0) = static_cast<Scalar>(kKF);
  p.servo.kP(0) = static_cast<Scalar>(kKP);
  p.servo.kD(0) = static_cast<Scalar>(kKD);
  if (loop.controller.configure(p) != ConfigStatus::kOk) {
    Line().s("1P: configure refused").end();
    return cm::kCheckFailed;
  }
  // Bring-up and enabling: the mock devices are ready at once.
  for (int i = 0; i < 8 && loop.runtime.phase() != hal::RuntimePhase::kRunning; ++i) loop.runtime.tick();
  if (loop.runtime.phase() != hal::RuntimePhase::kRunning) {
    Line().s("1P: the board did not start: ").s(loop.runtime.fault_reason().c_str()).end();
    return cm::kCheckFailed;
  }
  g_loop<L> = &loop;
  ntrfc_cm_systick_hook = loop_tick<L>;
  cm::systick_start(cm::kCoreHz / 1000 - 1, true);
  while (!loop.done) __asm volatile("wfi");
  cm::systick_stop();
  ntrfc_cm_systick_hook = nullptr;

  const double theory = kRate / kKF;
  const double f_ss = loop.sum / kWindow1P;
  const double err = absd(f_ss / theory - 1.0);
  const double ripple = absd((loop.hi - loop.lo) / theory);
  const bool ok = loop.contact_tick >= 0 && err <= kForceTolerance && ripple <= kForceTolerance &&
                  loop.held == 0 && loop.overruns == 0 && loop.runtime.phase() == hal::RuntimePhase::kRunning;
  Line l;
  l.s("1P closed loop, ").s(scalar).s(" core, SysTick at 1 kHz, ").i(kTicks1P).s(" ticks: contact at ")
      .f(loop.contact_tick * kDt, 3).s(" s").end();
  l.s("  steady f_M (mean of the last 0.5 s) ").f(f_ss, 5).s(" N, xdot_C/k_F ").f(theory, 5).s(" N, error ")
      .f(err * 100, 4).s("% (limit 0.5%)").end();
  l.s("  last 0.5 s spans ").f(loop.lo, 5).s(" .. ").f(loop.hi, 5).s(" N; held ticks ").i(loop.held)
      .s("; overruns ").i(loop.overruns).s("; stack peak ").u(cm::stack_peak_bytes()).s(" B").end();
  l.s(ok ? "PASS 1p " : "FAIL 1p ").s(scalar).end();
  return ok ? cm::kPass : cm::kCheckFailed;
}

// --- the 6-dof step on recorded inputs ---------------------------------------------------------

template <class Scalar>
int selftest_6dof(const char* scalar, double tolerance) {
  using C = step6::Controller<Scalar>;
  static step6::Kin<Scalar> kin(bench::merlin_config<Scalar>());
  static C ctl(kin);
  static typename C::Inputs in;
  static typename C::Outputs out;
  Joints<Scalar, 6> q0;
  for (int j = 0; j < 6; ++j) q0(j) = static_cast<Scalar>(step6::kRecord[0].theta_A[j]);
  if (ctl.configure(step6::params<Scalar>(kin)) != ConfigStatus::kOk || !ctl.reset(q0)) {
    Line().s("6dof: configure or reset refused").end();
    return cm::kCheckFailed;
  }
  in.master_ok = in.ft_ok = in.joints_ok = true;
  double worst[step6::kGroups] = {};
  int worst_tick[step6::kGroups] = {};
  int status_mismatch = 0;
  for (int k = 0; k < step6::kTickCount; ++k) {
    const step6::Tick& r = step6::kRecord[k];
    for (int j = 0; j < 6; ++j) {
      in.xdot_C(j) = static_cast<Scalar>(r.xdot_C[j]);
      in.F_S(j) = static_cast<Scalar>(r.F_S[j]);
      in.theta_A(j) = static_cast<Scalar>(r.theta_A[j]);
      in.thetadot_A(j) = static_cast<Scalar>(r.thetadot_A[j]);
    }
    ctl.step(in, out);
    if (static_cast<int>(out.status) != r.status) ++status_mismatch;
    const float* expected[4] = {r.thetadot_C, r.theta_C, r.effort, r.F_M};
    const Joints<Scalar, 6>* got[4] = {&out.thetadot_C, &out.theta_C, &out.effort, &out.F_M};
    for (int g = 0; g <= 4; ++g) {
      double e = 0;
      for (int j = 0; j < (g < 4 ? 6 : 1); ++j) {
        const double y = g < 4 ? static_cast<double>((*got[g])(j)) : static_cast<double>(out.sigma_min);
        const double ref = g < 4 ? static_cast<double>(expected[g][j]) : static_cast<double>(r.sigma_min);
        const double d = absd(y - ref) / static_cast<double>(step6::kFullScale[g]);
        e = d > e || !(d == d) ? d : e;  // a NaN counts as the worst
      }
      if (e > worst[g] || !(e == e)) {
        worst[g] = e;
        worst_tick[g] = k;
      }
    }
  }
  static const char* const kNames[step6::kGroups] = {"thetadot_C", "theta_C", "effort", "F_M", "sigma_min"};
  bool ok = status_mismatch == 0;
  Line l;
  l.s("6-dof step, ").s(scalar).s(" core, ").i(step6::kTickCount)
      .s(" recorded ticks (regular workspace, then through the wrist singularity) vs the double core").end();
  for (int g = 0; g < step6::kGroups; ++g) {
    const bool g_ok = worst[g] <= tolerance;
    ok = ok && g_ok;
    l.s("  ").s(kNames[g]).pad(14).s("max error / full scale ").f(worst[g] * 1e6, 2).s("e-6 at tick ").i(worst_tick[g])
        .s(g_ok ? "" : "  OVER").end();
  }
  l.s("  tolerance ").f(tolerance * 1e6, 0).s("e-6 of full scale; status mismatches ").i(status_mismatch)
      .s("; stack peak ").u(cm::stack_peak_bytes()).s(" B").end();
  l.s(ok ? "PASS 6dof " : "FAIL 6dof ").s(scalar).end();
  return ok ? cm::kPass : cm::kCheckFailed;
}

// --- the failure paths -------------------------------------------------------------------------

int provoke_fault() {
  Line().s("executing an undefined instruction").end();
  __asm volatile("udf #0");
  return cm::kCheckFailed;  // not reached if the handler works
}

int provoke_assert() {
  Line().s("indexing an Eigen vector of 6 at 6").end();
  Vec<float, 6> v = Vec<float, 6>::Zero();
  volatile int i = 6;
  volatile float x = v(i);
  (void)x;
  return cm::kCheckFailed;  // not reached if the assert is routed
}

struct Mode {
  const char* name;
  int (*run)();
};
const Mode kModes[] = {
    {"1p", [] { return selftest_1p<float>("float"); }},
    {"1p-q20", [] { return selftest_1p<Q20>("Q11.20 fixed-point"); }},
    {"6dof", [] { return selftest_6dof<float>("float", 1e-3); }},
    {"fault", provoke_fault},
    {"assert", provoke_assert},
};

bool same(const char* a, const char* b) {
  int k = 0;
  while (a[k] != '\0' && a[k] == b[k]) ++k;
  return a[k] == b[k];
}

}  // namespace

int main() {
  char cmd[96];
  cm::command_line(cmd, sizeof cmd);
  const char* mode = cmd;
  for (const char* p = cmd; *p != '\0'; ++p) {
    if (*p == ' ') mode = p + 1;
  }
  for (const Mode& m : kModes) {
    if (same(mode, m.name)) return m.run();
  }
  Line l;
  l.s("usage: qemu-run MACHINE ntrfc-cm-selftest.elf MODE; modes:");
  for (const Mode& m : kModes) l.s(" ").s(m.name);
  l.s(" (got '").s(mode).s("')").end();
  return cm::kUsage;
}

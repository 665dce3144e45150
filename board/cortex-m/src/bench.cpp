// ntrfc-cm-bench: instructions per control tick on the target, flash, RAM and peak stack.
// Run under qemu with -icount (qemu-run --icount 7): every instruction advances virtual time by
// 2^7 ns and SysTick, clocked from it, counts instructions. DWT CYCCNT is not emulated.
//
//   calibration  SysTick counts per instruction from a two-instruction loop run 500 and 1,500
//                times (2,000 instructions apart); a block of 256 NOPs must then measure 256 +- 1
//                instructions, else exit 1
//   a path       counts across one call, minus those of an empty call, / counts per instruction:
//                the instructions of the call's body (its call and return excluded); the mean of
//                kCalls warm calls (after kWarmup: the first call after reset iterates longer)
//   stack        the stack is painted before each path and the deepest change read after: the
//                whole stack in use then (main's and the meter's frames included)
//
// Paths (each a template on the scalar: a new scalar is one more entry in main):
//   1p-step      NtrfcController<Scalar, IdentityKinematics<1>>::step (the paper's 1P gains)
//   1p-tick      hal::BoardRuntime::tick for the 1P on devices with fixed readings: the device
//                reads, the supervisor, the step, the command and the reflection
//   6dof-nominal the benchmark arm (board/cortex-m/vectors/bench_6dof_setting.hpp) at its nominal pose
//   6dof-singular the same at q5 = 0.005 rad (damped least squares engaged)
// Built three times: ntrfc-cm-bench runs the float core (the 1P and the arm); the shipped fixed-point
// design (Q11.20) runs in two images, as the two boards would flash them: ntrfc-cm-bench-q20
// (NTRFC_CM_BENCH_FIXED=1) the 1P board (its step and its board tick), ntrfc-cm-bench-q20-6dof
// (NTRFC_CM_BENCH_FIXED=2) the arm's step (the geometry and solve in float).
// ntrfc-cm-bench-7dof (NTRFC_CM_BENCH_7DOF) runs the 7-joint step in float (the Panda, the null
// space's joint-limit avoidance on; its own image: beside the others it would pass the M3's flash).
// Output: a line "RESULT <cpu> <scalar> <key> <value>" per figure ("-" for the image's own
// figures); tools/bench/cortex-m reads them.
#include <cstdint>

#include "bench_6dof_setting.hpp"
#include "ntrfc/cm/runtime.hpp"
#include "ntrfc/controller.hpp"
#include "ntrfc/fixed.hpp"
#include "ntrfc/mixed_kinematics.hpp"
#include "ntrfc/hal/board_runtime.hpp"
#include "ntrfc/identity_kinematics.hpp"

#ifndef NTRFC_CM_CPU_NAME
#define NTRFC_CM_CPU_NAME "cortex-m"
#endif

namespace {

using namespace ntrfc;
using cm::Line;

constexpr int kWarmup = 3;
constexpr int kCalls = 20;
const char* const kCpu = NTRFC_CM_CPU_NAME;

__attribute__((noinline)) void empty_call() { __asm volatile("" ::: "memory"); }
// 2n instructions of loop (subs, bne) plus the same entry and exit for every n.
__attribute__((noinline)) void spin(std::uint32_t n) {
  __asm volatile("1: subs %0, %0, #1\n bne 1b" : "+r"(n) : : "cc", "memory");
}
void spin_500() { spin(500); }
void spin_1500() { spin(1500); }
__attribute__((noinline)) void nops_256() { __asm volatile(".rept 256\n nop\n .endr" ::: "memory"); }

std::uint32_t counts(void (*f)()) {
  const std::uint32_t a = cm::systick_value();
  f();
  const std::uint32_t b = cm::systick_value();
  return (a - b) & 0xFFFFFFu;  // a down-counter; the reload (2^24 - 1) is far above one call
}

// Integer arithmetic only, so the meter adds no soft-float double code to the image.
struct Meter {
  long long per_1000 = 0;  // SysTick counts per 1,000 instructions
  long long empty = 0;     // counts of an empty call
  /// Instructions of f's body, x100.
  long long centi_instructions(void (*f)()) const {
    return (static_cast<long long>(counts(f)) - empty) * 100000 / per_1000;
  }
};

const char* g_scalar = "-";  // the scalar being measured, in the RESULT lines

void result(const char* key, long long value) {
  Line().s("RESULT ").s(kCpu).s(" ").s(g_scalar).s(" ").s(key).s(" ").i(value).end();
}

struct PathResult {
  long long mean = 0, max = 0;  // instructions x100
  std::uint32_t stack = 0;
};

PathResult measure(const Meter& m, void (*f)()) {
  for (int i = 0; i < kWarmup; ++i) f();
  cm::stack_repaint();
  PathResult r;
  long long sum = 0;
  for (int i = 0; i < kCalls; ++i) {
    const long long n = m.centi_instructions(f);
    sum += n;
    r.max = n > r.max ? n : r.max;
  }
  r.mean = sum / kCalls;
  r.stack = cm::stack_peak_bytes();  // the whole stack in use: main's and the meter's frames too
  return r;
}

std::uint32_t g_stack_peak = 0;

void report(const char* key, const char* what, const PathResult& r) {
  Line().s("  ").s(what).pad(44).fixed(r.mean, 2).s(" instructions (max ").fixed(r.max, 2).s("), stack peak ")
      .u(r.stack).s(" B").end();
  result(key, (r.mean + 50) / 100);
  g_stack_peak = r.stack > g_stack_peak ? r.stack : g_stack_peak;
}

// --- the paths -----------------------------------------------------------------------------

// The shaped FMA law with the 1P's parameters (docs/contact-transients.md).
template <class Law>
void set_shaped(Law& law) {
  using S = decltype(law.boost);
  law.law = FmaLaw::kShaped;
  law.boost = S(2);
  law.boost_rate.setConstant(S(0.01f));
  law.tau_d_s = S(0.01f);
  law.damping_cap = S(10);
}

template <class Scalar>
struct OneP {
  using Controller = NtrfcController<Scalar, IdentityKinematics<Scalar, 1>>;
  Controller ctl;
  typename Controller::Inputs in;
  typename Controller::Outputs out;
  bool setup(bool shaped = false) {
    typename Controller::Params p;
    p.law.K_F(0) = Scalar(-0.0225f);
    if (shaped) set_shaped(p.law);
    p.servo.kP(0) = Scalar(500);
    p.servo.kD(0) = Scalar(75);
    in.master_ok = in.ft_ok = in.joints_ok = true;
    in.xdot_C(0) = Scalar(0.1f);
    in.F_S(0) = Scalar(-4.4f);
    in.theta_A(0) = Scalar(0.104f);
    in.thetadot_A(0) = Scalar(0.01f);  // the damping's cap is computed from it
    return ctl.configure(p) == ConfigStatus::kOk && ctl.reset(in.theta_A);
  }
};

// Devices that return fixed readings, in the scalar (no plant, no double arithmetic): the one
// board runtime's own cost (the devices' virtual calls, the supervisor, the step, the command and
// the reflection) in contact.
template <class Scalar>
struct FixedMaster final : hal::MasterDevice<Scalar, 1> {
  hal::DeviceStatus read_rate(Cartesian<Scalar, 1>& x) override {
    x(0) = Scalar(0.1f);
    return hal::DeviceStatus::kOk;
  }
};
template <class Scalar>
struct FixedSensor final : hal::ForceTorqueSensor<Scalar, 1> {
  hal::DeviceStatus read_wrench(Cartesian<Scalar, 1>& F) override {
    F(0) = Scalar(-4.4f);
    return hal::DeviceStatus::kOk;
  }
};
template <class Scalar>
struct FixedAmps final : hal::ServoAmplifiers<Scalar, 1> {
  Scalar effort = Scalar(0);
  hal::DeviceStatus read_state(hal::JointState<Scalar, 1>& s) override {
    s.theta_A(0) = Scalar(0.104f);
    s.thetadot_A(0) = Scalar(0);
    return hal::DeviceStatus::kOk;
  }
  hal::DeviceStatus write_command(const hal::JointCommand<Scalar, 1>& c) override {
    effort = c.effort(0);
    return hal::DeviceStatus::kOk;
  }
  void quick_stop() override {}
  hal::ServoPhase phase() const override { return hal::ServoPhase::kEnabled; }
  hal::ServoFault fault() const override { return hal::ServoFault::kNone; }
  int fault_joint() const override { return -1; }
};

template <class Scalar>
struct OnePTick {
  using Controller = typename OneP<Scalar>::Controller;
  using Runtime = hal::BoardRuntime<Controller>;
  OneP<Scalar> p;
  FixedMaster<Scalar> master;
  FixedSensor<Scalar> sensor;
  FixedAmps<Scalar> amps;
  Runtime runtime{p.ctl, {master, sensor, amps}, typename Runtime::Sup::Limits()};
  bool setup() {
    if (!p.setup()) return false;
    for (int i = 0; i < 8 && runtime.phase() != hal::RuntimePhase::kRunning; ++i) runtime.tick();
    for (int i = 0; i < 200; ++i) runtime.tick();  // past the supervisor's soft start
    return runtime.phase() == hal::RuntimePhase::kRunning;
  }
};

template <class Scalar>
struct SixDof {
  using Kin = SerialChainKinematics<Scalar, 6>;
  using Controller = NtrfcController<Scalar, Kin>;
  Controller ctl{Kin(bench::merlin_config<Scalar>())};
  typename Controller::Inputs in;
  typename Controller::Outputs out;
  bool setup(bool singular, bool shaped = false) {
    const Joints<Scalar, 6> q = bench::pose<Scalar>(singular);
    in = bench::inputs<Scalar>(q);
    in.thetadot_A.setConstant(Scalar(0.01f));
    auto p = bench::params<Scalar>(ctl.kinematics());
    if (shaped) set_shaped(p.law);
    return ctl.configure(p) == ConfigStatus::kOk && ctl.reset(q);
  }
};

template <class Scalar>
OneP<Scalar> g_1p;
template <class Scalar>
OnePTick<Scalar> g_1p_tick;
template <class Scalar>
SixDof<Scalar> g_6dof;

template <class Scalar>
__attribute__((noinline)) void step_1p() {
  g_1p<Scalar>.ctl.step(g_1p<Scalar>.in, g_1p<Scalar>.out);
}
template <class Scalar>
__attribute__((noinline)) void tick_1p() {
  g_1p_tick<Scalar>.runtime.tick();
}
template <class Scalar>
__attribute__((noinline)) void step_6dof() {
  g_6dof<Scalar>.ctl.step(g_6dof<Scalar>.in, g_6dof<Scalar>.out);
}

template <class Scalar>
bool bench_scalar(const Meter& m, const char* scalar) {
  g_scalar = scalar;
  Line().s(kCpu).s(", ").s(scalar).s(" core: instructions per call (mean of ").i(kCalls).s(" warm calls)").end();
  if (!g_1p<Scalar>.setup() || !g_1p_tick<Scalar>.setup()) return false;
  report("1p-step", "1P step", measure(m, step_1p<Scalar>));
  report("1p-tick", "1P board tick (devices, supervisor, step, command)", measure(m, tick_1p<Scalar>));
  if (!g_1p<Scalar>.setup(true)) return false;
  report("1p-step-shaped", "1P step, shaped FMA law", measure(m, step_1p<Scalar>));
  if (!g_6dof<Scalar>.setup(false, true)) return false;
  report("6dof-nominal-shaped", "6-dof step, nominal, shaped FMA law", measure(m, step_6dof<Scalar>));
  if (!g_6dof<Scalar>.setup(false)) return false;
  const PathResult nominal = measure(m, step_6dof<Scalar>);
  report("6dof-nominal", "6-dof step, nominal", nominal);
  const bool nominal_ok = g_6dof<Scalar>.out.status == StepStatus::kRunning;
  if (!g_6dof<Scalar>.setup(true)) return false;
  const PathResult singular = measure(m, step_6dof<Scalar>);
  report("6dof-singular", "6-dof step, singular neighbourhood", singular);
  const bool damped = g_6dof<Scalar>.ctl.kinematics().rate_telemetry().lambda > Scalar(0);
  Line().s("  singular / nominal ").fixed(singular.mean * 100 / nominal.mean, 2).s("x; damping engaged in the singular path: ")
      .s(damped ? "yes" : "NO").end();
  return nominal_ok && damped && g_6dof<Scalar>.out.status == StepStatus::kRunning;
}

#if defined(NTRFC_CM_BENCH_FIXED) && NTRFC_CM_BENCH_FIXED == 1
// The shipped fixed-point design (docs/fixed-point.md), the 1P board: Q11.20 throughout, the step
// and the one board runtime's tick.
bool bench_fixed(const Meter& m) {
  g_scalar = "q20";
  Line().s(kCpu).s(", Q11.20 fixed-point core, the 1P board: instructions per call").end();
  if (!g_1p<Q20>.setup() || !g_1p_tick<Q20>.setup()) return false;
  report("1p-step", "1P step", measure(m, step_1p<Q20>));
  report("1p-tick", "1P board tick (devices, supervisor, step, command)", measure(m, tick_1p<Q20>));
  if (!g_1p<Q20>.setup(true)) return false;
  report("1p-step-shaped", "1P step, shaped FMA law", measure(m, step_1p<Q20>));
  return fixed_overflows() == 0;
}
#elif defined(NTRFC_CM_BENCH_FIXED)
// The shipped fixed-point design (docs/fixed-point.md), the arm: the controller in Q11.20 with the
// geometry and the solve in float (MixedPrecisionKinematics).
struct SixDofMixed {
  using Inner = SerialChainKinematics<float, 6>;
  using Kin = MixedPrecisionKinematics<Q20, float, Inner>;
  using Controller = NtrfcController<Q20, Kin>;
  Controller ctl{Kin(Inner(bench::merlin_config<float>()))};
  Controller::Inputs in;
  Controller::Outputs out;
  bool setup(bool singular) {
    const Joints<float, 6> qf = bench::pose<float>(singular);
    const auto inf = bench::inputs<float>(qf);
    Joints<Q20, 6> q;
    for (int i = 0; i < 6; ++i) {
      q(i) = Q20(qf(i));
      in.theta_A(i) = q(i);
      in.xdot_C(i) = Q20(inf.xdot_C(i));
      in.F_S(i) = Q20(inf.F_S(i));
    }
    in.master_ok = in.ft_ok = in.joints_ok = true;
    Controller::Params p;
    p.law.K_F.setConstant(Q20(-0.01f));
    Joints<float, 6> lo, hi, rate;
    ctl.kinematics().inner().limits(lo, hi, rate);
    for (int i = 0; i < 6; ++i) {
      p.theta_min(i) = Q20(lo(i));
      p.theta_max(i) = Q20(hi(i));
      p.thetadot_max(i) = Q20(rate(i) < 2000.0f ? rate(i) : 2000.0f);
    }
    return ctl.configure(p) == ConfigStatus::kOk && ctl.reset(q);
  }
};
SixDofMixed g_6dof_mixed;
__attribute__((noinline)) void step_6dof_mixed() { g_6dof_mixed.ctl.step(g_6dof_mixed.in, g_6dof_mixed.out); }

// The arm's controller in Q11.20 with the geometry and the solve in float.
bool bench_fixed(const Meter& m) {
  g_scalar = "q20";
  Line().s(kCpu).s(", Q11.20 fixed-point core (6-dof: float geometry and solve): instructions per call").end();
  if (!g_6dof_mixed.setup(false)) return false;
  const PathResult nominal = measure(m, step_6dof_mixed);
  report("6dof-nominal", "6-dof step, nominal", nominal);
  const bool nominal_ok = g_6dof_mixed.out.status == StepStatus::kRunning;
  if (!g_6dof_mixed.setup(true)) return false;
  const PathResult singular = measure(m, step_6dof_mixed);
  report("6dof-singular", "6-dof step, singular neighbourhood", singular);
  return nominal_ok && g_6dof_mixed.out.status == StepStatus::kRunning && fixed_overflows() == 0;
}
#endif

#ifdef NTRFC_CM_BENCH_7DOF
// The 7-joint step (issue 14): the Panda with joint 1 inside the null-space push's zone, and next
// to a shoulder-and-wrist singularity.
struct SevenDof {
  using Kin = SerialChainKinematics<float, 7>;
  using Controller = NtrfcController<float, Kin>;
  Controller ctl{Kin(bench::panda_config<float>())};
  Controller::Inputs in;
  Controller::Outputs out;
  bool setup(bool singular) {
    const Joints<float, 7> q = bench::pose7<float>(singular);
    in = bench::inputs<float>(q);
    in.thetadot_A.setConstant(0.01f);
    return ctl.configure(bench::params<float>(ctl.kinematics())) == ConfigStatus::kOk && ctl.reset(q);
  }
};
SevenDof g_7dof;
__attribute__((noinline)) void step_7dof() { g_7dof.ctl.step(g_7dof.in, g_7dof.out); }

bool bench_7dof(const Meter& m) {
  g_scalar = "float";
  Line().s(kCpu).s(", float core, 7 joints: instructions per call (mean of ").i(kCalls).s(" warm calls)").end();
  if (!g_7dof.setup(false)) return false;
  const PathResult nominal = measure(m, step_7dof);
  report("7dof-nominal", "7-dof step, nominal, null-space push on", nominal);
  const bool pushing = g_7dof.ctl.kinematics().null_rate().cwiseAbs().maxCoeff() > 0.0f;
  const bool nominal_ok = g_7dof.out.status == StepStatus::kRunning;
  if (!g_7dof.setup(true)) return false;
  const PathResult singular = measure(m, step_7dof);
  report("7dof-singular", "7-dof step, singular neighbourhood", singular);
  const bool damped = g_7dof.ctl.kinematics().rate_telemetry().lambda > 0.0f;
  Line().s("  singular / nominal ").fixed(singular.mean * 100 / nominal.mean, 2).s("x; null-space push in the nominal path: ")
      .s(pushing ? "yes" : "NO").s("; damping engaged in the singular path: ").s(damped ? "yes" : "NO").end();
  return nominal_ok && pushing && damped && g_7dof.out.status == StepStatus::kRunning;
}
#endif

}  // namespace

int main() {
  cm::systick_start(0xFFFFFFu, false);
  Meter m;
  m.per_1000 = (static_cast<long long>(counts(spin_1500)) - counts(spin_500)) / 2;
  m.empty = counts(empty_call);
  const long long check = m.per_1000 > 0 ? m.centi_instructions(nops_256) : 0;
  const bool calibrated = check >= 25500 && check <= 25700;
  Line().s(kCpu).s(": SysTick counts per 1,000 instructions ").i(m.per_1000).s("; a 256-NOP block measures ")
      .fixed(check, 2).s(" instructions").s(calibrated ? "" : "  CALIBRATION FAILED").end();
  if (!calibrated) return cm::kCheckFailed;
#if defined(NTRFC_CM_BENCH_FIXED)
  const bool ok = bench_fixed(m);
#elif defined(NTRFC_CM_BENCH_7DOF)
  const bool ok = bench_7dof(m);
#else
  const bool ok = bench_scalar<float>(m, "float");
#endif

  Line().s("  flash ").u(cm::flash_bytes()).s(" B; RAM ").u(cm::ram_static_bytes()).s(" B static + ").u(g_stack_peak)
      .s(" B peak stack = ").u(cm::ram_static_bytes() + g_stack_peak).s(" B (stack room ").u(cm::stack_size_bytes())
      .s(" B)").end();
  g_scalar = "-";
  result("flash", cm::flash_bytes());
  result("ram-static", cm::ram_static_bytes());
  result("stack-peak", g_stack_peak);
  return ok ? cm::kPass : cm::kCheckFailed;
}

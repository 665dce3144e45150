// The control step allocates nothing after initialisation: every allocation made by the
// process is counted through replaced malloc/calloc/realloc and operator new, and the count
// over 20,000 control ticks must be zero.
#include <dlfcn.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "ntrfc/controller.hpp"
#include "ntrfc/hal/control_tick.hpp"
#include "ntrfc/identity_kinematics.hpp"
#include "ntrfc/sim/devices_1p.hpp"

extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
extern "C" void __libc_free(void*);

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
void note() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

extern "C" void* malloc(size_t n) { note(); return __libc_malloc(n); }
extern "C" void* calloc(size_t a, size_t b) { note(); return __libc_calloc(a, b); }
extern "C" void* realloc(void* p, size_t n) { note(); return __libc_realloc(p, n); }
extern "C" void free(void* p) { __libc_free(p); }
void* operator new(size_t n) { note(); if (void* p = __libc_malloc(n ? n : 1)) return p; throw std::bad_alloc(); }
void* operator new[](size_t n) { note(); if (void* p = __libc_malloc(n ? n : 1)) return p; throw std::bad_alloc(); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, size_t) noexcept { __libc_free(p); }

namespace {

template <class S>
long allocations_over_ticks(int ticks) {
  using namespace ntrfc;
  using Controller = NtrfcController<S, IdentityKinematics<S, 1>>;
  sim::Plant1P plant(sim::Plant1PParams{}, 1e-4);
  sim::SimClock clock;
  sim::ScriptedMaster1P<S> master(clock, sim::RateProfile{});
  sim::PlantForceSensor1P<S> ft(plant);
  sim::PlantActuator1P<S> act(plant);
  Controller c;
  typename Controller::Params p;
  p.law.K_F(0) = S(-0.0225);
  p.servo.kP(0) = S(500);
  p.servo.kD(0) = S(75);
  EXPECT_EQ(c.configure(p), ConfigStatus::kOk);
  hal::ControlTick<Controller, S> tick(c, master, ft, act);
  EXPECT_TRUE(tick.start());

  long during_ticks = 0;
  for (int k = 0; k < ticks; ++k) {
    clock.t_s = k * 1e-3;
    g_allocations = 0;
    g_counting = true;
    tick.tick();
    g_counting = false;
    during_ticks += g_allocations;
    plant.advance(act.f_A_N(), 1e-3);
  }
  EXPECT_TRUE(plant.in_contact());  // free motion, the transition and contact all exercised
  return during_ticks;
}

TEST(NoAlloc, HookCountsAllocations) {
  // The hook itself works: an allocation while counting is seen.
  g_allocations = 0;
  g_counting = true;
  void* volatile p = std::malloc(64);
  g_counting = false;
  std::free(p);
  EXPECT_GE(g_allocations.load(), 1);
}

TEST(NoAlloc, ControlTickAllocatesNothingDouble) { EXPECT_EQ(allocations_over_ticks<double>(20000), 0); }
TEST(NoAlloc, ControlTickAllocatesNothingFloat) { EXPECT_EQ(allocations_over_ticks<float>(20000), 0); }

}  // namespace

// The 1P laboratory (the paper's runs), the 6-dof MuJoCo laboratory and the Linux board run one
// function for their control loop: hal::BoardRuntime<Controller>::tick. The 1P laboratory and
// the Linux 1P board run the same instantiation of it (the same controller type); the 6-dof
// laboratory the same template on the arm's controller. Each of their ticks goes through it: a
// telemetry sink, which only BoardRuntime::tick calls, sees every one of them.
#include <string>
#include <type_traits>

#include <gtest/gtest.h>

#include "../board/lab_1p.hpp"
#include "ntrfc/board/can_board.hpp"
#include "ntrfc/hal/board_runtime.hpp"
#include "ntrfc/serial_chain_kinematics.hpp"
#include "ntrfc/sim/lab_1p.hpp"
#include "ntrfc/sim/lab_6dof.hpp"
#include "ntrfc/sim/scenario_1p.hpp"
#include "ntrfc/sim/scenario_6dof.hpp"

namespace {

using namespace ntrfc;

using Runtime1P = hal::BoardRuntime<NtrfcController<double, IdentityKinematics<double, 1>>>;
using Runtime6 = hal::BoardRuntime<NtrfcController<double, SerialChainKinematics<double, 6>>>;

static_assert(std::is_same_v<sim::Lab1P<double>::Runtime, Runtime1P>, "the 1P laboratory runs the board runtime");
static_assert(std::is_same_v<board::Board1P::Runtime, Runtime1P>, "the Linux board runs the same instantiation");
static_assert(std::is_same_v<sim::Lab6<double>::Runtime, Runtime6>, "the 6-dof laboratory runs the same template");

template <class Runtime>
struct CountingSink : Runtime::Sink {
  long ticks = 0, stepped = 0;
  void record(const typename Runtime::Record& r) override {
    ++ticks;
    stepped += r.stepped ? 1 : 0;
  }
};

TEST(OneRuntime, TheLabsAndTheBoardRunTheSameTick) {
  // One function: the 1P laboratory's tick and the board's are the same member function.
  void (Runtime1P::*lab_tick)(const hal::TickContext&) = &sim::Lab1P<double>::Runtime::tick;
  void (Runtime1P::*board_tick)(const hal::TickContext&) = &board::Board1P::Runtime::tick;
  EXPECT_TRUE(lab_tick == board_tick);

  // Every tick of each goes through it.
  const sim::ScenarioLoad s1 = sim::load_scenario_1p(test::kScenario1P, {});
  ASSERT_TRUE(s1.ok) << s1.error;
  sim::Lab1P<double> lab1(s1.scenario);
  CountingSink<Runtime1P> sink1;
  lab1.runtime().set_sink(&sink1);
  for (int k = 0; k < 2000; ++k) lab1.tick();
  EXPECT_EQ(sink1.ticks, 2000);
  EXPECT_EQ(sink1.stepped, 2000);

  test::Lab1P board;
  CountingSink<Runtime1P> sink_board;
  board.board->set_telemetry(&sink_board);
  for (int k = 0; k < 2000; ++k) board.tick();
  EXPECT_EQ(sink_board.ticks, 2000);
  EXPECT_EQ(sink_board.stepped, static_cast<long>(board.board->running_ticks()));
  EXPECT_GT(sink_board.stepped, 1000);

  const sim::Scenario6Load s6 = sim::load_scenario_6dof(std::string(NTRFC_SOURCE_DIR) + "/host-sim/scenarios/6dof_corner.toml", {});
  ASSERT_TRUE(s6.ok) << s6.error;
  sim::Lab6<double> lab6(s6.scenario);
  ASSERT_EQ(lab6.error(), "");
  CountingSink<Runtime6> sink6;
  lab6.runtime().set_sink(&sink6);
  for (int k = 0; k < 500; ++k) lab6.tick();
  EXPECT_EQ(sink6.ticks, 500);
  EXPECT_EQ(sink6.stepped, 500);
}

}  // namespace

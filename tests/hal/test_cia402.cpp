#include "ntrfc/hal/canopen/cia402.hpp"

#include <gtest/gtest.h>

namespace {

using namespace ntrfc::hal::cia402;

TEST(Cia402, StatuswordPatternsIdentifyEachState) {
  EXPECT_EQ(decode_statusword(0x0040), State::kSwitchOnDisabled);
  EXPECT_EQ(decode_statusword(0x0221), State::kReadyToSwitchOn);   // remote bit set
  EXPECT_EQ(decode_statusword(0x0623), State::kSwitchedOn);
  EXPECT_EQ(decode_statusword(0x1637), State::kOperationEnabled);  // quick-stop bit 5 set, target reached
  EXPECT_EQ(decode_statusword(0x0607), State::kQuickStopActive);
  EXPECT_EQ(decode_statusword(0x000F), State::kFaultReactionActive);
  EXPECT_EQ(decode_statusword(0x0208), State::kFault);
  EXPECT_EQ(decode_statusword(0x0000), State::kNotReadyToSwitchOn);
  for (const StatusPattern& p : kStatusPatterns) EXPECT_EQ(decode_statusword(statusword_of(p.state)), p.state);
}

TEST(Cia402, ControlwordCommands) {
  EXPECT_EQ(decode_controlword(0x06), Decoded::kShutdown);
  EXPECT_EQ(decode_controlword(0x07), Decoded::kSwitchOn);
  EXPECT_EQ(decode_controlword(0x0F), Decoded::kEnableOperation);
  EXPECT_EQ(decode_controlword(0x02), Decoded::kQuickStop);
  EXPECT_EQ(decode_controlword(0x00), Decoded::kDisableVoltage);
  EXPECT_EQ(decode_controlword(0x1F), Decoded::kEnableOperation);  // CSP: bit 4 is mode-specific
}

// Walk a drive with the master's commands: every state reaches operation enabled, faults need
// the reset edge.
State drive_to_enabled(State s, bool fault_until_reset, int* steps) {
  std::uint16_t prev = 0;
  bool fault = fault_until_reset;
  for (int k = 0; k < 12; ++k) {
    if (s == State::kOperationEnabled) { *steps = k; return s; }
    const std::uint16_t cw = next_command_to_enable(s, prev);
    if (cw == static_cast<std::uint16_t>(Command::kFaultReset)) fault = false;  // the cause was cleared
    s = drive_transition(s, cw, prev, fault);
    prev = cw;
  }
  *steps = -1;
  return s;
}

TEST(Cia402, EveryStateReachesOperationEnabled) {
  const State all[] = {State::kNotReadyToSwitchOn, State::kSwitchOnDisabled, State::kReadyToSwitchOn,
                       State::kSwitchedOn, State::kOperationEnabled, State::kQuickStopActive, State::kFault};
  for (State s : all) {
    int steps = 0;
    EXPECT_EQ(drive_to_enabled(s, false, &steps), State::kOperationEnabled) << static_cast<int>(s);
    EXPECT_GE(steps, 0);
  }
  int steps = 0;
  EXPECT_EQ(drive_to_enabled(State::kSwitchOnDisabled, false, &steps), State::kOperationEnabled);
  EXPECT_EQ(steps, 3);  // Shutdown, Switch on, Enable operation
}

TEST(Cia402, TransitionsOneByOne) {
  const auto t = [](State s, Command c, std::uint16_t prev = 0, bool fault = false) {
    return drive_transition(s, static_cast<std::uint16_t>(c), prev, fault);
  };
  EXPECT_EQ(t(State::kSwitchOnDisabled, Command::kShutdown), State::kReadyToSwitchOn);     // 2
  EXPECT_EQ(t(State::kReadyToSwitchOn, Command::kSwitchOn), State::kSwitchedOn);           // 3
  EXPECT_EQ(t(State::kSwitchedOn, Command::kEnableOperation), State::kOperationEnabled);   // 4
  EXPECT_EQ(t(State::kOperationEnabled, Command::kSwitchOn), State::kSwitchedOn);          // 5
  EXPECT_EQ(t(State::kSwitchedOn, Command::kShutdown), State::kReadyToSwitchOn);           // 6
  EXPECT_EQ(t(State::kReadyToSwitchOn, Command::kDisableVoltage), State::kSwitchOnDisabled);  // 7
  EXPECT_EQ(t(State::kOperationEnabled, Command::kShutdown), State::kReadyToSwitchOn);     // 8
  EXPECT_EQ(t(State::kOperationEnabled, Command::kDisableVoltage), State::kSwitchOnDisabled);  // 9
  EXPECT_EQ(t(State::kSwitchedOn, Command::kQuickStop), State::kSwitchOnDisabled);         // 10
  EXPECT_EQ(t(State::kOperationEnabled, Command::kQuickStop), State::kQuickStopActive);    // 11
  EXPECT_EQ(t(State::kQuickStopActive, Command::kDisableVoltage), State::kSwitchOnDisabled);  // 12
  EXPECT_EQ(t(State::kOperationEnabled, Command::kEnableOperation, 0x0F, true), State::kFaultReactionActive);  // 13
  EXPECT_EQ(t(State::kFaultReactionActive, Command::kEnableOperation), State::kFault);    // 14
  EXPECT_EQ(t(State::kFault, Command::kFaultReset, 0x00), State::kSwitchOnDisabled);      // 15, rising edge
  EXPECT_EQ(t(State::kFault, Command::kFaultReset, 0x80), State::kFault);                 // no edge, no reset
  EXPECT_EQ(t(State::kFault, Command::kFaultReset, 0x00, true), State::kFault);           // cause still present
  EXPECT_EQ(t(State::kQuickStopActive, Command::kEnableOperation), State::kOperationEnabled);  // 16
}

}  // namespace

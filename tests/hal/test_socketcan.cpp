// SocketCAN without a CAN-capable kernel: what can be checked here is the error-frame state rule
// and that a failed open says why in one line. The real-bus test runs under qemu: ctest
// socketcan_vm, tests/hal/socketcan_vm_probe.cpp (docs/vm-test.md).
#include "ntrfc/hal/can/socketcan.hpp"

#include <linux/can/error.h>

#include <gtest/gtest.h>

namespace {

using namespace ntrfc::hal;

CanFrame error_frame(std::uint32_t cls, std::uint8_t ctrl = 0) {
  CanFrame f;
  f.id = CanFrame::kErrorFlag | cls;
  f.len = 8;
  f.data[1] = ctrl;
  return f;
}

TEST(SocketCan, BusStateFollowsTheKernelsErrorFrames) {
  CanBusState s = CanBusState::kErrorActive;
  s = bus_state_after_error_frame(s, error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE));
  EXPECT_EQ(s, CanBusState::kErrorPassive);
  s = bus_state_after_error_frame(s, error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_ACTIVE));
  EXPECT_EQ(s, CanBusState::kErrorActive);
  s = bus_state_after_error_frame(s, error_frame(CAN_ERR_BUSOFF));
  EXPECT_EQ(s, CanBusState::kBusOff);
  s = bus_state_after_error_frame(s, error_frame(CAN_ERR_ACK));  // other errors: no change
  EXPECT_EQ(s, CanBusState::kBusOff);
  s = bus_state_after_error_frame(s, error_frame(CAN_ERR_RESTARTED));
  EXPECT_EQ(s, CanBusState::kErrorActive);
  CanFrame data;
  data.id = 0x181;
  EXPECT_EQ(bus_state_after_error_frame(CanBusState::kErrorPassive, data), CanBusState::kErrorPassive);
}

TEST(SocketCan, FailedOpenSaysWhyAndRefusesToSend) {
  SocketCanBus bus;
  const std::string err = bus.open("ntrfcnone0");
  ASSERT_NE(err, "");  // no such interface here (and on this machine no PF_CAN at all)
  EXPECT_EQ(err.rfind("ntrfcnone0: ", 0), 0u) << err;
  EXPECT_EQ(err.find('\n'), std::string::npos);
  EXPECT_FALSE(bus.is_open());
  EXPECT_EQ(bus.state(), CanBusState::kBusOff);
  CanFrame f;
  EXPECT_FALSE(bus.send(f));
  EXPECT_FALSE(bus.receive(f));
  EXPECT_EQ(bus.send_failures(), 1u);
  EXPECT_NE(bus.open(std::string(40, 'x')).find("too long"), std::string::npos);
}

}  // namespace

// Frames written and read in candump notation ("123#DEADBEEF"), for golden-frame tests.
#pragma once

#include <string>

#include <gtest/gtest.h>

#include "ntrfc/hal/can/log.hpp"

namespace ntrfc::test {

/// "ID#DATA" of a frame, without timestamp and interface.
inline std::string cd(const hal::CanFrame& f) {
  const std::string s = hal::format_candump(f, "can0");
  return s.substr(s.find("can0 ") + 5);
}

/// The frame that "ID#DATA" denotes (the test fails if the text is not a frame).
inline hal::CanFrame frame_of(const std::string& text) {
  hal::CanFrame f;
  std::string iface, err;
  EXPECT_TRUE(hal::parse_candump("(0.0) can0 " + text, f, iface, err)) << err;
  return f;
}

}  // namespace ntrfc::test

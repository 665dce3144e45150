// CANopen EMCY consumer (CiA 301 §7.2.7): an emergency message of one of the nodes with a
// non-zero error code is a drive fault (0x0000 is "error reset / no error").
#pragma once

#include <cstdint>

#include "ntrfc/hal/canopen/cia301.hpp"

namespace ntrfc::hal::canopen {

struct EmcyFault {
  std::uint8_t node = 0;
  std::uint16_t code = 0;
};

/// True if `f` is an EMCY with an error code; `out` gets its node and code.
inline bool emcy_fault(const CanFrame& f, EmcyFault& out) {
  cia301::Emcy e{};
  if (!cia301::parse_emcy(f, e) || e.error_code == 0) return false;
  out.node = e.node;
  out.code = e.error_code;
  return true;
}

}  // namespace ntrfc::hal::canopen

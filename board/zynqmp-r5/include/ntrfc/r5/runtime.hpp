// The Zynq UltraScale+ Cortex-R5F board's runtime (board/zynqmp-r5): the polled UART0 console,
// the TTC0 control clock, semihosting's exit status, the fault report, and a one-line formatter.
// No interrupts reach the R5 in QEMU's model (its GIC is wired to the APUs): everything polls.
#pragma once

#include <cstdint>

#include "ntrfc/hal/clock.hpp"

namespace ntrfc::r5 {

/// UART0 (Cadence, 0xFF000000): enable the transmitter.
void uart_init();
void uart_write(const char* s);
/// Semihosting SYS_EXIT_EXTENDED: QEMU's exit status is `code`.
[[noreturn]] void exit(int code);
/// MIDR and MPIDR of this core (which R5 it is).
std::uint32_t midr();
std::uint32_t mpidr();

/// One of TTC0's three counters (0xFF110000) as a 64-bit nanosecond clock: 133.33 MHz / 16 =
/// 8.33 MHz, 120 ns a count; the 16-bit counter wraps every 7.9 ms and is extended in software,
/// so it must be read at least every 3.9 ms (every control tick reads it). The board core uses
/// counter 0, the plant core counter 1: each starts its own.
class TtcClock final : public hal::Clock {
 public:
  static constexpr double kHz = 133333333.0 / 16.0;
  explicit TtcClock(int counter = 0) : counter_(counter < 0 || counter > 2 ? 0u : static_cast<std::uint32_t>(counter)) {}
  void start();
  std::uint64_t now_ns() const override;

 private:
  std::uint32_t counter_;
  mutable std::uint64_t counts_ = 0;
  mutable std::uint16_t last_ = 0;
};

/// Semihosting files on the host QEMU runs on (relative to its working directory): open for
/// writing ("wb"), write, close. A handle < 0 is a failed open.
int host_open_write(const char* path);
bool host_write(int handle, const void* data, std::uint32_t bytes);
void host_close(int handle);

/// One line of console output, built without the heap or printf.
class Line {
 public:
  Line& s(const char* text);
  Line& u(unsigned long long v);
  Line& i(long long v);
  Line& x(std::uint32_t v);  ///< 0x%08X
  Line& f(double v, int decimals);
  /// Writes the line and a newline to the UART.
  void out();

 private:
  void put(char c);
  static constexpr int kSize = 240;
  char buf_[kSize + 2];
  int n_ = 0;
};

/// An image's checks: a console line each ("ok   WHAT" or "FAIL WHAT"), the failed ones counted
/// (the image's exit status).
void check(bool ok, const char* what);
int failures();

}  // namespace ntrfc::r5

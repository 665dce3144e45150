// The bare-metal runtime of the Cortex-M images (board/cortex-m): semihosting console and exit
// code, the failure handler, SysTick, stack painting. No heap, no C library I/O.
//
// Exit codes of an image (qemu-system-arm exits with them through SYS_EXIT_EXTENDED):
//   0 pass, 1 a self-test check failed, 2 the failure handler (an Eigen assert, assert()),
//   3 a fault (HardFault or another unexpected exception), 4 the heap was called,
//   5 bad command line.
#pragma once

#include <cstdint>

namespace ntrfc::cm {

enum ExitCode : int { kPass = 0, kCheckFailed = 1, kFailure = 2, kFault = 3, kHeap = 4, kUsage = 5 };

// --- semihosting (bkpt 0xab; the debugger or qemu's -semihosting services it) ---------------
/// Writes a NUL-terminated string to the host's console (SYS_WRITE0).
void write0(const char* s);
/// Ends the program with `code` as the emulator's exit status (SYS_EXIT_EXTENDED).
[[noreturn]] void exit(int code);
/// The command line the emulator was given (SYS_GET_CMDLINE, -semihosting-config arg=...);
/// empty if none. `buf` holds at most `size` - 1 characters.
void command_line(char* buf, int size);

// --- console: one line at a time, integers and fixed decimals only -------------------------
class Line {
 public:
  Line& s(const char* text);
  Line& i(long long v);
  Line& u(unsigned long long v);
  Line& hex(std::uint32_t v);                 ///< 0x%08x
  /// `scaled` / 10^digits with `digits` decimals (e.g. fixed(-44444, 4) -> -4.4444).
  Line& fixed(long long scaled, int digits);
  /// v rounded to `digits` decimals (|v| < 9e18 / 10^digits; NaN prints as "nan").
  Line& f(double v, int digits);
  Line& pad(int width);                       ///< spaces up to column `width`
  void end();                                 ///< newline, write, clear

 private:
  void put(char c);
  static constexpr int kSize = 160;
  char buf_[kSize + 2] = {};
  int n_ = 0;
};

// --- failure ------------------------------------------------------------------------------
/// Reports `what` (and where) on the console and exits with kFailure. Eigen's asserts and the
/// C library's assert() end here.
[[noreturn]] void fail(const char* what, const char* file, int line);

// --- SysTick ------------------------------------------------------------------------------
/// Starts SysTick on the core clock, counting down from `reload` (24 bits; a period of
/// reload + 1 counts), with or without its interrupt (the control tick: SysTick_Handler calls
/// ntrfc_cm_systick_hook).
void systick_start(std::uint32_t reload, bool interrupt);
void systick_stop();
std::uint32_t systick_value();          ///< the down-counter (24 bits)
bool systick_pending();                 ///< an interrupt is pending (set again while handling one)
/// Processor clock of the mps2 boards' SysTick (CLKSOURCE = core clock).
constexpr std::uint32_t kCoreHz = 25000000;

// --- memory -------------------------------------------------------------------------------
constexpr std::uint32_t kStackPaint = 0x5A5AA5A5u;  ///< written over the free stack at reset
/// Bytes of the stack used so far: from the top of RAM down to the lowest word whose paint
/// (written at reset from the end of .bss to just below the reset stack pointer) has changed.
std::uint32_t stack_peak_bytes();
/// Paints the free stack again (below the caller's frame), so the next stack_peak_bytes()
/// measures what runs from here on.
void stack_repaint();
std::uint32_t stack_size_bytes();       ///< room between the end of .bss and the top of RAM
std::uint32_t ram_static_bytes();       ///< .data + .bss
std::uint32_t flash_bytes();            ///< vector table, code, read-only data, .data's image

}  // namespace ntrfc::cm

/// The handler of the image's SysTick interrupt (the control tick); set before starting it.
extern "C" void (*ntrfc_cm_systick_hook)();

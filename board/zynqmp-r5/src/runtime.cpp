// The R5's runtime: UART0, TTC0, semihosting, the fault handlers, and the traps that keep the heap
// out (board/cortex-m/check-no-heap fails an image that links any of them).
#include "ntrfc/r5/runtime.hpp"

#include <cstddef>
#include <new>

namespace ntrfc::r5 {
namespace {

volatile std::uint32_t& reg(std::uint32_t addr) { return *reinterpret_cast<volatile std::uint32_t*>(static_cast<std::uintptr_t>(addr)); }

constexpr std::uint32_t kUart0 = 0xFF000000u, kUartCr = 0x00, kUartSr = 0x2C, kUartFifo = 0x30;
constexpr std::uint32_t kUartCrTxEnable = 0x10, kUartCrRxDisable = 0x04 /* RXDIS: the console only talks */;
constexpr std::uint32_t kUartSrTxFull = 1u << 4;
// TTC0's counter n (0..2): its clock control at 0x00 + 4n, counter control at 0x0C + 4n, value
// at 0x18 + 4n (UG1085, TTC registers).
constexpr std::uint32_t kTtc0 = 0xFF110000u, kTtcClk = 0x00, kTtcCntCtrl = 0x0C, kTtcValue = 0x18;
constexpr std::uint32_t kTtcPrescale16 = (3u << 1) | 1u;  // PS_V = 3: 2^(3+1) = 16; PS_EN
constexpr std::uint32_t kTtcCountUp = 0x00;                // counter enabled, counting up, no reset
constexpr std::uint32_t kTtcReset = 0x10;                  // RST: counter to 0

int semihost(int op, const void* arg) {
  register int r0 __asm("r0") = op;
  register const void* r1 __asm("r1") = arg;
  __asm volatile("svc 0x123456" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}
constexpr int kSysOpen = 0x01, kSysClose = 0x02, kSysWrite = 0x05, kSysExitExtended = 0x20;
constexpr std::uint32_t kOpenWriteBinary = 5;  // fopen mode "wb"
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026;

}  // namespace

void uart_init() { reg(kUart0 + kUartCr) = kUartCrTxEnable | kUartCrRxDisable; }

void uart_write(const char* s) {
  for (int k = 0; s[k] != '\0' && k < 4096; ++k) {
    for (int spin = 0; spin < 100000 && (reg(kUart0 + kUartSr) & kUartSrTxFull); ++spin) {
    }
    reg(kUart0 + kUartFifo) = static_cast<std::uint8_t>(s[k]);
  }
}

void exit(int code) {
  const std::uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<std::uint32_t>(code)};
  for (;;) semihost(kSysExitExtended, block);
}

std::uint32_t midr() {
  std::uint32_t v;
  __asm volatile("mrc p15, 0, %0, c0, c0, 0" : "=r"(v));
  return v;
}
std::uint32_t mpidr() {
  std::uint32_t v;
  __asm volatile("mrc p15, 0, %0, c0, c0, 5" : "=r"(v));
  return v;
}

int host_open_write(const char* path) {
  std::uint32_t len = 0;
  while (len < 255 && path[len] != '\0') ++len;
  const std::uint32_t block[3] = {static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(path)), kOpenWriteBinary, len};
  return semihost(kSysOpen, block);
}
bool host_write(int handle, const void* data, std::uint32_t bytes) {
  const std::uint32_t block[3] = {static_cast<std::uint32_t>(handle), static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(data)), bytes};
  return semihost(kSysWrite, block) == 0;  // the bytes not written
}
void host_close(int handle) {
  const std::uint32_t block[1] = {static_cast<std::uint32_t>(handle)};
  semihost(kSysClose, block);
}

void TtcClock::start() {
  const std::uint32_t n = 4 * counter_;
  reg(kTtc0 + kTtcClk + n) = kTtcPrescale16;
  reg(kTtc0 + kTtcCntCtrl + n) = kTtcReset;
  reg(kTtc0 + kTtcCntCtrl + n) = kTtcCountUp;
  last_ = static_cast<std::uint16_t>(reg(kTtc0 + kTtcValue + n));
  counts_ = 0;
}

std::uint64_t TtcClock::now_ns() const {
  const auto v = static_cast<std::uint16_t>(reg(kTtc0 + kTtcValue + 4 * counter_));
  counts_ += static_cast<std::uint16_t>(v - last_);  // modulo 2^16: one wrap at most between reads
  last_ = v;
  return static_cast<std::uint64_t>(static_cast<double>(counts_) * (1e9 / kHz));
}

void Line::put(char c) {
  if (n_ < kSize) buf_[n_++] = c;
}
Line& Line::s(const char* text) {
  for (int k = 0; text[k] != '\0' && k < kSize; ++k) put(text[k]);
  return *this;
}
Line& Line::u(unsigned long long v) {
  char d[20];
  int k = 0;
  do {
    d[k++] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v && k < 20);
  while (k) put(d[--k]);
  return *this;
}
Line& Line::i(long long v) {
  if (v < 0) {
    put('-');
    return u(static_cast<unsigned long long>(-(v + 1)) + 1);
  }
  return u(static_cast<unsigned long long>(v));
}
Line& Line::x(std::uint32_t v) {
  s("0x");
  for (int k = 7; k >= 0; --k) put("0123456789ABCDEF"[(v >> (4 * k)) & 15]);
  return *this;
}
Line& Line::f(double v, int decimals) {
  if (!(v == v)) return s("nan");
  if (v < 0) put('-'), v = -v;
  double scale = 1;
  for (int k = 0; k < decimals && k < 9; ++k) scale *= 10;
  const auto whole = static_cast<unsigned long long>(v * scale + 0.5);
  u(whole / static_cast<unsigned long long>(scale));
  if (decimals > 0) {
    put('.');
    unsigned long long frac = whole % static_cast<unsigned long long>(scale);
    char d[10];
    for (int k = decimals - 1; k >= 0; --k) d[k] = static_cast<char>('0' + frac % 10), frac /= 10;
    for (int k = 0; k < decimals; ++k) put(d[k]);
  }
  return *this;
}
namespace {
int failed_checks = 0;
}  // namespace
void check(bool ok, const char* what) {
  Line().s(ok ? "ok   " : "FAIL ").s(what).out();
  if (!ok) ++failed_checks;
}
int failures() { return failed_checks; }

void Line::out() {
  buf_[n_] = '\r';
  buf_[n_ + 1] = '\0';
  uart_write(buf_);
  uart_write("\n");
  n_ = 0;
}

}  // namespace ntrfc::r5

// ---- faults and traps -------------------------------------------------------------------------

extern "C" {

/// An exception the image does not take (undefined instruction, aborts, SVC, IRQ, FIQ): one line
/// naming it and the return address, then exit status 3.
[[noreturn]] void ntrfc_r5_fault(const char* what, std::uint32_t lr) {
  ntrfc::r5::Line().s("ntrfc-r5: FAULT ").s(what).s(" at ").x(lr).out();
  ntrfc::r5::exit(3);
}

// Static objects are never destroyed on a board that never exits: their destructors are not
// registered (no atexit list, no heap for it).
void* __dso_handle = &__dso_handle;
int __cxa_atexit(void (*)(void*), void*, void*) { return 0; }

// No heap: these exist only so that a link that needs them fails the no-heap check by name.
[[noreturn]] void ntrfc_r5_heap_trap() {
  ntrfc::r5::Line().s("ntrfc-r5: FAULT heap use").out();
  ntrfc::r5::exit(4);
}
void* malloc(std::size_t) { ntrfc_r5_heap_trap(); }
void free(void*) { ntrfc_r5_heap_trap(); }
void* calloc(std::size_t, std::size_t) { ntrfc_r5_heap_trap(); }
void* realloc(void*, std::size_t) { ntrfc_r5_heap_trap(); }
void* _sbrk(int) { ntrfc_r5_heap_trap(); }

}  // extern "C"

void* operator new(std::size_t) { ntrfc_r5_heap_trap(); }
void* operator new[](std::size_t) { ntrfc_r5_heap_trap(); }
void operator delete(void*) noexcept { ntrfc_r5_heap_trap(); }
void operator delete[](void*) noexcept { ntrfc_r5_heap_trap(); }
void operator delete(void*, std::size_t) noexcept { ntrfc_r5_heap_trap(); }
void operator delete[](void*, std::size_t) noexcept { ntrfc_r5_heap_trap(); }
// The aligned forms: a polymorphic class holding aligned (Eigen) members has a deleting destructor
// that names them, and the C++ library's own would call free.
void* operator new(std::size_t, std::align_val_t) { ntrfc_r5_heap_trap(); }
void* operator new[](std::size_t, std::align_val_t) { ntrfc_r5_heap_trap(); }
void operator delete(void*, std::align_val_t) noexcept { ntrfc_r5_heap_trap(); }
void operator delete[](void*, std::align_val_t) noexcept { ntrfc_r5_heap_trap(); }
void operator delete(void*, std::size_t, std::align_val_t) noexcept { ntrfc_r5_heap_trap(); }
void operator delete[](void*, std::size_t, std::align_val_t) noexcept { ntrfc_r5_heap_trap(); }

// Semihosting, the console formatter, the failure handler, SysTick, memory figures, and the
// traps that keep the heap out: malloc and friends, sbrk, operator new/delete. None of these is
// meant to be linked: board/cortex-m/check-no-heap fails an image in which any of them is.
#include <cstddef>
#include <cstdint>

#include "ntrfc/cm/runtime.hpp"

extern "C" std::uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack, __flash_start;

namespace ntrfc::cm {
namespace {

constexpr int kSysWrite0 = 0x04;
constexpr int kSysGetCmdline = 0x15;
constexpr int kSysExitExtended = 0x20;
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026;

int semihost(int op, const void* arg) {
  register int r0 __asm("r0") = op;
  register const void* r1 __asm("r1") = arg;
  __asm volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

volatile std::uint32_t& reg(std::uint32_t addr) { return *reinterpret_cast<volatile std::uint32_t*>(addr); }
constexpr std::uint32_t kSystCsr = 0xE000E010u, kSystRvr = 0xE000E014u, kSystCvr = 0xE000E018u;
constexpr std::uint32_t kIcsr = 0xE000ED04u;

}  // namespace

void write0(const char* s) { semihost(kSysWrite0, s); }

void exit(int code) {
  const std::uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<std::uint32_t>(code)};
  for (;;) semihost(kSysExitExtended, block);
}

void command_line(char* buf, int size) {
  struct {
    char* buf;
    int len;
  } block = {buf, size - 1};
  if (size <= 0) return;
  if (semihost(kSysGetCmdline, &block) != 0) block.len = 0;
  buf[block.len < 0 ? 0 : (block.len < size ? block.len : size - 1)] = '\0';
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
  } while (v != 0 && k < 20);
  while (k > 0) put(d[--k]);
  return *this;
}

Line& Line::i(long long v) {
  if (v < 0) {
    put('-');
    return u(0ull - static_cast<unsigned long long>(v));
  }
  return u(static_cast<unsigned long long>(v));
}

Line& Line::hex(std::uint32_t v) {
  s("0x");
  for (int k = 7; k >= 0; --k) put("0123456789abcdef"[(v >> (4 * k)) & 0xFu]);
  return *this;
}

Line& Line::fixed(long long scaled, int digits) {
  unsigned long long p = 1;
  for (int k = 0; k < digits && k < 18; ++k) p *= 10;
  if (scaled < 0) put('-');
  const unsigned long long a = scaled < 0 ? 0ull - static_cast<unsigned long long>(scaled)
                                          : static_cast<unsigned long long>(scaled);
  u(a / p);
  if (digits <= 0) return *this;
  put('.');
  unsigned long long frac = a % p;
  for (unsigned long long q = p / 10; q > 0; q /= 10) {
    put(static_cast<char>('0' + (frac / q) % 10));
  }
  return *this;
}

Line& Line::f(double v, int digits) {
  if (!(v == v)) return s("nan");
  double p = 1;
  for (int k = 0; k < digits && k < 18; ++k) p *= 10;
  const double r = v * p;
  if (r > 9.0e18 || r < -9.0e18) return s(v > 0 ? "+big" : "-big");
  return fixed(static_cast<long long>(r < 0 ? r - 0.5 : r + 0.5), digits);
}

Line& Line::pad(int width) {
  while (n_ < width && n_ < kSize) put(' ');
  return *this;
}

void Line::end() {
  buf_[n_++] = '\n';
  buf_[n_] = '\0';
  write0(buf_);
  n_ = 0;
}

void fail(const char* what, const char* file, int line) {
  Line l;
  l.s("FAIL: ").s(what).end();
  if (file) l.s("  at ").s(file).s(":").i(line).end();
  exit(kFailure);
}

void systick_start(std::uint32_t reload, bool interrupt) {
  reg(kSystCsr) = 0;
  reg(kSystRvr) = reload & 0xFFFFFFu;
  reg(kSystCvr) = 0;  // any write clears it; it reloads on the next clock
  reg(kSystCsr) = (1u << 2) | (interrupt ? (1u << 1) : 0u) | 1u;  // core clock, (TICKINT), ENABLE
}

void systick_stop() { reg(kSystCsr) = 0; }
std::uint32_t systick_value() { return reg(kSystCvr); }
bool systick_pending() { return (reg(kIcsr) & (1u << 26)) != 0; }

std::uint32_t stack_peak_bytes() {
  const std::uint32_t* p = &_ebss;
  while (p < &_estack && *p == kStackPaint) ++p;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&_estack) - reinterpret_cast<std::uintptr_t>(p));
}

void stack_repaint() {
  std::uint32_t* sp;
  __asm volatile("mov %0, sp" : "=r"(sp));
  for (std::uint32_t* p = &_ebss; p < sp - 16;) *p++ = kStackPaint;
}

std::uint32_t stack_size_bytes() {
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&_estack) - reinterpret_cast<std::uintptr_t>(&_ebss));
}

std::uint32_t ram_static_bytes() {
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&_ebss) - reinterpret_cast<std::uintptr_t>(&_sdata));
}

std::uint32_t flash_bytes() {
  const auto data = reinterpret_cast<std::uintptr_t>(&_edata) - reinterpret_cast<std::uintptr_t>(&_sdata);
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&_sidata) + data -
                                    reinterpret_cast<std::uintptr_t>(&__flash_start));
}

}  // namespace ntrfc::cm

// --- the failure handler's C entry points ---------------------------------------------------
extern "C" {

void ntrfc_cm_assert_failed(const char* expr, const char* file, int line) { ntrfc::cm::fail(expr, file, line); }

// newlib's assert(): the same handler instead of fiprintf + abort.
void __assert_func(const char* file, int line, const char* /*func*/, const char* expr) {
  ntrfc::cm::fail(expr, file, line);
}

// A pure virtual called (an object used during its construction or destruction).
void __cxa_pure_virtual() { ntrfc::cm::fail("pure virtual call", nullptr, 0); }

// Static destructors are never run (main does not return to a C library exit); registering one
// needs no storage.
int __cxa_atexit(void (*)(void*), void*, void*) { return 0; }
int __aeabi_atexit(void*, void (*)(void*), void*) { return 0; }
void* __dso_handle = nullptr;

// --- the heap traps --------------------------------------------------------------------------
[[noreturn]] static void heap_called(const char* what) {
  ntrfc::cm::Line l;
  l.s("FAIL: heap: ").s(what).s(" called").end();
  ntrfc::cm::exit(ntrfc::cm::kHeap);
}

struct _reent;
void* malloc(std::size_t) { heap_called("malloc"); }
void free(void*) { heap_called("free"); }
void* calloc(std::size_t, std::size_t) { heap_called("calloc"); }
void* realloc(void*, std::size_t) { heap_called("realloc"); }
void* memalign(std::size_t, std::size_t) { heap_called("memalign"); }
void* _malloc_r(_reent*, std::size_t) { heap_called("_malloc_r"); }
void _free_r(_reent*, void*) { heap_called("_free_r"); }
void* _calloc_r(_reent*, std::size_t, std::size_t) { heap_called("_calloc_r"); }
void* _realloc_r(_reent*, void*, std::size_t) { heap_called("_realloc_r"); }
void* _sbrk(std::ptrdiff_t) { heap_called("_sbrk"); }
void* _sbrk_r(_reent*, std::ptrdiff_t) { heap_called("_sbrk_r"); }

}  // extern "C"

void* operator new(std::size_t) { heap_called("operator new"); }
void* operator new[](std::size_t) { heap_called("operator new[]"); }
// The deleting destructors of classes with virtual destructors (the HAL's devices) name
// operator delete even when nothing is ever allocated; it is never called.
void operator delete(void*) noexcept { heap_called("operator delete"); }
void operator delete(void*, std::size_t) noexcept { heap_called("operator delete"); }
void operator delete[](void*) noexcept { heap_called("operator delete[]"); }
void operator delete[](void*, std::size_t) noexcept { heap_called("operator delete[]"); }

#include "alloc_counter.hpp"

#include <atomic>
#include <cstddef>
#include <new>

extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void __libc_free(void*);

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
void note() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
void* checked(void* p) {
  if (!p) throw std::bad_alloc();
  return p;
}
}  // namespace

namespace ntrfc::test {
void start_counting_allocations() {
  g_allocations = 0;
  g_counting = true;
}
long stop_counting_allocations() {
  g_counting = false;
  return g_allocations.load();
}
}  // namespace ntrfc::test

extern "C" void* malloc(std::size_t n) { note(); return __libc_malloc(n); }
extern "C" void* calloc(std::size_t a, std::size_t b) { note(); return __libc_calloc(a, b); }
extern "C" void* realloc(void* p, std::size_t n) { note(); return __libc_realloc(p, n); }
extern "C" void free(void* p) { __libc_free(p); }
void* operator new(std::size_t n) { note(); return checked(__libc_malloc(n ? n : 1)); }
void* operator new[](std::size_t n) { note(); return checked(__libc_malloc(n ? n : 1)); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }

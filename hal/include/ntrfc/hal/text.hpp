// A fixed-capacity line of text for messages the HAL builds at run time (why a device failed,
// why the board stopped): no heap, truncates at its capacity, always NUL-terminated. Bare metal
// and the Linux board share it; host code copies it into a std::string where it needs one.
#pragma once

#include <cstddef>
#include <cstdint>

namespace ntrfc::hal {

class Text {
 public:
  static constexpr std::size_t kCapacity = 120;

  Text() { s_[0] = '\0'; }
  explicit Text(const char* s) : Text() { add(s); }

  Text& add(const char* s) {
    for (std::size_t i = 0; s && s[i] != '\0' && n_ < kCapacity; ++i) s_[n_++] = s[i];
    s_[n_] = '\0';
    return *this;
  }
  Text& add(const Text& t) { return add(t.c_str()); }
  /// A signed decimal number.
  Text& num(long long v) {
    char d[24];
    int k = 0;
    const bool neg = v < 0;
    unsigned long long u = neg ? 0ULL - static_cast<unsigned long long>(v) : static_cast<unsigned long long>(v);
    do {
      d[k++] = static_cast<char>('0' + u % 10);
      u /= 10;
    } while (u != 0 && k < 23);
    if (neg && n_ < kCapacity) s_[n_++] = '-';
    while (k > 0 && n_ < kCapacity) s_[n_++] = d[--k];
    s_[n_] = '\0';
    return *this;
  }
  /// An unsigned number in hexadecimal with `digits` digits at least ("0x" first).
  Text& hex(std::uint32_t v, int digits = 1) {
    add("0x");
    char d[8];
    int k = 0;
    do {
      d[k++] = "0123456789ABCDEF"[v & 0xFu];
      v >>= 4;
    } while ((v != 0 || k < digits) && k < 8);
    while (k > 0 && n_ < kCapacity) s_[n_++] = d[--k];
    s_[n_] = '\0';
    return *this;
  }
  void clear() {
    n_ = 0;
    s_[0] = '\0';
  }

  const char* c_str() const { return s_; }
  std::size_t size() const { return n_; }
  bool empty() const { return n_ == 0; }

 private:
  char s_[kCapacity + 1];
  std::size_t n_ = 0;
};

}  // namespace ntrfc::hal

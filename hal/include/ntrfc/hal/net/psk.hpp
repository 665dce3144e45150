// A pre-shared 32-byte key as a key file holds it: 64 hexadecimal digits on one line (whitespace
// around them ignored). Shared by the config loader and the master link over UDP.
#pragma once

#include <array>
#include <cctype>
#include <cstddef>
#include <cstdint>

namespace ntrfc::hal {

using PresharedKey = std::array<std::uint8_t, 32>;

/// false, and `out` unchanged, if `text` is not 64 hexadecimal digits.
inline bool parse_key_hex(const char* text, std::size_t n, PresharedKey& out) {
  std::size_t b = 0, e = n;
  while (b < e && std::isspace(static_cast<unsigned char>(text[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(text[e - 1]))) --e;
  if (e - b != 2 * out.size()) return false;
  auto nibble = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  PresharedKey k{};
  for (std::size_t i = 0; i < k.size(); ++i) {
    const int hi = nibble(text[b + 2 * i]), lo = nibble(text[b + 2 * i + 1]);
    if (hi < 0 || lo < 0) return false;
    k[i] = static_cast<std::uint8_t>(hi << 4 | lo);
  }
  out = k;
  return true;
}

}  // namespace ntrfc::hal

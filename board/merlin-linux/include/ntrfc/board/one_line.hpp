// The loaders' errors are one line (board config and 1P scenario): text they quote from the file
// or the command line (a value, a key, toml++'s description of a parse error) can hold a newline
// or other control characters, which are written as \xNN.
#pragma once

#include <cstdio>
#include <string>

namespace ntrfc::board {

inline std::string one_line(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u != 0x7F) {
      out += c;
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02X", u);
      out += hex;
    }
  }
  return out;
}

}  // namespace ntrfc::board

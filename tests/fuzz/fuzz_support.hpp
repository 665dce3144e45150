// What the libFuzzer harnesses share: a reader that takes typed values off the input (zeros once
// it runs out), CAN frames built from it, a scratch file for the file readers, and the property
// checks, which print the property and abort so that libFuzzer keeps the input as a crash.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include <unistd.h>

#include "ntrfc/hal/can/frame.hpp"

#define FUZZ_CHECK(cond)                                                                  \
  do {                                                                                    \
    if (!(cond)) ::ntrfc::fuzz::property_failed(__FILE__, __LINE__, #cond, std::string()); \
  } while (0)
#define FUZZ_CHECK_MSG(cond, msg)                                                \
  do {                                                                           \
    if (!(cond)) ::ntrfc::fuzz::property_failed(__FILE__, __LINE__, #cond, (msg)); \
  } while (0)

namespace ntrfc::fuzz {

[[noreturn]] inline void property_failed(const char* file, int line, const char* what, const std::string& msg) {
  std::fprintf(stderr, "%s:%d: property violated: %s\n", file, line, what);
  if (!msg.empty()) std::fprintf(stderr, "  %s\n", msg.c_str());
  std::abort();
}

class Input {
 public:
  Input(const std::uint8_t* data, std::size_t size) : p_(data), n_(size) {}
  bool empty() const { return i_ >= n_; }
  std::size_t left() const { return n_ - i_; }
  std::uint8_t u8() { return i_ < n_ ? p_[i_++] : 0; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(u8() | (u8() << 8)); }
  std::uint32_t u32() { return u16() | (static_cast<std::uint32_t>(u16()) << 16); }
  std::uint64_t u64() { return u32() | (static_cast<std::uint64_t>(u32()) << 32); }
  /// Any double, NaN and infinities included (the raw bits).
  double f64() {
    const std::uint64_t u = u64();
    double d;
    std::memcpy(&d, &u, sizeof d);
    return d;
  }

 private:
  const std::uint8_t* p_;
  std::size_t n_;
  std::size_t i_ = 0;
};

/// A frame in the domain a driver delivers: a standard (11-bit) or extended (29-bit) identifier,
/// optionally remote or an error frame, 0..8 data bytes, zeros past the length. 14 bytes of
/// input: flags, identifier (4), length, data (8).
inline hal::CanFrame frame(Input& in) {
  hal::CanFrame f;
  const std::uint8_t flags = in.u8();
  const std::uint32_t id = in.u32();
  if (flags & 0x04) f.id = hal::CanFrame::kErrorFlag | (id & hal::CanFrame::kExtendedMask);
  else if (flags & 0x01) f.id = hal::CanFrame::kExtendedFlag | (id & hal::CanFrame::kExtendedMask);
  else f.id = id & hal::CanFrame::kStandardMask;
  if (flags & 0x02) f.id |= hal::CanFrame::kRtrFlag;
  f.len = static_cast<std::uint8_t>(in.u8() % 9);
  for (std::uint8_t i = 0; i < 8; ++i) {
    const std::uint8_t b = in.u8();
    if (i < f.len) f.data[i] = b;
  }
  return f;
}

/// Same identifier, flags, length and data bytes (the timestamp aside).
inline bool same_frame(const hal::CanFrame& a, const hal::CanFrame& b) { return a == b; }

/// A file of this process's own, removed at exit, that the file readers and loaders read: in
/// $TMPDIR, else in /dev/shm (on ext4 a rewritten file is flushed at close, ~100x slower).
inline const std::string& scratch_path(const char* suffix) {
  static std::string path;
  if (path.empty()) {
    const char* env = std::getenv("TMPDIR");
    const std::string dir = env && *env ? env : access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
    std::string tmpl = dir + "/ntrfc-fuzz-XXXXXX";
    const int fd = mkstemp(tmpl.data());
    if (fd < 0) property_failed(__FILE__, __LINE__, "mkstemp", tmpl);
    close(fd);
    unlink(tmpl.c_str());
    path = tmpl + suffix;
    std::atexit([] { unlink(path.c_str()); });
  }
  return path;
}

inline void write_file(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f || (size && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0)
    property_failed(__FILE__, __LINE__, "write the scratch file", path);
}

/// An error message in the loaders' and readers' form: one line that starts with `prefix`.
inline bool one_line_from(const std::string& error, const std::string& prefix) {
  return error.size() > prefix.size() && error.compare(0, prefix.size(), prefix) == 0 &&
         error.find('\n') == std::string::npos && error.find('\r') == std::string::npos;
}

/// A loader's input: the file's text, then optionally a line "%%" and command-line overrides
/// ("section.field=value"), one a line.
struct LoaderInput {
  std::string file;
  std::vector<std::string> overrides;
};
inline LoaderInput loader_input(const std::uint8_t* data, std::size_t size) {
  LoaderInput in;
  in.file.assign(reinterpret_cast<const char*>(data), size);
  const std::size_t sep = in.file.find("\n%%\n");
  if (sep == std::string::npos) return in;
  std::string rest = in.file.substr(sep + 4);
  in.file.resize(sep + 1);
  for (std::size_t at = 0; at < rest.size();) {
    const std::size_t nl = rest.find('\n', at);
    in.overrides.push_back(rest.substr(at, nl == std::string::npos ? std::string::npos : nl - at));
    at = nl == std::string::npos ? rest.size() : nl + 1;
  }
  return in;
}

/// The loader's result on the input (written to the scratch file `path`); an exception that
/// escapes the loader is a violation.
template <class Load>
auto load_input(const char* loader, const std::uint8_t* data, std::size_t size, const std::string& path, Load load) {
  const LoaderInput in = loader_input(data, size);
  write_file(path, reinterpret_cast<const std::uint8_t*>(in.file.data()), in.file.size());
  const std::string what = std::string("no exception escapes ") + loader;
  try {
    return load(path, in.overrides);
  } catch (const std::exception& e) {
    property_failed(__FILE__, __LINE__, what.c_str(), e.what());
  } catch (...) {
    property_failed(__FILE__, __LINE__, what.c_str(), "");
  }
}

/// A loader's error: one line naming the file, or the command-line flag, first.
inline bool loader_error(const std::string& error, const std::string& path) {
  return one_line_from(error, path + ": ") || one_line_from(error, "command line (--");
}

}  // namespace ntrfc::fuzz

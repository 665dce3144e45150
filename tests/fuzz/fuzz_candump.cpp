// candump logs: parse_candump on the input as one line and on each of its lines,
// read_candump_file on the input as a file, and format_candump of a frame built from the input.
//
// Properties: a parsed line gives a frame a driver could deliver (0..8 bytes, an 11-bit standard
// or 29-bit extended identifier, or an error frame) and an interface name without blanks, and
// format_candump writes it back as a line that parses to the same frame, interface and time; a
// line that does not parse gets a one-line reason; the file reader returns exactly the frames of
// its non-blank lines, or stops at the first bad line with "PATH: line N: reason" (one line);
// any frame format_candump writes parses back unchanged (the time to the microsecond).
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "ntrfc/hal/can/log.hpp"

namespace {

using namespace ntrfc::hal;
using ntrfc::fuzz::Input;
using ntrfc::fuzz::same_frame;

bool in_domain(const CanFrame& f) {
  if (f.len > 8) return false;
  for (std::uint8_t i = f.len; i < 8; ++i)
    if (f.data[i] != 0) return false;
  if (f.error()) return true;
  const std::uint32_t id = f.id & ~CanFrame::kRtrFlag;
  return f.extended() ? (id & ~CanFrame::kExtendedFlag) <= CanFrame::kExtendedMask : id <= CanFrame::kStandardMask;
}

bool blank_free(const std::string& s) {
  for (char c : s)
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f' || c == '\0') return false;
  return !s.empty();
}

/// parse_candump on one line, and what the parser promises about it. True if it parsed.
bool check_line(const std::string& line, CanFrame& f, std::string& why) {
  std::string iface;
  if (!parse_candump(line, f, iface, why)) {
    FUZZ_CHECK_MSG(!why.empty() && why.find('\n') == std::string::npos, why);
    return false;
  }
  FUZZ_CHECK(in_domain(f));
  FUZZ_CHECK(blank_free(iface));
  const std::string again = format_candump(f, iface);
  CanFrame g;
  std::string iface2, why2;
  FUZZ_CHECK_MSG(parse_candump(again, g, iface2, why2), again + ": " + why2);
  FUZZ_CHECK_MSG(same_frame(f, g) && iface2 == iface, line + " -> " + again);
  FUZZ_CHECK_MSG(g.timestamp_ns == f.timestamp_ns, line + " -> " + again + ": the time changed");
  return true;
}

void check_file(const std::uint8_t* data, std::size_t size) {
  const std::string& path = ntrfc::fuzz::scratch_path(".log");
  ntrfc::fuzz::write_file(path, data, size);
  std::vector<CanFrame> frames;
  std::string error;
  const bool ok = read_candump_file(path, frames, error);
  // The same file line by line.
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::size_t at = 0, k = 0;
  int n = 0;
  for (bool more = !text.empty(); more;) {
    const std::size_t nl = text.find('\n', at);
    const std::string line = text.substr(at, nl == std::string::npos ? std::string::npos : nl - at);
    more = nl != std::string::npos && nl + 1 < text.size();
    at = nl + 1;
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    CanFrame f;
    std::string why;
    if (!check_line(line, f, why)) {
      FUZZ_CHECK_MSG(!ok && error == path + ": line " + std::to_string(n) + ": " + why, error);
      FUZZ_CHECK(ntrfc::fuzz::one_line_from(error, path + ": "));
      return;
    }
    FUZZ_CHECK(ok || k < frames.size());
    FUZZ_CHECK_MSG(k < frames.size() && same_frame(frames[k], f) && frames[k].timestamp_ns == f.timestamp_ns,
                   "the file reader's frame is the line's");
    ++k;
  }
  FUZZ_CHECK_MSG(ok && k == frames.size(), error);
}

/// format_candump of a frame in the domain, parsed back.
void check_format(Input& in) {
  CanFrame f = ntrfc::fuzz::frame(in);
  if (f.rtr()) f.data.fill(0);  // a remote frame carries no data
  f.timestamp_ns = in.u64();
  std::string iface;
  const char* chars = "abcdefghijklmnopqrstuvwxyz0123456789_.-";
  for (int n = 1 + in.u8() % 15; n > 0; --n) iface += chars[in.u8() % 39];
  const std::string line = format_candump(f, iface);
  CanFrame g;
  std::string iface2, why;
  FUZZ_CHECK_MSG(parse_candump(line, g, iface2, why), line + ": " + why);
  FUZZ_CHECK_MSG(same_frame(f, g) && iface2 == iface, line);
  FUZZ_CHECK_MSG(g.timestamp_ns == f.timestamp_ns - f.timestamp_ns % 1000, line);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  CanFrame f;
  std::string why;
  check_line(std::string(reinterpret_cast<const char*>(data), size), f, why);
  check_file(data, size);
  Input in(data, size);
  check_format(in);
  return 0;
}

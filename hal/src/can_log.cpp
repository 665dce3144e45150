#include "ntrfc/hal/can/log.hpp"

#include <cerrno>
#include <cinttypes>
#include <cstring>
#include <fstream>

#include "ntrfc/hal/can/pcap_format.hpp"

namespace ntrfc::hal {
namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

std::uint32_t get32(const std::uint8_t* p, bool swap) {
  const std::uint32_t le = static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
                          (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
  return swap ? __builtin_bswap32(le) : le;
}

}  // namespace

std::string format_candump(const CanFrame& f, const std::string& iface) {
  char buf[96];
  const unsigned long long sec = f.timestamp_ns / 1000000000ull, usec = (f.timestamp_ns % 1000000000ull) / 1000ull;
  int n = std::snprintf(buf, sizeof buf, "(%010llu.%06llu) %s ", sec, usec, iface.c_str());
  std::string s(buf, static_cast<size_t>(n));
  if (f.error()) n = std::snprintf(buf, sizeof buf, "%08X#", f.id & (CanFrame::kErrorFlag | CanFrame::kExtendedMask));
  else if (f.extended()) n = std::snprintf(buf, sizeof buf, "%08X#", f.identifier());
  else n = std::snprintf(buf, sizeof buf, "%03X#", f.identifier());
  s.append(buf, static_cast<size_t>(n));
  if (f.rtr()) {
    s += 'R';
    if (f.len > 0) s += static_cast<char>('0' + f.len);
    return s;
  }
  for (std::uint8_t i = 0; i < f.len && i < 8; ++i) {
    std::snprintf(buf, sizeof buf, "%02X", f.data[i]);
    s += buf;
  }
  return s;
}

bool parse_candump(const std::string& line, CanFrame& f, std::string& iface, std::string& error) {
  f = CanFrame{};
  unsigned long long sec = 0, usec = 0;
  char ifbuf[64] = {0}, rest[96] = {0};
  int consumed = 0;
  if (std::sscanf(line.c_str(), " (%llu.%llu) %63s %95s%n", &sec, &usec, ifbuf, rest, &consumed) != 4) {
    error = "expected '(seconds.micro) interface id#data'";
    return false;
  }
  for (size_t i = static_cast<size_t>(consumed); i < line.size(); ++i) {
    if (line[i] != ' ' && line[i] != '\t' && line[i] != '\r') {
      error = "unexpected text after the frame";
      return false;
    }
  }
  // The time must fit the frame's 64-bit nanoseconds (a millisecond epoch, say, does not).
  if (usec > 999999ull || sec > (UINT64_MAX - usec * 1000ull) / 1000000000ull) {
    error = "timestamp out of range: microseconds 0 to 999999, the time below 2^64 ns";
    return false;
  }
  iface = ifbuf;
  f.timestamp_ns = sec * 1000000000ull + usec * 1000ull;
  const std::string fr(rest);
  const size_t hash = fr.find('#');
  if (hash == std::string::npos) {
    error = "frame '" + fr + "' has no '#'";
    return false;
  }
  if (hash != 3 && hash != 8) {
    error = "identifier '" + fr.substr(0, hash) + "' must have 3 (standard) or 8 (extended) hex digits";
    return false;
  }
  std::uint32_t id = 0;
  for (size_t i = 0; i < hash; ++i) {
    const int h = hex_value(fr[i]);
    if (h < 0) {
      error = "identifier '" + fr.substr(0, hash) + "' is not hexadecimal";
      return false;
    }
    id = (id << 4) | static_cast<std::uint32_t>(h);
  }
  if (hash == 3) {
    if (id > CanFrame::kStandardMask) {
      error = "standard identifier above 0x7FF";
      return false;
    }
    f.id = id;
  } else if (id & CanFrame::kErrorFlag) {
    // An error frame: flag and class bits as candump prints them, never the EFF or RTR flag.
    if (id & (CanFrame::kExtendedFlag | CanFrame::kRtrFlag)) {
      error = "error frame identifier above 0x3FFFFFFF";
      return false;
    }
    f.id = id;
  } else {
    if (id > CanFrame::kExtendedMask) {
      error = "extended identifier above 0x1FFFFFFF";
      return false;
    }
    f.id = id | CanFrame::kExtendedFlag;
  }
  const std::string data = fr.substr(hash + 1);
  if (!data.empty() && (data[0] == 'R' || data[0] == 'r')) {
    f.id |= CanFrame::kRtrFlag;
    if (data.size() == 2 && data[1] >= '0' && data[1] <= '8') f.len = static_cast<std::uint8_t>(data[1] - '0');
    else if (data.size() != 1) {
      error = "remote frame '" + data + "': expected R or R0..R8";
      return false;
    }
    return true;
  }
  if (data.size() % 2 != 0 || data.size() > 16) {
    error = "data '" + data + "' must be 0 to 8 bytes as pairs of hex digits";
    return false;
  }
  for (size_t i = 0; i < data.size(); i += 2) {
    const int hi = hex_value(data[i]), lo = hex_value(data[i + 1]);
    if (hi < 0 || lo < 0) {
      error = "data '" + data + "' is not hexadecimal";
      return false;
    }
    f.data[i / 2] = static_cast<std::uint8_t>((hi << 4) | lo);
  }
  f.len = static_cast<std::uint8_t>(data.size() / 2);
  return true;
}

bool read_candump_file(const std::string& path, std::vector<CanFrame>& frames, std::string& error) {
  std::ifstream in(path);
  if (!in) {
    error = path + ": " + std::strerror(errno);
    return false;
  }
  std::string line, iface, why;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    CanFrame f;
    if (!parse_candump(line, f, iface, why)) {
      error = path + ": line " + std::to_string(n) + ": " + why;
      return false;
    }
    frames.push_back(f);
  }
  return true;
}

std::string PcapWriter::open(const std::string& path) {
  close();
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) return path + ": " + std::strerror(errno);
  std::uint8_t h[pcap::kGlobalHeaderBytes];
  pcap::global_header(h);
  if (std::fwrite(h, 1, sizeof h, file_) != sizeof h) {
    close();
    return path + ": write failed";
  }
  return "";
}

bool PcapWriter::write(const CanFrame& f) {
  if (!file_) return false;
  std::uint8_t rec[pcap::kRecordBytes];
  pcap::record(f, rec);
  return std::fwrite(rec, 1, sizeof rec, file_) == sizeof rec;
}

void PcapWriter::close() {
  if (file_) std::fclose(file_);
  file_ = nullptr;
}

bool read_pcap(const std::string& path, std::vector<CanFrame>& frames, std::string& error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = path + ": " + std::strerror(errno);
    return false;
  }
  std::uint8_t hdr[24];
  if (!in.read(reinterpret_cast<char*>(hdr), 24)) {
    error = path + ": shorter than a pcap header";
    return false;
  }
  const std::uint32_t magic_le = get32(hdr, false);
  bool swap = false, nanos = false;
  if (magic_le == 0xa1b2c3d4u) {
  } else if (magic_le == 0xd4c3b2a1u) {
    swap = true;
  } else if (magic_le == 0xa1b23c4du) {
    nanos = true;
  } else if (magic_le == 0x4d3cb2a1u) {
    swap = nanos = true;
  } else {
    error = path + ": not a pcap file (magic " + std::to_string(magic_le) + ")";
    return false;
  }
  const std::uint32_t link = get32(hdr + 20, swap);
  if (link != pcap::kLinkTypeCanSocketCan) {
    error = path + ": link type " + std::to_string(link) + ", expected 227 (CAN_SOCKETCAN)";
    return false;
  }
  std::uint8_t rh[16];
  for (int n = 1; in.read(reinterpret_cast<char*>(rh), 16); ++n) {
    const std::uint32_t sec = get32(rh, swap), frac = get32(rh + 4, swap), incl = get32(rh + 8, swap);
    if (incl < 8 || incl > 72) {
      error = path + ": record " + std::to_string(n) + ": captured length " + std::to_string(incl);
      return false;
    }
    std::uint8_t rec[72] = {0};
    if (!in.read(reinterpret_cast<char*>(rec), incl)) {
      error = path + ": record " + std::to_string(n) + ": truncated";
      return false;
    }
    CanFrame f;
    f.id = (static_cast<std::uint32_t>(rec[0]) << 24) | (static_cast<std::uint32_t>(rec[1]) << 16) |
           (static_cast<std::uint32_t>(rec[2]) << 8) | rec[3];
    f.len = rec[4] > 8 ? 8 : rec[4];
    for (std::uint32_t i = 0; i < f.len && 8 + i < incl; ++i) f.data[i] = rec[8 + i];
    f.timestamp_ns = static_cast<std::uint64_t>(sec) * 1000000000ull + frac * (nanos ? 1ull : 1000ull);
    frames.push_back(f);
  }
  return true;
}

}  // namespace ntrfc::hal

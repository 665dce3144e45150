// Bus logs in the two formats the CAN tools read: can-utils' candump log lines
// "(1436509052.249713) vcan0 123#DEADBEEF" (canplayer replays them), and pcap captures with
// LINKTYPE_CAN_SOCKETCAN (227) that Wireshark/tshark open and decode
// (tshark -r FILE -d can.subdissector,canopen). Host and Linux-board code (uses the C library).
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "ntrfc/hal/can/frame.hpp"

namespace ntrfc::hal {

/// One candump log line, without the newline.
std::string format_candump(const CanFrame& f, const std::string& iface);

/// Parses one candump log line. On failure returns false and sets `error` to the reason.
bool parse_candump(const std::string& line, CanFrame& f, std::string& iface, std::string& error);

/// Reads a whole candump log; on a bad line returns false with "PATH: line N: reason".
bool read_candump_file(const std::string& path, std::vector<CanFrame>& frames, std::string& error);

class PcapWriter {
 public:
  PcapWriter() = default;
  PcapWriter(const PcapWriter&) = delete;
  PcapWriter& operator=(const PcapWriter&) = delete;
  ~PcapWriter() { close(); }
  /// Creates the file and writes the global header (microsecond timestamps). "" or the reason.
  std::string open(const std::string& path);
  /// Appends one frame as a 16-byte SocketCAN record (identifier and flags big-endian).
  bool write(const CanFrame& f);
  void close();
  bool is_open() const { return file_ != nullptr; }

 private:
  std::FILE* file_ = nullptr;
};

/// Reads a LINKTYPE_CAN_SOCKETCAN pcap file (either byte order, us or ns timestamps).
bool read_pcap(const std::string& path, std::vector<CanFrame>& frames, std::string& error);

}  // namespace ntrfc::hal

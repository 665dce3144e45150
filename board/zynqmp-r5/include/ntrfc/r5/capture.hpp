// The plant core's capture (board/zynqmp-r5): the frames its LoggingCanBus put in a FrameLog ring,
// moved as pcap records, in 4 KiB pieces, into a file on the host by semihosting (in QEMU's working
// directory). The same record format as the Linux board's PcapWriter (hal/can/pcap_format.hpp), so
// tshark decodes it as CANopen the same way.
#pragma once

#include <cstddef>
#include <cstdint>

#include "ntrfc/hal/can/logging_bus.hpp"
#include "ntrfc/hal/can/pcap_format.hpp"
#include "ntrfc/r5/runtime.hpp"

namespace ntrfc::r5 {

class Capture {
 public:
  bool open(const char* path) {
    handle_ = host_open_write(path);
    if (handle_ < 0) return ok_ = false;
    std::uint8_t h[hal::pcap::kGlobalHeaderBytes];
    hal::pcap::global_header(h);
    ok_ = host_write(handle_, h, sizeof h);
    return ok_;
  }
  /// Moves what the ring holds into the file (a piece when full; all of it with `flush`).
  void drain(hal::FrameLog& log, bool flush) {
    hal::LoggedFrame l;
    for (std::size_t k = 0; k < hal::FrameLog::capacity() && log.pop(l); ++k) {
      hal::pcap::record(l.frame, piece_ + n_ * hal::pcap::kRecordBytes);
      ++frames_;
      if (++n_ == kPiece) write_piece();
    }
    if (flush && n_ > 0) write_piece();
  }
  void close() {
    if (handle_ >= 0) host_close(handle_);
    handle_ = -1;
  }
  bool ok() const { return ok_; }
  std::uint32_t frames() const { return frames_; }

 private:
  void write_piece() {
    ok_ = ok_ && handle_ >= 0 && host_write(handle_, piece_, static_cast<std::uint32_t>(n_ * hal::pcap::kRecordBytes));
    n_ = 0;
  }
  static constexpr std::size_t kPiece = 128;  // 4 KiB
  std::uint8_t piece_[kPiece * hal::pcap::kRecordBytes];
  std::size_t n_ = 0;
  std::uint32_t frames_ = 0;
  int handle_ = -1;
  bool ok_ = false;
};

}  // namespace ntrfc::r5

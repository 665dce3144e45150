// CANopen SDO client (CiA 301 §7.2.4): expedited downloads, and uploads both expedited and
// segmented (§7.2.4.3.3-7.2.4.3.5: initiate upload 0x40; the server's response is expedited,
// e = 1, or opens a segmented transfer, e = 0, whose segments the client requests with 0x60 / 0x70,
// the toggle alternating, until the server's c bit). One transfer in flight, answered, aborted
// (the server's 0x80, or the client's own abort on a protocol error) or timed out. Time in
// microseconds from the board's clock: the timeout runs from the last request sent, so a
// segmented upload may take one timeout per segment.
//
// An upload keeps at most kUploadCapacity bytes (a fixed buffer; the rest of a longer object is
// received and dropped, truncated() says so) and takes at most kMaxUploadBytes, beyond which the
// client aborts it (0x05040005, out of memory): a server that never sets c cannot hold it.
// on_frame() takes the replies; poll() sends the next segment request and reports the status.
#pragma once

#include <cstdint>

#include "ntrfc/hal/can/bus.hpp"
#include "ntrfc/hal/canopen/cia301.hpp"

namespace ntrfc::hal::canopen {

/// SDO abort codes (CiA 301 Table 22) the client and the emulated drive use.
namespace sdo_abort {
constexpr std::uint32_t kToggleBit = 0x05030000u;        ///< toggle bit not alternated
constexpr std::uint32_t kTimeout = 0x05040000u;          ///< SDO protocol timed out
constexpr std::uint32_t kCommand = 0x05040001u;          ///< command specifier not valid
constexpr std::uint32_t kOutOfMemory = 0x05040005u;      ///< out of memory
constexpr std::uint32_t kReadOnly = 0x06010002u;         ///< attempt to write a read-only object
constexpr std::uint32_t kNoObject = 0x06020000u;         ///< object does not exist
constexpr std::uint32_t kLength = 0x06070010u;           ///< data type / length does not match
constexpr std::uint32_t kRange = 0x06090030u;            ///< value range exceeded
constexpr std::uint32_t kGeneral = 0x08000000u;          ///< general error

/// A short text for the codes above ("" for others).
constexpr const char* to_string(std::uint32_t code) {
  switch (code) {
    case kToggleBit: return "toggle bit not alternated";
    case kTimeout: return "SDO protocol timed out";
    case kCommand: return "command specifier not valid";
    case kOutOfMemory: return "out of memory";
    case kReadOnly: return "read-only object";
    case kNoObject: return "object does not exist";
    case kLength: return "length does not match";
    case kRange: return "value range exceeded";
    case kGeneral: return "general error";
    default: return "";
  }
}
}  // namespace sdo_abort

class SdoClient {
 public:
  enum class Status : std::uint8_t { kIdle, kBusy, kDone, kAborted, kTimedOut };
  static constexpr int kUploadCapacity = 32;
  static constexpr std::uint32_t kMaxUploadBytes = 1024;

  explicit SdoClient(CanBus& bus) : bus_(bus) {}

  /// Sends the download request (1, 2 or 4 bytes, expedited); its answer is awaited from now.
  void download(std::uint8_t node, std::uint16_t index, std::uint8_t subindex, std::uint32_t value, std::uint8_t size,
                std::uint64_t now_us) {
    begin(node, index, subindex, Op::kDownload, now_us);
    bus_.send(cia301::sdo_download(node, index, subindex, value, size));
  }
  /// Sends the initiate upload request; the data is read from data()/value() once kDone.
  void upload(std::uint8_t node, std::uint16_t index, std::uint8_t subindex, std::uint64_t now_us) {
    begin(node, index, subindex, Op::kUpload, now_us);
    bus_.send(cia301::sdo_upload_request(node, index, subindex));
  }

  /// A server's reply: taken (true) if it answers the transfer in flight.
  bool on_frame(const CanFrame& f) {
    if (status_ != Status::kBusy || f.identifier() != cia301::kSdoTxBase + node_) return false;
    cia301::SdoResponse r{};
    if (cia301::parse_sdo_response(f, r)) {  // abort, download confirmation, expedited upload
      if (r.index != index_ || r.subindex != subindex_) return false;
      if (r.kind == cia301::SdoReply::kAbort) {
        finish(Status::kAborted, r.value);
      } else if (r.kind == cia301::SdoReply::kDownloadOk && op_ == Op::kDownload && !segmented_) {
        finish(Status::kDone);
      } else if (r.kind == cia301::SdoReply::kUploadData && op_ == Op::kUpload && !segmented_) {
        std::uint8_t b[4];
        cia301::put_le(b, r.value, 4);
        keep(b, r.size);
        finish(Status::kDone);
      } else {
        return false;
      }
      return true;
    }
    if (op_ != Op::kUpload) return false;
    cia301::SdoUploadInitiate init{};
    if (!segmented_ && cia301::parse_sdo_upload_initiate(f, init)) {
      if (init.index != index_ || init.subindex != subindex_) return false;
      segmented_ = true;
      announced_ = init.size_indicated ? init.size : 0;
      request_due_ = true;  // the first segment request (toggle 0), from poll()
      return true;
    }
    cia301::SdoUploadSegment seg{};
    if (segmented_ && !request_due_ && cia301::parse_sdo_upload_segment(f, seg)) {
      if (seg.toggle != toggle_) {
        abort_transfer(sdo_abort::kToggleBit);
        return true;
      }
      keep(seg.data, seg.len);
      if (seg.last) {
        finish(Status::kDone);
      } else if (total_ >= kMaxUploadBytes) {
        abort_transfer(sdo_abort::kOutOfMemory);
      } else {
        toggle_ = !toggle_;
        request_due_ = true;
      }
      return true;
    }
    return false;
  }

  /// The transfer's status now: sends the segment request due, if any; kTimedOut once it has
  /// waited longer than timeout_us for a reply (the client then aborts it on the bus).
  Status poll(std::uint64_t now_us, std::uint32_t timeout_us) {
    if (status_ != Status::kBusy) return status_;
    if (request_due_) {
      request_due_ = false;
      sent_us_ = now_us;
      bus_.send(cia301::sdo_upload_segment_request(node_, toggle_));
    } else if (now_us - sent_us_ > timeout_us) {
      bus_.send(cia301::sdo_abort(cia301::kSdoRxBase, node_, index_, subindex_, sdo_abort::kTimeout));
      status_ = Status::kTimedOut;
    }
    return status_;
  }

  Status status() const { return status_; }
  /// The server's abort code, or the client's own (toggle, out of memory) when it aborted.
  std::uint32_t abort_code() const { return abort_code_; }
  bool aborted_by_client() const { return client_abort_; }

  /// The uploaded data: the first size() bytes (at most kUploadCapacity).
  const std::uint8_t* data() const { return buf_; }
  int size() const { return kept_; }
  /// Bytes the server sent (more than size() when truncated), and the size it announced (0: none).
  std::uint32_t total_size() const { return total_; }
  std::uint32_t announced_size() const { return announced_; }
  bool truncated() const { return total_ > static_cast<std::uint32_t>(kept_); }
  /// The first (up to) four bytes as a little-endian number: an expedited upload's value.
  std::uint32_t value() const { return cia301::get_le(buf_, kept_ < 4 ? kept_ : 4); }
  bool segmented() const { return segmented_; }

 private:
  enum class Op : std::uint8_t { kDownload, kUpload };

  void begin(std::uint8_t node, std::uint16_t index, std::uint8_t subindex, Op op, std::uint64_t now_us) {
    node_ = node;
    index_ = index;
    subindex_ = subindex;
    op_ = op;
    sent_us_ = now_us;
    status_ = Status::kBusy;
    abort_code_ = 0;
    client_abort_ = false;
    segmented_ = request_due_ = toggle_ = false;
    kept_ = 0;
    total_ = announced_ = 0;
    for (std::uint8_t& b : buf_) b = 0;
  }
  void keep(const std::uint8_t* p, int n) {
    for (int i = 0; i < n; ++i) {
      if (kept_ < kUploadCapacity) buf_[kept_++] = p[i];
      ++total_;
    }
  }
  void finish(Status s, std::uint32_t code = 0) {
    status_ = s;
    abort_code_ = code;
    request_due_ = false;
  }
  void abort_transfer(std::uint32_t code) {
    bus_.send(cia301::sdo_abort(cia301::kSdoRxBase, node_, index_, subindex_, code));
    finish(Status::kAborted, code);
    client_abort_ = true;
  }

  CanBus& bus_;
  std::uint8_t node_ = 0, subindex_ = 0;
  std::uint16_t index_ = 0;
  Op op_ = Op::kDownload;
  std::uint64_t sent_us_ = 0;
  Status status_ = Status::kIdle;
  std::uint32_t abort_code_ = 0;
  bool client_abort_ = false;
  bool segmented_ = false, request_due_ = false, toggle_ = false;
  std::uint8_t buf_[kUploadCapacity] = {};
  int kept_ = 0;
  std::uint32_t total_ = 0, announced_ = 0;
};

}  // namespace ntrfc::hal::canopen

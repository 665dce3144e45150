// CANopen SDO client (CiA 301 §7.2.4), expedited downloads: one request in flight, answered by a
// download confirmation or an abort, or timed out. Time in microseconds from the board's clock.
#pragma once

#include <cstdint>

#include "ntrfc/hal/can/bus.hpp"
#include "ntrfc/hal/canopen/cia301.hpp"

namespace ntrfc::hal::canopen {

class SdoClient {
 public:
  enum class Status : std::uint8_t { kIdle, kBusy, kDone, kAborted, kTimedOut };

  explicit SdoClient(CanBus& bus) : bus_(bus) {}

  /// Sends the request; its answer is awaited from now.
  void download(std::uint8_t node, std::uint16_t index, std::uint8_t subindex, std::uint32_t value, std::uint8_t size,
                std::uint64_t now_us) {
    node_ = node;
    index_ = index;
    subindex_ = subindex;
    sent_us_ = now_us;
    status_ = Status::kBusy;
    bus_.send(cia301::sdo_download(node, index, subindex, value, size));
  }
  /// A server's reply: taken (true) if it answers the request in flight.
  bool on_frame(const CanFrame& f) {
    cia301::SdoResponse r{};
    if (status_ != Status::kBusy || !cia301::parse_sdo_response(f, r)) return false;
    if (r.node != node_ || r.index != index_ || r.subindex != subindex_) return false;
    if (r.kind == cia301::SdoReply::kAbort) {
      abort_code_ = r.value;
      status_ = Status::kAborted;
    } else if (r.kind == cia301::SdoReply::kDownloadOk) {
      status_ = Status::kDone;
    }
    return true;
  }
  /// The request's status now: kTimedOut once it has waited longer than timeout_us.
  Status poll(std::uint64_t now_us, std::uint32_t timeout_us) {
    if (status_ == Status::kBusy && now_us - sent_us_ > timeout_us) status_ = Status::kTimedOut;
    return status_;
  }
  Status status() const { return status_; }
  std::uint32_t abort_code() const { return abort_code_; }

 private:
  CanBus& bus_;
  std::uint8_t node_ = 0, subindex_ = 0;
  std::uint16_t index_ = 0;
  std::uint64_t sent_us_ = 0;
  Status status_ = Status::kIdle;
  std::uint32_t abort_code_ = 0;
};

}  // namespace ntrfc::hal::canopen

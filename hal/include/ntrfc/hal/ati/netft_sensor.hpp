// The ForceTorqueSensor HAL device for an ATI Net F/T or Axia streaming RDT records over UDP
// (netft_rdt.hpp) on a DatagramLink to the sensor (a UdpLink to its port 49152 on the board).
//
//   activate()    starts real-time streaming (command 0x0002, sample count 0: until stopped)
//   read_wrench() takes every datagram that arrived since the last tick (at most 64), keeps the
//                 newest in-order record, converts its counts with the configured counts per
//                 force and per torque
//   tare()        sets the sensor's software bias (command 0x0042): its next records read zero
//   deactivate(), shutdown()  stop streaming (0x0000)
//
// rdt_sequence decides order: a record at or before the last one taken is late and dropped, a
// gap is counted as lost records. A tick whose datagrams brought no new in-order record has no
// new reading: after stale_ticks such ticks in a row the sensor is stale, which the supervisor's
// F/T stale condition stops on. A non-zero status word is a fault. Anything that is not a
// 36-byte record is counted and ignored. No heap, bounded.
#pragma once

#include <array>
#include <cstdint>

#include "ntrfc/hal/ati/netft_rdt.hpp"
#include "ntrfc/hal/devices.hpp"
#include "ntrfc/hal/net/datagram.hpp"

namespace ntrfc::hal {

template <class Scalar>
class NetFtSensor final : public ForceTorqueSensor<Scalar, 6> {
 public:
  /// `counts_per_force` (counts/N) and `counts_per_torque` (counts/(N m)): the sensor's
  /// configuration (cfgcpf, cfgcpt), > 0.
  NetFtSensor(DatagramLink& link, double counts_per_force, double counts_per_torque, std::uint16_t stale_ticks = 2)
      : link_(link), cpf_(counts_per_force), cpt_(counts_per_torque), stale_ticks_(stale_ticks) {}

  Result activate() override {
    tracker_.reset();
    have_ = false;
    return command(netft::Command::kStartStreaming) ? Result::kOk : Result::kError;
  }
  Result deactivate() override {
    command(netft::Command::kStop);
    return Result::kOk;
  }
  void shutdown() override { command(netft::Command::kStop); }
  void describe_error(Text& out) const override { out.add("the start-streaming request could not be sent"); }
  void tare() override { command(netft::Command::kSetSoftwareBias); }

  DeviceStatus read_wrench(Cartesian<Scalar, 6>& F_S) override {
    bool fresh = false;
    std::array<std::uint8_t, netft::kRecordBytes + 1> buf{};
    for (int guard = 0; guard < 64; ++guard) {
      const long n = link_.receive(buf.data(), buf.size());
      if (n < 0) break;
      netft::Record r;
      if (!netft::decode(buf.data(), static_cast<std::size_t>(n), r)) {
        ++malformed_;
        continue;
      }
      if (tracker_.take(r.rdt_sequence) == netft::Arrival::kLate) continue;
      last_ = r;
      have_ = fresh = true;
      ++records_;
    }
    stale_ = fresh ? 0 : static_cast<std::uint16_t>(stale_ + (stale_ < 0xFFFF ? 1 : 0));
    if (!have_) return DeviceStatus::kStale;
    for (int i = 0; i < 6; ++i) {
      const double per = i < 3 ? cpf_ : cpt_;
      F_S(i) = static_cast<Scalar>(static_cast<double>(last_.counts[static_cast<std::size_t>(i)]) / per);
    }
    if (last_.status != 0) return DeviceStatus::kFault;
    return stale_ > stale_ticks_ ? DeviceStatus::kStale : DeviceStatus::kOk;
  }

  const netft::Record& last_record() const { return last_; }
  /// Records lost (gaps in rdt_sequence), late (dropped), malformed datagrams, records taken.
  std::uint64_t lost() const { return tracker_.lost(); }
  std::uint64_t late() const { return tracker_.late(); }
  std::uint64_t malformed() const { return malformed_; }
  std::uint64_t records() const { return records_; }

 private:
  bool command(netft::Command c) {
    const auto b = netft::encode(netft::Request{c, 0});
    return link_.send(b.data(), b.size());
  }

  DatagramLink& link_;
  double cpf_, cpt_;
  std::uint16_t stale_ticks_;
  std::uint16_t stale_ = 0;
  netft::SequenceTracker tracker_;
  netft::Record last_{};
  bool have_ = false;
  std::uint64_t malformed_ = 0, records_ = 0;
};

}  // namespace ntrfc::hal

// The ForceTorqueSensor HAL device for an ATI Net CAN OEM board on its own CanBus endpoint
// (a socket filtered to the board's base id on the Linux board). Each read_wrench() consumes the
// responses that arrived since the last tick, converts the newest complete reading and sends
// the next READ_SG request: the wrench is one control period old, and a reading that does not
// arrive makes the sensor stale after `stale_ticks` ticks. The calibration (matrix and counts)
// is read from the board over the bus while the sensor configures (AtiCalibrationReader), or
// comes from the board configuration (ATI ships it with the sensor); the bias is taken on the
// host (tare), as ATI recommends.
#pragma once

#include <array>
#include <cstdint>

#include "ntrfc/hal/ati/ati_calibration_reader.hpp"
#include "ntrfc/hal/ati/netcan_oem.hpp"
#include "ntrfc/hal/can/bus.hpp"
#include "ntrfc/hal/devices.hpp"

namespace ntrfc::hal {

template <class Scalar>
class AtiForceTorqueSensor final : public ForceTorqueSensor<Scalar, 6> {
 public:
  /// `cal`: the calibration to use, or, with `read_calibration_timeout_ticks` > 0, none: configure()
  /// reads it from the board, each request answered within that many ticks.
  AtiForceTorqueSensor(CanBus& bus, std::uint8_t base_id, const ati::Calibration& cal, std::uint16_t stale_ticks = 2,
                       std::uint16_t read_calibration_timeout_ticks = 0)
      : bus_(bus),
        base_(base_id),
        cal_(cal),
        stale_ticks_(stale_ticks),
        as_(base_id),
        reader_(bus, base_id, read_calibration_timeout_ticks),
        read_calibration_(read_calibration_timeout_ticks > 0) {}

  /// The calibration read-out, one request in flight, polled once a tick until done.
  Result configure() override {
    if (!read_calibration_) return Result::kOk;
    if (!reading_) {
      reader_.start();
      reading_ = true;
    }
    switch (reader_.poll()) {
      case ati::AtiCalibrationReader::Result::kBusy: return Result::kBusy;
      case ati::AtiCalibrationReader::Result::kDone:
        cal_ = reader_.calibration();
        read_calibration_ = reading_ = false;
        return Result::kOk;
      default: return Result::kError;
    }
  }
  /// Sends the first request, so that the first tick has a reading.
  Result activate() override { return bus_.send(ati::request(base_, ati::kReadSgA)) ? Result::kOk : Result::kError; }
  void describe_error(Text& out) const override {
    out.add("calibration read-out ")
        .add(reader_.poll_result() == ati::AtiCalibrationReader::Result::kTimeout ? "timed out" : "gave a bad calibration")
        .add(" at step ")
        .num(reader_.step());
  }

  DeviceStatus read_wrench(Cartesian<Scalar, 6>& F_S) override {
    CanFrame f;
    for (int guard = 0; guard < 64 && bus_.receive(f); ++guard) as_.feed(f);
    const bool fresh = as_.count() != last_count_;
    last_count_ = as_.count();
    stale_ = fresh ? 0 : static_cast<std::uint16_t>(stale_ + (stale_ < 0xFFFF ? 1 : 0));
    bus_.send(ati::request(base_, ati::kReadSgA));
    if (as_.count() == 0) return DeviceStatus::kStale;
    if (tare_pending_) {
      for (int i = 0; i < 6; ++i) bias_[static_cast<size_t>(i)] = as_.last().sg[static_cast<size_t>(i)];
      tare_pending_ = false;
    }
    cal_.apply(as_.last(), bias_, F_S);
    if (as_.last().status & ati::kStatusAnyError) return DeviceStatus::kFault;
    return stale_ > stale_ticks_ ? DeviceStatus::kStale : DeviceStatus::kOk;
  }

  /// The calibration read from the board at bring-up (AtiCalibrationReader), or from a file.
  void set_calibration(const ati::Calibration& cal) { cal_ = cal; }
  const ati::Calibration& calibration() const { return cal_; }
  /// Take the next reading as the zero (host-side bias).
  void tare() override { tare_pending_ = true; }
  std::uint32_t sample_counter() const { return as_.count(); }
  std::uint16_t status() const { return as_.last().status; }

 private:
  CanBus& bus_;
  std::uint8_t base_;
  ati::Calibration cal_;
  std::uint16_t stale_ticks_;
  ati::SgAssembler as_;
  std::array<std::int32_t, 6> bias_{};
  std::uint32_t last_count_ = 0;
  std::uint16_t stale_ = 0;
  bool tare_pending_ = false;
  ati::AtiCalibrationReader reader_;
  bool read_calibration_ = false, reading_ = false;
};

}  // namespace ntrfc::hal

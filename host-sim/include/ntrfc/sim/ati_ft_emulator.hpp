// An ATI Net CAN OEM board on a CAN bus, for host-sim and tests: it answers READ_SG with the
// strain gauges that the wrench set by the plant would produce through its calibration
// (sg = C^-1 (counts . wrench) + offset, rounded to int16; a gauge out of range saturates and
// sets the status error bit), and answers the calibration, counts, serial-number and active-
// calibration requests. poll() once per tick.
#pragma once

#include <Eigen/Dense>

#include "ntrfc/hal/ati/netcan_oem.hpp"
#include "ntrfc/hal/can/bus.hpp"
#include "ntrfc/sim/count_noise.hpp"

namespace ntrfc::sim {

class AtiFtEmulator {
 public:
  AtiFtEmulator(hal::CanBus& bus, std::uint8_t base_id, const hal::ati::Calibration& cal)
      : bus_(bus), base_(base_id), cal_(cal) {
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) C_(r, c) = static_cast<double>(cal.matrix[static_cast<size_t>(r)][static_cast<size_t>(c)]);
  }

  void set_wrench(const Eigen::Matrix<double, 6, 1>& w) { wrench_ = w; }
  void set_offset(const Eigen::Matrix<double, 6, 1>& sg_offset) { offset_ = sg_offset; }
  void set_silent(bool s) { silent_ = s; }
  /// Gauge noise: each reading adds an independent integer in [-counts, counts] to each gauge
  /// (a real sensor's counts always move; the frozen-sensor watchdog relies on it). Seeded.
  void set_noise(int counts, std::uint32_t seed) { noise_.set(counts, seed); }
  /// Answer every request with the gauges of the moment of freezing (a stuck converter).
  void set_frozen(bool f) {
    if (f && !frozen_) frozen_gauges_ = gauges();
    frozen_ = f;
  }
  std::uint32_t requests() const { return requests_; }

  void poll() {
    hal::CanFrame f;
    while (bus_.receive(f)) {
      const int op = hal::ati::opcode_of(f, base_);
      if (op < 0 || silent_) continue;
      if (op == hal::ati::kReadSgA) {
        ++requests_;
        hal::CanFrame a, b;
        hal::ati::sg_frames(base_, frozen_ ? frozen_gauges_ : gauges(), a, b);
        bus_.send(a);
        bus_.send(b);
      } else if (op == hal::ati::kReadMatrixRowA && f.len == 1 && f.data[0] < 6) {
        std::array<hal::CanFrame, 3> rows;
        hal::ati::matrix_row_frames(base_, cal_.matrix[f.data[0]], rows);
        for (const auto& r : rows) bus_.send(r);
      } else if (op == hal::ati::kReadCountsPerUnit) {
        std::uint8_t d[8];
        hal::ati::put_be32(d, cal_.counts_per_force);
        hal::ati::put_be32(d + 4, cal_.counts_per_torque);
        bus_.send(hal::CanFrame::standard(hal::ati::identifier(base_, hal::ati::kReadCountsPerUnit), 8, d));
      } else if (op == hal::ati::kSetActiveCalibration && f.len == 1) {
        bus_.send(hal::CanFrame::standard(hal::ati::identifier(base_, hal::ati::kSetActiveCalibration), 1, f.data.data()));
      } else if (op == hal::ati::kReadSerialNumber) {
        const std::uint8_t sn[8] = {'F', 'T', '1', '2', '3', '4', '5', ' '};
        bus_.send(hal::CanFrame::standard(hal::ati::identifier(base_, hal::ati::kReadSerialNumber), 8, sn));
      }
    }
  }

 private:
  hal::ati::StrainGauges gauges() const {
    Eigen::Matrix<double, 6, 1> counts = wrench_;
    counts.head<3>() *= cal_.counts_per_force;
    counts.tail<3>() *= cal_.counts_per_torque;
    const Eigen::Matrix<double, 6, 1> sg = C_.partialPivLu().solve(counts) + offset_;
    hal::ati::StrainGauges s;
    for (int i = 0; i < 6; ++i) {
      double v = std::round(sg(i)) + static_cast<double>(noise_.next());
      if (v > 32767 || v < -32768) {
        s.status |= hal::ati::kStatusAnyError;  // saturated gauge
        v = v > 0 ? 32767 : -32768;
      }
      s.sg[static_cast<size_t>(i)] = static_cast<std::int16_t>(v);
    }
    return s;
  }

  hal::CanBus& bus_;
  std::uint8_t base_;
  hal::ati::Calibration cal_;
  Eigen::Matrix<double, 6, 6> C_;
  Eigen::Matrix<double, 6, 1> wrench_ = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 1> offset_ = Eigen::Matrix<double, 6, 1>::Zero();
  std::uint32_t requests_ = 0;

  bool silent_ = false, frozen_ = false;
  mutable CountNoise noise_;  // gauges() is const: each reading draws new noise
  hal::ati::StrainGauges frozen_gauges_{};
};

}  // namespace ntrfc::sim

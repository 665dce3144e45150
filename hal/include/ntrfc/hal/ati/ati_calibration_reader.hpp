// Reads an ATI Net CAN OEM board's calibration over the bus at bring-up: the six rows of the
// calibration matrix (opcode 0x2 with the row; answered by 0x2, 0x3, 0x4 with two f32 each)
// and the counts per unit (0x7), one request in flight at a time. Non-blocking: poll() once
// per tick until it is done or has timed out. Static memory.
#pragma once

#include <cstdint>

#include "ntrfc/hal/ati/netcan_oem.hpp"
#include "ntrfc/hal/can/bus.hpp"

namespace ntrfc::hal::ati {

/// The two matrix elements of one row-part frame (opcode 0x2, 0x3 or 0x4); part is 0..2.
inline bool parse_matrix_part(const CanFrame& f, std::uint8_t base_id, int& part, float& a, float& b) {
  const int op = opcode_of(f, base_id);
  if (op < kReadMatrixRowA || op > kReadMatrixRowC || f.len != 8) return false;
  part = op - kReadMatrixRowA;
  a = get_be_f32(f.data.data());
  b = get_be_f32(f.data.data() + 4);
  return true;
}

class AtiCalibrationReader {
 public:
  enum class Result : std::uint8_t { kBusy, kDone, kTimeout, kBadCalibration };

  AtiCalibrationReader(CanBus& bus, std::uint8_t base_id, std::uint16_t timeout_ticks)
      : bus_(bus), base_(base_id), timeout_(timeout_ticks) {}

  void start() {
    step_ = 0;
    parts_ = 0;
    wait_ = 0;
    result_ = Result::kBusy;
    send_request();
  }

  Result poll() {
    if (result_ != Result::kBusy) return result_;
    CanFrame f;
    for (int guard = 0; guard < 64 && bus_.receive(f); ++guard) {
      int part = 0;
      float a = 0, b = 0;
      std::uint32_t cpf = 0, cpt = 0;
      if (step_ < 6 && parse_matrix_part(f, base_, part, a, b)) {
        cal_.matrix[static_cast<std::size_t>(step_)][static_cast<std::size_t>(2 * part)] = a;
        cal_.matrix[static_cast<std::size_t>(step_)][static_cast<std::size_t>(2 * part + 1)] = b;
        parts_ |= static_cast<std::uint8_t>(1u << part);
        if (parts_ == 0x7) next();
      } else if (step_ == 6 && parse_counts_per_unit(f, base_, cpf, cpt)) {
        cal_.counts_per_force = cpf;
        cal_.counts_per_torque = cpt;
        result_ = cpf == 0 || cpt == 0 || !plausible_matrix() ? Result::kBadCalibration : Result::kDone;
        return result_;
      }
    }
    if (++wait_ > timeout_) result_ = Result::kTimeout;
    return result_;
  }

  const Calibration& calibration() const { return cal_; }
  /// What the last poll() returned.
  Result poll_result() const { return result_; }
  /// The step that was in progress: 0..5 a matrix row, 6 the counts per unit.
  int step() const { return step_; }

 private:
  void next() {
    ++step_;
    parts_ = 0;
    wait_ = 0;
    send_request();
  }
  void send_request() {
    if (step_ < 6) bus_.send(request(base_, kReadMatrixRowA, static_cast<std::uint8_t>(step_)));
    else bus_.send(request(base_, kReadCountsPerUnit));
  }
  /// Every element finite and within +-1e9, the board configuration's range for ft.matrix: with
  /// 16-bit gauges and counts of at least 1 the wrench then stays finite in float too.
  bool plausible_matrix() const {
    for (const auto& row : cal_.matrix)
      for (float v : row)
        if (!(v >= -1e9f && v <= 1e9f)) return false;
    return true;
  }

  CanBus& bus_;
  std::uint8_t base_;
  std::uint16_t timeout_;
  Calibration cal_{};
  int step_ = 0;
  std::uint8_t parts_ = 0;
  std::uint16_t wait_ = 0;
  Result result_ = Result::kBusy;
};

}  // namespace ntrfc::hal::ati

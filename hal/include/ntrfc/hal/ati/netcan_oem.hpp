// ATI Net CAN OEM F/T interface board: the frame layouts as one table, builders and parsers, and
// the host-side conversion (the board sends raw strain gauges; the host applies the 6x6
// calibration matrix, the counts per unit and the bias). Sources and the open questions are in
// docs/protocols.md ("ATI Net CAN OEM").
//
//   identifier = (base_id << 4) | opcode     base_id 0..0x7F, 11-bit standard frames
//   multi-byte values are big-endian
//
//   opcode  request data        response frames (opcode, payload)
//   0x0     -                   0x0: status u16, SG0, SG2, SG4 (i16)   0x1: SG1, SG3, SG5 (i16)
//   0x2     row (0..5)          0x2: C[row][0..1]  0x3: C[row][2..3]  0x4: C[row][4..5]  (f32 each)
//   0x5     -                   0x5: serial number, 8 ASCII bytes
//   0x6     calibration index   0x6: the active calibration index
//   0x7     -                   0x7: counts per force u32, counts per torque u32
//   0xC     -                   (none: the board resets)
#pragma once

#include <array>
#include <cstdint>
#include <cstring>

#include "ntrfc/hal/can/frame.hpp"

namespace ntrfc::hal::ati {

enum Opcode : std::uint8_t {
  kReadSgA = 0x0,
  kReadSgB = 0x1,
  kReadMatrixRowA = 0x2,
  kReadMatrixRowB = 0x3,
  kReadMatrixRowC = 0x4,
  kReadSerialNumber = 0x5,
  kSetActiveCalibration = 0x6,
  kReadCountsPerUnit = 0x7,
  kReset = 0xC,
};

/// Status word bits (bit 15: any error).
constexpr std::uint16_t kStatusAnyError = 0x8000;

constexpr std::uint32_t identifier(std::uint8_t base_id, std::uint8_t opcode) {
  return (static_cast<std::uint32_t>(base_id & 0x7F) << 4) | (opcode & 0x0F);
}
/// The opcode of a frame from this board, or -1 if the frame is not from it.
inline int opcode_of(const CanFrame& f, std::uint8_t base_id) {
  if (f.extended() || f.rtr() || f.error()) return -1;
  const std::uint32_t id = f.identifier();
  return (id >> 4) == (base_id & 0x7Fu) ? static_cast<int>(id & 0x0F) : -1;
}

inline void put_be16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v);
}
inline std::uint16_t get_be16(const std::uint8_t* p) { return static_cast<std::uint16_t>((p[0] << 8) | p[1]); }
inline void put_be32(std::uint8_t* p, std::uint32_t v) {
  put_be16(p, static_cast<std::uint16_t>(v >> 16));
  put_be16(p + 2, static_cast<std::uint16_t>(v));
}
inline std::uint32_t get_be32(const std::uint8_t* p) {
  return (static_cast<std::uint32_t>(get_be16(p)) << 16) | get_be16(p + 2);
}
inline void put_be_f32(std::uint8_t* p, float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  put_be32(p, u);
}
inline float get_be_f32(const std::uint8_t* p) {
  const std::uint32_t u = get_be32(p);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

inline CanFrame request(std::uint8_t base_id, Opcode op) { return CanFrame::standard(identifier(base_id, op), 0, nullptr); }
inline CanFrame request(std::uint8_t base_id, Opcode op, std::uint8_t arg) {
  return CanFrame::standard(identifier(base_id, op), 1, &arg);
}

/// One strain-gauge reading, assembled from the two response frames.
struct StrainGauges {
  std::uint16_t status = 0;
  std::array<std::int16_t, 6> sg{};
};

/// Builds the two READ_SG response frames (for the emulator and the golden tests).
inline void sg_frames(std::uint8_t base_id, const StrainGauges& s, CanFrame& a, CanFrame& b) {
  std::uint8_t da[8], db[6];
  put_be16(da, s.status);
  put_be16(da + 2, static_cast<std::uint16_t>(s.sg[0]));
  put_be16(da + 4, static_cast<std::uint16_t>(s.sg[2]));
  put_be16(da + 6, static_cast<std::uint16_t>(s.sg[4]));
  put_be16(db, static_cast<std::uint16_t>(s.sg[1]));
  put_be16(db + 2, static_cast<std::uint16_t>(s.sg[3]));
  put_be16(db + 4, static_cast<std::uint16_t>(s.sg[5]));
  a = CanFrame::standard(identifier(base_id, kReadSgA), 8, da);
  b = CanFrame::standard(identifier(base_id, kReadSgB), 6, db);
}

/// Collects READ_SG responses: feed every frame; complete() once A and then B have arrived.
class SgAssembler {
 public:
  explicit SgAssembler(std::uint8_t base_id) : base_(base_id) {}
  /// True if the frame was one of ours (consumed).
  bool feed(const CanFrame& f) {
    const int op = opcode_of(f, base_);
    if (op == kReadSgA && f.len == 8) {
      cur_.status = get_be16(f.data.data());
      cur_.sg[0] = static_cast<std::int16_t>(get_be16(f.data.data() + 2));
      cur_.sg[2] = static_cast<std::int16_t>(get_be16(f.data.data() + 4));
      cur_.sg[4] = static_cast<std::int16_t>(get_be16(f.data.data() + 6));
      have_a_ = true;
      return true;
    }
    if (op == kReadSgB && f.len == 6 && have_a_) {
      cur_.sg[1] = static_cast<std::int16_t>(get_be16(f.data.data()));
      cur_.sg[3] = static_cast<std::int16_t>(get_be16(f.data.data() + 2));
      cur_.sg[5] = static_cast<std::int16_t>(get_be16(f.data.data() + 4));
      done_ = cur_;
      have_a_ = false;
      ++count_;
      return true;
    }
    return op >= 0;
  }
  std::uint32_t count() const { return count_; }  ///< complete readings so far (a sample counter)
  const StrainGauges& last() const { return done_; }

 private:
  std::uint8_t base_;
  StrainGauges cur_{}, done_{};
  bool have_a_ = false;
  std::uint32_t count_ = 0;
};

/// The host-side conversion: wrench = diag(1/cpf x3, 1/cpt x3) C (sg - bias_sg).
/// Units follow the calibration (N and N m for an SI calibration).
struct Calibration {
  std::array<std::array<float, 6>, 6> matrix{};  ///< C, as read row by row (opcodes 0x2-0x4)
  std::uint32_t counts_per_force = 1;
  std::uint32_t counts_per_torque = 1;

  template <class Wrench6>
  void apply(const StrainGauges& s, const std::array<std::int32_t, 6>& bias_sg, Wrench6& out) const {
    for (int r = 0; r < 6; ++r) {
      double acc = 0;
      for (int c = 0; c < 6; ++c)
        acc += static_cast<double>(matrix[static_cast<size_t>(r)][static_cast<size_t>(c)]) *
               static_cast<double>(static_cast<std::int32_t>(s.sg[static_cast<size_t>(c)]) - bias_sg[static_cast<size_t>(c)]);
      acc /= static_cast<double>(r < 3 ? counts_per_force : counts_per_torque);
      out(r) = static_cast<typename Wrench6::Scalar>(acc);
    }
  }
};

/// The three frames of one calibration-matrix row (for the emulator and the golden tests).
inline void matrix_row_frames(std::uint8_t base_id, const std::array<float, 6>& row, std::array<CanFrame, 3>& out) {
  for (int k = 0; k < 3; ++k) {
    std::uint8_t d[8];
    put_be_f32(d, row[static_cast<size_t>(2 * k)]);
    put_be_f32(d + 4, row[static_cast<size_t>(2 * k + 1)]);
    out[static_cast<size_t>(k)] = CanFrame::standard(identifier(base_id, static_cast<std::uint8_t>(kReadMatrixRowA + k)), 8, d);
  }
}

inline bool parse_counts_per_unit(const CanFrame& f, std::uint8_t base_id, std::uint32_t& cpf, std::uint32_t& cpt) {
  if (opcode_of(f, base_id) != kReadCountsPerUnit || f.len != 8) return false;
  cpf = get_be32(f.data.data());
  cpt = get_be32(f.data.data() + 4);
  return true;
}

}  // namespace ntrfc::hal::ati

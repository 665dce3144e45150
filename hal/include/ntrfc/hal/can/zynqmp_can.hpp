// The Zynq UltraScale+ CAN controller (CANPS, two in the PS: CAN0 at 0xFF060000, CAN1 at
// 0xFF070000), polled and register-level, behind the same CanBus interface as SocketCAN and the
// in-process bus: send() into the TX FIFO, receive() from the RX FIFO with a timestamp from the
// board's clock, up to four hardware acceptance filters (more: software filters), the error
// counters and the status register as the bus state, bus-off.
//
// The register map (offsets from the controller's base; bits as the fields below):
//   | register       | offset    | use here                                                          |
//   |----------------|-----------|-------------------------------------------------------------------|
//   | SRR            | 0x00      | bit 0 SRST (reset: configuration mode), bit 1 CEN (enable)          |
//   | MSR            | 0x04      | 0 normal, bit 1 LBACK (internal loopback), bit 2 SNOOP              |
//   | BRPR           | 0x08      | baud-rate prescaler - 1 (bits 7:0), written in configuration mode  |
//   | BTR            | 0x0C      | TS1-1 [3:0], TS2-1 [6:4], SJW-1 [8:7]                              |
//   | ECR            | 0x10      | TEC [7:0], REC [15:8]                                               |
//   | ESR            | 0x14      | ACKER 4, BERR 3, STER 2, FMER 1, CRCER 0 (write 1 to clear)        |
//   | SR             | 0x18      | CONFIG 0, LBACK 1, NORMAL 3, ERRWRN 6, ESTAT [8:7] (01 active,     |
//   |                |           | 11 passive, 10 bus off), TXFLL 10                                   |
//   | ISR, IER, ICR  | 0x1C-0x24 | TXOK 1, TXFLL 2, RXOK 4, RXUFLW 5, RXOFLW 6, RXNEMP 7, ERROR 8,     |
//   |                |           | BSOFF 9, TXFEMP 14 (ICR: write 1 to clear)                          |
//   | TXFIFO ID..D2  | 0x30-0x3C | ID, DLC (<<28), DATA1 (DB0 in 31:24 .. DB3 in 7:0), DATA2; writing  |
//   |                |           | DATA2 queues the frame                                              |
//   | RXFIFO ID..D2  | 0x50-0x5C | the same; DLC bits 15:0 the controller's own timestamp             |
//   | AFR            | 0x60      | UAF1..UAF4 (bits 0..3): acceptance filters in use                  |
//   | AFMR/AFIR 1..4 | 0x64-0x80 | mask / identifier pairs, in the ID register's layout               |
// The ID register: IDH [31:21] (the standard identifier, or the extended one's 11 high bits),
// SRR/RTR [20] (a standard frame's remote request; 1 in an extended frame), IDE [19], IDL [18:1]
// (the extended identifier's 18 low bits), RTR [0] (an extended frame's remote request).
// Sources: Zynq UltraScale+ Device TRM (UG1085), chapter "CAN Controller", and the register
// definitions of QEMU's model (hw/net/can/xlnx-zynqmp-can.c, QEMU 7.2), which the tests run on;
// the model's quirks are in ../shared/reference/zynqmp-r5-can.md and docs/zynqmp-r5.md.
//
// Receive reads the RX FIFO's four words once each, in order (QEMU 7.2 pops a FIFO word on every
// read of the RX block), and clears RXNEMP after each frame (the model does not clear it on a
// read; it sets it again while frames remain). No heap, no exceptions; every loop is bounded.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "ntrfc/hal/can/bus.hpp"
#include "ntrfc/hal/clock.hpp"

namespace ntrfc::hal {

namespace zynqmp_can {
inline constexpr std::uintptr_t kCan0Base = 0xFF060000u, kCan1Base = 0xFF070000u;
inline constexpr std::uint32_t kSrr = 0x00, kMsr = 0x04, kBrpr = 0x08, kBtr = 0x0C, kEcr = 0x10, kEsr = 0x14, kSr = 0x18,
                               kIsr = 0x1C, kIer = 0x20, kIcr = 0x24, kTxId = 0x30, kTxDlc = 0x34, kTxData1 = 0x38,
                               kTxData2 = 0x3C, kRxId = 0x50, kRxDlc = 0x54, kRxData1 = 0x58, kRxData2 = 0x5C, kAfr = 0x60,
                               kAfmr1 = 0x64, kAfir1 = 0x68;
inline constexpr std::uint32_t kSrrReset = 1u << 0, kSrrEnable = 1u << 1;
inline constexpr std::uint32_t kMsrLoopback = 1u << 1;
inline constexpr std::uint32_t kSrConfig = 1u << 0, kSrLoopback = 1u << 1, kSrNormal = 1u << 3, kSrEstatShift = 7,
                               kSrEstatMask = 3u << 7, kSrTxFull = 1u << 10;
inline constexpr std::uint32_t kEstatActive = 1, kEstatBusOff = 2, kEstatPassive = 3;
inline constexpr std::uint32_t kIxrTxOk = 1u << 1, kIxrTxFull = 1u << 2, kIxrRxOk = 1u << 4, kIxrRxUnderflow = 1u << 5,
                               kIxrRxOverflow = 1u << 6, kIxrRxNotEmpty = 1u << 7, kIxrError = 1u << 8,
                               kIxrBusOff = 1u << 9, kIxrTxEmpty = 1u << 14;
inline constexpr std::uint32_t kIdStdShift = 21, kIdSrrRtr = 1u << 20, kIdIde = 1u << 19, kIdLowShift = 1, kIdRtr = 1u << 0;
inline constexpr std::uint32_t kDlcShift = 28;
inline constexpr int kHardwareFilters = 4;

/// A frame's identifier and flags (CanFrame::id: SocketCAN's layout) as the ID register word.
constexpr std::uint32_t id_word(std::uint32_t id) {
  if (id & CanFrame::kExtendedFlag) {
    const std::uint32_t ext = id & CanFrame::kExtendedMask;
    return ((ext >> 18) << kIdStdShift) | kIdSrrRtr | kIdIde | ((ext & 0x3FFFFu) << kIdLowShift) |
           ((id & CanFrame::kRtrFlag) ? kIdRtr : 0u);
  }
  return ((id & CanFrame::kStandardMask) << kIdStdShift) | ((id & CanFrame::kRtrFlag) ? kIdSrrRtr : 0u);
}
/// The ID register word as CanFrame::id.
constexpr std::uint32_t frame_id(std::uint32_t w) {
  if (w & kIdIde) {
    const std::uint32_t ext = ((w >> kIdStdShift) << 18) | ((w >> kIdLowShift) & 0x3FFFFu);
    return CanFrame::kExtendedFlag | (ext & CanFrame::kExtendedMask) | ((w & kIdRtr) ? CanFrame::kRtrFlag : 0u);
  }
  return ((w >> kIdStdShift) & CanFrame::kStandardMask) | ((w & kIdSrrRtr) ? CanFrame::kRtrFlag : 0u);
}
/// A filter (CanFilter: SocketCAN's id/mask over CanFrame::id, flags included) as the controller's
/// mask and identifier words (AFMR, AFIR), when it can be one: its mask must cover the extended
/// flag (it accepts standard or extended frames, not both: the hardware compares IDE). false when
/// it cannot (the software filters then take every filter).
constexpr bool filter_words(const CanFilter& f, std::uint32_t& mask, std::uint32_t& ident) {
  if (!(f.mask & CanFrame::kExtendedFlag)) return false;
  const std::uint32_t kind = f.id & CanFrame::kExtendedFlag;
  const std::uint32_t which = kind ? CanFrame::kExtendedMask : CanFrame::kStandardMask;
  mask = id_word(kind | (f.mask & (which | CanFrame::kRtrFlag))) | kIdIde;  // IDE always compared
  ident = id_word(kind | (f.id & (which | CanFrame::kRtrFlag)));
  return true;
}
}  // namespace zynqmp_can

/// One ZynqMP CAN controller. `base`: its registers (kCan0Base, kCan1Base); `clock`: the board's
/// (the receive timestamps), or nullptr (timestamps 0).
class ZynqMpCan final : public CanBus {
 public:
  static constexpr std::size_t kMaxFilters = 16;

  ZynqMpCan(std::uintptr_t base, const Clock* clock) : base_(base), clock_(clock) {}

  /// Reset, bit timing, filters off, normal (or internal loopback) mode, enable. `brpr`, `btr`:
  /// the register values (e.g. 1 Mbit/s from a 100 MHz CAN reference: brpr 4, btr 0x1C: 20 tq a
  /// bit). false if the controller did not leave configuration mode.
  bool start(std::uint32_t brpr, std::uint32_t btr, bool loopback = false) {
    namespace z = zynqmp_can;
    write(z::kSrr, z::kSrrReset);
    bool config = false;
    for (int i = 0; i < 1000 && !config; ++i) config = (read(z::kSr) & z::kSrConfig) != 0;
    if (!config) return false;
    write(z::kBrpr, brpr & 0xFFu);
    write(z::kBtr, btr & 0x1FFu);
    write(z::kAfr, 0);
    write(z::kIer, 0);  // polled: no interrupts
    write(z::kMsr, loopback ? z::kMsrLoopback : 0u);
    write(z::kIcr, 0xFFFFFFFFu);
    write(z::kSrr, z::kSrrEnable);
    const std::uint32_t want = loopback ? z::kSrLoopback : z::kSrNormal;
    for (int i = 0; i < 1000; ++i)
      if (read(z::kSr) & want) return started_ = true;
    return false;
  }
  bool started() const { return started_; }

  bool send(const CanFrame& f) override {
    namespace z = zynqmp_can;
    if (!started_ || state() == CanBusState::kBusOff || tx_full()) {
      ++send_failures_;
      return false;
    }
    const std::uint8_t n = f.len > 8 ? 8 : f.len;
    auto word = [&](int first) {
      std::uint32_t w = 0;
      for (int k = 0; k < 4; ++k) w |= static_cast<std::uint32_t>(first + k < n ? f.data[static_cast<std::size_t>(first + k)] : 0) << (24 - 8 * k);
      return w;
    };
    write(z::kTxId, z::id_word(f.id));
    write(z::kTxDlc, static_cast<std::uint32_t>(n) << z::kDlcShift);
    write(z::kTxData1, word(0));
    write(z::kTxData2, word(4));  // queues the frame
    ++sent_;
    return true;
  }

  bool receive(CanFrame& f) override {
    namespace z = zynqmp_can;
    if (!started_) return false;
    for (int guard = 0; guard < 64; ++guard) {
      const std::uint32_t isr = read(z::kIsr);
      if (isr & z::kIxrRxOverflow) {
        ++rx_overflows_;
        write(z::kIcr, z::kIxrRxOverflow);
      }
      if (!(isr & z::kIxrRxNotEmpty)) return false;
      // The four words once each, in this order (the model pops a word on every read).
      const std::uint32_t id = read(z::kRxId), dlc = read(z::kRxDlc), d1 = read(z::kRxData1), d2 = read(z::kRxData2);
      write(z::kIcr, z::kIxrRxNotEmpty | z::kIxrRxOk);
      CanFrame r;
      r.id = z::frame_id(id);
      const std::uint32_t len = dlc >> z::kDlcShift;
      r.len = static_cast<std::uint8_t>(len > 8 ? 8 : len);
      for (int k = 0; k < 4; ++k) {
        r.data[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(d1 >> (24 - 8 * k));
        r.data[static_cast<std::size_t>(4 + k)] = static_cast<std::uint8_t>(d2 >> (24 - 8 * k));
      }
      for (int k = r.len; k < 8; ++k) r.data[static_cast<std::size_t>(k)] = 0;
      r.timestamp_ns = clock_ ? clock_->now_ns() : 0;
      controller_timestamp_ = static_cast<std::uint16_t>(dlc & 0xFFFFu);
      ++received_;
      if (!passes(r)) {
        ++filtered_;
        continue;
      }
      f = r;
      return true;
    }
    return false;
  }

  /// Up to four filters go to the controller's acceptance filters (the frames others would take
  /// never enter its FIFO); more, or one the hardware cannot express, are software filters on
  /// every received frame (at most kMaxFilters). count 0: everything.
  bool set_filters(const CanFilter* filters, std::size_t count) override {
    namespace z = zynqmp_can;
    if (count > kMaxFilters) return false;
    std::array<std::uint32_t, z::kHardwareFilters> masks{}, idents{};
    bool hardware = count > 0 && count <= static_cast<std::size_t>(z::kHardwareFilters);
    for (std::size_t i = 0; hardware && i < count; ++i) hardware = z::filter_words(filters[i], masks[i], idents[i]);
    for (std::size_t i = 0; i < count; ++i) filters_[i] = filters[i];
    n_filters_ = count;
    write(z::kAfr, 0);  // the pairs are written with their UAF bits clear
    hardware_filters_ = hardware;
    if (hardware) {
      std::uint32_t afr = 0;
      for (std::size_t i = 0; i < count; ++i) {
        write(z::kAfmr1 + 8 * static_cast<std::uint32_t>(i), masks[i]);
        write(z::kAfir1 + 8 * static_cast<std::uint32_t>(i), idents[i]);
        afr |= 1u << i;
      }
      write(z::kAfr, afr);
    }
    return true;
  }

  CanBusState state() const override {
    namespace z = zynqmp_can;
    const std::uint32_t estat = (read(z::kSr) & z::kSrEstatMask) >> z::kSrEstatShift;
    if (estat == z::kEstatBusOff || (read(z::kIsr) & z::kIxrBusOff)) return CanBusState::kBusOff;
    if (estat == z::kEstatPassive) return CanBusState::kErrorPassive;
    return CanBusState::kErrorActive;
  }
  /// Transmit and receive error counters (ECR).
  std::uint8_t tx_errors() const { return static_cast<std::uint8_t>(read(zynqmp_can::kEcr)); }
  std::uint8_t rx_errors() const { return static_cast<std::uint8_t>(read(zynqmp_can::kEcr) >> 8); }

  std::uint64_t sent() const { return sent_; }
  std::uint64_t received() const { return received_; }
  std::uint64_t filtered() const { return filtered_; }
  std::uint64_t send_failures() const { return send_failures_; }
  std::uint64_t rx_overflows() const { return rx_overflows_; }
  bool hardware_filters() const { return hardware_filters_; }
  /// The controller's own 16-bit timestamp of the last frame received (bit times).
  std::uint16_t controller_timestamp() const { return controller_timestamp_; }

 private:
  std::uint32_t read(std::uint32_t off) const { return *reinterpret_cast<volatile const std::uint32_t*>(base_ + off); }
  void write(std::uint32_t off, std::uint32_t v) { *reinterpret_cast<volatile std::uint32_t*>(base_ + off) = v; }
  /// The TX FIFO is full: SR.TXFLL (live on the hardware), or ISR.TXFLL, which latches; it is
  /// cleared and read again (QEMU's model sets only the ISR bit, and sets it again at once while
  /// the FIFO is still full).
  bool tx_full() {
    namespace z = zynqmp_can;
    if (read(z::kSr) & z::kSrTxFull) return true;
    if (!(read(z::kIsr) & z::kIxrTxFull)) return false;
    write(z::kIcr, z::kIxrTxFull);
    return (read(z::kIsr) & z::kIxrTxFull) != 0;
  }
  bool passes(const CanFrame& f) const {
    if (n_filters_ == 0) return true;
    for (std::size_t i = 0; i < n_filters_; ++i)
      if (filters_[i].accepts(f)) return true;
    return false;
  }

  std::uintptr_t base_;
  const Clock* clock_;
  bool started_ = false, hardware_filters_ = false;
  std::array<CanFilter, kMaxFilters> filters_{};
  std::size_t n_filters_ = 0;
  std::uint64_t sent_ = 0, received_ = 0, filtered_ = 0, send_failures_ = 0, rx_overflows_ = 0;
  std::uint16_t controller_timestamp_ = 0;
};

}  // namespace ntrfc::hal

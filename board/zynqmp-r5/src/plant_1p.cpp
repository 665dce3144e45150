// ntrfc-r5-plant-1p: the other side of the bus, on the second Cortex-R5F (rpu-cpu[1]) through the
// ZynqMP's CAN1: host-sim's 1P laboratory built for bare metal (the CiA 402 drive, the ATI sensor
// and the operator's station emulators in front of the paper's plant, can_station_1p.hpp), on
// the physics baked from host-sim/scenarios/1p_paper.toml and the board's baked config. Time is
// the drive's: each SYNC advances the plant one period, so the plant core only polls.
//
// Every frame it sends and receives goes through the Linux board's LoggingCanBus into a ring, and
// from there, in 4 KiB pieces, into a pcap file on the host (semihosting; NTRFC_R5_CAPTURE, in
// QEMU's working directory). When the board says it has stopped, the plant core finishes the
// capture, leaves its figures in the mailbox, and halts (the board prints and exits).
#include <cmath>
#include <cstdint>
#include <new>

#include "board_1p.hpp"
#include "ntrfc/hal/can/logging_bus.hpp"
#include "ntrfc/hal/can/pcap_format.hpp"
#include "ntrfc/hal/can/zynqmp_can.hpp"
#include "ntrfc/r5/deadline_loop.hpp"
#include "ntrfc/r5/mailbox.hpp"
#include "ntrfc/r5/one_bus_plant.hpp"
#include "ntrfc/r5/runtime.hpp"
#include "plant_1p_paper.hpp"

#ifndef NTRFC_R5_CAPTURE
#define NTRFC_R5_CAPTURE "r5_1p.pcap"
#endif
// The fault variant (ntrfc-r5-plant-1p-hb-loss): the drive stops sending heartbeats at this time
// of the run (s, the drive's SYNC time), in contact, as a dead drive or a cut cable would.
#ifndef NTRFC_R5_HEARTBEAT_LOSS_S
#define NTRFC_R5_HEARTBEAT_LOSS_S 0.0
#endif

namespace {

namespace pcap = ntrfc::hal::pcap;
using Config = ntrfc::config::BakedBoard<1>;
using Plant = ntrfc::r5::OneBusStation1P<Config>;

/// The capture file: the ring's frames as pcap records, written in pieces.
class Capture {
 public:
  bool open(const char* path) {
    handle_ = ntrfc::r5::host_open_write(path);
    if (handle_ < 0) return ok_ = false;
    std::uint8_t h[pcap::kGlobalHeaderBytes];
    pcap::global_header(h);
    ok_ = ntrfc::r5::host_write(handle_, h, sizeof h);
    return ok_;
  }
  /// Moves what the ring holds into the file (a piece when full; all of it with `flush`).
  void drain(ntrfc::hal::FrameLog& log, bool flush) {
    ntrfc::hal::LoggedFrame l;
    for (std::size_t k = 0; k < ntrfc::hal::FrameLog::capacity() && log.pop(l); ++k) {
      pcap::record(l.frame, piece_ + n_ * pcap::kRecordBytes);
      ++frames_;
      if (++n_ == kPiece) write_piece();
    }
    if (flush && n_ > 0) write_piece();
  }
  void close() {
    if (handle_ >= 0) ntrfc::r5::host_close(handle_);
    handle_ = -1;
  }
  bool ok() const { return ok_; }
  std::uint32_t frames() const { return frames_; }

 private:
  void write_piece() {
    ok_ = ok_ && handle_ >= 0 && ntrfc::r5::host_write(handle_, piece_, static_cast<std::uint32_t>(n_ * pcap::kRecordBytes));
    n_ = 0;
  }
  static constexpr std::size_t kPiece = 128;  // 4 KiB
  std::uint8_t piece_[kPiece * pcap::kRecordBytes];
  std::size_t n_ = 0;
  std::uint32_t frames_ = 0;
  int handle_ = -1;
  bool ok_ = false;
};

/// Between polls of CAN1 (tens of microseconds under QEMU): a tick's frames still come back well
/// within the period, and the board's core is not kept from the emulator's lock.
constexpr int kPollPauseLoops = 30000;

ntrfc::hal::FrameLog frame_log;
Capture capture;
alignas(Plant) unsigned char plant_storage[sizeof(Plant)];

}  // namespace

int main() {
  ntrfc::r5::TtcClock clock(1);
  clock.start();
  ntrfc::hal::ZynqMpCan can1(ntrfc::hal::zynqmp_can::kCan1Base, &clock);
  volatile ntrfc::r5::Mailbox& mb = ntrfc::r5::mailbox();
  if (!can1.start(4, 0x1C)) {
    ntrfc::r5::Line().s("ntrfc-r5 plant: CAN1 does not leave configuration mode").out();
    return 1;  // the board times out waiting for the plant core
  }
  capture.open(NTRFC_R5_CAPTURE);
  ntrfc::hal::LoggingCanBus logged(can1, frame_log, clock);
  const Config cfg = ntrfc::baked::board_1p();
  Plant* plant = new (plant_storage) Plant(logged, cfg, ntrfc::baked::plant_1p_paper());  // placement: no heap
  auto& station = plant->station();
  station.drive_emulator().set_clock(&clock);  // polled continuously: heartbeats by the clock
  mb.plant_ready = 1;
  ntrfc::r5::publish();

  // Until the board has stopped (and 20 ms more for the NMT stop's repeats); bounded at 10 min.
  std::uint64_t stop_at = 0, last_poll = clock.now_ns(), max_gap = 0;
  std::uint32_t gaps_over_1ms = 0;
  bool silenced = false;
  std::uint64_t quick_stop_ns = 0;  // the fault variant: when the drive took the quick stop
  const std::uint64_t give_up = last_poll + 600000000000ull;
  for (std::uint64_t k = 0; k < (1ull << 40); ++k) {
    station.poll();
    if (NTRFC_R5_HEARTBEAT_LOSS_S > 0 && !silenced && station.t_s() >= NTRFC_R5_HEARTBEAT_LOSS_S) {
      station.drive_emulator().set_silent(true);
      silenced = true;
    }
    if (silenced && quick_stop_ns == 0 && station.drive().state() == ntrfc::hal::cia402::State::kQuickStopActive)
      quick_stop_ns = clock.now_ns();
    ntrfc::r5::DeadlineLoop::pause(kPollPauseLoops);  // the board's core needs the emulator's lock for its registers too
    if ((k & 255) == 0 || frame_log.size() > ntrfc::hal::FrameLog::capacity() / 2) capture.drain(frame_log, false);
    const std::uint64_t now = clock.now_ns();
    if (now - last_poll > max_gap) max_gap = now - last_poll;
    if (now - last_poll > 1000000) ++gaps_over_1ms;
    last_poll = now;
    if (stop_at == 0 && mb.board_done) stop_at = now + 20000000;
    if ((stop_at && now >= stop_at) || now >= give_up) break;
  }
  capture.drain(frame_log, true);
  capture.close();
  mb.capture_frames = capture.frames();
  const std::uint64_t seen = can1.sent() + can1.received();
  mb.capture_lost = static_cast<std::uint32_t>(seen > capture.frames() ? seen - capture.frames() : 0);
  mb.plant_syncs = static_cast<std::uint32_t>(station.drive().syncs());
  mb.plant_commands = static_cast<std::uint32_t>(station.commands_sent());
  mb.plant_reflections = static_cast<std::uint32_t>(station.reflections());
  mb.board_stopped = station.board_stopped() ? 1 : 0;
  mb.plant_dropped = static_cast<std::uint32_t>(plant->dropped());
  if (silenced) {  // from the heartbeat that was due after the last one, plus the consumer's timeout
    const std::uint64_t expiry_ns = station.drive().last_heartbeat_ns() + 1000000ull * static_cast<std::uint64_t>(cfg.heartbeat_timeout_ms);
    mb.heartbeat_lost = 1;
    mb.quick_stop_after_expiry_us =
        quick_stop_ns == 0 ? -1 : static_cast<std::int32_t>((static_cast<std::int64_t>(quick_stop_ns) - static_cast<std::int64_t>(expiry_ns)) / 1000);
  }
  mb.plant_max_gap_ns = static_cast<std::uint32_t>(max_gap);
  mb.plant_gaps_over_1ms = gaps_over_1ms;
  mb.contact_force_uN = static_cast<std::int32_t>(std::lround(1e6 * station.plant().contact_force()));
  ntrfc::r5::publish();
  mb.capture_done = capture.ok() ? 1 : 2;
  ntrfc::r5::publish();
  for (;;) __asm volatile("wfi");  // halted: no interrupt reaches the R5 here; the board exits QEMU
}

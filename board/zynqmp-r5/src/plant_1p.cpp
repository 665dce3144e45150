// ntrfc-r5-plant-1p: the other side of the bus, on the second Cortex-R5F (rpu-cpu[1]) through the
// ZynqMP's CAN1: host-sim's 1P laboratory built for bare metal (the CiA 402 drive, the ATI sensor
// and the operator's station emulators in front of the paper's plant, can_station_1p.hpp), on
// the physics baked from host-sim/scenarios/1p_paper.toml and the board's baked config. Time is
// the drive's: each SYNC advances the plant one period, so the plant core only polls (plant_run.hpp).
//
// Every frame it sends and receives goes through the Linux board's LoggingCanBus into a ring, and
// from there into a pcap file on the host (capture.hpp; NTRFC_R5_CAPTURE, in QEMU's working
// directory). When the board says it has stopped, the plant core finishes the capture, leaves its
// figures in the mailbox, and halts (the board prints and exits).
#include <cmath>
#include <cstdint>
#include <new>

#include "board_1p.hpp"
#include "ntrfc/r5/mailbox.hpp"
#include "ntrfc/r5/one_bus_plant.hpp"
#include "ntrfc/r5/plant_run.hpp"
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

using Config = ntrfc::config::BakedBoard<1>;
using Plant = ntrfc::r5::OneBusStation1P<Config>;

ntrfc::r5::PlantCore core;
alignas(Plant) unsigned char plant_storage[sizeof(Plant)];

}  // namespace

int main() {
  if (!core.start(NTRFC_R5_CAPTURE)) return 1;
  volatile ntrfc::r5::Mailbox& mb = ntrfc::r5::mailbox();
  const Config cfg = ntrfc::baked::board_1p();
  Plant* plant = new (plant_storage) Plant(core.bus(), cfg, ntrfc::baked::plant_1p_paper());  // placement: no heap
  auto& station = plant->station();
  station.drive_emulator().set_clock(&core.clock());  // polled continuously: heartbeats by the clock
  mb.plant_ready = 1;
  ntrfc::r5::publish();

  const ntrfc::r5::PlantRun run =
      ntrfc::r5::run_plant(station, {&station.drive_emulator(), NTRFC_R5_HEARTBEAT_LOSS_S}, core, mb);
  mb.contact_force_uN = static_cast<std::int32_t>(std::lround(1e6 * station.plant().contact_force()));
  ntrfc::r5::report_plant(mb, run, station, station.drive(), plant->dropped(), core, cfg.heartbeat_timeout_ms);
  for (;;) __asm volatile("wfi");  // halted: no interrupt reaches the R5 here; the board exits QEMU
}

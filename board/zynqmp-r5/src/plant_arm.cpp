// ntrfc-r5-plant-arm: the other side of the 6-dof board's bus, on the second Cortex-R5F
// (rpu-cpu[1]) through the ZynqMP's CAN1: host-sim's kinematic arm laboratory built for bare metal
// (can_station_arm.hpp): six CiA 402 drive emulators whose joints follow their CSP targets, the
// Merlin's forward kinematics from the board's baked config, a corner of three spring walls in the
// tool's start frame, the ATI emulator at the wrist and the operator's station sending the corner
// scenario's twist (sim::StationArmPhysics: 0.1, -0.2, -0.15 in/s). No physics engine: the plant
// core has no MuJoCo, and a kinematic arm is what the steady forces need (F_M = v/K_F whatever the
// wall's stiffness).
//
// As the 1P's plant core (plant_1p.cpp): it polls (plant_run.hpp), captures every frame into a pcap
// on the host (NTRFC_R5_CAPTURE), and in the fault variant (NTRFC_R5_HEARTBEAT_LOSS_S) stops one
// drive's heartbeats (NTRFC_R5_HEARTBEAT_LOSS_JOINT) in contact.
#include <cmath>
#include <cstdint>
#include <new>

#include "board_arm.hpp"
#include "ntrfc/r5/mailbox.hpp"
#include "ntrfc/r5/one_bus_plant.hpp"
#include "ntrfc/r5/plant_run.hpp"
#include "ntrfc/r5/runtime.hpp"

#ifndef NTRFC_R5_CAPTURE
#define NTRFC_R5_CAPTURE "r5_arm.pcap"
#endif
// The fault variant: this joint's drive stops its heartbeats at this time of the laboratory's run
// (s from when every drive is enabled), when the tool is in the corner.
#ifndef NTRFC_R5_HEARTBEAT_LOSS_S
#define NTRFC_R5_HEARTBEAT_LOSS_S 0.0
#endif
#ifndef NTRFC_R5_HEARTBEAT_LOSS_JOINT
#define NTRFC_R5_HEARTBEAT_LOSS_JOINT 0
#endif

namespace {

constexpr int kJoints = 6;
using Config = ntrfc::config::BakedBoard<kJoints>;
using Plant = ntrfc::r5::OneBusStationArm<Config, kJoints>;

ntrfc::r5::PlantCore core;
alignas(Plant) unsigned char plant_storage[sizeof(Plant)];

}  // namespace

int main() {
  if (!core.start(NTRFC_R5_CAPTURE)) return 1;
  volatile ntrfc::r5::Mailbox& mb = ntrfc::r5::mailbox();
  const Config cfg = ntrfc::baked::board_arm();
  const ntrfc::sim::StationArmPhysics physics;  // the corner scenario's (as the host's R5Composition test)
  Plant* plant = new (plant_storage) Plant(core.bus(), cfg, physics);  // placement: no heap
  auto& station = plant->station();
  for (int j = 0; j < kJoints; ++j) station.drive_emulator(j).set_clock(&core.clock());  // polled continuously: heartbeats by the clock
  if (!plant->attached()) ntrfc::r5::Line().s("ntrfc-r5 plant: a client did not attach to CAN1").out();
  mb.plant_ready = plant->attached() ? 1 : 0;
  ntrfc::r5::publish();

  auto& cut = station.drive_emulator(NTRFC_R5_HEARTBEAT_LOSS_JOINT);
  const ntrfc::r5::PlantRun run = ntrfc::r5::run_plant(station, {&cut, NTRFC_R5_HEARTBEAT_LOSS_S}, core, mb);
  const ntrfc::Vec3<double> F_wall_M = station.force_M_N();  // in the tool frame the arm holds at the end
  for (int i = 0; i < 3; ++i) {
    mb.wall_force_uN[i] = static_cast<std::int32_t>(std::lround(1e6 * F_wall_M(i)));
    mb.commanded_um_s[i] = static_cast<std::int32_t>(std::lround(1e6 * physics.v_mps[static_cast<std::size_t>(i)]));
  }
  ntrfc::r5::report_plant(mb, run, station, cut, plant->dropped(), core, cfg.heartbeat_timeout_ms);
  for (;;) __asm volatile("wfi");  // halted: no interrupt reaches the R5 here; the board exits QEMU
}

// A kinematic arm laboratory behind a CAN bus, for a plant core with no physics engine (the R5's):
// N CiA 402 drive emulators whose joints follow their CSP targets exactly (ideal position loops),
// the arm's forward kinematics (the controller's own chain, sensor and tool frames, from the board
// config), a corner of three walls of springs in the tool's start frame, the ATI emulator reading
// the wall's wrench at the wrist sensor, and the operator's station sending the scripted twist over
// the master link. Static memory: `Config` is a BoardConfig or a BakedBoard.
//
// Walls: along each axis i of the tool's start frame {M0} the operator commands v_i; a wall stands
// gap_i ahead in that direction and pushes back k_wall (d_i - gap_i) once the tool point is past
// it. The wrench on the arm at the sensor, in {S}: F_S = R_BS^T F_B, M_S = R_BS^T ((p_tool - p_S)
// x F_B). In steady contact the NTRFC law leaves F_M,i = -v_i / K_F,i whatever k_wall is.
//
// Time is the drives': each SYNC (one a control period) advances the laboratory one period; the
// walls and the operator's script start when every drive is operation enabled.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>

#include <Eigen/Core>

#include "ntrfc/config/controller_setup.hpp"
#include "ntrfc/hal/can/bus.hpp"
#include "ntrfc/hal/master_link.hpp"
#include "ntrfc/hal/mock/plant_1p_devices.hpp"
#include "ntrfc/serial_chain_kinematics.hpp"
#include "ntrfc/sim/ati_ft_emulator.hpp"
#include "ntrfc/sim/can_station_1p.hpp"
#include "ntrfc/sim/cia402_drive_emulator.hpp"

namespace ntrfc::sim {

/// The corner and the operator of a kinematic arm run.
struct StationArmPhysics {
  std::array<double, 3> gap_m{0.008, 0.010, 0.008};  ///< each wall's distance ahead of the tool at the start
  double k_wall_N_per_m = 2e5;
  std::array<double, 3> v_mps{0.00254, -0.00508, -0.00381};  ///< the commanded tool rates in {M} (0.1, -0.2, -0.15 in/s)
  std::array<double, 3> start_s{0.5, 1.0, 1.5};
  double ramp_s = 0.3;
  int noise_counts = 2;  ///< gauge noise (the frozen-sensor watchdog needs the counts to move)
};

template <class Config, int N>
class KinematicArmStation {
 public:
  struct Buses {
    std::array<hal::CanBus*, N> drive{};
    hal::CanBus* ft = nullptr;
    hal::CanBus* master = nullptr;
  };

  KinematicArmStation(const Config& board, const StationArmPhysics& physics, Buses buses)
      : board_(board), phys_(physics), buses_(buses), kin_(config::arm_kinematics<double, N>(board)), ft_(*buses.ft, board.ft_base_id, calibration()) {
    for (int j = 0; j < N; ++j) {
      const auto& jc = board.joints[static_cast<std::size_t>(j)];
      drives_[static_cast<std::size_t>(j)].emplace(*buses.drive[static_cast<std::size_t>(j)], jc.node);
      const double q = board.arm().start_q[static_cast<std::size_t>(j)];
      drives_[static_cast<std::size_t>(j)]->set_position_counts(jc.zero_counts + static_cast<std::int32_t>(std::lround(q * jc.counts_per_unit())));
    }
    ft_.set_noise(physics.noise_counts, 4242);
  }

  void poll() {
    ft_.poll();
    for (auto& d : drives_) d->poll();
    while (syncs_seen_ < drives_[0]->syncs()) {
      ++syncs_seen_;
      on_sync();
    }
    hal::CanFrame f;
    double v[3];
    while (buses_.master->receive(f))
      if (hal::master_link::reflection_of(f, board_.master_base_id, v)) ++reflections_;
  }

  Cia402DriveEmulator& drive_emulator(int j) { return *drives_[static_cast<std::size_t>(j)]; }
  const Cia402DriveEmulator& drive(int j) const { return *drives_[static_cast<std::size_t>(j)]; }
  AtiFtEmulator& ft_emulator() { return ft_; }
  bool started() const { return started_; }
  double t_s() const { return started_ ? static_cast<double>(syncs_seen_ - start_sync_) * board_.period_s() : 0.0; }
  /// The walls' force on the tool in {M0} (N), the last period.
  const Vec3<double>& force_M0_N() const { return F_M0_; }
  /// The same force in the tool frame the arm holds now {M} (the frame the board's F_M is in).
  Vec3<double> force_M_N() const { return kin_.T_B_M().R.transpose() * (T_B_M0_.R * F_M0_); }
  /// The tool frame at the start {M0} and now {M}, in the base frame.
  const Transform<double>& T_B_M0() const { return T_B_M0_; }
  const Transform<double>& T_B_M() const { return kin_.T_B_M(); }
  std::uint64_t commands_sent() const { return commands_; }
  std::uint64_t reflections() const { return reflections_; }
  bool board_stopped() const {
    for (const auto& d : drives_)
      if (d->nmt_state() != hal::cia301::NmtState::kStopped || d->syncs() == 0) return false;
    return true;
  }

 private:
  hal::ati::Calibration calibration() const {
    hal::ati::Calibration c = station_ft_calibration();
    c.counts_per_force = 40;  // 53 N of steady force is some 2,100 gauge counts
    c.counts_per_torque = 800;
    return c;
  }

  void on_sync() {
    bool all_enabled = true;
    for (const auto& d : drives_) all_enabled = all_enabled && d->operation_enabled();
    Joints<double, N> q;
    for (int j = 0; j < N; ++j) {
      const auto& jc = board_.joints[static_cast<std::size_t>(j)];
      q(j) = static_cast<double>(drives_[static_cast<std::size_t>(j)]->position_counts() - jc.zero_counts) / jc.counts_per_unit();
    }
    kin_.update(q);
    const Transform<double>& T_B_M = kin_.T_B_M();
    if (!started_ && all_enabled) {
      started_ = true;
      start_sync_ = syncs_seen_;
      T_B_M0_ = T_B_M;
    }
    Eigen::Matrix<double, 6, 1> w = Eigen::Matrix<double, 6, 1>::Zero();
    F_M0_.setZero();
    if (started_) {
      const Vec3<double> d = T_B_M0_.R.transpose() * (T_B_M.p - T_B_M0_.p);
      for (int i = 0; i < 3; ++i) {
        const double v = phys_.v_mps[static_cast<std::size_t>(i)];
        if (v == 0.0) continue;
        const double s = v > 0 ? 1.0 : -1.0;
        const double past = s * d(i) - phys_.gap_m[static_cast<std::size_t>(i)];
        if (past > 0) F_M0_(i) = -s * phys_.k_wall_N_per_m * past;
      }
      const Vec3<double> F_B = T_B_M0_.R * F_M0_;
      const Transform<double> T_B_S = T_B_M * kin_.T_M_S();
      const Vec3<double> F_S = T_B_S.R.transpose() * F_B;
      const Vec3<double> M_S = T_B_S.R.transpose() * (T_B_M.p - T_B_S.p).cross(F_B);
      w.template head<3>() = F_S;
      w.template tail<3>() = M_S;
    }
    ft_.set_wrench(w);
    const auto every = static_cast<std::uint64_t>(std::llround(board_.control_rate_hz / board_.station_rate_hz()));
    if ((syncs_seen_ - 1) % (every < 1 ? 1 : every) == 0) send_command();
  }

  void send_command() {
    if (board_.master_station_control)  // station control: the CONTROL frame, no e-stop, no reset
      hal::master_link::send_control(*buses_.master, board_.master_base_id, false, false, control_seq_++);
    double lin[3] = {0, 0, 0}, ang[3] = {0, 0, 0};
    for (int i = 0; i < 3 && started_; ++i)
      lin[i] = hal::mock::rate_profile(phys_.v_mps[static_cast<std::size_t>(i)], phys_.start_s[static_cast<std::size_t>(i)], phys_.ramp_s, 0.0, t_s());
    hal::master_link::send_command(*buses_.master, board_.master_base_id, lin, ang, board_.master_rate_lsb, seq_);
    ++seq_;
    ++commands_;
  }

  Config board_;
  StationArmPhysics phys_;
  Buses buses_;
  SerialChainKinematics<double, N> kin_;
  std::array<std::optional<Cia402DriveEmulator>, N> drives_{};
  AtiFtEmulator ft_;
  std::uint64_t syncs_seen_ = 0, start_sync_ = 0, commands_ = 0, reflections_ = 0;
  bool started_ = false;
  Transform<double> T_B_M0_;
  Vec3<double> F_M0_ = Vec3<double>::Zero();
  std::uint8_t seq_ = 0, control_seq_ = 0;
};

}  // namespace ntrfc::sim

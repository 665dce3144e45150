#include "ntrfc/sim/station_1p.hpp"

#include <cmath>

#include "ntrfc/hal/master_link.hpp"
#include "ntrfc/sim/station_udp.hpp"

namespace ntrfc::sim {

hal::ati::Calibration station_ft_calibration() {
  hal::ati::Calibration c;
  const float m[6][6] = {{0.9f, 0.05f, -0.02f, 0.01f, 0.0f, 0.03f}, {0.04f, 1.1f, 0.02f, 0.0f, -0.01f, 0.0f},
                         {0.0f, -0.03f, 0.8f, 0.02f, 0.01f, 0.0f},  {0.01f, 0.0f, 0.0f, 1.2f, 0.05f, -0.02f},
                         {0.0f, 0.02f, -0.01f, 0.03f, 0.95f, 0.0f}, {0.02f, 0.0f, 0.01f, 0.0f, -0.04f, 1.05f}};
  for (int r = 0; r < 6; ++r)
    for (int k = 0; k < 6; ++k) c.matrix[static_cast<std::size_t>(r)][static_cast<std::size_t>(k)] = m[r][k];
  c.counts_per_force = 1000;
  c.counts_per_torque = 100000;
  return c;
}

Station1P::Station1P(const config::BoardConfig& board, const Scenario1P& scenario, Buses buses)
    : board_(board),
      scenario_(scenario),
      buses_(buses),
      dt_s_(board.period_s()),
      counts_per_m_(board.joints.at(0).counts_per_unit()),
      zero_counts_(board.joints.at(0).zero_counts),
      plant_(scenario.plant, scenario.plant_step_s),
      drive_(buses.drive, board.joints.at(0).node),
      ft_(buses.ft, board.ft_base_id, station_ft_calibration()) {
  plant_.set_state(scenario.initial_L_A_m, 0.0);
  drive_.set_ideal_tracking(false);
  ft_.set_noise(2, 12345);  // +-2 mN of gauge noise
  if (!board.ft_on_can() && buses.ft_net)
    netft_.emplace(*buses.ft_net, static_cast<double>(board.ft_counts_per_force), static_cast<double>(board.ft_counts_per_torque));
  if (netft_) netft_->set_noise(static_cast<int>(std::lround(0.002 * static_cast<double>(board.ft_counts_per_force))), 12345);  // +-2 mN, as the Net CAN emulator's gauges
  drive_.set_position_counts(zero_counts_ + static_cast<std::int32_t>(std::lround(plant_.L_A() * counts_per_m_)));
}

void Station1P::poll() {
  ft_.poll();  // answers READ_SG with the force now, before this SYNC's period is simulated
  if (netft_) netft_->poll();  // the RDT requests (start, stop, bias)
  drive_.poll();
  while (syncs_seen_ < drive_.syncs()) {
    ++syncs_seen_;
    on_sync();
  }
  if (buses_.master_net) {  // master.transport = "udp": authenticated reflections
    Vec3<double> F;
    while (receive_reflection(*buses_.master_net, board_.master_key, F)) {
      ++reflections_;
      last_reflection_N_ = F(board_.master_axis < 3 ? board_.master_axis : 0);
    }
  }
  hal::CanFrame f;
  while (buses_.master.receive(f)) {
    double v[3];
    std::uint8_t seq;
    if (f.identifier() == board_.master_base_id + 2 &&
        hal::master_link::decode3(f, hal::master_link::kForceLsb, v, seq)) {
      ++reflections_;
      last_reflection_N_ = v[board_.master_axis < 3 ? board_.master_axis : 0];
    }
  }
}

void Station1P::on_sync() {
  // The drive reported the position at this SYNC; now apply its loop over the next period.
  const double target_m = static_cast<double>(drive_.target_counts() - zero_counts_) / counts_per_m_;
  const double target_rate = have_prev_target_ ? (target_m - prev_target_m_) / dt_s_ : 0.0;
  prev_target_m_ = target_m;
  have_prev_target_ = true;
  // Quick stop active: the drive holds the position where the quick stop found it, whatever
  // targets arrive (CiA 402: decelerate, then hold; the master sends target = actual meanwhile).
  const bool quick_stop = drive_.state() == hal::cia402::State::kQuickStopActive;
  if (quick_stop && !quick_stop_latched_) quick_stop_hold_m_ = plant_.L_A();
  quick_stop_latched_ = quick_stop;
  double f_A = 0.0;
  if (quick_stop) f_A = scenario_.kP * (quick_stop_hold_m_ - plant_.L_A()) - scenario_.kD * plant_.Ldot_A();
  else if (drive_.operation_enabled()) f_A = scenario_.kP * (target_m - plant_.L_A()) + scenario_.kD * (target_rate - plant_.Ldot_A());
  if (brake_) plant_.set_state(plant_.L_A(), 0.0);
  else plant_.advance(f_A, dt_s_);
  drive_.set_position_counts(zero_counts_ + static_cast<std::int32_t>(std::lround(plant_.L_A() * counts_per_m_)));
  Eigen::Matrix<double, 6, 1> w = Eigen::Matrix<double, 6, 1>::Zero();
  w(board_.ft_axis) = plant_.contact_force() + ft_offset_N_;
  ft_.set_wrench(w);
  if (netft_) {  // a record a period, streamed as the sensor does
    netft_->set_wrench(w);
    netft_->send();
  }
  peak_force_N_ = std::fmax(peak_force_N_, std::fabs(plant_.contact_force()));
  // The station's cycle (master.station_rate): one command every so many control periods.
  const auto every = static_cast<std::uint64_t>(std::llround(board_.control_rate_hz / board_.station_rate_hz()));
  if ((syncs_seen_ - 1) % (every < 1 ? 1 : every) == 0) send_command();
}

void Station1P::send_command() {
  if (!buses_.master_net && board_.master_station_control && !control_silent_) {
    namespace ml = hal::master_link;
    const std::uint8_t flags = static_cast<std::uint8_t>((estop_ ? ml::kEstopBit : 0) | (reset_pending_ ? ml::kResetBit : 0));
    buses_.master.send(ml::encode_control(board_.master_base_id + 3, flags, control_seq_++));
    reset_pending_ = false;
  }
  if (master_silent_) return;
  double lin[3] = {0, 0, 0}, ang[3] = {0, 0, 0};
  const double rate = scenario_.op.at(t_s());
  if (board_.master_axis < 3) lin[board_.master_axis] = rate;
  else ang[board_.master_axis - 3] = rate;
  if (buses_.master_net) {  // master.transport = "udp": one authenticated datagram
    send_command_udp(*buses_.master_net, board_, udp_seq_, lin, ang, estop_, reset_pending_);
    reset_pending_ = false;
    ++seq_count_;
    return;
  }
  buses_.master.send(hal::master_link::encode3(board_.master_base_id, lin, board_.master_rate_lsb, seq_));
  buses_.master.send(hal::master_link::encode3(board_.master_base_id + 1, ang, board_.master_rate_lsb, seq_));
  ++seq_;
  ++seq_count_;
}

}  // namespace ntrfc::sim

// Live telemetry off the real-time loop: every decimation-th tick record of the board runtime
// (hal/board_runtime.hpp TickRecord) is reduced to a fixed-size sample and pushed into a
// lock-free ring (hal/spsc_ring.hpp: never blocks, never allocates; a full ring drops and counts);
// a non-real-time thread drains the ring, formats each sample as one JSON object and sends it as
// one UDP datagram. The format is PlotJuggler's "UDP server" with the JSON protocol (a flat object
// of numbers; nested objects are flattened to "a/b"; "t" is the timestamp field) and what
// tools/ntrfc dashboard reads. Documented in docs/operator.md ("Telemetry").
//
//   {"t": 12.345, "tick": 12345, "phase": "running", "phase_code": 2,
//    "supervisor": "enabled", "supervisor_code": 2, "reason": "drives enabled", "reason_code": 2,
//    "F_M": {"x": -4.44, ...}, "F_ref": {"x": -4.44, ...}, "xdot_C": {"x": 0.1, ...},
//    "theta": {"0": 0.1, ...}, "sigma_min": 1, "overruns": 0, "stepped": 1,
//    "bus_load": {"can0": 0.591, ...}, "dropped": 0}
//
// F_M is the wrench in {M} (N, N m); F_ref = xdot_C / K_F per axis (what the steady contact force
// is to be; 0 where K_F is 0); xdot_C is the operator's command (m/s, rad/s); theta the measured
// joint positions; bus_load each bus's computed worst-case load (0..1); overruns the deadline
// overruns so far; dropped the samples the ring had no room for.
#pragma once

#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include "ntrfc/config/board_config.hpp"
#include "ntrfc/config/bus_load.hpp"
#include "ntrfc/hal/board_runtime.hpp"
#include "ntrfc/hal/net/udp.hpp"
#include "ntrfc/hal/spsc_ring.hpp"

namespace ntrfc::board {

/// One telemetry record, fixed-size (the ring's item).
struct TelemetrySample {
  static constexpr int kMaxCart = 6, kMaxJoints = 7;
  std::uint64_t tick = 0;
  std::uint64_t overruns = 0;  ///< so far
  double t_s = 0;              ///< tick x control period
  std::uint8_t cart = 0, joints = 0;
  hal::RuntimePhase phase = hal::RuntimePhase::kBringUp;
  SupervisorState supervisor = SupervisorState::kDisabled;
  StopReason reason = StopReason::kNone;
  bool stepped = false;
  std::array<double, kMaxCart> F_M{}, xdot_C{};
  std::array<double, kMaxJoints> theta{};
  double sigma_min = 0;
};

/// What is the same in every record: the axes' K_F, the buses' loads.
struct TelemetryContext {
  std::array<double, TelemetrySample::kMaxCart> k_F{};
  std::vector<std::pair<std::string, double>> bus_loads;  ///< name, load (0..1)
};

/// The JSON object of one sample (no newline).
std::string telemetry_json(const TelemetrySample& s, const TelemetryContext& c, std::uint64_t dropped);

/// The non-real-time side: the ring, the thread, the socket.
class TelemetrySender {
 public:
  using Ring = hal::SpscRing<TelemetrySample, 1024>;
  TelemetrySender() = default;
  ~TelemetrySender() { stop(); }
  TelemetrySender(const TelemetrySender&) = delete;
  TelemetrySender& operator=(const TelemetrySender&) = delete;

  /// Opens the socket to address:port (an ephemeral local port). "" or one line why not.
  std::string open(const std::string& address, std::uint16_t port, TelemetryContext context);
  bool is_open() const { return link_.is_open(); }
  std::uint16_t local_port() const { return link_.local_port(); }
  /// Starts the sending thread.
  void start();
  /// Sends what is left and joins the thread.
  void stop();
  /// The real-time side: never blocks (false, counted in dropped(), when the ring is full).
  bool push(const TelemetrySample& s) { return ring_.push(s); }
  std::uint64_t sent() const { return sent_.load(); }
  std::uint64_t dropped() const { return ring_.dropped(); }
  std::uint64_t send_failures() const { return failures_.load(); }

 private:
  void drain();

  Ring ring_;
  hal::UdpLink link_;
  TelemetryContext context_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> sent_{0}, failures_{0};
};

/// The real-time side: the board runtime's sink (CanBoard::set_telemetry). Every `decimation`-th
/// record becomes a sample in the sender's ring; overruns are counted on every record.
template <class Scalar, int NCart, int NJoint>
class TelemetryPublisher final : public hal::TelemetrySink<Scalar, NCart, NJoint> {
  static_assert(NCart <= TelemetrySample::kMaxCart && NJoint <= TelemetrySample::kMaxJoints, "telemetry: too many axes or joints");

 public:
  /// At the board config's telemetry rate and control period.
  TelemetryPublisher(TelemetrySender& sender, const config::BoardConfig& cfg)
      : sender_(sender), decimation_(static_cast<std::uint32_t>(cfg.telemetry_decimation())), period_s_(cfg.period_s()) {}

  void record(const hal::TickRecord<Scalar, NCart, NJoint>& r) override {
    if (r.overran) ++overruns_;
    if (++count_ < decimation_) return;
    count_ = 0;
    TelemetrySample s;
    s.tick = r.tick;
    s.overruns = overruns_;
    s.t_s = static_cast<double>(r.tick) * period_s_;
    s.cart = NCart;
    s.joints = NJoint;
    s.phase = r.phase;
    s.supervisor = r.supervisor;
    s.reason = r.reason;
    s.stepped = r.stepped;
    for (int a = 0; a < NCart; ++a) {
      s.F_M[static_cast<std::size_t>(a)] = static_cast<double>(r.out.F_M(a));
      s.xdot_C[static_cast<std::size_t>(a)] = static_cast<double>(r.xdot_C_operator(a));
    }
    for (int j = 0; j < NJoint; ++j) s.theta[static_cast<std::size_t>(j)] = static_cast<double>(r.in.theta_A(j));
    s.sigma_min = static_cast<double>(r.out.sigma_min);
    sender_.push(s);
  }

 private:
  TelemetrySender& sender_;
  std::uint32_t decimation_, count_ = 0;
  double period_s_;
  std::uint64_t overruns_ = 0;
};

/// Opens and starts `sender` as the board config says ([telemetry] address, port; the axes' K_F,
/// the buses' loads): "" (also when telemetry is off) or one line naming the field and the reason.
/// Start it before the loop takes SCHED_FIFO, so that the thread does not inherit it.
std::string start_telemetry(TelemetrySender& sender, const config::BoardConfig& cfg);

/// The publisher for `Board` (CanBoard::set_telemetry) at the config's rate.
template <class Board>
using BoardTelemetryPublisher = TelemetryPublisher<typename Board::Scalar, Board::kCart, Board::kJoints>;

}  // namespace ntrfc::board

#include "ntrfc/board/telemetry.hpp"
#include "ntrfc/sim/can_lab_6dof.hpp"
#include "ntrfc/sim/run_6dof.hpp"
#include "run_6dof_loop.hpp"

namespace ntrfc::sim {

namespace {
// What only the run through CAN knows: the bring-up's ticks and the Net F/T device's counters.
template <class Lab>
void finish(Lab& lab, Summary6& sum) {
  sum.bring_up_ticks = static_cast<int>(lab.bring_up_ticks());
  if (lab.error().empty() && !lab.config().ft_on_can()) {
    sum.ft_records = lab.board().netft().records();
    sum.ft_lost = lab.board().netft().lost();
    sum.ft_late = lab.board().netft().late();
  }
}

/// The run, with the layout's telemetry ([telemetry] address: the board's records as UDP JSON,
/// as ntrfc-board sends them; the laboratory runs faster than real time, so the records come
/// faster than their rate says).
template <class Lab>
Summary6 run(Lab& lab, const Scenario6& s, Trace6* trace) {
  board::TelemetrySender telemetry;
  if (lab.error().empty()) {
    if (const std::string err = board::start_telemetry(telemetry, lab.config()); !err.empty()) {
      Summary6 sum;
      sum.error = err;
      return sum;
    }
  }
  board::BoardTelemetryPublisher<typename Lab::Board> publisher(telemetry, lab.config());
  if (telemetry.is_open()) lab.board().set_telemetry(&publisher);
  Summary6 sum = detail::run_lab(lab, s, trace);
  if (telemetry.is_open()) {
    lab.board().set_telemetry(nullptr);
    telemetry.stop();
    sum.telemetry_sent = telemetry.sent();
    sum.telemetry_dropped = telemetry.dropped();
  }
  finish(lab, sum);
  return sum;
}
}  // namespace

Summary6 run_6dof_can(const Scenario6& s, const config::BoardConfig& layout, Trace6* trace) {
  if (s.scalar != ScalarKind::kDouble) {
    Summary6 sum;
    sum.error = "run.scalar: the board over CAN runs in double (the in-process laboratory runs float)";
    return sum;
  }
  if (s.joint_count() == 7) {
    CanLab7 lab(s, layout);
    return run(lab, s, trace);
  }
  CanLab6 lab(s, layout);
  return run(lab, s, trace);
}

}  // namespace ntrfc::sim

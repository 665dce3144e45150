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
}  // namespace

Summary6 run_6dof_can(const Scenario6& s, const config::BoardConfig& layout, Trace6* trace) {
  if (s.scalar != ScalarKind::kDouble) {
    Summary6 sum;
    sum.error = "run.scalar: the board over CAN runs in double (the in-process laboratory runs float)";
    return sum;
  }
  if (s.joint_count() == 7) {
    CanLab7 lab(s, layout);
    Summary6 sum = detail::run_lab(lab, s, trace);
    finish(lab, sum);
    return sum;
  }
  CanLab6 lab(s, layout);
  Summary6 sum = detail::run_lab(lab, s, trace);
  finish(lab, sum);
  return sum;
}

}  // namespace ntrfc::sim

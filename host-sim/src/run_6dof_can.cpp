#include "ntrfc/sim/can_lab_6dof.hpp"
#include "ntrfc/sim/run_6dof.hpp"
#include "run_6dof_loop.hpp"

namespace ntrfc::sim {

Summary6 run_6dof_can(const Scenario6& s, const config::BoardConfig& layout, Trace6* trace) {
  if (s.scalar != ScalarKind::kDouble) {
    Summary6 sum;
    sum.error = "run.scalar: the board over CAN runs in double (the in-process laboratory runs float)";
    return sum;
  }
  if (s.joint_count() == 7) {
    CanLab7 lab(s, layout);
    Summary6 sum = detail::run_lab(lab, s, trace);
    sum.bring_up_ticks = static_cast<int>(lab.bring_up_ticks());
    return sum;
  }
  CanLab6 lab(s, layout);
  Summary6 sum = detail::run_lab(lab, s, trace);
  sum.bring_up_ticks = static_cast<int>(lab.bring_up_ticks());
  return sum;
}

}  // namespace ntrfc::sim

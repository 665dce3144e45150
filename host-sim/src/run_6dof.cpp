#include "ntrfc/sim/run_6dof.hpp"

#include "ntrfc/sim/lab_6dof.hpp"
#include "run_6dof_loop.hpp"

namespace ntrfc::sim {

namespace {

template <class S, int N>
Summary6 run(const Scenario6& s, Trace6* trace) {
  Lab6<S, N> lab(s);
  return detail::run_lab(lab, s, trace);
}

}  // namespace

Summary6 run_6dof(const Scenario6& s, Trace6* trace) {
  const bool seven = s.joint_count() == 7;
  if (s.scalar == ScalarKind::kFloat) return seven ? run<float, 7>(s, trace) : run<float, 6>(s, trace);
  return seven ? run<double, 7>(s, trace) : run<double, 6>(s, trace);
}

}  // namespace ntrfc::sim

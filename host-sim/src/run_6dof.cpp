#include "ntrfc/sim/run_6dof.hpp"

#include "ntrfc/sim/lab_6dof.hpp"
#include "run_6dof_loop.hpp"

namespace ntrfc::sim {

namespace {

template <class S>
Summary6 run(const Scenario6& s, Trace6* trace) {
  Lab6<S> lab(s);
  return detail::run_lab(lab, s, trace);
}

}  // namespace

Summary6 run_6dof(const Scenario6& s, Trace6* trace) {
  if (s.scalar == ScalarKind::kFloat) return run<float>(s, trace);
  return run<double>(s, trace);
}

}  // namespace ntrfc::sim

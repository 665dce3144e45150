// The 6-dof control step allocates nothing: counted through replaced allocation functions, and
// checked by Eigen's own runtime guard (EIGEN_RUNTIME_NO_MALLOC with asserts on, see
// tests/CMakeLists.txt), over paths through the regular workspace and a singular neighbourhood.
#include <gtest/gtest.h>

#include "../support/alloc_counter.hpp"
#include "ntrfc/controller.hpp"
#include "ntrfc/robots.hpp"
#include "ntrfc/serial_chain_kinematics.hpp"

#ifndef EIGEN_RUNTIME_NO_MALLOC
#error "this test needs EIGEN_RUNTIME_NO_MALLOC"
#endif

namespace {

using namespace ntrfc;
using ntrfc::test::start_counting_allocations;
using ntrfc::test::stop_counting_allocations;

template <class S, int N>
long allocations(const ChainModel<S, N>& chain, Joints<S, N> q) {
  using Kin = SerialChainKinematics<S, N>;
  typename Kin::Config c;
  c.chain = chain;
  c.payload_mass_kg = S(1);
  c.inertial_compensation = true;
  Kin kin(c);
  NtrfcController<S, Kin> ctl(kin);
  typename NtrfcController<S, Kin>::Params p;
  p.law.K_F.setConstant(S(-0.01));
  p.fma.lpf_cutoff_hz = S(30);
  kin.limits(p.theta_min, p.theta_max, p.thetadot_max);
  EXPECT_EQ(ctl.configure(p), ConfigStatus::kOk);
  EXPECT_TRUE(ctl.reset(q));
  typename NtrfcController<S, Kin>::Inputs in;
  typename NtrfcController<S, Kin>::Outputs out;
  in.master_ok = in.ft_ok = in.joints_ok = true;
  in.xdot_C << S(0.01), S(0), S(0.01), S(0), S(0), S(0.02);
  in.F_S << S(1), S(-2), S(3), S(0.1), S(0.2), S(-0.1);
  long total = 0;
  for (int k = 0; k < 4000; ++k) {
    in.theta_A = q;
    q(4) = S(0.3) - S(0.6) * static_cast<S>(k) / S(4000);  // the wrist through its singularity
    Eigen::internal::set_is_malloc_allowed(false);
    start_counting_allocations();
    ctl.step(in, out);
    total += stop_counting_allocations();
    Eigen::internal::set_is_malloc_allowed(true);
    EXPECT_EQ(out.status, StepStatus::kRunning);
  }
  return total;
}

TEST(NoAlloc6, SixJointsDouble) {
  Joints<double, 6> q;
  q << -1.0, 0.4, -0.6, 0.3, 0.3, 0.2;
  EXPECT_EQ((allocations<double, 6>(merlin_mr6500<double>(), q)), 0);
}

TEST(NoAlloc6, SixJointsFloat) {
  Joints<float, 6> q;
  q << 0.2f, 0.0f, 0.0f, 0.4f, 0.3f, 0.3f;
  EXPECT_EQ((allocations<float, 6>(puma560<float>(), q)), 0);
}

TEST(NoAlloc6, SevenJoints) {
  ChainModel<double, 7> m;
  const auto p = puma560<double>();
  for (int i = 0; i < 6; ++i) m.joints[static_cast<size_t>(i)] = p.joints[static_cast<size_t>(i)];
  m.joints[6].origin = p.T_last_F;
  Joints<double, 7> q;
  q << 0.2, 0.0, 0.0, 0.4, 0.3, 0.3, 0.1;
  EXPECT_EQ((allocations<double, 7>(m, q)), 0);
}

TEST(NoAlloc6, EigenGuardIsArmed) {
  // The guard fires on a dynamic allocation: a death test proves the check is live.
  EXPECT_DEATH(
      {
        Eigen::internal::set_is_malloc_allowed(false);
        Eigen::MatrixXd big(64, 64);
        big.setZero();
      },
      "");
}

}  // namespace

// ntrfc-icount PATH N: runs one 6-dof resolved-rate path N times, for instruction counting under
// callgrind (tools/bench/icount runs it at two N and takes the difference, so start-up cancels).
//   PATH: step6-double-nominal | step6-double-singular | step6-float-nominal |
//         step6-float-singular | kdl-nominal | kdl-singular |
//         step7-double-nominal | step7-double-singular | rr7-double-nominal | rr7-double-singular |
//         kdl-nso-nominal | kdl-nso-singular
//         (7 joints: the Panda with the null space's joint-limit avoidance, against KDL's own
//         null-space solver ChainIkSolverVel_pinv_nso pulling towards the joints' centres)
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <kdl/chain.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <kdl/chainiksolvervel_pinv_nso.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "bench_6dof_setup.hpp"

namespace {

/// The controller's step on the 6-joint Merlin or the 7-joint Panda, n times.
template <class S, int N>
double run_step(bool singular, long n) {
  using namespace ntrfc;
  using Kin = SerialChainKinematics<S, N>;
  Kin kin = [] {
    if constexpr (N == 6) return Kin(bench::merlin_config<S>());
    else return Kin(bench::panda_config<S>());
  }();
  NtrfcController<S, Kin> ctl(kin);
  ctl.configure(bench::params<S>(kin));
  const Joints<S, N> q = [singular] {
    if constexpr (N == 6) return bench::pose<S>(singular);
    else return bench::pose7<S>(singular);
  }();
  ctl.reset(q);
  typename NtrfcController<S, Kin>::Inputs in = bench::inputs<S>(q);
  typename NtrfcController<S, Kin>::Outputs out;
  double acc = 0;
  for (long k = 0; k < n; ++k) {
    ctl.step(in, out);
    acc += static_cast<double>(out.thetadot_C(0));
  }
  return acc;
}

double run_kdl(bool singular, long n) {
  const KDL::Chain chain = bench::kdl_chain();
  KDL::ChainJntToJacSolver jac(chain);
  KDL::ChainIkSolverVel_pinv ik(chain);
  KDL::JntArray q(6), qd(6);
  const auto qq = bench::pose<double>(singular);
  for (int i = 0; i < 6; ++i) q(i) = qq(i);
  KDL::Jacobian J(6);
  const KDL::Twist t(KDL::Vector(0.01, -0.02, 0.01), KDL::Vector::Zero());
  double acc = 0;
  for (long k = 0; k < n; ++k) {
    jac.JntToJac(q, J);
    ik.CartToJnt(q, t, qd);
    acc += qd(0);
  }
  return acc;
}

// Like for like with KDL's solver: the 7-joint kinematics alone (FK, Jacobian, sigma_min, the
// damped solve and the null space's push), without the rest of the controller's step.
double run_rr7(bool singular, long n) {
  using namespace ntrfc;
  using Kin = SerialChainKinematics<double, 7>;
  Kin kin(bench::panda_config<double>());
  const Joints<double, 7> q = bench::pose7<double>(singular);
  Joints<double, 7> lo, hi, rate, qd;
  kin.limits(lo, hi, rate);
  Cartesian<double, 6> xdot;
  xdot << 0.01, -0.02, 0.01, 0, 0, 0;
  double acc = 0;
  for (long k = 0; k < n; ++k) {
    kin.update(q);
    kin.joint_rates(xdot, rate, qd);
    acc += qd(0);
  }
  return acc;
}

double run_kdl_nso(bool singular, long n) {
  const KDL::Chain chain = bench::kdl_chain7();
  const auto c = bench::panda_config<double>();
  KDL::JntArray centre(7), weights(7), q(7), qd(7);
  for (int i = 0; i < 7; ++i) {
    const auto& j = c.chain.joints[static_cast<size_t>(i)];
    centre(i) = 0.5 * (j.lower + j.upper);
    weights(i) = 1.0;
  }
  KDL::ChainJntToJacSolver jac(chain);
  KDL::ChainIkSolverVel_pinv_nso ik(chain, centre, weights);
  const auto qq = bench::pose7<double>(singular);
  for (int i = 0; i < 7; ++i) q(i) = qq(i);
  KDL::Jacobian J(7);
  const KDL::Twist t(KDL::Vector(0.01, -0.02, 0.01), KDL::Vector::Zero());
  double acc = 0;
  for (long k = 0; k < n; ++k) {
    jac.JntToJac(q, J);
    ik.CartToJnt(q, t, qd);
    acc += qd(0);
  }
  return acc;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: ntrfc-icount PATH N\n");
    return 2;
  }
  const std::string path = argv[1];
  const long n = std::atol(argv[2]);
  const bool singular = path.find("singular") != std::string::npos;
  double acc;
  if (path.rfind("step6-double", 0) == 0) acc = run_step<double, 6>(singular, n);
  else if (path.rfind("step6-float", 0) == 0) acc = run_step<float, 6>(singular, n);
  else if (path.rfind("step7-double", 0) == 0) acc = run_step<double, 7>(singular, n);
  else if (path.rfind("rr7-double", 0) == 0) acc = run_rr7(singular, n);
  else if (path.rfind("kdl-nso", 0) == 0) acc = run_kdl_nso(singular, n);
  else if (path.rfind("kdl", 0) == 0) acc = run_kdl(singular, n);
  else {
    std::fprintf(stderr, "ntrfc-icount: unknown path %s\n", path.c_str());
    return 2;
  }
  return acc == 12345.678 ? 1 : 0;  // keep the work observable
}

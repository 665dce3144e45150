// ntrfc-icount PATH N: runs one 6-dof resolved-rate path N times, for instruction counting under
// callgrind (tools/bench/icount runs it at two N and takes the difference, so start-up cancels).
//   PATH: step6-double-nominal | step6-double-singular | step6-float-nominal |
//         step6-float-singular | kdl-nominal | kdl-singular
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <kdl/chain.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "bench_6dof_setup.hpp"

namespace {

template <class S>
double run_step6(bool singular, long n) {
  using namespace ntrfc;
  using Kin = SerialChainKinematics<S, 6>;
  Kin kin(bench::merlin_config<S>());
  NtrfcController<S, Kin> ctl(kin);
  ctl.configure(bench::params<S>(kin));
  const Joints<S, 6> q = bench::pose<S>(singular);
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
  if (path.rfind("step6-double", 0) == 0) acc = run_step6<double>(singular, n);
  else if (path.rfind("step6-float", 0) == 0) acc = run_step6<float>(singular, n);
  else if (path.rfind("kdl", 0) == 0) acc = run_kdl(singular, n);
  else {
    std::fprintf(stderr, "ntrfc-icount: unknown path %s\n", path.c_str());
    return 2;
  }
  return acc == 12345.678 ? 1 : 0;  // keep the work observable
}

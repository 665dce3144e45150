// Resolved rate through the wrist, elbow and shoulder singularities of both models: bounded joint
// rates, no jump between ticks, and the paper's switch (LU, then a truncated SVD pseudoinverse
// below the threshold) as the contrast.
#include <cmath>
#include <cstdio>
#include <string>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "ntrfc/resolved_rate.hpp"
#include "ntrfc/robots.hpp"

namespace {

using namespace ntrfc;
using M6 = ChainModel<double, 6>;
using Q = Joints<double, 6>;
using J6 = Jacobian<double, 6>;

J6 jac(const M6& m, const Q& q) {
  J6 J;
  jacobian_base<double, 6>(m, q, Transform<double>{}, J);
  return rotate_jacobian<double, 6>(forward_kinematics<double, 6>(m, q).R, J);  // {M} = the flange
}

// The reference decompositions on dynamic-size matrices: Eigen compiles each once (on the fixed
// sizes this unit took over a minute to compile, the longest of the test suites).
using SvdX = Eigen::JacobiSVD<Eigen::MatrixXd>;

double sigma_min(const J6& J) { return SvdX(Eigen::MatrixXd(J)).singularValues()(5); }

/// The joint-j value in [lo, hi] where sigma_min is smallest (scan, then golden section).
double find_singular(const M6& m, Q q, int j, double lo, double hi) {
  auto f = [&](double v) { q(j) = v; return sigma_min(jac(m, q)); };
  double best = lo, fbest = f(lo);
  for (int i = 1; i <= 2000; ++i) {
    const double v = lo + (hi - lo) * i / 2000.0;
    const double fv = f(v);
    if (fv < fbest) { fbest = fv; best = v; }
  }
  double a = best - (hi - lo) / 2000.0, b = best + (hi - lo) / 2000.0;
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  for (int i = 0; i < 80; ++i) {
    const double c = b - g * (b - a), d = a + g * (b - a);
    if (f(c) < f(d)) b = d; else a = c;
  }
  return 0.5 * (a + b);
}

/// The paper's scheme: Gaussian elimination, switched to an SVD pseudoinverse (singular values
/// below the threshold dropped) in the singular neighbourhood.
Q paper_switch(const J6& J, const Twist<double>& xdot, double eps) {
  const SvdX svd(Eigen::MatrixXd(J), Eigen::ComputeFullU | Eigen::ComputeFullV);
  if (svd.singularValues()(5) >= eps) return Eigen::MatrixXd(J).partialPivLu().solve(Eigen::VectorXd(xdot));
  Eigen::VectorXd s = svd.singularValues();
  for (int i = 0; i < 6; ++i) s(i) = s(i) >= eps ? 1 / s(i) : 0;
  return svd.matrixV() * s.asDiagonal() * svd.matrixU().transpose() * xdot;
}

struct PathResult {
  double max_rate = 0;        // max ||thetadot|| along the path
  double max_step = 0;        // max ||thetadot(k+1) - thetadot(k)||
  double min_sigma = 1e9;     // smallest true sigma_min on the path
  double worst_estimate = 0;  // max |sigma_est - sigma_true| where sigma_true < 2 eps
  double switch_max_step = 0; // the same for the paper's switch
  double lu_max_rate = 0;     // plain LU, no damping
};

PathResult run_path(const M6& m, Q q0, int j, double center, double half_width, const Twist<double>& xdot) {
  ResolvedRate<double, 6> rr;
  const double eps = rr.params().sigma_threshold;
  PathResult r;
  Q prev = Q::Zero(), prev_sw = Q::Zero();
  const int n = 4000;
  for (int k = 0; k <= n; ++k) {
    Q q = q0;
    q(j) = center - half_width + 2 * half_width * k / n;
    const J6 J = jac(m, q);
    Q qd;
    EXPECT_TRUE(rr.solve(J, xdot, Q::Constant(1e9), qd));
    const double s = sigma_min(J);
    r.min_sigma = std::min(r.min_sigma, s);
    if (s < 2 * eps) r.worst_estimate = std::max(r.worst_estimate, std::fabs(rr.telemetry().sigma_min - s));
    const Q sw = paper_switch(J, xdot, eps);
    if (k > 0) {
      r.max_step = std::max(r.max_step, (qd - prev).norm());
      r.switch_max_step = std::max(r.switch_max_step, (sw - prev_sw).norm());
    }
    r.max_rate = std::max(r.max_rate, qd.norm());
    const Q lu = Eigen::MatrixXd(J).partialPivLu().solve(Eigen::VectorXd(xdot));
    if (lu.allFinite()) r.lu_max_rate = std::max(r.lu_max_rate, lu.norm());
    prev = qd;
    prev_sw = sw;
  }
  return r;
}

struct SingularCase {
  const char* name;
  M6 (*model)();
  Q q0;
  int joint;
  double lo, hi;  // where to look for the singular value of `joint`
};

class SingularPaths : public ::testing::TestWithParam<SingularCase> {};

TEST_P(SingularPaths, BoundedAndContinuous) {
  const SingularCase& c = GetParam();
  const M6 m = c.model();
  const double qs = find_singular(m, c.q0, c.joint, c.lo, c.hi);
  Q q = c.q0;
  q(c.joint) = qs;
  ASSERT_LT(sigma_min(jac(m, q)), 1e-6) << "no singularity found for " << c.name;

  // The command: the direction the arm loses at the singularity plus a generic part.
  const SvdX svd(Eigen::MatrixXd(jac(m, q)), Eigen::ComputeFullU);
  Twist<double> xdot = 0.05 * svd.matrixU().col(5) + 0.02 * Twist<double>::Ones();
  // Wide enough to start and end in the regular workspace (sigma_min >= 1.5 eps).
  const double eps = ResolvedRateParams<double>{}.sigma_threshold;
  double w = 0.05;
  auto sigma_at = [&](double v) { Q p = c.q0; p(c.joint) = v; return sigma_min(jac(m, p)); };
  while (w < 1.5 && (sigma_at(qs - w) < 1.5 * eps || sigma_at(qs + w) < 1.5 * eps)) w += 0.05;
  ASSERT_LT(w, 1.5) << c.name;
  const PathResult r = run_path(m, c.q0, c.joint, qs, w, xdot);
  const double bound = xdot.norm() / eps;  // exact for lambda_max = eps with a true sigma_min

  EXPECT_LT(r.min_sigma, 1e-4);
  EXPECT_LT(r.max_rate, 1.1 * bound);
  EXPECT_GT(r.lu_max_rate, 20 * bound);       // without damping the rates explode
  EXPECT_LT(r.max_step, 0.01 * r.max_rate);   // 4000 ticks across: no jump
  EXPECT_GT(r.switch_max_step, 0.1 * r.max_rate);  // the paper's switch does jump
  EXPECT_LT(r.worst_estimate, 0.1 * eps);
  std::printf("%-16s sigma_min %.1e  max|qd|/bound %.3f  max step/max|qd| %.4f  switch step/max|qd| %.3f  "
              "undamped LU max|qd|/bound %.0f\n",
              c.name, r.min_sigma, r.max_rate / bound, r.max_step / r.max_rate, r.switch_max_step / r.max_rate,
              r.lu_max_rate / bound);
}

const Q kPumaNominal = (Q() << 0.2, 0.0, 0.0, 0.4, 1.2, 0.3).finished();  // sigma_min 0.23
const Q kMerlinNominal = (Q() << -1.0, 0.4, -0.6, 0.3, 0.6, 0.2).finished();

INSTANTIATE_TEST_SUITE_P(
    BothModels, SingularPaths,
    ::testing::Values(SingularCase{"puma_wrist", &puma560<double>, kPumaNominal, 4, -0.5, 0.5},
                      SingularCase{"puma_elbow", &puma560<double>, kPumaNominal, 2, -2.5, -0.5},
                      SingularCase{"puma_shoulder", &puma560<double>, kPumaNominal, 1, 0.8, 2.5},
                      SingularCase{"merlin_wrist", &merlin_mr6500<double>, kMerlinNominal, 4, -0.5, 0.5},
                      SingularCase{"merlin_elbow", &merlin_mr6500<double>, kMerlinNominal, 2, -1.5, 1.5},
                      SingularCase{"merlin_shoulder", &merlin_mr6500<double>, kMerlinNominal, 1, -2.3, 2.3}),
    [](const ::testing::TestParamInfo<SingularCase>& i) { return std::string(i.param.name); });

TEST(ResolvedRate, RateLimitsKeepTheCartesianDirection) {
  const M6 m = puma560<double>();
  const J6 J = jac(m, kPumaNominal);
  ResolvedRate<double, 6> rr;
  Twist<double> xdot;
  xdot << 0.5, -0.3, 0.2, 0.4, 0.1, -0.6;
  Q free_qd, limited;
  ASSERT_TRUE(rr.solve(J, xdot, Q::Constant(1e9), free_qd));
  const double limit = 0.25 * free_qd.cwiseAbs().maxCoeff();
  ASSERT_TRUE(rr.solve(J, xdot, Q::Constant(limit), limited));
  EXPECT_LE(limited.cwiseAbs().maxCoeff(), limit * (1 + 1e-12));
  EXPECT_NEAR(rr.telemetry().rate_scale, 0.25, 1e-12);
  const Twist<double> achieved = J * limited;
  EXPECT_LT((achieved - 0.25 * xdot).norm(), 1e-12);  // same direction, a quarter of the speed
}

TEST(ResolvedRate, RedundantArmGivesTheMinimumNormSolution) {
  ChainModel<double, 7> m;
  const M6 p = puma560<double>();
  for (int i = 0; i < 6; ++i) m.joints[static_cast<size_t>(i)] = p.joints[static_cast<size_t>(i)];
  m.joints[6].origin = p.T_last_F * from_xyz_rpy<double>(Vec3<double>(0, 0.05, 0.1), Vec3<double>(0.3, 0, 0));
  Joints<double, 7> q;
  q << 0.2, 0.6, -1.2, 0.4, 0.5, 0.3, 0.7;
  Jacobian<double, 7> J;
  jacobian_base<double, 7>(m, q, Transform<double>{}, J);
  ResolvedRate<double, 7> rr;
  Twist<double> xdot;
  xdot << 0.1, 0.2, -0.1, 0.05, -0.2, 0.1;
  Joints<double, 7> qd;
  ASSERT_TRUE(rr.solve(J, xdot, Joints<double, 7>::Constant(1e9), qd));
  EXPECT_EQ(rr.telemetry().lambda, 0.0);
  const Joints<double, 7> expect = Eigen::MatrixXd(J).completeOrthogonalDecomposition().pseudoInverse() * Eigen::VectorXd(xdot);
  EXPECT_LT((qd - expect).norm(), 1e-10);
  EXPECT_LT((J * qd - xdot).norm(), 1e-10);
}

TEST(ResolvedRate, ExactSingularityStaysFinite) {
  const M6 m = puma560<double>();
  Q q = kPumaNominal;
  q(4) = 0;  // the wrist exactly singular
  ResolvedRate<double, 6> rr;
  Q qd;
  ASSERT_TRUE(rr.solve(jac(m, q), Twist<double>::Ones(), Q::Constant(1e9), qd));
  EXPECT_TRUE(qd.allFinite());
  EXPECT_LT(rr.telemetry().sigma_min, 1e-3);
  EXPECT_GT(rr.telemetry().lambda, 0.9 * rr.params().lambda_max);
  EXPECT_GT(rr.telemetry().condition, 1e3);
}

TEST(ResolvedRate, FloatAgreesWithDoubleInTheRegularWorkspace) {
  const M6 md = puma560<double>();
  const ChainModel<float, 6> mf = puma560<float>();
  const Joints<float, 6> qf = kPumaNominal.cast<float>();
  Jacobian<float, 6> Jf;
  jacobian_base<float, 6>(mf, qf, Transform<float>{}, Jf);
  Jf = rotate_jacobian<float, 6>(forward_kinematics<float, 6>(mf, qf).R, Jf);
  Twist<double> xd;
  xd << 0.1, -0.05, 0.08, 0.2, -0.1, 0.05;
  ResolvedRate<double, 6> rd;
  ResolvedRate<float, 6> rf;
  Q qd;
  Joints<float, 6> qf_out;
  ASSERT_TRUE(rd.solve(jac(md, kPumaNominal), xd, Q::Constant(1e9), qd));
  ASSERT_TRUE(rf.solve(Jf, xd.cast<float>(), Joints<float, 6>::Constant(1e9f), qf_out));
  EXPECT_LT((qf_out.cast<double>() - qd).norm(), 1e-4 * qd.norm());
}

}  // namespace

// Arms as data: the registry's descriptions, chosen by name, are the robot models the firmware
// has (the same chains, bit for bit), with limits, rates, scaling and a start pose inside them.
#include "ntrfc/arms.hpp"

#include <cstring>

#include <gtest/gtest.h>

namespace {

using namespace ntrfc;

TEST(Arms, ChosenByNameAndTheChainsAreTheModels) {
  ASSERT_NE(find_arm("1p"), nullptr);
  ASSERT_NE(find_arm("merlin_mr6500"), nullptr);
  ASSERT_NE(find_arm("puma560"), nullptr);
  EXPECT_EQ(find_arm("ur5"), nullptr);
  EXPECT_EQ(find_arm("1p")->dof, 1);
  const auto same = [](const ChainModel<double, 6>& a, const ChainModel<double, 6>& b) {
    for (int i = 0; i < 6; ++i) {
      const auto& x = a.joints[static_cast<std::size_t>(i)];
      const auto& y = b.joints[static_cast<std::size_t>(i)];
      if (x.origin.R != y.origin.R || x.origin.p != y.origin.p || x.axis != y.axis || x.lower != y.lower ||
          x.upper != y.upper || x.type != y.type)
        return false;
    }
    return a.T_last_F.R == b.T_last_F.R && a.T_last_F.p == b.T_last_F.p;
  };
  EXPECT_TRUE(same(find_arm("merlin_mr6500")->chain_as<double, 6>(), merlin_mr6500<double>()));
  EXPECT_TRUE(same(find_arm("puma560")->chain_as<double, 6>(), puma560<double>()));
  const ChainModel<float, 6> f = find_arm("puma560")->chain_as<float, 6>();
  EXPECT_EQ(f.joints[1].origin.p.x(), static_cast<float>(puma560<double>().joints[1].origin.p.x()));
}

TEST(Arms, EveryArmStartsInsideItsLimitsWithRatesScalingAndDynamics) {
  for (const ArmDescription& a : arms()) {
    ASSERT_GE(a.dof, 1) << a.name;
    ASSERT_LE(a.dof, kMaxArmJoints) << a.name;
    EXPECT_GT(std::strlen(a.summary), 10u) << a.name;
    for (int i = 0; i < a.dof; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      const JointModel<double>& j = a.chain.joints[k];
      EXPECT_LT(j.lower, j.upper) << a.name << " joint " << i + 1;
      EXPECT_GE(a.start_q[k], j.lower) << a.name << " joint " << i + 1;
      EXPECT_LE(a.start_q[k], j.upper) << a.name << " joint " << i + 1;
      EXPECT_GT(j.max_rate, 0) << a.name;
      EXPECT_LT(j.max_rate, 100) << a.name << ": no rate limit";
      EXPECT_GT(a.encoder_counts_per_rev[k] * a.gear_ratio[k], 0) << a.name;
      EXPECT_TRUE(a.direction[k] == 1 || a.direction[k] == -1) << a.name;
      if (j.type == JointType::kPrismatic) {
        EXPECT_GT(a.screw_lead_m[k], 0) << a.name;
      }
      EXPECT_GT(a.link_mass_kg[k], 0) << a.name << ": MuJoCo needs a mass on every moving body";
    }
  }
}

}  // namespace

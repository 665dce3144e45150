#include "ntrfc/sim/scenario_1p.hpp"

#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>

#include "../support/temp_path.hpp"

namespace {

using ntrfc::sim::load_scenario_1p;

const std::string kPaper = std::string(NTRFC_SOURCE_DIR) + "/host-sim/scenarios/1p_paper.toml";

std::string read(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// The paper scenario with one line replaced (by regex on the line), written to a temp file.
std::string mutated(const std::string& line_regex, const std::string& replacement) {
  const std::string text = std::regex_replace(read(kPaper), std::regex(line_regex), replacement);
  const std::string path = ntrfc::test::temp_path("mutated_scenario.toml");
  std::ofstream(path) << text;
  return path;
}

TEST(Scenario1P, LoadsThePaperExample) {
  const auto l = load_scenario_1p(kPaper, {});
  ASSERT_TRUE(l.ok) << l.error;
  const auto& s = l.scenario;
  EXPECT_EQ(s.plant.m, 1.0);
  EXPECT_EQ(s.plant.c_A, 0.4);
  EXPECT_EQ(s.plant.k_E, 1000.0);
  EXPECT_EQ(s.plant.c_E, 1.0);
  EXPECT_EQ(s.plant.L_0, 0.10);
  EXPECT_EQ(s.kP, 500.0);
  EXPECT_EQ(s.kD, 75.0);
  EXPECT_EQ(s.k_F, -0.0225);
  EXPECT_EQ(s.op.rate_mps, 0.1);
  EXPECT_EQ(s.control_rate_hz, 1000.0);
  EXPECT_EQ(s.plant.contact, ntrfc::sim::ContactModel::kUnilateral);
  EXPECT_EQ(s.scalar, ntrfc::sim::ScalarKind::kDouble);
}

TEST(Scenario1P, CommandLineOverridesAnyField) {
  const auto l = load_scenario_1p(
      kPaper, {"fma.k_F=-0.01", "environment.contact=attached", "run.scalar=\"float\"", "plant.m=2"});
  ASSERT_TRUE(l.ok) << l.error;
  EXPECT_EQ(l.scenario.k_F, -0.01);
  EXPECT_EQ(l.scenario.plant.contact, ntrfc::sim::ContactModel::kAttached);
  EXPECT_EQ(l.scenario.scalar, ntrfc::sim::ScalarKind::kFloat);
  EXPECT_EQ(l.scenario.plant.m, 2.0);
}

TEST(Scenario1P, EveryFieldIsRequired) {
  // All but the FMA law's: a file that names no law gets the shaped law with its defaults.
  for (const auto& f : ntrfc::sim::scenario_1p_schema().fields()) {
    const std::string field = f.section + "." + f.key;
    EXPECT_EQ(f.required, f.section != "fma" || f.key == "k_F" || f.key == "deadband") << field;
    if (!f.required) continue;
    const std::string key = f.key;
    const auto l = load_scenario_1p(mutated("(^|\\n)" + key + " = [^\\n]*", "$1"), {});
    EXPECT_FALSE(l.ok) << field;
    EXPECT_NE(l.error.find(field + ": missing"), std::string::npos) << l.error;
  }
}

TEST(Scenario1P, WithoutALawTheShapedLawWithItsDefaults) {
  const auto l = load_scenario_1p(mutated("(^|\\n)law = [^\\n]*", "$1"), {});
  ASSERT_TRUE(l.ok) << l.error;
  EXPECT_EQ(l.scenario.law, ntrfc::FmaLaw::kShaped);
  EXPECT_EQ(l.scenario.boost, 2.0);
  EXPECT_EQ(l.scenario.tau_d_s, 0.01);
  const auto paper = load_scenario_1p(std::string(NTRFC_SOURCE_DIR) + "/host-sim/scenarios/1p_paper.toml", {});
  ASSERT_TRUE(paper.ok) << paper.error;
  EXPECT_EQ(paper.scenario.law, ntrfc::FmaLaw::kPaper);  // the paper's file says so
  const auto bad = load_scenario_1p(std::string(NTRFC_SOURCE_DIR) + "/host-sim/scenarios/1p_paper.toml", {"fma.law=adaptive"});
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.error.find("fma.law"), std::string::npos) << bad.error;
  const auto neg = load_scenario_1p(std::string(NTRFC_SOURCE_DIR) + "/host-sim/scenarios/1p_paper.toml", {"fma.tau_d=-1"});
  EXPECT_FALSE(neg.ok);
  EXPECT_NE(neg.error.find("fma.tau_d"), std::string::npos) << neg.error;
}

struct BadInput {
  const char* line_regex;
  const char* replacement;
  const char* expected;  // the whole error after "<file>: "
};

class Scenario1PBadInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(Scenario1PBadInput, OneLineNamingTheFieldAndTheReason) {
  const BadInput& c = GetParam();
  const std::string path = mutated(c.line_regex, c.replacement);
  const auto l = load_scenario_1p(path, {});
  ASSERT_FALSE(l.ok);
  EXPECT_EQ(l.error, path + ": " + c.expected);
  EXPECT_EQ(l.error.find('\n'), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(
    Table, Scenario1PBadInput,
    ::testing::Values(
        BadInput{"m = 1.0 ", "m = 0.0 ", "plant.m: must be > 0 (got 0)"},
        BadInput{"m = 1.0 ", "m = -1 ", "plant.m: must be > 0 (got -1)"},
        BadInput{"m = 1.0 ", "m = nan ", "plant.m: must be finite (got nan)"},
        BadInput{"m = 1.0 ", "m = \"heavy\" ", "plant.m: must be a number"},
        BadInput{"c_E = 1.0 ", "c_E = -1.0 ", "environment.c_E: must be >= 0 (got -1)"},
        BadInput{"k_F = -0.0225 ", "k_F = 0.0 ",
                 "fma.k_F = 0: unstable in contact: Routh-Hurwitz needs a0 = -kP k_E k_F > 0, i.e. k_F < 0"},
        BadInput{"k_F = -0.0225 ", "k_F = 0.01 ",
                 "fma.k_F = 0.01: unstable in contact: Routh-Hurwitz needs a0 = -kP k_E k_F > 0, i.e. k_F < 0"},
        BadInput{"k_F = -0.0225 ", "k_F = inf ", "fma.k_F: must be finite (got inf)"},
        BadInput{"contact = \"unilateral\"", "contact = \"sticky\"",
                 "environment.contact: must be \"unilateral\" or \"attached\" (got \"sticky\")"},
        BadInput{"step = 1e-4 ", "step = 0.01 ",
                 "plant.step: must not exceed the control period 1/run.control_rate = 0.001 s"},
        BadInput{"ramp_time = 1.0 ", "ramp_time = 1.0\nspeed = 3\n", "operator.speed: unknown field"},
        BadInput{"\\[run\\]", "[walls]\nn = 1\n[run]", "walls: unknown section"},
        BadInput{"duration = 5.0 ", "duration = = 5.0 ",
                 "line 32: Error while parsing value: could not determine value type"},
        // Text quoted from the file keeps the error on one line (found by tests/fuzz/fuzz_scenario).
        BadInput{"m = 1.0 ", "m = -n\n", "line 5: Error while parsing floating-point: expected 'nan', saw '-n\\x0A'"},
        BadInput{"contact = \"unilateral\"", "contact = \"a\\nb\"",
                 "environment.contact: must be \"unilateral\" or \"attached\" (got \"a\\x0Ab\")"}),
    [](const ::testing::TestParamInfo<BadInput>& i) { return "case" + std::to_string(i.index); });

TEST(Scenario1P, QuadraticConditionNamesTheStableRange) {
  // A heavy device: k_F = -0.1 lies in the band the quadratic of Eq. 9 excludes.
  const auto l = load_scenario_1p(kPaper, {"plant.m=100", "fma.k_F=-0.1"});
  ASSERT_FALSE(l.ok);
  EXPECT_EQ(l.error.rfind("command line (--fma.k_F): fma.k_F = -0.1: unstable in contact: Routh-Hurwitz needs "
                          "a2 a1 - a3 a0 > 0 (the quadratic of Eq. 9); stable k_F for these parameters: (-inf, -7.",
                          0),
            0u)
      << l.error;
}

TEST(Scenario1P, OverrideErrorsNameTheFlag) {
  auto l = load_scenario_1p(kPaper, {"fma.gain=-0.01"});
  EXPECT_EQ(l.error, "command line (--fma.gain): fma.gain: unknown field");
  l = load_scenario_1p(kPaper, {"plant.m=-3"});
  EXPECT_EQ(l.error, "command line (--plant.m): plant.m: must be > 0 (got -3)");
  l = load_scenario_1p(kPaper, {"plant.m"});
  EXPECT_EQ(l.error, "command line (--plant.m): expected --section.field=value");
}

TEST(Scenario1P, MissingFileIsOneLine) {
  const auto l = load_scenario_1p("/nonexistent/scenario.toml", {});
  ASSERT_FALSE(l.ok);
  EXPECT_EQ(l.error.rfind("/nonexistent/scenario.toml: ", 0), 0u);
  EXPECT_EQ(l.error.find('\n'), std::string::npos);
}

}  // namespace

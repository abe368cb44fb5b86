// Tests of sweep files (io/sweep_file.h): the grid/list expansion, seeded
// random teams, the reduced task's keys, and the errors of bad files.
#include "covgame/io/sweep_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "support/paper_cases.h"

namespace covgame {
namespace {

const std::string& kExamples = testing::kExamplesDir;

TEST(SweepParseTest, GridIsCartesianProductLastKeyFastest) {
  const SweepSpec spec = ParseSweep(testing::kSmallSweepText, "test.toml", kExamples);
  ASSERT_EQ(spec.size(), 3 * 2 * 2);
  // Keys in sorted order.
  ASSERT_EQ(spec.keys,
            (std::vector<std::string>{"adversaries.sigma", "agents.count", "agents.gain"}));
  EXPECT_EQ(spec.values[0], (std::vector<std::string>{"20", "2", "1"}));
  EXPECT_EQ(spec.values[1], (std::vector<std::string>{"20", "2", "2"}));
  EXPECT_EQ(spec.values[3], (std::vector<std::string>{"20", "3", "1"}));
  EXPECT_EQ(spec.values[11], (std::vector<std::string>{"30", "3", "3"}));
  std::set<std::vector<std::string>> distinct(spec.values.begin(), spec.values.end());
  EXPECT_EQ(distinct.size(), 12u);
}

TEST(SweepParseTest, ListOfRunsAndFixedOverrides) {
  const SweepSpec spec = ParseSweep(R"(
base = "paper_3v3_gamma3.toml"
[set]
"simulation.t_end" = 5
[[runs]]
agents.gain = 1.5
[[runs]]
agents.gain = 2.5
)",
                                    "test.toml",
                                    kExamples);
  ASSERT_EQ(spec.size(), 2);
  const Scenario run1 = BuildRunScenario(spec, 1);
  EXPECT_EQ(run1.params.k_p, 2.5);
  EXPECT_EQ(run1.simulation.t_end, 5.0);
  // No count key: the base positions are kept.
  EXPECT_EQ(run1.initial.M(), 3);
  EXPECT_EQ(run1.initial.p[0], Vec2(33.0, 17.0));
}

TEST(SweepParseTest, RejectsBadFilesWithScenarioError) {
  const std::string base = "base = \"paper_3v3_gamma3.toml\"\n";
  EXPECT_THROW(ParseSweep(base, "t.toml", kExamples), ScenarioError);  // no runs
  EXPECT_THROW(ParseSweep(base + "bogus = 1\n[grid]\nagents.gain = [1]\n", "t.toml", kExamples),
               ScenarioError);
  EXPECT_THROW(ParseSweep(base + "[grid]\nagents.gain = [1, -2]\n", "t.toml", kExamples),
               ScenarioError);  // run 1 invalid
  EXPECT_THROW(ParseSweep(base + "[grid]\nagents.positions = [1]\n", "t.toml", kExamples),
               ScenarioError);  // not a scalar key
  EXPECT_THROW(ParseSweep(base + "[grid]\nagents.count = [0]\n", "t.toml", kExamples),
               ScenarioError);
  EXPECT_THROW(
      ParseSweep(base + "task = \"optimise\"\n[grid]\nagents.gain = [1]\n", "t.toml", kExamples),
      ScenarioError);
  EXPECT_THROW(
      ParseSweep("base = \"missing.toml\"\n[grid]\nagents.gain = [1]\n", "t.toml", kExamples),
      ScenarioError);
}

// The message of the ScenarioError that ParseSweep throws for `text`.
std::string SweepErrorOf(const std::string& text) {
  try {
    ParseSweep(text, "t.toml", kExamples);
  } catch (const ScenarioError& error) {
    return error.what();
  }
  ADD_FAILURE() << "accepted: " << text;
  return "";
}

TEST(SweepParseTest, RangeEndsKeepSubnormalsAndRejectInexactIntegers) {
  const std::string base = "base = \"paper_3v3_gamma3.toml\"\n[grid]\n";
  // A subnormal end point went through a decimal string and std::stod, which
  // throws out_of_range for it.
  const SweepSpec spec =
      ParseSweep(base + "simulation.converge_tol = { from = 5e-324, to = 1e-9, count = 2 }\n",
                 "t.toml",
                 kExamples);
  ASSERT_EQ(spec.size(), 2);
  EXPECT_EQ(BuildRunScenario(spec, 0).simulation.convergence_tol, 5e-324);
  const std::string range =
      SweepErrorOf(base + "agents.gain = { from = 1, to = 9007199254740993, count = 2 }\n");
  EXPECT_NE(range.find("agents.gain.to: integer 9007199254740993"), std::string::npos) << range;
  // A listed integer reaches the scenario validator, which names the key.
  const std::string list = SweepErrorOf(base + "agents.gain = [-9007199254740993]\n");
  EXPECT_NE(list.find("agents.gain"), std::string::npos) << list;
  EXPECT_NE(list.find("2^53"), std::string::npos) << list;
}

TEST(SweepParseTest, RangeCountOutOfBoundsSaysTheBounds) {
  const std::string message = SweepErrorOf(
      "base = \"paper_3v3_gamma3.toml\"\n[grid]\n"
      "agents.gain = { from = 1, to = 2, count = 20000000 }\n");
  EXPECT_NE(message.find("between 1 and 10^7, got 20000000"), std::string::npos) << message;
}

TEST(SweepParseTest, RandomTeamsAreSeededPerRunAndInsideTheDomain) {
  const SweepSpec spec = ParseSweep(testing::kSmallSweepText, "test.toml", kExamples);
  const Scenario a = BuildRunScenario(spec, 3);
  const Scenario b = BuildRunScenario(spec, 3);
  ASSERT_EQ(a.initial.M(), 3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(a.initial.p[i], b.initial.p[i]);  // same run, same draw
    EXPECT_TRUE(a.params.domain.Contains(a.initial.p[i]));
  }
  // Runs 3 and 9 differ only in sigma, yet get independent draws.
  const Scenario c = BuildRunScenario(spec, 9);
  EXPECT_NE(a.initial.p[0], c.initial.p[0]);
  // Adversaries are not swept: the base positions.
  EXPECT_EQ(a.initial.s[0], Vec2(100.0, 32.0));
}

// The 1-D game on [-1, 1]: at epsilon = 2 the Hopf threshold is
// gamma_H = mu4/mu2 - 1 = 0.8303 (docs/bifurcation.md, AUTO-07p agrees to
// 1e-9) and the bifurcation is supercritical (l1 < 0): stable cycles for
// gamma < gamma_H, a stable midpoint above. At epsilon = 1 < epsilon_c the
// midpoint is a local Nash equilibrium, stable for every gamma.
const char* kReducedText = R"(
task = "reduced"
[set]
simulation.t_end = 400.0
[grid]
epsilon = [1.0, 2.0, 3.0]
gamma = [0.3, 0.6, 1.2, 2.0]
)";

TEST(SweepReducedTest, ParsesKeysDefaultsAndDerivedSigma) {
  const SweepSpec spec = ParseSweep(kReducedText, "reduced.toml", kExamples);
  ASSERT_EQ(spec.task, SweepTask::kReduced);
  ASSERT_EQ(spec.size(), 12);
  EXPECT_TRUE(spec.base_path.empty());
  EXPECT_EQ(spec.keys, (std::vector<std::string>{"epsilon", "gamma"}));
  const ReducedRun run = BuildReducedRun(spec, 5);  // epsilon 2, gamma 0.6
  EXPECT_EQ(run.params.a, -1.0);
  EXPECT_EQ(run.params.b, 1.0);
  EXPECT_DOUBLE_EQ(run.params.sigma, 0.5);
  EXPECT_DOUBLE_EQ(run.epsilon(), 2.0);
  EXPECT_DOUBLE_EQ(run.params.k_p, 0.6);
  EXPECT_EQ(run.params.k_s, 1.0);
  EXPECT_DOUBLE_EQ(run.p0, -0.2);
  EXPECT_DOUBLE_EQ(run.s0, 0.2);
  EXPECT_EQ(run.simulation.t_end, 400.0);
  EXPECT_THROW(BuildRunScenario(spec, 0), ScenarioError);

  // sigma instead of epsilon, agents.gain instead of gamma, another interval.
  const SweepSpec other = ParseSweep(R"(
task = "reduced"
[set]
domain.a = 0.0
domain.b = 100.0
adversaries.gain = 2.0
adversaries.delay = 0.125
[[runs]]
adversaries.sigma = 25.0
agents.gain = 1.0
agents.delay = 0.5
)",
                                     "reduced.toml",
                                     kExamples);
  const ReducedRun r = BuildReducedRun(other, 0);
  EXPECT_DOUBLE_EQ(r.epsilon(), 2.0);
  EXPECT_DOUBLE_EQ(r.gamma(), 0.5);
  EXPECT_DOUBLE_EQ(r.p0, 40.0);
  EXPECT_DOUBLE_EQ(r.s0, 60.0);
  EXPECT_EQ(r.simulation.tau_p, 0.5);
  EXPECT_EQ(r.simulation.tau_s, 0.125);
  EXPECT_EQ(run.simulation.tau_p, 0.0);  // no delay unless given
  EXPECT_EQ(run.simulation.tau_s, 0.0);

  // The shipped (gamma, tau_p) example: 20 x 21 runs, tau_s = 0.
  const SweepSpec chart = LoadSweep(kExamples + "/sweep_reduced_gamma_tau.toml");
  ASSERT_EQ(chart.size(), 420);
  EXPECT_EQ(chart.keys, (std::vector<std::string>{"agents.delay", "gamma"}));
  const ReducedRun last = BuildReducedRun(chart, 419);
  EXPECT_DOUBLE_EQ(last.simulation.tau_p, 1.0);
  EXPECT_DOUBLE_EQ(last.gamma(), 5.0);
  EXPECT_DOUBLE_EQ(last.epsilon(), 2.0);
}

TEST(SweepReducedTest, RejectsBadReducedFiles) {
  const std::string head = "task = \"reduced\"\n";
  // No epsilon or sigma; both; a base; a planar key; a bad interval; gamma <= 0.
  EXPECT_THROW(ParseSweep(head + "[grid]\ngamma = [1]\n", "t.toml", kExamples), ScenarioError);
  EXPECT_THROW(
      ParseSweep(
          head + "[set]\nadversaries.sigma = 1\n[grid]\nepsilon = [1]\n", "t.toml", kExamples),
      ScenarioError);
  EXPECT_THROW(ParseSweep("base = \"paper_3v3_gamma3.toml\"\n" + head + "[grid]\nepsilon = [1]\n",
                          "t.toml",
                          kExamples),
               ScenarioError);
  EXPECT_THROW(
      ParseSweep(head + "[grid]\nepsilon = [1]\nagents.count = [2]\n", "t.toml", kExamples),
      ScenarioError);
  EXPECT_THROW(
      ParseSweep(head + "[set]\ndomain.a = 2\n[grid]\nepsilon = [1]\n", "t.toml", kExamples),
      ScenarioError);
  EXPECT_THROW(ParseSweep(head + "[grid]\nepsilon = [1]\ngamma = [1, 0]\n", "t.toml", kExamples),
               ScenarioError);
  // keep_runs: a planar run directory, so not for the 1-D game; a boolean.
  for (const char* bad : {"keep_runs = true\n", "keep_runs = 1\n"}) {
    try {
      ParseSweep(head + bad + "[grid]\nepsilon = [1]\n", "t.toml", kExamples);
      FAIL() << "no error for " << bad;
    } catch (const ScenarioError& error) {
      EXPECT_NE(std::string(error.what()).find("keep_runs"), std::string::npos) << error.what();
    }
  }
  // A negative delay, named.
  try {
    ParseSweep(head + "[grid]\nepsilon = [1]\nagents.delay = [0, -0.5]\n", "t.toml", kExamples);
    FAIL() << "no error";
  } catch (const ScenarioError& error) {
    EXPECT_NE(std::string(error.what()).find("agents.delay"), std::string::npos) << error.what();
  }
  try {
    ParseSweep(head + "[grid]\nepsilon = [1]\nsimulation.bogus = [1]\n", "t.toml", kExamples);
    FAIL() << "no error";
  } catch (const ScenarioError& error) {
    EXPECT_NE(std::string(error.what()).find("simulation.bogus"), std::string::npos)
        << error.what();
  }
}

TEST(SweepFileTest, IsReducedSweepFileReadsTheTaskOnly) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("covgame_sweep_file_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  EXPECT_FALSE(IsReducedSweepFile(dir / "missing.toml"));
  std::ofstream(dir / "reduced.toml") << kReducedText;
  EXPECT_TRUE(IsReducedSweepFile(dir / "reduced.toml"));
  std::ofstream(dir / "planar.toml") << testing::kSmallSweepText;
  EXPECT_FALSE(IsReducedSweepFile(dir / "planar.toml"));
  std::ofstream(dir / "broken.toml") << "task = \"reduced\n";
  EXPECT_THROW(IsReducedSweepFile(dir / "broken.toml"), ScenarioError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace covgame

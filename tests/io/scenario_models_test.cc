// Scenario keys for per-member gains, speed limits, random start positions
// (count + seed), positions given by --set, and the [importance] table: each
// parses to the game it names, round-trips through summary.json, and every
// bad value is one line naming the file and the key.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include "covgame/dynamics/simulation.h"
#include "covgame/io/run_directory.h"
#include "covgame/io/scenario.h"
#include "covgame/io/sweep_file.h"
#include "support/run_fixture.h"

namespace covgame {
namespace {

const char* const kSource = "models.toml";

const std::string kBase = R"(
[domain]
vertices = [[0.0, 0.0], [150.0, 0.0], [150.0, 150.0], [0.0, 150.0]]
[agents]
positions = [[33.0, 17.0], [45.0, 35.0], [54.0, 10.0]]
gain = 3.0
[adversaries]
positions = [[100.0, 32.0], [45.0, 33.0], [69.0, 89.0]]
gain = 1.0
sigma = 20.0
[simulation]
t_end = 2.0
output_dt = 0.5
)";

std::string With(const std::string& from, const std::string& to) {
  std::string text = kBase;
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test bug: '" << from << "' not in the base";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// The input is rejected with one line "models.toml: ...KEY...: ...; ...".
::testing::AssertionResult Rejects(const std::string& text,
                                   const std::string& key,
                                   const ScenarioOverrides& overrides = {}) {
  try {
    ParseScenario(text, kSource, overrides);
  } catch (const ScenarioError& error) {
    const std::string message = error.what();
    if (message.rfind(std::string(kSource) + ": ", 0) != 0 ||
        message.find(key) == std::string::npos || message.find('\n') != std::string::npos ||
        message.find("; ") == std::string::npos) {
      return ::testing::AssertionFailure() << "bad message: " << message;
    }
    return ::testing::AssertionSuccess();
  } catch (const std::exception& error) {
    return ::testing::AssertionFailure() << "threw a non-ScenarioError: " << error.what();
  }
  return ::testing::AssertionFailure() << "accepted the input";
}

TEST(ScenarioModels, GainListIsOneGainPerMember) {
  const Scenario s = ParseScenario(With("gain = 3.0", "gain = [1.0, 2.5, 4.0]"), kSource);
  EXPECT_EQ(s.params.k_p, 1.0);
  EXPECT_EQ(s.params.agent_gain_weight, (std::vector<double>{1.0, 2.5, 4.0}));
  EXPECT_EQ(s.params.AgentGain(1), 2.5);
  EXPECT_TRUE(s.params.adversary_gain_weight.empty());
  const Scenario a = ParseScenario(With("gain = 1.0", "gain = [0.5, 1, 2]"), kSource);
  EXPECT_EQ(a.params.AdversaryGain(2), 2.0);
  EXPECT_TRUE(Rejects(With("gain = 3.0", "gain = [1.0, 2.0]"), "agents.gain"));
  EXPECT_TRUE(Rejects(With("gain = 3.0", "gain = [1.0, -2.0, 1.0]"), "agents.gain[1]"));
  EXPECT_TRUE(Rejects(With("gain = 1.0", "gain = [1.0, 1e200, 1.0]"), "adversaries.gain[1]"));
  EXPECT_TRUE(Rejects(With("gain = 3.0", "gain = [1.0, \"x\", 1.0]"), "agents.gain[1]"));
  // --set takes a list too, and a scalar replaces a list.
  const Scenario set = ParseScenario(kBase, kSource, {{"agents.gain", "[2, 3, 4]"}});
  EXPECT_EQ(set.params.agent_gain_weight, (std::vector<double>{2.0, 3.0, 4.0}));
  const Scenario scalar =
      ParseScenario(With("gain = 3.0", "gain = [1, 2, 3]"), kSource, {{"agents.gain", "5"}});
  EXPECT_TRUE(scalar.params.agent_gain_weight.empty());
  EXPECT_EQ(scalar.params.k_p, 5.0);
}

TEST(ScenarioModels, MaxSpeed) {
  const Scenario none = ParseScenario(kBase, kSource);
  EXPECT_FALSE(none.params.HasSpeedLimit());
  const Scenario s = ParseScenario(With("gain = 3.0", "gain = 3.0\nmax_speed = 0.25"),
                                   kSource,
                                   {{"adversaries.max_speed", "2"}});
  EXPECT_EQ(s.params.agent_max_speed, 0.25);
  EXPECT_EQ(s.params.adversary_max_speed, 2.0);
  EXPECT_TRUE(Rejects(With("gain = 3.0", "gain = 3.0\nmax_speed = 0"), "agents.max_speed"));
  EXPECT_TRUE(Rejects(kBase, "adversaries.max_speed", {{"adversaries.max_speed", "-1"}}));
}

TEST(ScenarioModels, RandomPositionsFromCountAndSeed) {
  const std::string text =
      With("positions = [[33.0, 17.0], [45.0, 35.0], [54.0, 10.0]]", "count = 12\nseed = 7");
  const Scenario a = ParseScenario(text, kSource);
  const Scenario b = ParseScenario(text, kSource);
  ASSERT_EQ(a.initial.M(), 12);
  EXPECT_EQ(a.initial.p, b.initial.p);  // the same seed, the same draw
  for (const Vec2& q : a.initial.p) EXPECT_TRUE(a.params.domain.Contains(q));
  const Scenario other = ParseScenario(text, kSource, {{"agents.seed", "8"}});
  EXPECT_NE(other.initial.p, a.initial.p);
  // The default seed is 1.
  const Scenario seed1 = ParseScenario(
      With("positions = [[33.0, 17.0], [45.0, 35.0], [54.0, 10.0]]", "count = 12"), kSource);
  EXPECT_EQ(seed1.initial.p, ParseScenario(text, kSource, {{"agents.seed", "1"}}).initial.p);
  // Adversaries likewise (sigma is one number, so it is given for all).
  const Scenario adv = ParseScenario(
      With("positions = [[100.0, 32.0], [45.0, 33.0], [69.0, 89.0]]", "count = 5"), kSource);
  EXPECT_EQ(adv.initial.N(), 5);
  EXPECT_EQ(adv.params.sigma.size(), 5u);

  EXPECT_TRUE(Rejects(With("gain = 3.0", "gain = 3.0\ncount = 4"), "agents.count"));
  EXPECT_TRUE(Rejects(With("gain = 3.0", "gain = 3.0\nseed = 4"), "agents.seed"));
  EXPECT_TRUE(Rejects(text, "agents.count", {{"agents.count", "0"}}));
  EXPECT_TRUE(Rejects(text, "agents.count", {{"agents.count", "2.5"}}));
  EXPECT_TRUE(Rejects(text, "agents.count", {{"agents.count", "20000"}}));
  EXPECT_TRUE(Rejects(text, "agents.seed", {{"agents.seed", "-1"}}));
  // A per-agent gain list must match the drawn count.
  EXPECT_TRUE(Rejects(text, "agents.gain", {{"agents.gain", "[1, 2]"}}));
}

// The scenario's draw is the sweeps' generator: agents.count = 5 with seed 7
// gives the positions of run 0 of a sweep with seed = 7 over agents.count.
TEST(ScenarioModels, RandomPositionsAreTheSweepsDraw) {
  const std::string examples = std::string(COVGAME_SOURCE_DIR) + "/examples";
  const SweepSpec spec = ParseSweep(
      "base = \"paper_3v3_gamma3.toml\"\nseed = 7\n[grid]\nagents.count = [5, 6]\n"
      "adversaries.count = [4]\n",
      "sweep.toml",
      examples);
  const Scenario run0 = BuildRunScenario(spec, 0);
  ASSERT_EQ(run0.initial.M(), 5);
  const Scenario own = LoadScenario(examples + "/paper_3v3_gamma3.toml",
                                    {{"agents.count", "5"},
                                     {"agents.seed", "7"},
                                     {"adversaries.count", "4"},
                                     {"adversaries.seed", "7"}});
  EXPECT_EQ(own.initial.p, run0.initial.p);
  EXPECT_EQ(own.initial.s, run0.initial.s);
}

TEST(ScenarioModels, SetPositions) {
  const Scenario s =
      ParseScenario(kBase, kSource, {{"agents.positions", "[[10, 10], [20.5, 30], [140, 1]]"}});
  ASSERT_EQ(s.initial.M(), 3);
  EXPECT_EQ(s.initial.p[1], Vec2(20.5, 30.0));
  const Scenario four = ParseScenario(
      kBase, kSource, {{"adversaries.positions", "[[1, 1], [2, 2], [3, 3], [4, 4]]"}});
  EXPECT_EQ(four.initial.N(), 4);
  // positions replace a random draw, and a count replaces positions.
  const std::string random =
      With("positions = [[33.0, 17.0], [45.0, 35.0], [54.0, 10.0]]", "count = 12\nseed = 7");
  EXPECT_EQ(ParseScenario(random, kSource, {{"agents.positions", "[[1, 2]]"}}).initial.M(), 1);
  EXPECT_EQ(ParseScenario(kBase, kSource, {{"agents.count", "6"}}).initial.M(), 6);
  EXPECT_TRUE(Rejects(kBase, "agents.positions[1]", {{"agents.positions", "[[1, 2], [200, 2]]"}}));
  EXPECT_TRUE(Rejects(kBase, "--set agents.positions", {{"agents.positions", "[[1, 2]"}}));
  EXPECT_TRUE(Rejects(kBase, "agents.positions[0]", {{"agents.positions", "[[1, 2, 3]]"}}));
  EXPECT_TRUE(Rejects(kBase, "agents.positions[1]", {{"agents.positions", "[[1, 2], [1, 2]]"}}));
  // Scalars keep refusing arrays.
  EXPECT_TRUE(Rejects(kBase, "--set simulation.t_end", {{"simulation.t_end", "[1]"}}));
}

TEST(ScenarioModels, Importance) {
  const Scenario s = ParseScenario(kBase + R"(
[importance]
uniform = 1e-4
positions = [[20.0, 20.0], [100.0, 120.0]]
weights = [0.5, 2.0]
sigma = [10.0, 30.0]
)",
                                   kSource);
  const ImportanceDensity& imp = s.params.importance;
  EXPECT_EQ(imp.uniform, 1e-4);
  ASSERT_EQ(imp.centers.size(), 2u);
  EXPECT_EQ(imp.centers[1], Vec2(100.0, 120.0));
  EXPECT_EQ(imp.weights[1], 2.0);
  EXPECT_EQ(imp.sigma[0], 10.0);
  const Scenario one = ParseScenario(
      kBase + "[importance]\npositions = [[20.0, 20.0]]\nweights = [1]\nsigma = 15\n", kSource);
  EXPECT_EQ(one.params.importance.sigma, std::vector<double>{15.0});
  EXPECT_TRUE(ParseScenario(kBase, kSource).params.importance.empty());
  const std::string gauss = "positions = [[20.0, 20.0]]\nweights = [1]\nsigma = 15\n";
  EXPECT_TRUE(Rejects(kBase + "[importance]\nuniform = -1\n", "importance.uniform"));
  EXPECT_TRUE(Rejects(kBase + "[importance]\nweights = [1]\n", "importance.weights"));
  EXPECT_TRUE(Rejects(kBase + "[importance]\npositions = [[20.0, 20.0]]\nsigma = 3\n",
                      "importance.weights"));
  EXPECT_TRUE(Rejects(kBase + "[importance]\npositions = [[20.0, 20.0]]\nweights = [1, 2]\n"
                              "sigma = 3\n",
                      "importance.weights"));
  EXPECT_TRUE(Rejects(kBase + "[importance]\npositions = [[20.0, 20.0]]\nweights = [0]\n"
                              "sigma = 3\n",
                      "importance.weights[0]"));
  EXPECT_TRUE(Rejects(kBase + "[importance]\npositions = [[200.0, 20.0]]\nweights = [1]\n"
                              "sigma = 3\n",
                      "importance.positions[0]"));
  EXPECT_TRUE(Rejects(kBase + "[importance]\npositions = [[20.0, 20.0]]\nweights = [1]\n"
                              "sigma = 1e-9\n",
                      "importance.sigma"));
  EXPECT_TRUE(Rejects(kBase + "[importance]\n" + gauss + "colour = 1\n", "importance.colour"));
  EXPECT_TRUE(Rejects(
      kBase + "[importance]\n" + gauss, "importance.uniform", {{"importance.uniform", "-2"}}));
}

// Every new key survives summary.json: LoadRunDir gives back the same game,
// and the drawn positions are the run's initial state.
TEST(ScenarioModels, RoundTripThroughSummary) {
  const std::string text =
      With("positions = [[33.0, 17.0], [45.0, 35.0], [54.0, 10.0]]", "count = 4\nseed = 3") +
      "[importance]\nuniform = 1e-4\npositions = [[20.0, 20.0]]\nweights = [0.5]\nsigma = 10\n";
  const Scenario scenario = ParseScenario(text,
                                          kSource,
                                          {{"agents.gain", "[1, 2, 3, 4]"},
                                           {"adversaries.gain", "[0.5, 1, 2]"},
                                           {"agents.max_speed", "0.75"}});
  const SimulationResult result = Simulate(scenario.params, scenario.initial, scenario.simulation);
  ASSERT_NE(result.status, SimulationStatus::kFailed) << result.reason;
  testing::ScratchDir dir;
  WriteSimulationOutputs(dir.path().string(), scenario, result, nullptr);
  const RunData run = LoadRunDir(dir.path());
  EXPECT_EQ(run.states.front().p, scenario.initial.p);
  EXPECT_EQ(run.params.k_p * run.params.agent_gain_weight[3], 4.0);
  EXPECT_EQ(run.params.AdversaryGain(0), 0.5);
  EXPECT_EQ(run.params.agent_max_speed, 0.75);
  EXPECT_EQ(run.params.adversary_max_speed, std::numeric_limits<double>::infinity());
  EXPECT_EQ(run.params.importance.uniform, 1e-4);
  EXPECT_EQ(run.params.importance.centers, scenario.params.importance.centers);
  EXPECT_EQ(run.params.importance.sigma, scenario.params.importance.sigma);
  // The same game: the field at the start is the same to the bit.
  EXPECT_EQ(GameField(run.params, run.states.front()),
            GameField(scenario.params, scenario.initial));
}

}  // namespace
}  // namespace covgame

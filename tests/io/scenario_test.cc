// Tests of scenario parsing and validation (src/io/scenario.cc): one test per
// kind of bad input, each checking that a ScenarioError is thrown and that its
// one-line message names the file and the offending key; a valid parse of the
// shipped examples; and --set overrides.
#include "covgame/io/scenario.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

namespace covgame {
namespace {

// Positions are typed as exact binary fractions or small integers, so parsed
// values must equal them exactly.
constexpr double kExact = 0.0;

const char* const kSource = "bad.toml";

// A valid scenario; tests break it with Replace().
const std::string kValid = R"(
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
t_end = 300.0
output_dt = 0.5
rtol = 1e-8
atol = 1e-8
converge_tol = 1e-9
)";

// kValid with the first occurrence of `from` replaced by `to`.
std::string Replace(const std::string& from, const std::string& to) {
  std::string text = kValid;
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test bug: '" << from << "' not in kValid";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// Checks that `error` is one line "<source>: ...<key>...: ...; ...".
::testing::AssertionResult IsGoodMessage(const std::string& message,
                                         const std::string& source,
                                         const std::string& key) {
  if (message.rfind(source + ": ", 0) != 0) {
    return ::testing::AssertionFailure() << "does not start with '" << source << ": ': " << message;
  }
  if (message.find(key) == std::string::npos) {
    return ::testing::AssertionFailure() << "does not name '" << key << "': " << message;
  }
  if (message.find('\n') != std::string::npos) {
    return ::testing::AssertionFailure() << "is not one line: " << message;
  }
  if (message.find("; ") == std::string::npos) {
    return ::testing::AssertionFailure() << "says no fix ('; ...'): " << message;
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult RejectsText(const std::string& text,
                                       const std::string& key,
                                       const ScenarioOverrides& overrides = {}) {
  try {
    ParseScenario(text, kSource, overrides);
  } catch (const ScenarioError& error) {
    return IsGoodMessage(error.what(), kSource, key);
  } catch (const std::exception& error) {
    return ::testing::AssertionFailure() << "threw a non-ScenarioError: " << error.what();
  }
  return ::testing::AssertionFailure() << "accepted the input";
}

std::string ExamplePath(const std::string& name) {
  return std::string(COVGAME_SOURCE_DIR) + "/examples/" + name;
}

TEST(ScenarioTest, ParsesValidText) {
  const Scenario scenario = ParseScenario(kValid, "ok.toml");
  EXPECT_EQ(scenario.source, "ok.toml");
  ASSERT_EQ(scenario.initial.M(), 3);
  ASSERT_EQ(scenario.initial.N(), 3);
  EXPECT_EQ(scenario.initial.p[1], Vec2(45.0, 35.0));
  EXPECT_EQ(scenario.initial.s[2], Vec2(69.0, 89.0));
  EXPECT_EQ(scenario.params.k_p, 3.0);
  EXPECT_EQ(scenario.params.k_s, 1.0);
  EXPECT_EQ(scenario.params.sigma, std::vector<double>(3, 20.0));
  EXPECT_NEAR(scenario.params.domain.area(), 150.0 * 150.0, kExact);
  EXPECT_EQ(scenario.simulation.t_end, 300.0);
  EXPECT_EQ(scenario.simulation.output_dt, 0.5);
  EXPECT_EQ(scenario.simulation.rtol, 1e-8);
  EXPECT_EQ(scenario.simulation.atol, 1e-8);
  EXPECT_EQ(scenario.simulation.convergence_tol, 1e-9);
}

TEST(ScenarioTest, ParsesEveryExample) {
  for (const char* name : {"paper_3v3_gamma1.toml",
                           "paper_3v3_gamma3.toml",
                           "paper_3v1_sigma20.toml",
                           "paper_3v1_sigma60.toml"}) {
    SCOPED_TRACE(name);
    const Scenario scenario = LoadScenario(ExamplePath(name));
    EXPECT_EQ(scenario.initial.M(), 3);
    EXPECT_EQ(scenario.params.sigma.size(), scenario.initial.s.size());
  }
  const Scenario gamma1 = LoadScenario(ExamplePath("paper_3v3_gamma1.toml"));
  EXPECT_EQ(gamma1.params.k_p, 1.0);
  EXPECT_EQ(gamma1.params.k_s, 1.0);
  const Scenario gamma3 = LoadScenario(ExamplePath("paper_3v3_gamma3.toml"));
  EXPECT_EQ(gamma3.params.k_p, 3.0);
  EXPECT_EQ(gamma3.params.k_s, 1.0);
  EXPECT_EQ(gamma3.initial.p[0], Vec2(33.0, 17.0));
  EXPECT_EQ(gamma3.initial.s[0], Vec2(100.0, 32.0));
  const Scenario sigma60 = LoadScenario(ExamplePath("paper_3v1_sigma60.toml"));
  ASSERT_EQ(sigma60.initial.N(), 1);
  EXPECT_EQ(sigma60.initial.s[0], Vec2(45.0, 33.0));
  EXPECT_EQ(sigma60.params.sigma, std::vector<double>{60.0});
}

TEST(ScenarioTest, AcceptsIntegersForFloats) {
  const Scenario scenario = ParseScenario(Replace("gain = 3.0", "gain = 3"), kSource);
  EXPECT_EQ(scenario.params.k_p, 3.0);
  const Scenario integer_points = ParseScenario(
      Replace("[[33.0, 17.0], [45.0, 35.0], [54.0, 10.0]]", "[[33, 17], [45, 35], [54, 10]]"),
      kSource);
  EXPECT_EQ(integer_points.initial.p[2], Vec2(54.0, 10.0));
}

TEST(ScenarioTest, SimulationTableIsOptional) {
  const std::string text = kValid.substr(0, kValid.find("[simulation]"));
  const Scenario scenario = ParseScenario(text, kSource);
  const SimulationOptions defaults;
  EXPECT_EQ(scenario.simulation.t_end, defaults.t_end);
  EXPECT_EQ(scenario.simulation.output_dt, defaults.output_dt);
}

TEST(ScenarioTest, SigmaListGivesOnePerAdversary) {
  const Scenario scenario =
      ParseScenario(Replace("sigma = 20.0", "sigma = [10, 20.5, 30]"), kSource);
  EXPECT_EQ(scenario.params.sigma, (std::vector<double>{10.0, 20.5, 30.0}));
}

TEST(ScenarioTest, PointOnTheBoundaryIsInside) {
  const Scenario scenario = ParseScenario(Replace("[33.0, 17.0]", "[150.0, 75.0]"), kSource);
  EXPECT_EQ(scenario.initial.p[0], Vec2(150.0, 75.0));
}

// ---- bad inputs: one test each ----

TEST(ScenarioTest, RejectsUnknownTopLevelTable) {
  EXPECT_TRUE(RejectsText(kValid + "[solver]\nmethod = 1\n", "solver"));
}

TEST(ScenarioTest, RejectsUnknownTopLevelKey) {
  EXPECT_TRUE(RejectsText("title = \"x\"\n" + kValid, "title"));
}

TEST(ScenarioTest, RejectsUnknownKeyInTable) {
  EXPECT_TRUE(RejectsText(Replace("gain = 1.0", "gain = 1.0\nspeed = 2.0"), "adversaries.speed"));
}

TEST(ScenarioTest, RejectsTypoInSimulationKey) {
  EXPECT_TRUE(RejectsText(Replace("t_end = 300.0", "tend = 300.0"), "simulation.tend"));
}

TEST(ScenarioTest, RejectsTableGivenAsValue) {
  EXPECT_TRUE(RejectsText("domain = 3\n" + kValid.substr(kValid.find("[agents]")), "domain"));
}

TEST(ScenarioTest, RejectsStringForNumber) {
  EXPECT_TRUE(RejectsText(Replace("gain = 3.0", "gain = \"3.0\""), "agents.gain"));
}

TEST(ScenarioTest, RejectsBooleanForNumber) {
  EXPECT_TRUE(RejectsText(Replace("t_end = 300.0", "t_end = true"), "simulation.t_end"));
}

TEST(ScenarioTest, RejectsNaN) {
  EXPECT_TRUE(RejectsText(Replace("rtol = 1e-8", "rtol = nan"), "simulation.rtol"));
}

TEST(ScenarioTest, RejectsInfinity) {
  EXPECT_TRUE(RejectsText(Replace("[45.0, 35.0]", "[45.0, inf]"), "agents.positions[1]"));
}

TEST(ScenarioTest, RejectsPointWithThreeCoordinates) {
  EXPECT_TRUE(RejectsText(Replace("[45.0, 35.0]", "[45.0, 35.0, 1.0]"), "agents.positions[1]"));
}

TEST(ScenarioTest, RejectsPositionsThatAreNotAList) {
  EXPECT_TRUE(RejectsText(
      Replace("positions = [[100.0, 32.0], [45.0, 33.0], [69.0, 89.0]]", "positions = 4.0"),
      "adversaries.positions"));
}

TEST(ScenarioTest, RejectsZeroSigma) {
  EXPECT_TRUE(RejectsText(Replace("sigma = 20.0", "sigma = 0.0"), "adversaries.sigma"));
}

TEST(ScenarioTest, RejectsNegativeSigmaInList) {
  EXPECT_TRUE(
      RejectsText(Replace("sigma = 20.0", "sigma = [20.0, -1.0, 20.0]"), "adversaries.sigma[1]"));
}

TEST(ScenarioTest, RejectsSigmaListOfWrongLength) {
  EXPECT_TRUE(RejectsText(Replace("sigma = 20.0", "sigma = [20.0, 20.0]"), "adversaries.sigma"));
}

TEST(ScenarioTest, RejectsMissingSigma) {
  EXPECT_TRUE(RejectsText(Replace("sigma = 20.0", ""), "adversaries.sigma"));
}

TEST(ScenarioTest, RejectsZeroAgentGain) {
  EXPECT_TRUE(RejectsText(Replace("gain = 3.0", "gain = 0"), "agents.gain"));
}

TEST(ScenarioTest, RejectsNegativeAdversaryGain) {
  EXPECT_TRUE(RejectsText(Replace("gain = 1.0", "gain = -1.0"), "adversaries.gain"));
}

TEST(ScenarioTest, RejectsNonPositiveTEnd) {
  EXPECT_TRUE(RejectsText(Replace("t_end = 300.0", "t_end = 0.0"), "simulation.t_end"));
}

TEST(ScenarioTest, RejectsNonPositiveOutputDt) {
  EXPECT_TRUE(RejectsText(Replace("output_dt = 0.5", "output_dt = -0.5"), "simulation.output_dt"));
}

TEST(ScenarioTest, RejectsOutputDtLargerThanTEnd) {
  EXPECT_TRUE(RejectsText(Replace("output_dt = 0.5", "output_dt = 301"), "simulation.output_dt"));
}

TEST(ScenarioTest, RejectsNonPositiveRtol) {
  EXPECT_TRUE(RejectsText(Replace("rtol = 1e-8", "rtol = 0.0"), "simulation.rtol"));
}

TEST(ScenarioTest, RejectsNonPositiveAtol) {
  EXPECT_TRUE(RejectsText(Replace("atol = 1e-8", "atol = -1e-8"), "simulation.atol"));
}

TEST(ScenarioTest, RejectsNegativeConvergeTol) {
  EXPECT_TRUE(RejectsText(Replace("converge_tol = 1e-9", "converge_tol = -1.0"),
                          "simulation.converge_tol"));
}

TEST(ScenarioTest, RejectsAgentOutsideDomain) {
  EXPECT_TRUE(RejectsText(Replace("[54.0, 10.0]", "[54.0, -0.5]"), "agents.positions[2]"));
}

TEST(ScenarioTest, RejectsAdversaryOutsideDomain) {
  EXPECT_TRUE(RejectsText(Replace("[69.0, 89.0]", "[169.0, 89.0]"), "adversaries.positions[2]"));
}

TEST(ScenarioTest, RejectsCoincidentAgents) {
  EXPECT_TRUE(RejectsText(Replace("[54.0, 10.0]", "[33.0, 17.0]"), "agents.positions[2]"));
}

TEST(ScenarioTest, RejectsEmptyAgentTeam) {
  EXPECT_TRUE(RejectsText(
      Replace("positions = [[33.0, 17.0], [45.0, 35.0], [54.0, 10.0]]", "positions = []"),
      "agents.positions"));
}

TEST(ScenarioTest, RejectsEmptyAdversaryTeam) {
  EXPECT_TRUE(RejectsText(
      Replace("positions = [[100.0, 32.0], [45.0, 33.0], [69.0, 89.0]]", "positions = []"),
      "adversaries.positions"));
}

TEST(ScenarioTest, RejectsMissingAgentsTable) {
  const std::string text =
      Replace("[agents]\npositions = [[33.0, 17.0], [45.0, 35.0], [54.0, 10.0]]\ngain = 3.0\n", "");
  EXPECT_TRUE(RejectsText(text, "agents.positions"));
}

TEST(ScenarioTest, RejectsDomainWithTwoVertices) {
  EXPECT_TRUE(RejectsText(Replace("[[0.0, 0.0], [150.0, 0.0], [150.0, 150.0], [0.0, 150.0]]",
                                  "[[0.0, 0.0], [150.0, 0.0]]"),
                          "domain.vertices"));
}

TEST(ScenarioTest, RejectsNonConvexDomain) {
  // An arrowhead: the vertex (75, 20) makes a reflex angle.
  EXPECT_TRUE(RejectsText(Replace("[[0.0, 0.0], [150.0, 0.0], [150.0, 150.0], [0.0, 150.0]]",
                                  "[[0.0, 0.0], [75.0, 20.0], [150.0, 0.0], [75.0, 150.0]]"),
                          "domain.vertices"));
}

TEST(ScenarioTest, RejectsCollinearDomain) {
  EXPECT_TRUE(RejectsText(Replace("[[0.0, 0.0], [150.0, 0.0], [150.0, 150.0], [0.0, 150.0]]",
                                  "[[0.0, 0.0], [50.0, 50.0], [150.0, 150.0]]"),
                          "domain.vertices"));
}

TEST(ScenarioTest, RejectsMalformedToml) {
  const std::string text = Replace("gain = 3.0", "gain = = 3.0");
  EXPECT_TRUE(RejectsText(text, "line 6"));
  try {
    ParseScenario(text, kSource);
  } catch (const ScenarioError& error) {
    EXPECT_NE(std::string(error.what()).find("column"), std::string::npos) << error.what();
  }
}

TEST(ScenarioTest, RejectsTruncatedToml) {
  const std::string truncated = kValid.substr(0, kValid.find("[45.0, 35.0]") + 4);
  EXPECT_TRUE(RejectsText(truncated, "line "));
}

TEST(ScenarioTest, RejectsDuplicateKey) {
  EXPECT_TRUE(RejectsText(Replace("gain = 3.0", "gain = 3.0\ngain = 4.0"), "line 7"));
}

TEST(ScenarioTest, RejectsMissingFile) {
  const std::string path = "no_such_dir/missing.toml";
  try {
    LoadScenario(path);
    FAIL() << "accepted a missing file";
  } catch (const ScenarioError& error) {
    EXPECT_TRUE(IsGoodMessage(error.what(), path, "cannot read"));
  }
}

TEST(ScenarioTest, RejectsDirectoryAsFile) {
  const std::string path = std::string(COVGAME_SOURCE_DIR) + "/examples";
  try {
    LoadScenario(path);
    FAIL() << "accepted a directory";
  } catch (const ScenarioError& error) {
    EXPECT_TRUE(IsGoodMessage(error.what(), path, "directory"));
  }
}

TEST(ScenarioTest, RejectsUnreadableFile) {
  // A path that exists but cannot be read as a file: a directory. (Removing
  // permission bits would not do: CI runs as root, which ignores them.)
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / "covgame_scenario_test_unreadable.toml";
  std::filesystem::remove_all(path);
  std::filesystem::create_directory(path);
  try {
    LoadScenario(path.string());
    ADD_FAILURE() << "accepted a directory as a scenario file";
  } catch (const ScenarioError& error) {
    EXPECT_TRUE(IsGoodMessage(error.what(), path.string(), "cannot read"));
  }
  std::filesystem::remove_all(path);
}

// ---- --set overrides ----

TEST(ScenarioTest, SetOverridesScalars) {
  const Scenario scenario = ParseScenario(kValid,
                                          kSource,
                                          {{"agents.gain", "1"},
                                           {"adversaries.gain", "2.5"},
                                           {"simulation.t_end", "50"},
                                           {"simulation.output_dt", "0.25"},
                                           {"simulation.converge_tol", "0"}});
  EXPECT_EQ(scenario.params.k_p, 1.0);
  EXPECT_EQ(scenario.params.k_s, 2.5);
  EXPECT_EQ(scenario.simulation.t_end, 50.0);
  EXPECT_EQ(scenario.simulation.output_dt, 0.25);
  EXPECT_EQ(scenario.simulation.convergence_tol, 0.0);
}

TEST(ScenarioTest, SetSigmaScalarReplacesList) {
  const std::string text = Replace("sigma = 20.0", "sigma = [10.0, 20.0, 30.0]");
  const Scenario scenario = ParseScenario(text, kSource, {{"adversaries.sigma", "60"}});
  EXPECT_EQ(scenario.params.sigma, std::vector<double>(3, 60.0));
}

TEST(ScenarioTest, SetAddsAMissingKey) {
  const Scenario scenario =
      ParseScenario(Replace("sigma = 20.0", ""), kSource, {{"adversaries.sigma", "5"}});
  EXPECT_EQ(scenario.params.sigma, std::vector<double>(3, 5.0));
}

TEST(ScenarioTest, LaterSetWins) {
  const Scenario scenario =
      ParseScenario(kValid, kSource, {{"agents.gain", "2"}, {"agents.gain", "4"}});
  EXPECT_EQ(scenario.params.k_p, 4.0);
}

TEST(ScenarioTest, RejectsSetOfUnknownKey) {
  EXPECT_TRUE(RejectsText(kValid, "--set agents.speed", {{"agents.speed", "1"}}));
}

TEST(ScenarioTest, RejectsSetOfNonScalarKey) {
  EXPECT_TRUE(RejectsText(kValid, "--set agents.positions", {{"agents.positions", "1"}}));
}

TEST(ScenarioTest, RejectsSetWithUnparsableValue) {
  EXPECT_TRUE(RejectsText(kValid, "--set adversaries.sigma", {{"adversaries.sigma", "sixty"}}));
  EXPECT_TRUE(RejectsText(kValid, "--set agents.gain", {{"agents.gain", ""}}));
  EXPECT_TRUE(RejectsText(kValid, "--set agents.gain", {{"agents.gain", "1 2"}}));
}

TEST(ScenarioTest, RejectsSetWithOutOfRangeValue) {
  // Parsed, but invalid: the validator names the key and the --set flag.
  EXPECT_TRUE(RejectsText(kValid, "--set adversaries.sigma", {{"adversaries.sigma", "-3"}}));
  EXPECT_TRUE(RejectsText(kValid, "simulation.output_dt", {{"simulation.t_end", "0.1"}}));
}

TEST(ScenarioTest, DelaysAreOptionalAndParsed) {
  const Scenario none = ParseScenario(kValid, kSource);
  EXPECT_EQ(none.simulation.tau_p, 0.0);
  EXPECT_EQ(none.simulation.tau_s, 0.0);
  const Scenario both =
      ParseScenario(Replace("gain = 1.0", "gain = 1.0\ndelay = 0.25")
                        .replace(kValid.find("gain = 3.0"), 10, "gain = 3.0\ndelay = 2"),
                    kSource);
  EXPECT_EQ(both.simulation.tau_p, 2.0);
  EXPECT_EQ(both.simulation.tau_s, 0.25);
  const Scenario overridden = ParseScenario(kValid, kSource, {{"agents.delay", "0.5"}});
  EXPECT_EQ(overridden.simulation.tau_p, 0.5);
}

TEST(ScenarioTest, RejectsBadDelays) {
  EXPECT_TRUE(RejectsText(Replace("gain = 3.0", "gain = 3.0\ndelay = -0.1"), "agents.delay"));
  EXPECT_TRUE(RejectsText(Replace("gain = 1.0", "gain = 1.0\ndelay = inf"), "adversaries.delay"));
  EXPECT_TRUE(RejectsText(Replace("gain = 1.0", "gain = 1.0\ndelay = \"x\""), "adversaries.delay"));
  EXPECT_TRUE(RejectsText(kValid, "agents.delay", {{"agents.delay", "-1"}}));
  // t_end = 300: a delay below 3e-5 is below 1e-7 of the run (a typo).
  EXPECT_TRUE(RejectsText(kValid, "adversaries.delay", {{"adversaries.delay", "1e-6"}}));
}

}  // namespace
}  // namespace covgame

// Tests of the scenario writer (src/io/scenario_writer.cc): what it writes
// reads back through ParseScenario to bit-identical parameters, state and
// simulation options (the shipped examples, awkward doubles, per-adversary
// sigma), numbers use the shortest round-trip form, and invalid input is
// rejected with a message.
#include "covgame/io/scenario_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "covgame/io/scenario.h"

namespace covgame {
namespace {

// Round trips must be exact: the writer promises bit-identical doubles.
void ExpectSameScenario(const Scenario& a, const Scenario& b) {
  ASSERT_EQ(a.params.domain.size(), b.params.domain.size());
  for (int k = 0; k < a.params.domain.size(); ++k) {
    EXPECT_EQ(a.params.domain.vertices()[k], b.params.domain.vertices()[k]) << "vertex " << k;
  }
  EXPECT_EQ(a.params.k_p, b.params.k_p);
  EXPECT_EQ(a.params.k_s, b.params.k_s);
  EXPECT_EQ(a.params.sigma, b.params.sigma);
  ASSERT_EQ(a.initial.M(), b.initial.M());
  ASSERT_EQ(a.initial.N(), b.initial.N());
  for (int i = 0; i < a.initial.M(); ++i) EXPECT_EQ(a.initial.p[i], b.initial.p[i]) << "p" << i;
  for (int j = 0; j < a.initial.N(); ++j) EXPECT_EQ(a.initial.s[j], b.initial.s[j]) << "s" << j;
  EXPECT_EQ(a.simulation.t_end, b.simulation.t_end);
  EXPECT_EQ(a.simulation.output_dt, b.simulation.output_dt);
  EXPECT_EQ(a.simulation.rtol, b.simulation.rtol);
  EXPECT_EQ(a.simulation.atol, b.simulation.atol);
  EXPECT_EQ(a.simulation.convergence_tol, b.simulation.convergence_tol);
  EXPECT_EQ(a.simulation.tau_p, b.simulation.tau_p);
  EXPECT_EQ(a.simulation.tau_s, b.simulation.tau_s);
  // Per-member gains: the gains themselves (a list is read back as weights
  // of the factor 1), speed limits and the importance density.
  for (int i = 0; i < a.initial.M(); ++i) EXPECT_EQ(a.params.AgentGain(i), b.params.AgentGain(i));
  for (int j = 0; j < a.initial.N(); ++j) {
    EXPECT_EQ(a.params.AdversaryGain(j), b.params.AdversaryGain(j));
  }
  EXPECT_EQ(a.params.agent_max_speed, b.params.agent_max_speed);
  EXPECT_EQ(a.params.adversary_max_speed, b.params.adversary_max_speed);
  EXPECT_EQ(a.params.importance.uniform, b.params.importance.uniform);
  EXPECT_EQ(a.params.importance.centers, b.params.importance.centers);
  EXPECT_EQ(a.params.importance.weights, b.params.importance.weights);
  EXPECT_EQ(a.params.importance.sigma, b.params.importance.sigma);
  ASSERT_EQ(a.params.covariance.size(), b.params.covariance.size());
  for (std::size_t j = 0; j < a.params.covariance.size(); ++j) {
    EXPECT_EQ(a.params.covariance[j], b.params.covariance[j]) << "covariance " << j;
  }
}

// Every shipped scenario example (not the sweep files), so that a scenario
// key added to the reader but not to the writer fails here.
TEST(ScenarioWriterTest, ShippedExamplesRoundTrip) {
  int examples = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(COVGAME_SOURCE_DIR) + "/examples")) {
    if (entry.path().extension() != ".toml") continue;
    std::ifstream file(entry.path());
    std::stringstream text_in;
    text_in << file.rdbuf();
    if (text_in.str().find("[domain]") == std::string::npos) {
      continue;  // a sweep file (docs/sweeps.md), not a scenario
    }
    const std::string name = entry.path().filename().string();
    SCOPED_TRACE(name);
    ++examples;
    const Scenario original = LoadScenario(entry.path().string());
    const std::string text = ScenarioToToml(original, "written by the test");
    ExpectSameScenario(original, ParseScenario(text, "written.toml"));
  }
  EXPECT_GE(examples, 9);
}

// A state reached by a simulation has full 17-digit coordinates; so do the
// parameters a user typed into a numeric field.
TEST(ScenarioWriterTest, AwkwardDoublesRoundTripBitForBit) {
  GameParameters params{ConvexPolygon({{0.0, 0.0}, {150.0, 0.0}, {150.0, 150.0}, {0.0, 150.0}}),
                        1.0 / 3.0,
                        std::nextafter(1.0, 2.0),
                        {20.000000000000004, 0.1 + 0.2, 1e-2 * 150.0 * std::sqrt(2.0)}};
  GameState state;
  state.p = {{33.123456789012345, 17.0 / 7.0}, {std::nextafter(45.0, 0.0), 35.0}, {1e-300, 10.0}};
  state.s = {{100.0 / 3.0, 32.0}, {45.0, 149.99999999999997}, {69.0, 89.0}};
  SimulationOptions simulation;
  simulation.t_end = 123.456;
  simulation.output_dt = 0.1;
  simulation.rtol = 3e-9;
  simulation.atol = 1.5e-10;
  simulation.convergence_tol = 0.0;
  const std::string text = ScenarioToToml(params, state, simulation);
  const Scenario back = ParseScenario(text, "written.toml");
  ExpectSameScenario(Scenario{"", params, state, simulation}, back);
  // Distinct sigmas are written as a list.
  EXPECT_NE(text.find("sigma = ["), std::string::npos) << text;
}

TEST(ScenarioWriterTest, ShortestRoundTripDigits) {
  GameParameters params{ConvexPolygon({{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}}), 2.0, 0.5, {0.1}};
  GameState state;
  state.p = {{0.25, 0.25}};
  state.s = {{0.1, 0.3}};
  SimulationOptions simulation;
  simulation.t_end = 300.0;
  simulation.output_dt = 0.5;
  simulation.rtol = 1e-8;
  simulation.atol = 1e-8;
  simulation.convergence_tol = 1e-9;
  const std::string text = ScenarioToToml(params, state, simulation, "line one\nline two");
  const std::string expected =
      "# line one\n"
      "# line two\n"
      "\n"
      "[domain]\n"
      "vertices = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]\n"
      "\n"
      "[agents]\n"
      "positions = [[0.25, 0.25]]\n"
      "gain = 2.0\n"
      "\n"
      "[adversaries]\n"
      "positions = [[0.1, 0.3]]\n"
      "gain = 0.5\n"
      "sigma = 0.1\n"
      "\n"
      "[simulation]\n"
      "t_end = 300.0\n"
      "output_dt = 0.5\n"
      "rtol = 1e-08\n"
      "atol = 1e-08\n"
      "converge_tol = 1e-09\n";
  EXPECT_EQ(text, expected);
}

TEST(ScenarioWriterTest, RejectsInvalidInput) {
  GameParameters params{ConvexPolygon({{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}}), 1.0, 1.0, {0.1}};
  GameState state;
  state.p = {{0.25, 0.25}};
  state.s = {{0.1, 0.3}};
  const SimulationOptions simulation;
  GameState no_agents = state;
  no_agents.p.clear();
  EXPECT_THROW(ScenarioToToml(params, no_agents, simulation), std::invalid_argument);
  GameParameters two_sigma = params;
  two_sigma.sigma = {0.1, 0.2};
  EXPECT_THROW(ScenarioToToml(two_sigma, state, simulation), std::invalid_argument);
  GameState nan_state = state;
  nan_state.s[0].x() = std::numeric_limits<double>::quiet_NaN();
  try {
    ScenarioToToml(params, nan_state, simulation);
    ADD_FAILURE() << "a NaN coordinate was written";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("adversary position"), std::string::npos)
        << error.what();
  }
}

}  // namespace
}  // namespace covgame

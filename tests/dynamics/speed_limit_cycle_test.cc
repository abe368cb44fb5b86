// How a speed limit changes the paper's gamma = 1 chase cycle of the 3-vs-3
// case (examples/paper_3v3_gamma1.toml, paper Section 5): a limit above the
// cycle's peak speeds leaves the cycle as it is (the saturation is inactive
// on it, so it is an orbit of the limited field too), and a limit below
// them slows the chase: the orbit has a longer period and no speed beyond
// the limit.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "covgame/dynamics/simulation.h"
#include "covgame/game/game.h"
#include "covgame/io/scenario.h"

namespace covgame {
namespace {

struct Peak {
  double agents = 0.0;
  double adversaries = 0.0;
};

// The largest speeds over the last period of a periodic run.
Peak PeakSpeeds(const GameParameters& params, const SimulationResult& run, int M, int N) {
  Peak peak;
  const double from = run.t_final - run.cycle->period;
  for (const TrajectorySample& sample : run.samples) {
    if (sample.t < from) continue;
    const GameEvaluation ev = EvaluateGame(params, GameState::Unflatten(sample.x, M, N));
    for (const Vec2& u : ev.velocity_p) peak.agents = std::max(peak.agents, u.norm());
    for (const Vec2& u : ev.velocity_s) peak.adversaries = std::max(peak.adversaries, u.norm());
  }
  return peak;
}

TEST(SpeedLimitCycle, PaperGammaOneCycle) {
  const Scenario scenario =
      LoadScenario(std::string(COVGAME_SOURCE_DIR) + "/examples/paper_3v3_gamma1.toml");
  const int M = scenario.initial.M();
  const int N = scenario.initial.N();
  SimulationOptions options = scenario.simulation;
  options.detect_cycles = true;
  options.sample_payoff = false;
  const SimulationResult free = Simulate(scenario.params, scenario.initial, options);
  ASSERT_EQ(free.status, SimulationStatus::kPeriodic) << free.reason;
  const Peak peak = PeakSpeeds(scenario.params, free, M, N);
  ASSERT_GT(peak.agents, 0.0);

  // Above the peaks (by 20 %, far more than the sampling can miss of a peak
  // at output_dt = 0.5): the same cycle. The periods agree to the detector's
  // period tolerance (1e-4 relative), not to the bit: the transient differs
  // (the start is faster than the cycle) and so does the sampled phase.
  GameParameters above = scenario.params;
  above.agent_max_speed = 1.2 * peak.agents;
  above.adversary_max_speed = 1.2 * peak.adversaries;
  const SimulationResult same = Simulate(above, scenario.initial, options);
  ASSERT_EQ(same.status, SimulationStatus::kPeriodic) << same.reason;
  EXPECT_NEAR(same.cycle->period, free.cycle->period, 1e-3 * free.cycle->period);
  for (Eigen::Index k = 0; k < free.cycle->amplitude.size(); ++k) {
    EXPECT_NEAR(same.cycle->amplitude[k], free.cycle->amplitude[k], 1e-3 * 150.0) << k;
  }

  // Below the peaks (agents and adversaries at 60 % of theirs): a changed
  // chase. No velocity exceeds the limit, and the run settles on a slower
  // cycle (a longer period).
  GameParameters below = scenario.params;
  below.agent_max_speed = 0.6 * peak.agents;
  below.adversary_max_speed = 0.6 * peak.adversaries;
  options.t_end = 1500.0;
  const SimulationResult slow = Simulate(below, scenario.initial, options);
  ASSERT_NE(slow.status, SimulationStatus::kFailed) << slow.reason;
  for (const TrajectorySample& sample : slow.samples) {
    const GameEvaluation ev = EvaluateGame(below, GameState::Unflatten(sample.x, M, N));
    for (const Vec2& u : ev.velocity_p) ASSERT_LE(u.norm(), below.agent_max_speed * (1 + 1e-14));
    for (const Vec2& u : ev.velocity_s) {
      ASSERT_LE(u.norm(), below.adversary_max_speed * (1 + 1e-14));
    }
  }
  // Measured: the free cycle's period is 80.2, the limited one's 98.8; the
  // saturation is active on the limited cycle (its peak speeds are the limits).
  ASSERT_EQ(slow.status, SimulationStatus::kPeriodic) << slow.reason;
  EXPECT_GT(slow.cycle->period, 1.1 * free.cycle->period)
      << "free period " << free.cycle->period << ", limited " << slow.cycle->period;
  const Peak limited = PeakSpeeds(below, slow, M, N);
  EXPECT_NEAR(limited.agents, below.agent_max_speed, 1e-12 * below.agent_max_speed);
  EXPECT_NEAR(limited.adversaries, below.adversary_max_speed, 1e-12 * below.adversary_max_speed);
  RecordProperty("free_period", std::to_string(free.cycle->period));
  RecordProperty("limited_status", ToString(slow.status));
  if (slow.cycle) RecordProperty("limited_period", std::to_string(slow.cycle->period));
}

}  // namespace
}  // namespace covgame

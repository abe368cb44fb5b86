// The delayed 2-D game field (simulation.h, DelayedGameField): which block
// reads which delayed state (docs/derivations.md, section 11), its reduction
// to GameField without delay, and a delayed run of the paper's 3-vs-3 case.
#include <gtest/gtest.h>

#include <string>

#include "covgame/dynamics/simulation.h"
#include "covgame/game/game.h"
#include "covgame/io/scenario.h"

namespace covgame {
namespace {

Scenario Paper3v3() {
  return LoadScenario(std::string(COVGAME_SOURCE_DIR) + "/examples/paper_3v3_gamma3.toml");
}

TEST(DelayedGameField, EqualsTheFieldWithoutDelay) {
  const Scenario scenario = Paper3v3();
  const Eigen::VectorXd x = scenario.initial.Flatten();
  const DelayedSystemField field = DelayedGameField(scenario.params, 3, 3);
  EXPECT_EQ(field(x, x, x), GameField(scenario.params, scenario.initial));
}

TEST(DelayedGameField, EachBlockReadsTheOpponentsDelayedState) {
  const Scenario scenario = Paper3v3();
  const Eigen::VectorXd x = scenario.initial.Flatten();
  const DelayedSystemField field = DelayedGameField(scenario.params, 3, 3);
  const Eigen::VectorXd base = field(x, x, x);
  Eigen::VectorXd moved_p = x;
  moved_p.head(6).array() += 1.5;  // the agents, as seen with some delay
  Eigen::VectorXd moved_s = x;
  moved_s.tail(6).array() += 1.5;  // the adversaries, as seen with some delay
  // The agents' block reads S(t - tau_p) only; the adversaries' block reads
  // P(t - tau_s) only.
  const Eigen::VectorXd agents_see_old_p = field(x, moved_p, x);
  const Eigen::VectorXd agents_see_old_s = field(x, moved_s, x);
  const Eigen::VectorXd adversaries_see_old_p = field(x, x, moved_p);
  const Eigen::VectorXd adversaries_see_old_s = field(x, x, moved_s);
  EXPECT_EQ(agents_see_old_p, base);
  EXPECT_EQ(adversaries_see_old_s, base);
  EXPECT_EQ(agents_see_old_s.tail(6), base.tail(6));
  EXPECT_GT((agents_see_old_s.head(6) - base.head(6)).norm(), 1e-3);
  EXPECT_EQ(adversaries_see_old_p.head(6), base.head(6));
  EXPECT_GT((adversaries_see_old_p.tail(6) - base.tail(6)).norm(), 1e-3);
  // And the moved blocks equal the undelayed field at the mixed states.
  GameState mixed = scenario.initial;
  for (auto& s : mixed.s) s.array() += 1.5;
  EXPECT_EQ(agents_see_old_s.head(6), GameField(scenario.params, mixed).head(6));
}

TEST(DelayedGame, ShortRunAgreesWithTheOdeForASmallDelay) {
  // 3-vs-3 to t = 5: with tau_p = 1e-3 the trajectory differs from the ODE
  // by O(tau) (velocities ~10 length units per time unit, so ~1e-2), and the
  // run samples the same grid.
  const Scenario scenario = Paper3v3();
  SimulationOptions options = scenario.simulation;
  options.t_end = 5.0;
  const SimulationResult ode = Simulate(scenario.params, scenario.initial, options);
  options.tau_p = 1e-3;
  options.tau_s = 2e-3;
  const SimulationResult dde = Simulate(scenario.params, scenario.initial, options);
  ASSERT_EQ(dde.status, SimulationStatus::kTEnd) << dde.reason;
  ASSERT_EQ(dde.samples.size(), ode.samples.size());
  const double difference = (dde.x_final - ode.x_final).cwiseAbs().maxCoeff();
  EXPECT_LT(difference, 0.2);
  EXPECT_GT(difference, 1e-6);
  options.tau_p = -1.0;
  EXPECT_THROW(Simulate(scenario.params, scenario.initial, options), std::invalid_argument);
}

}  // namespace
}  // namespace covgame

// The delayed 2-D game field (simulation.h, DelayedGameField): which block
// reads which delayed state (docs/derivations.md, section 11), its reduction
// to GameField without delay, and a delayed run of the paper's 3-vs-3 case.
#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "covgame/dynamics/sampled_history.h"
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

TEST(DelayedGame, ContinuingFromASampledHistoryAgreesWithTheStraightRun) {
  // Run to 2T, against a run to T continued to 2T with the first run's
  // samples (every h) as its history (SampledDelayHistory). The history's
  // error is that of the interpolant, |phi - x| <= h^3 M3 / 12 + h^4 M4 / 384
  // (sampled_history.h), M3 and M4 the largest third and fourth
  // derivatives of a coordinate on [T - tau_max, T], estimated here from
  // the straight run's fine samples by divided differences. The
  // continuation then differs from the straight run by that error carried
  // through the delayed field over [T, 2T], which shrinks with h at the
  // interpolant's order or better. Tolerances 1e-11 keep the integrator's
  // own error below the differences measured. Measured (T = 4, tau_p = 0.5,
  // tau_s = 0.3): M3 = 3.2, M4 = 2.4; history errors 1.9e-4 and 2.3e-5 for
  // h = 0.1 and 0.05 against the bounds 2.7e-4 and 3.4e-5; differences at
  // 2T 2.3e-5 and 1.5e-6, a ratio of 15.9: fourth order, as for the scalar
  // equation (sampled_history_test.cc: the run integrates the history's
  // error, in which the slopes' h^3 terms cancel in pairs).
  Scenario scenario = Paper3v3();
  SimulationOptions options = scenario.simulation;
  options.tau_p = 0.5;
  options.tau_s = 0.3;
  options.rtol = options.atol = 1e-11;
  const double T = 4.0;
  const double tau_max = 0.5;
  const double fine = 0.01;
  options.t_end = 2.0 * T;
  options.output_dt = fine;
  const SimulationResult straight = Simulate(scenario.params, scenario.initial, options);
  ASSERT_EQ(straight.status, SimulationStatus::kTEnd) << straight.reason;

  // M3, M4 on [T - tau_max - 0.1, T] by divided differences of the samples.
  double M3 = 0.0;
  double M4 = 0.0;
  for (std::size_t k = 0; k + 4 < straight.samples.size(); ++k) {
    if (straight.samples[k].t < T - tau_max - 0.1 || straight.samples[k + 4].t > T) continue;
    const auto& x = straight.samples;
    const Eigen::VectorXd d3 =
        (x[k + 3].x - 3.0 * x[k + 2].x + 3.0 * x[k + 1].x - x[k].x) / (fine * fine * fine);
    const Eigen::VectorXd d4 =
        (x[k + 4].x - 4.0 * x[k + 3].x + 6.0 * x[k + 2].x - 4.0 * x[k + 1].x + x[k].x) /
        (fine * fine * fine * fine);
    M3 = std::max(M3, d3.cwiseAbs().maxCoeff());
    M4 = std::max(M4, d4.cwiseAbs().maxCoeff());
  }

  std::vector<double> differences;
  for (double h : {0.1, 0.05}) {
    SimulationOptions first = options;
    first.t_end = T;
    first.output_dt = h;
    const SimulationResult part = Simulate(scenario.params, scenario.initial, first);
    ASSERT_EQ(part.status, SimulationStatus::kTEnd) << part.reason;
    std::vector<double> t;
    std::vector<Eigen::VectorXd> x;
    for (const TrajectorySample& sample : part.samples) {
      t.push_back(sample.t);
      x.push_back(sample.x);
    }
    SimulationOptions second = options;
    second.t_end = T;
    second.history = SampledDelayHistory(t, x, T, tau_max);
    OdeVector start;
    second.history.value(0.0, start);
    const Eigen::VectorXd x0 = Eigen::Map<const Eigen::VectorXd>(start.data(), 12);
    EXPECT_EQ(x0, part.x_final);  // the start is the last sample, exactly

    // The history's error against the straight run's samples.
    double history_error = 0.0;
    for (const TrajectorySample& sample : straight.samples) {
      if (sample.t < T - tau_max || sample.t > T) continue;
      OdeVector phi;
      second.history.value(sample.t - T, phi);
      history_error = std::max(
          history_error,
          (Eigen::Map<const Eigen::VectorXd>(phi.data(), 12) - sample.x).cwiseAbs().maxCoeff());
    }
    const double bound = h * h * h * M3 / 12.0 + h * h * h * h * M4 / 384.0;
    EXPECT_LE(history_error, bound) << "h = " << h;

    const SimulationResult continued =
        Simulate(scenario.params, GameState::Unflatten(x0, 3, 3), second);
    ASSERT_EQ(continued.status, SimulationStatus::kTEnd) << continued.reason;
    const double difference = (continued.x_final - straight.x_final).cwiseAbs().maxCoeff();
    differences.push_back(difference);
  }
  EXPECT_GT(differences[0] / differences[1], 6.0);
}

TEST(DelayedGame, ConstantHistoryIsTheDefaultBitForBit) {
  // options.history = the constant start state with no breaks: the same
  // steps and samples as no history at all.
  Scenario scenario = Paper3v3();
  SimulationOptions options = scenario.simulation;
  options.tau_p = 0.5;
  options.tau_s = 0.3;
  options.t_end = 5.0;
  options.output_dt = 0.25;
  const SimulationResult plain = Simulate(scenario.params, scenario.initial, options);
  const Eigen::VectorXd x0 = scenario.initial.Flatten();
  options.history.value = [x0](double, OdeVector& x) {
    x.assign(x0.data(), x0.data() + x0.size());
  };
  const SimulationResult given = Simulate(scenario.params, scenario.initial, options);
  EXPECT_EQ(given.steps_accepted, plain.steps_accepted);
  ASSERT_EQ(given.samples.size(), plain.samples.size());
  for (std::size_t k = 0; k < given.samples.size(); ++k) {
    EXPECT_EQ(given.samples[k].x, plain.samples[k].x) << k;
  }
  // A start state other than the history's value at 0 is refused, with or
  // without delays.
  GameState moved = scenario.initial;
  moved.p[0].x() += 1.0;
  EXPECT_THROW(Simulate(scenario.params, moved, options), std::invalid_argument);
  options.tau_p = options.tau_s = 0.0;
  EXPECT_THROW(Simulate(scenario.params, moved, options), std::invalid_argument);
  EXPECT_NO_THROW(Simulate(scenario.params, scenario.initial, options));
}

}  // namespace
}  // namespace covgame

// Simulate() (simulation.h): each status on small cases of both games, and
// the reduced 1-D game as a simulated scenario against its closed forms.
#include "covgame/dynamics/simulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "covgame/game/game.h"
#include "covgame/game/reduced_game.h"
#include "covgame/geometry/convex_polygon.h"

namespace covgame {
namespace {

// The trajectory's tail, over the last 10% of the run: ~0 for a converged
// run, the amplitude of a limit cycle.
constexpr double kTailTimeFraction = 0.1;

// The 1-D game on [0, 100] with sigma = 20 (epsilon = 2.5 > epsilon_c): the
// midpoint is a stable focus above gamma_hopf and repels below it, where the
// trajectory settles on a limit cycle.
constexpr double kA = 0.0, kB = 100.0, kSigma = 20.0;

double GammaHopf() { return AnalyzeReducedGame(kA, kB, kSigma, 1.0, 1.0).gamma_hopf; }

// One agent against one adversary in a 100 x 100 square.
GameParameters SquareOneVersusOne(double k_p) {
  return GameParameters{
      ConvexPolygon({Vec2(0, 0), Vec2(100, 0), Vec2(100, 100), Vec2(0, 100)}), k_p, 1.0, {20.0}};
}
GameState OneVersusOne() {
  GameState state;
  state.p = {Vec2(30, 40)};
  state.s = {Vec2(60, 70)};
  return state;
}

// ---- statuses ----

TEST(SimulateStatus, ConvergedReducedGameStopsAtTheMidpoint) {
  const SimulationResult run = Simulate({kA, kB, kSigma, 1.15 * GammaHopf(), 1.0}, 45.0, 55.0);
  ASSERT_EQ(run.status, SimulationStatus::kConverged) << run.reason;
  EXPECT_LT(run.t_final, ReducedGameSimulationOptions().t_end);
  EXPECT_NEAR(run.x_final[0], 50.0, 1e-6);
  EXPECT_NEAR(run.x_final[1], 50.0, 1e-6);
  EXPECT_TRUE(run.final_state.p.empty());  // no 2-D state for the 1-D game
  // The samples end at t_final with the final state.
  EXPECT_EQ(run.samples.back().t, run.t_final);
  EXPECT_EQ(run.samples.back().x, run.x_final);
}

TEST(SimulateStatus, ConvergedPlanarGameHasAFinalState) {
  SimulationOptions options;
  options.convergence_tol = 1e-3;
  options.t_end = 2000.0;
  const SimulationResult run = Simulate(SquareOneVersusOne(3.0), OneVersusOne(), options);
  ASSERT_EQ(run.status, SimulationStatus::kConverged) << run.reason;
  ASSERT_EQ(run.final_state.M(), 1);
  ASSERT_EQ(run.final_state.N(), 1);
  EXPECT_EQ(run.final_state.Flatten(), run.x_final);
  EXPECT_LT(GameField(SquareOneVersusOne(3.0), run.final_state).lpNorm<Eigen::Infinity>(), 1e-3);
  EXPECT_TRUE(std::isfinite(run.samples.back().H));
}

TEST(SimulateStatus, PeriodicBelowGammaHopfWithCycleDetection) {
  SimulationOptions options = ReducedGameSimulationOptions();
  options.detect_cycles = true;
  const SimulationResult run =
      Simulate({kA, kB, kSigma, 0.85 * GammaHopf(), 1.0}, 45.0, 55.0, options);
  ASSERT_EQ(run.status, SimulationStatus::kPeriodic) << run.reason;
  ASSERT_TRUE(run.cycle.has_value());
  EXPECT_LT(run.t_final, options.t_end);
  EXPECT_GT(run.cycle->period, 0.0);
  EXPECT_GT(run.cycle->H_max, run.cycle->H_min);
  // Without payoff samples the cycle, its H range included, is the same.
  options.sample_payoff = false;
  const SimulationResult bare =
      Simulate({kA, kB, kSigma, 0.85 * GammaHopf(), 1.0}, 45.0, 55.0, options);
  ASSERT_EQ(bare.status, SimulationStatus::kPeriodic) << bare.reason;
  EXPECT_EQ(bare.cycle->period, run.cycle->period);
  EXPECT_EQ(bare.cycle->H_min, run.cycle->H_min);
  EXPECT_EQ(bare.cycle->H_max, run.cycle->H_max);
  EXPECT_TRUE(std::isnan(bare.samples.back().H));
}

TEST(SimulateStatus, TEndWhenNeitherConvergedNorPeriodic) {
  SimulationOptions options = ReducedGameSimulationOptions();
  options.t_end = 5.0;
  const SimulationResult run =
      Simulate({kA, kB, kSigma, 0.85 * GammaHopf(), 1.0}, 45.0, 55.0, options);
  EXPECT_EQ(run.status, SimulationStatus::kTEnd) << run.reason;
  EXPECT_EQ(run.t_final, 5.0);
  EXPECT_FALSE(run.cycle.has_value());
  EXPECT_NEAR(run.samples.back().t, 5.0, 1e-12);
}

TEST(SimulateStatus, FailedIsAStatusWithAReason) {
  // An agent outside the square: the field is undefined at the start.
  GameState outside = OneVersusOne();
  outside.p[0] = Vec2(-10.0, 40.0);
  const SimulationResult planar = Simulate(SquareOneVersusOne(1.0), outside, SimulationOptions{});
  EXPECT_EQ(planar.status, SimulationStatus::kFailed);
  EXPECT_FALSE(planar.reason.empty());
  // The adversary 60 sigma outside [a, b]: its Gaussian mass in [a, b] underflows.
  const SimulationResult reduced = Simulate({kA, kB, kSigma, 1.0, 1.0}, 50.0, kB + 60.0 * kSigma);
  EXPECT_EQ(reduced.status, SimulationStatus::kFailed);
  EXPECT_NE(reduced.reason.find("underflows"), std::string::npos) << reduced.reason;
  // Invalid parameters are an exception, not a status.
  EXPECT_THROW(Simulate({kB, kA, kSigma, 1.0, 1.0}, 50.0, 50.0), std::invalid_argument);
}

TEST(SimulateStatus, InterruptedByTheCancelFlag) {
  int polls = 0;
  const SimulationResult run = Simulate({kA, kB, kSigma, 0.85 * GammaHopf(), 1.0},
                                        45.0,
                                        55.0,
                                        ReducedGameSimulationOptions(),
                                        [&polls] { return ++polls >= 3; });
  EXPECT_EQ(run.status, SimulationStatus::kInterrupted) << run.reason;
  EXPECT_EQ(polls, 3);
  EXPECT_EQ(run.samples.back().t, run.t_final);  // the samples reach the stop
}

TEST(SimulateStatus, ToStringNamesEveryStatus) {
  EXPECT_STREQ(ToString(SimulationStatus::kConverged), "converged");
  EXPECT_STREQ(ToString(SimulationStatus::kTEnd), "t_end");
  EXPECT_STREQ(ToString(SimulationStatus::kFailed), "failed");
  EXPECT_STREQ(ToString(SimulationStatus::kInterrupted), "interrupted");
  EXPECT_STREQ(ToString(SimulationStatus::kPeriodic), "periodic");
}

// ---- trajectory statistics ----

// ---- the drawn path ----

// Largest distance of a 2-D point of x from its chord a -> b.
double ChordDistance(const Eigen::VectorXd& a, const Eigen::VectorXd& b, const Eigen::VectorXd& x) {
  double worst = 0.0;
  for (Eigen::Index k = 0; k + 1 < x.size(); k += 2) {
    const Vec2 u(a[k], a[k + 1]);
    const Vec2 d = Vec2(b[k], b[k + 1]) - u;
    const Vec2 w = Vec2(x[k], x[k + 1]) - u;
    const double s = d.squaredNorm() > 0.0 ? std::clamp(w.dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    worst = std::max(worst, (w - s * d).norm());
  }
  return worst;
}

// The paper's 3-vs-3 start at gamma = 3, whose trajectories bend sharply in
// the first time units (docs/img/trajectories_3v3.png).
GameParameters PaperSquare() {
  return GameParameters{ConvexPolygon({Vec2(0, 0), Vec2(150, 0), Vec2(150, 150), Vec2(0, 150)}),
                        3.0,
                        1.0,
                        {20.0, 20.0, 20.0}};
}
GameState PaperStart() {
  GameState state;
  state.p = {Vec2(33, 17), Vec2(45, 35), Vec2(54, 10)};
  state.s = {Vec2(45, 33), Vec2(69, 89), Vec2(100, 32)};
  return state;
}

// Every output sample of a run (a dense grid, 0.01 apart) lies within the
// tolerance of the path's polyline: between consecutive path points each 2-D
// point of the state stays near its chord. The path checks the chord at the
// steps' ends and at halving points whose own chords are within a quarter of
// the tolerance, so a point between check points can be up to 1.25 times
// the tolerance away; the path has far fewer points than the samples.
TEST(SimulationPath, EverySampleLiesWithinTheToleranceOfThePath) {
  SimulationOptions options;
  options.t_end = 30.0;
  options.output_dt = 0.01;
  options.sample_payoff = false;
  options.path_tolerance = 0.01;
  const SimulationResult run = Simulate(PaperSquare(), PaperStart(), options);
  ASSERT_EQ(run.status, SimulationStatus::kTEnd) << run.reason;
  ASSERT_GE(run.path.size(), 2u);
  EXPECT_EQ(run.path.front().t, 0.0);
  EXPECT_EQ(run.path.front().x, PaperStart().Flatten());
  EXPECT_EQ(run.path.back().t, run.t_final);
  EXPECT_EQ(run.path.back().x, run.x_final);
  EXPECT_LT(run.path.size(), run.samples.size() / 10);
  std::size_t k = 0;
  double worst = 0.0;
  for (const TrajectorySample& sample : run.samples) {
    while (k + 2 < run.path.size() && run.path[k + 1].t < sample.t) ++k;
    ASSERT_LT(k + 1, run.path.size());
    ASSERT_LE(run.path[k].t, sample.t);
    worst = std::max(worst, ChordDistance(run.path[k].x, run.path[k + 1].x, sample.x));
  }
  EXPECT_LE(worst, 1.25 * options.path_tolerance);
  // Times increase strictly.
  for (std::size_t i = 1; i < run.path.size(); ++i) EXPECT_GT(run.path[i].t, run.path[i - 1].t);
}

// A delayed run draws its path too (the delay integrator passes its steps
// on), and a run without a tolerance keeps none.
TEST(SimulationPath, DelayedRunsHaveAPathAndZeroToleranceNone) {
  SimulationOptions options;
  options.t_end = 10.0;
  options.path_tolerance = 0.01;
  options.tau_s = 0.5;
  const SimulationResult delayed = Simulate(PaperSquare(), PaperStart(), options);
  ASSERT_EQ(delayed.status, SimulationStatus::kTEnd) << delayed.reason;
  ASSERT_GE(delayed.path.size(), 3u);
  EXPECT_EQ(delayed.path.back().x, delayed.x_final);
  options.path_tolerance = 0.0;
  EXPECT_TRUE(Simulate(PaperSquare(), PaperStart(), options).path.empty());
  options.path_tolerance = -1.0;
  EXPECT_THROW(Simulate(PaperSquare(), PaperStart(), options), std::invalid_argument);
}

TEST(TrajectoryTailMean, AveragesTheLastFractionOfTheSamples) {
  std::vector<TrajectorySample> samples;
  for (int k = 0; k < 8; ++k) samples.push_back({double(k), Eigen::Vector2d(k, -2.0 * k), 0, 0});
  // The last quarter: samples 6 and 7.
  const std::optional<Eigen::VectorXd> mean = TrajectoryTailMean(samples, 0.25);
  ASSERT_TRUE(mean.has_value());
  EXPECT_EQ(*mean, Eigen::Vector2d(6.5, -13.0));
  // At least one sample.
  EXPECT_EQ(*TrajectoryTailMean(samples, 0.01), Eigen::Vector2d(7.0, -14.0));
  EXPECT_FALSE(TrajectoryTailMean({}, 0.25).has_value());
}

// ---- the reduced game against its closed forms ----

TEST(ReducedGameSimulation, ConvergesAboveGammaHopfAndCyclesBelow) {
  const ReducedGameMidpoint closed = AnalyzeReducedGame(kA, kB, kSigma, 1.0, 1.0);
  ASSERT_GT(closed.epsilon, closed.epsilon_c);
  const double p0 = 45.0, s0 = 55.0;  // 5 from the midpoint

  const SimulationResult above = Simulate({kA, kB, kSigma, 1.15 * closed.gamma_hopf, 1.0}, p0, s0);
  EXPECT_EQ(above.status, SimulationStatus::kConverged) << above.reason;
  EXPECT_NEAR(above.x_final[0], 0.5 * (kA + kB), 1e-6);
  EXPECT_NEAR(above.x_final[1], 0.5 * (kA + kB), 1e-6);
  EXPECT_LT(TrajectoryTailHalfRange(above, kTailTimeFraction).maxCoeff(), 1e-3);

  const SimulationResult below = Simulate({kA, kB, kSigma, 0.85 * closed.gamma_hopf, 1.0}, p0, s0);
  EXPECT_EQ(below.status, SimulationStatus::kTEnd) << below.reason;
  // The oscillation grew from the initial offset 5 and persists over the last
  // 10% of the run (100 time units, many periods 2 pi / omega ~ 8).
  const Eigen::VectorXd amplitude = TrajectoryTailHalfRange(below, kTailTimeFraction);
  EXPECT_GT(amplitude[0], 5.0);
  EXPECT_GT(amplitude[1], 5.0);
  // Same orbit from a start outside it: the cycle attracts from both sides.
  const Eigen::VectorXd outside = TrajectoryTailHalfRange(
      Simulate({kA, kB, kSigma, 0.85 * closed.gamma_hopf, 1.0}, 20.0, 80.0), kTailTimeFraction);
  EXPECT_NEAR(outside[0], amplitude[0], 1e-3 * amplitude[0]);
  EXPECT_NEAR(outside[1], amplitude[1], 1e-3 * amplitude[1]);
}

TEST(ReducedGameSimulation, ConvergesForEveryGammaBelowEpsilonCritical) {
  const double sigma = 60.0;  // epsilon = 0.83 < epsilon_c
  for (double gamma : {0.05, 0.3, 1.0, 3.0}) {
    const SimulationResult run = Simulate({kA, kB, sigma, gamma, 1.0}, 30.0, 70.0);
    EXPECT_EQ(run.status, SimulationStatus::kConverged) << "gamma " << gamma << ": " << run.reason;
    EXPECT_NEAR(run.x_final[0], 50.0, 1e-6);
    EXPECT_NEAR(run.x_final[1], 50.0, 1e-6);
  }
}

}  // namespace
}  // namespace covgame

// The Hopf boundary in (gamma, tau) by continuation of the crossing roots
// (delay_chart.h, TraceDelayBoundary): on the 1-D game against the closed
// forms tau_n(gamma) of reduced_game.h, and on the paper's 3-vs-3 game
// against the bisected crossings of the delay scan.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "covgame/analysis/delay_chart.h"
#include "covgame/game/reduced_game.h"
#include "support/paper_cases.h"

namespace covgame {
namespace {

// The 1-D game on [0, 1] with sigma = 0.25 (epsilon = 2): gamma_H = 0.8303.
constexpr double kA = 0.0;
constexpr double kB = 1.0;
constexpr double kSigma = 0.25;
constexpr double kKs = 1.0;

DelayBlocks ReducedBlocks(double gamma) {
  return SplitJacobianByDelay(AnalyzeReducedGame(kA, kB, kSigma, gamma * kKs, kKs).jacobian, 1);
}

std::vector<double> Grid(double lo, double hi, int points) {
  std::vector<double> out;
  for (int k = 0; k < points; ++k) out.push_back(lo + (hi - lo) * k / (points - 1.0));
  return out;
}

TEST(TraceDelayBoundary, FollowsTheClosedFormCrossingsOfTheReducedGame) {
  const double gamma_h = AnalyzeReducedGame(kA, kB, kSigma, 1.0, kKs).gamma_hopf;
  const std::vector<double> gammas = Grid(gamma_h + 0.02, 5.0, 61);
  // Seeds: tau_0 and tau_1 at one gamma, perturbed by 1e-3 (Newton finds the
  // crossing), and tau_0 again at another gamma (the same branch: skipped).
  const ReducedDelayCrossings at20 =
      ReducedGameDelayCrossings(kA, kB, kSigma, gammas[20] * kKs, kKs, 2);
  const ReducedDelayCrossings at45 =
      ReducedGameDelayCrossings(kA, kB, kSigma, gammas[45] * kKs, kKs, 1);
  const std::vector<DelayBranchPoint> seeds = {
      {gammas[20], at20.tau[0] * 1.001, *at20.omega * 0.999},
      {gammas[20], at20.tau[1] * 0.999, *at20.omega * 1.001},
      {gammas[45], at45.tau[0], *at45.omega}};
  const DelayBoundary boundary = TraceDelayBoundary(
      ReducedBlocks, [&](double gamma) { return gamma > gamma_h; }, gammas, seeds);
  ASSERT_EQ(boundary.branches.size(), 2u);
  for (int n = 0; n < 2; ++n) {
    ASSERT_EQ(boundary.branches[static_cast<std::size_t>(n)].size(), gammas.size()) << n;
    for (const DelayBranchPoint& point : boundary.branches[static_cast<std::size_t>(n)]) {
      const ReducedDelayCrossings closed =
          ReducedGameDelayCrossings(kA, kB, kSigma, point.gamma * kKs, kKs, 2);
      // Newton to 1e-13 on log det; the closed form to rounding.
      EXPECT_NEAR(point.tau, closed.tau[static_cast<std::size_t>(n)], 1e-10) << point.gamma;
      EXPECT_NEAR(point.omega, *closed.omega, 1e-10) << point.gamma;
    }
  }
  // The boundary is tau_0 at every gamma (all above gamma_H), from branch 0.
  ASSERT_EQ(boundary.boundary.size(), gammas.size());
  for (std::size_t k = 0; k < gammas.size(); ++k) {
    EXPECT_EQ(boundary.boundary[k].gamma, gammas[k]);
    EXPECT_EQ(boundary.boundary_branch[k], 0);
    EXPECT_NEAR(boundary.boundary[k].tau,
                ReducedGameDelayCrossings(kA, kB, kSigma, gammas[k] * kKs, kKs, 1).tau[0],
                1e-10);
  }
  // Bad grids and seeds.
  EXPECT_THROW(TraceDelayBoundary(ReducedBlocks, [](double) { return true; }, {2.0, 1.0}, {}),
               std::invalid_argument);
  EXPECT_THROW(
      TraceDelayBoundary(ReducedBlocks, [](double) { return true; }, {1.0, 2.0}, {{1.5, 0.3, 1.0}}),
      std::invalid_argument);
}

// Below gamma_H the midpoint is unstable without delay: no boundary there,
// although the branches continue.
TEST(TraceDelayBoundary, HasNoBoundaryWhereUnstableWithoutDelay) {
  const double gamma_h = AnalyzeReducedGame(kA, kB, kSigma, 1.0, kKs).gamma_hopf;
  const std::vector<double> gammas = Grid(0.5 * gamma_h, 2.0 * gamma_h, 21);
  const ReducedDelayCrossings seed =
      ReducedGameDelayCrossings(kA, kB, kSigma, gammas[20] * kKs, kKs, 1);
  const DelayBoundary boundary = TraceDelayBoundary(ReducedBlocks,
                                                    [&](double gamma) { return gamma > gamma_h; },
                                                    gammas,
                                                    {{gammas[20], seed.tau[0], *seed.omega}});
  ASSERT_FALSE(boundary.branches.empty());
  for (const DelayBranchPoint& point : boundary.boundary) EXPECT_GT(point.gamma, gamma_h);
  // tau_0 -> 0 as gamma -> gamma_H from above: the branch leaves tau >= 0
  // there and ends (no point below gamma_H on it).
  for (const DelayBranchPoint& point : boundary.branches.front()) {
    EXPECT_GE(point.tau, 0.0);
    EXPECT_GT(point.gamma, gamma_h);
  }
}

// Whether this build runs under AddressSanitizer (scripts/sanitize.sh, at
// -O1), where the continuation below takes about 4.5 minutes instead of 8 s.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kUnderAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kUnderAddressSanitizer = true;
#else
constexpr bool kUnderAddressSanitizer = false;
#endif
#else
constexpr bool kUnderAddressSanitizer = false;
#endif

// The paper's 3-vs-3 equilibrium: the continued boundary passes through the
// bisected critical delays of the coarse scan (tau_tol 1e-10 relative) at
// every coarse gamma, and gives tau_c(3) = 0.6823 (docs/delay.md). Under the
// sanitizers one coarse gamma and five fine ones run the same code paths.
TEST(GameDelayBoundary, PassesThroughTheScannedCrossingsOf3v3) {
  const Scenario scenario = testing::PaperScenario("paper_3v3_gamma3.toml");
  const NewtonResult equilibrium = testing::PaperEquilibrium(scenario);
  ASSERT_EQ(equilibrium.status, NewtonStatus::kConverged);
  const std::vector<double> coarse =
      kUnderAddressSanitizer ? std::vector<double>{3.0} : std::vector<double>{2.0, 3.0, 4.0};
  // Step 0.25: contains the coarse gammas.
  const std::vector<double> fine = kUnderAddressSanitizer ? Grid(2.5, 3.5, 5) : Grid(2.0, 4.0, 9);
  std::vector<DelayChartColumn> chart;
  const DelayBoundary boundary =
      GameDelayBoundary(scenario.params, equilibrium.state, coarse, fine, 0.0, 1.5, 11, chart);
  ASSERT_EQ(chart.size(), coarse.size());
  ASSERT_FALSE(boundary.boundary.empty());
  for (const DelayChartColumn& column : chart) {
    ASSERT_TRUE(column.critical.has_value()) << column.gamma;
    bool found = false;
    for (const DelayBranchPoint& point : boundary.boundary) {
      if (point.gamma != column.gamma) continue;
      found = true;
      // Bisection to 1e-10 (1 + tau) over a crossing speed of order 1.
      EXPECT_NEAR(point.tau, column.critical->tau, 1e-8) << column.gamma;
      EXPECT_NEAR(point.omega, column.critical->omega, 1e-6) << column.gamma;
    }
    EXPECT_TRUE(found) << column.gamma;
  }
  for (const DelayBranchPoint& point : boundary.boundary) {
    if (point.gamma == 3.0) EXPECT_NEAR(point.tau, 0.6823, 5e-5);
  }
}

}  // namespace
}  // namespace covgame

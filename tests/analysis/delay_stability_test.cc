// Tests of the delayed linear stability: the reduced game's closed-form Hopf
// crossings (reduced_game.h) against the collocation + Newton roots
// (delay_stability.h), the crossing direction, the total-delay invariance,
// and the delayed reduced game simulated on both sides of a crossing.
#include "covgame/analysis/delay_stability.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <random>
#include <stdexcept>

#include "covgame/dynamics/simulation.h"
#include "covgame/game/reduced_game.h"

namespace covgame {
namespace {

// The reduced game on [0, 1] with sigma = 0.25: epsilon = 2 > epsilon_c, so
// gamma_hopf > 0 and a Hopf point exists without delay.
constexpr double kA = 0.0;
constexpr double kB = 1.0;
constexpr double kSigma = 0.25;
constexpr double kKs = 1.0;

DelayBlocks ReducedBlocks(double k_p) {
  const ReducedGameMidpoint midpoint = AnalyzeReducedGame(kA, kB, kSigma, k_p, kKs);
  return SplitJacobianByDelay(midpoint.jacobian, 1);
}

TEST(ReducedGameDelayCrossings, SolveTheCharacteristicEquationOnTheAxis) {
  for (double gamma_offset : {-0.3, 0.05, 0.5, 2.0}) {
    const ReducedGameMidpoint midpoint = AnalyzeReducedGame(kA, kB, kSigma, 1.0, kKs);
    const double k_p = (midpoint.gamma_hopf + gamma_offset) * kKs;
    const ReducedGameMidpoint at = AnalyzeReducedGame(kA, kB, kSigma, k_p, kKs);
    const ReducedDelayCrossings crossings = ReducedGameDelayCrossings(kA, kB, kSigma, k_p, kKs, 3);
    ASSERT_TRUE(crossings.omega.has_value());
    EXPECT_EQ(crossings.stable_without_delay, gamma_offset > 0.0);
    for (double tau : crossings.tau) {
      // |Delta(i omega)| relative to the size of its terms (omega^2 ~ k^2):
      // rounding only.
      const std::complex<double> value =
          ReducedGameCharacteristic(at, k_p, kKs, tau, std::complex<double>(0.0, *crossings.omega));
      EXPECT_LT(std::abs(value), 1e-14 * (1.0 + k_p * k_p)) << gamma_offset << " " << tau;
    }
  }
}

TEST(ReducedGameDelayCrossings, MatchTheGeneratorRootsTo1e10) {
  // At tau_0 the rightmost root of the collocation + Newton method is
  // i omega: both solve Delta = 0, the closed form exactly up to rounding,
  // Newton to 1e-12 relative.
  const ReducedGameMidpoint midpoint = AnalyzeReducedGame(kA, kB, kSigma, 1.0, kKs);
  for (double gamma : {midpoint.gamma_hopf + 0.1, midpoint.gamma_hopf + 1.0, 5.0}) {
    const double k_p = gamma * kKs;
    const ReducedDelayCrossings crossings = ReducedGameDelayCrossings(kA, kB, kSigma, k_p, kKs, 2);
    ASSERT_TRUE(crossings.omega.has_value());
    for (int n = 0; n < 2; ++n) {
      // Split the total delay unevenly: only the sum may matter.
      const double tau = crossings.tau[n];
      const std::vector<CharacteristicRoot> roots =
          RightmostCharacteristicRoots(ReducedBlocks(k_p), 0.3 * tau, 0.7 * tau);
      ASSERT_FALSE(roots.empty());
      // The crossing pair is the rightmost at tau_0; at tau_1 others are to
      // its right (the pair that crossed at tau_0, and real roots near
      // delta): take the root nearest i omega, which must be on the axis.
      const CharacteristicRoot& root =
          *std::min_element(roots.begin(),
                            roots.end(),
                            [&](const CharacteristicRoot& x, const CharacteristicRoot& y) {
                              const std::complex<double> crossing(0.0, *crossings.omega);
                              return std::abs(x.lambda - crossing) < std::abs(y.lambda - crossing);
                            });
      EXPECT_TRUE(root.converged);
      EXPECT_NEAR(root.lambda.real(), 0.0, 1e-10) << gamma << " n = " << n;
      EXPECT_NEAR(root.lambda.imag(), *crossings.omega, 1e-10) << gamma << " n = " << n;
    }
  }
}

TEST(ReducedGameDelayCrossings, EveryCrossingDestabilises) {
  const ReducedGameMidpoint midpoint = AnalyzeReducedGame(kA, kB, kSigma, 1.0, kKs);
  const double k_p = (midpoint.gamma_hopf + 0.5) * kKs;
  const ReducedDelayCrossings crossings = ReducedGameDelayCrossings(kA, kB, kSigma, k_p, kKs, 3);
  ASSERT_TRUE(crossings.stable_without_delay);
  EXPECT_DOUBLE_EQ(crossings.critical_delay, crossings.tau[0]);
  // The number of roots with Re > 0 from the generator equals the count of
  // the closed form between and beyond the crossings.
  const std::vector<double> probes = {0.5 * crossings.tau[0],
                                      0.5 * (crossings.tau[0] + crossings.tau[1]),
                                      0.5 * (crossings.tau[1] + crossings.tau[2]),
                                      1.1 * crossings.tau[2]};
  for (double tau : probes) {
    DelayRootOptions options;
    options.count = 8;
    options.chebyshev_degree = 40;
    int unstable = 0;
    for (const CharacteristicRoot& root :
         RightmostCharacteristicRoots(ReducedBlocks(k_p), tau, 0.0, options)) {
      if (root.lambda.real() > 0.0) unstable += root.lambda.imag() > 0.0 ? 2 : 1;
    }
    EXPECT_EQ(unstable, ReducedGameUnstableRoots(crossings, tau)) << tau;
  }
}

TEST(ReducedGameDelayCrossings, NoCrossingBelowEpsilonCritical) {
  // epsilon = 0.5: delta = gamma_hopf < 0 and |delta| > D: stable for every
  // delay.
  const ReducedDelayCrossings crossings = ReducedGameDelayCrossings(0.0, 1.0, 1.0, 1.0, 1.0);
  EXPECT_TRUE(crossings.stable_without_delay);
  EXPECT_FALSE(crossings.omega.has_value());
  EXPECT_TRUE(std::isinf(crossings.critical_delay));
  EXPECT_THROW(ReducedGameDelayCrossings(0.0, 1.0, 1.0, 1.0, 1.0, 0), std::invalid_argument);
}

TEST(RightmostCharacteristicRoots, DependOnTheTotalDelayOnly) {
  // Random blocks with the game's sparsity (A_p in the agents' rows and
  // adversaries' columns, A_s the other way): det Delta depends on
  // e^{-lambda tau_p} e^{-lambda tau_s} only (Schur complement).
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd J(6, 6);
  for (Eigen::Index i = 0; i < 6; ++i) {
    for (Eigen::Index j = 0; j < 6; ++j) J(i, j) = normal(rng);
  }
  J.diagonal().array() -= 3.0;
  const DelayBlocks blocks = SplitJacobianByDelay(J, 4);
  DelayRootOptions options;
  options.chebyshev_degree = 40;
  const auto uneven = RightmostCharacteristicRoots(blocks, 0.3, 0.5, options);
  const auto one_sided = RightmostCharacteristicRoots(blocks, 0.8, 0.0, options);
  ASSERT_GE(uneven.size(), 3u);
  ASSERT_GE(one_sided.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(std::abs(uneven[k].lambda - one_sided[k].lambda), 1e-10) << k;
    EXPECT_LT(std::abs(CharacteristicDeterminant(blocks, 0.3, 0.5, uneven[k].lambda)), 1e-9);
  }
  // Without delay: the eigenvalues of J.
  const auto undelayed = RightmostCharacteristicRoots(blocks, 0.0, 0.0, options);
  EXPECT_LT(std::abs(CharacteristicDeterminant(blocks, 0.0, 0.0, undelayed[0].lambda)), 1e-9);
}

TEST(RightmostCharacteristicRoots, CollocationConvergesSpectrally) {
  // Before Newton, the collocation eigenvalue approaches the root fast in
  // the degree n: at n = 16 within 1e-8 of the refined root.
  const ReducedGameMidpoint midpoint = AnalyzeReducedGame(kA, kB, kSigma, 1.0, kKs);
  const double k_p = (midpoint.gamma_hopf + 0.5) * kKs;
  const double tau = 1.3 * ReducedGameDelayCrossings(kA, kB, kSigma, k_p, kKs).tau[0];
  DelayRootOptions options;
  options.chebyshev_degree = 16;
  const CharacteristicRoot root =
      RightmostCharacteristicRoots(ReducedBlocks(k_p), tau, 0.0, options)[0];
  EXPECT_LT(std::abs(root.generator_estimate - root.lambda), 1e-8);
  options.chebyshev_degree = 4;
  const CharacteristicRoot coarse =
      RightmostCharacteristicRoots(ReducedBlocks(k_p), tau, 0.0, options)[0];
  EXPECT_GT(std::abs(coarse.generator_estimate - coarse.lambda), 1e-8);
  EXPECT_LT(std::abs(coarse.lambda - root.lambda), 1e-12);
}

TEST(ScanTotalDelay, LocatesTheClosedFormCrossings) {
  // Bisection to 1e-10 relative against tau_0, tau_1 of the closed form;
  // 1e-9 allows for the root's own 1e-12 error divided by the crossing speed
  // d Re lambda / d tau (~0.5 here).
  const ReducedGameMidpoint midpoint = AnalyzeReducedGame(kA, kB, kSigma, 1.0, kKs);
  const double k_p = (midpoint.gamma_hopf + 0.5) * kKs;
  const ReducedDelayCrossings crossings = ReducedGameDelayCrossings(kA, kB, kSigma, k_p, kKs, 2);
  const DelayScan scan = ScanTotalDelay(ReducedBlocks(k_p), 0.0, 1.2 * crossings.tau[1], 25);
  ASSERT_EQ(scan.loci.size(), 25u);
  // The rightmost root crosses once: at tau_1 the second pair crosses to
  // the right of the axis while the first is already there.
  ASSERT_EQ(scan.crossings.size(), 1u);
  EXPECT_TRUE(scan.crossings[0].destabilising);
  EXPECT_NEAR(scan.crossings[0].tau, crossings.tau[0], 1e-9);
  EXPECT_NEAR(scan.crossings[0].omega, *crossings.omega, 1e-8);
  EXPECT_THROW(ScanTotalDelay(ReducedBlocks(k_p), 1.0, 0.5, 10), std::invalid_argument);
  EXPECT_THROW(ScanTotalDelay(ReducedBlocks(k_p), 0.0, 1.0, 1), std::invalid_argument);
}

TEST(ScanTotalDelay, CancelStopsTheScanAndSaysSo) {
  const ReducedGameMidpoint midpoint = AnalyzeReducedGame(kA, kB, kSigma, 1.0, kKs);
  const double k_p = (midpoint.gamma_hopf + 0.5) * kKs;
  const ReducedDelayCrossings crossings = ReducedGameDelayCrossings(kA, kB, kSigma, k_p, kKs, 2);
  DelayScanOptions options;
  int polls = 0;
  options.cancel = [&polls] { return ++polls > 5; };  // five roots, then stop
  const DelayScan cancelled =
      ScanTotalDelay(ReducedBlocks(k_p), 0.0, 1.2 * crossings.tau[1], 25, options);
  EXPECT_TRUE(cancelled.cancelled);
  EXPECT_EQ(cancelled.loci.size(), 5u);
  EXPECT_TRUE(cancelled.crossings.empty());
  // Cancelled during the bisection: the grid is whole, the crossing not found.
  polls = 0;
  options.cancel = [&polls] { return ++polls > 27; };  // 25 grid roots, 2 bisection steps
  const DelayScan in_bisection =
      ScanTotalDelay(ReducedBlocks(k_p), 0.0, 1.2 * crossings.tau[1], 25, options);
  EXPECT_TRUE(in_bisection.cancelled);
  EXPECT_EQ(in_bisection.loci.size(), 25u);
  EXPECT_TRUE(in_bisection.crossings.empty());
  options.cancel = [] { return false; };
  const DelayScan whole =
      ScanTotalDelay(ReducedBlocks(k_p), 0.0, 1.2 * crossings.tau[1], 25, options);
  EXPECT_FALSE(whole.cancelled);
  EXPECT_EQ(whole.crossings.size(), 1u);
}

TEST(RightmostCharacteristicRoots, RejectsBadInput) {
  const DelayBlocks blocks = ReducedBlocks(1.0);
  EXPECT_THROW(RightmostCharacteristicRoots(blocks, -1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(RightmostCharacteristicRoots(blocks, 0.0, std::nan("")), std::invalid_argument);
  DelayRootOptions options;
  options.count = 0;
  EXPECT_THROW(RightmostCharacteristicRoots(blocks, 1.0, 0.0, options), std::invalid_argument);
}

// The delayed reduced game from a small perturbation of the midpoint: the
// amplitude over [t1, t2] against over [0, t1].
double AmplitudeGrowth(double k_p, double tau_p, double tau_s, double t_end) {
  SimulationOptions options = ReducedGameSimulationOptions();
  options.t_end = t_end;
  options.tau_p = tau_p;
  options.tau_s = tau_s;
  options.convergence_tol = 0.0;
  const double mid = 0.5 * (kA + kB);
  const SimulationResult run = Simulate({kA, kB, kSigma, k_p, kKs}, mid + 1e-6, mid, options);
  EXPECT_EQ(run.status, SimulationStatus::kTEnd) << run.reason;
  double early = 0.0;
  double late = 0.0;
  for (const TrajectorySample& sample : run.samples) {
    const double deviation = std::abs(sample.x[0] - mid);
    if (sample.t < 0.5 * t_end) early = std::max(early, deviation);
    if (sample.t >= 0.75 * t_end) late = std::max(late, deviation);
  }
  return late / early;
}

TEST(DelayedReducedGame, SimulationChangesStabilityAtTheCrossing) {
  // 10% on either side of tau_0: the rightmost roots have Re lambda of about
  // -/+ 0.1 tau_0 |d Re lambda / d tau|, so over t_end the perturbation
  // decays or grows by orders of magnitude, far from the ratio 1.
  const ReducedGameMidpoint midpoint = AnalyzeReducedGame(kA, kB, kSigma, 1.0, kKs);
  const double k_p = (midpoint.gamma_hopf + 0.5) * kKs;
  const double tau_0 = ReducedGameDelayCrossings(kA, kB, kSigma, k_p, kKs).tau[0];
  const DelayBlocks blocks = ReducedBlocks(k_p);
  for (double factor : {0.9, 1.1}) {
    const double tau = factor * tau_0;
    const double rate = RightmostCharacteristicRoots(blocks, tau, 0.0)[0].lambda.real();
    const double t_end = 6.0 / std::abs(rate);  // e^{+-6}: 400 times up or down
    const double growth = AmplitudeGrowth(k_p, 0.5 * tau, 0.5 * tau, t_end);
    if (factor < 1.0) {
      EXPECT_LT(rate, 0.0);
      EXPECT_LT(growth, 0.1) << "tau = " << tau;
    } else {
      EXPECT_GT(rate, 0.0);
      EXPECT_GT(growth, 10.0) << "tau = " << tau;
    }
  }
}

TEST(DelayedReducedGame, ZeroDelayEqualsTheOdeRun) {
  // Through SimulateDelayedSystem (the delayed field with both delays 0) and
  // through Simulate's ODE path: the same run to the last bit.
  const ReducedGameParameters params{kA, kB, kSigma, 2.0, kKs};
  SimulationOptions options = ReducedGameSimulationOptions();
  options.t_end = 6.0;
  const SimulationResult ode = Simulate(params, 0.45, 0.55, options);
  const PayoffFunction payoff = [&](const Eigen::VectorXd& x) {
    return PayoffSample{EvaluateReducedGame(kA, kB, kSigma, params.k_p, params.k_s, x[0], x[1]).H,
                        0.0};
  };
  const SimulationResult dde = SimulateDelayedSystem(
      DelayedReducedGameField(params), payoff, Eigen::Vector2d(0.45, 0.55), options);
  ASSERT_EQ(ode.samples.size(), dde.samples.size());
  for (std::size_t k = 0; k < ode.samples.size(); ++k) {
    EXPECT_EQ(ode.samples[k].x, dde.samples[k].x);
  }
  // A small delay stays close, |x_tau - x_0| = O(tau), but differs (at
  // t = 5, in the transient).
  options.tau_p = 1e-3;
  const SimulationResult delayed = Simulate(params, 0.45, 0.55, options);
  const double difference = (delayed.samples[50].x - ode.samples[50].x).norm();
  EXPECT_LT(difference, 1e-2);
  EXPECT_GT(difference, 1e-6);
}

}  // namespace
}  // namespace covgame

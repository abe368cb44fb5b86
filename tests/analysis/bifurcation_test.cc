// The bifurcation diagram (include/covgame/analysis/bifurcation.h) on the
// subcritical normal form with a fold of cycles, whose branch is known in
// closed form, and on the 1-D game against fixed-gamma shooting; the crossing
// locator (stability.h) on spectra with known crossings; and the branch
// seeded from a given cycle.
#include "covgame/analysis/bifurcation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

#include "covgame/analysis/periodic_orbit.h"
#include "covgame/analysis/stability.h"
#include "covgame/game/reduced_game.h"
#include "support/fold_normal_form.h"

namespace covgame {
namespace {

// B and C from differences of an analytic Jacobian, errors ~1e-9 relative at
// the default steps (hopf.h); 1e-7 leaves two digits.
constexpr double kForms = 1e-7;

// The 1-D game on [-1, 1], sigma = 0.5 (epsilon = 2).
struct ReducedCase {
  double a = -1, b = 1, sigma = 0.5, k_s = 1.0;
};

// The subcritical normal form with a fold of cycles (fold_normal_form.h)
// as a family in gamma = mu + 1.5: Hopf at gamma = 1.5 (l1 = 4 / omega > 0:
// the coefficient of r^3 is +2), cycles mu = r^4 - 2 r^2 for mu in [-1, 0)
// (small, unstable) and mu >= -1 (large, stable), fold at gamma = 0.5, r = 1.
// No parameter derivative: the continuation's difference fallback.
SystemFamily FoldFamily(double omega) {
  return [omega](double gamma) { return testing::FoldNormalForm(gamma - 1.5, omega, false); };
}

TEST(BifurcationDiagram, FollowsTheSubcriticalBranchRoundTheFold) {
  const double omega = 1.5, T = 2 * std::numbers::pi / omega;
  BifurcationOptions options;
  options.gamma_points = 50;
  options.cycle_points = 200;
  options.cycle_relative_span = 0.9;
  const BifurcationDiagram d =
      ComputeBifurcationDiagram(FoldFamily(omega), Eigen::Vector2d::Zero(), 0.3, 2.2, options);
  ASSERT_EQ(d.hopf_points.size(), 1u);
  const HopfPoint& hopf = d.hopf_points[0];
  EXPECT_NEAR(hopf.gamma, 1.5, 1e-10);
  EXPECT_NEAR(hopf.analysis.l1, 4 / omega, kForms);
  EXPECT_FALSE(hopf.analysis.supercritical);
  EXPECT_EQ(hopf.analysis.cycle_side, -1);
  ASSERT_EQ(d.cycle_branches.size(), 1u);
  const CycleBranch& branch = d.cycle_branches[0];
  ASSERT_GE(branch.points.size(), 5u) << branch.stop_reason;
  // Closed forms along the whole branch (tolerances as in periodic_orbit_test:
  // shooting to 1e-9, log multipliers to 1e-5 max(1, |log mu|)).
  for (const CyclePoint& p : branch.points) {
    const double r = p.orbit.x0.norm(), mu = p.gamma - 1.5;
    EXPECT_NEAR(mu, r * r * r * r - 2 * r * r, 1e-7) << "r " << r;
    EXPECT_NEAR(p.orbit.period, T, 1e-7 * T);
    const double log_mu = 4 * T * r * r * (1 - r * r);
    EXPECT_NEAR(
        std::log(p.orbit.max_nontrivial_modulus), log_mu, 1e-5 * std::max(1.0, std::abs(log_mu)));
  }
  // Starts small and unstable next to the Hopf point ...
  const CyclePoint& first = branch.points.front();
  EXPECT_LT(first.orbit.x0.norm(), 0.1);
  EXPECT_FALSE(first.orbit.orbitally_stable);
  EXPECT_GT(first.gamma, 1.45);
  EXPECT_LT(first.gamma, 1.5);
  // ... one fold at gamma = 0.5, r = 1 (tolerances: periodic_orbit_test) ...
  ASSERT_EQ(branch.folds.size(), 1u);
  const CyclePoint& fold = branch.points[static_cast<std::size_t>(branch.folds[0])];
  EXPECT_NEAR(fold.gamma, 0.5, 1e-8);
  EXPECT_NEAR(fold.orbit.x0.norm(), 1.0, 1e-6);
  ASSERT_EQ(branch.stability_changes.size(), 1u);
  EXPECT_LE(std::abs(branch.stability_changes[0] - branch.folds[0]), 1);
  // ... and returns as the large stable cycle to the top of the range.
  EXPECT_EQ(branch.status, ContinuationStatus::kParameterBound) << branch.stop_reason;
  EXPECT_NE(branch.stop_reason.find("the end of the requested gamma range"), std::string::npos)
      << branch.stop_reason;
  const CyclePoint& last = branch.points.back();
  EXPECT_NEAR(last.gamma, 2.2, 1e-12);
  EXPECT_NEAR(last.orbit.x0.squaredNorm(), 1 + std::sqrt(1 + (2.2 - 1.5)), 1e-7);
  EXPECT_TRUE(last.orbit.orbitally_stable);
}

TEST(BifurcationDiagram, ReducedGameBranchMatchesFixedGammaShooting) {
  // The pseudo-arclength branch of the 1-D game against SolvePeriodicOrbit
  // at the branch's own gammas (natural-parameter shooting, an independent
  // solve): periods and multipliers agree to the shooting accuracy.
  const ReducedCase c;
  const double gamma_hopf = AnalyzeReducedGame(c.a, c.b, c.sigma, c.k_s, c.k_s).gamma_hopf;
  const SystemFamily family = ReducedGameGammaFamily(c.a, c.b, c.sigma, c.k_s);
  BifurcationOptions options;
  options.lyapunov.length_scale = c.sigma;
  options.gamma_points = 40;
  options.cycle_points = 12;
  const BifurcationDiagram d =
      ComputeBifurcationDiagram(family, Eigen::Vector2d::Zero(), 0.3, 2.0, options);
  ASSERT_EQ(d.hopf_points.size(), 1u);
  EXPECT_NEAR(d.hopf_points[0].gamma, gamma_hopf, 1e-10);
  ASSERT_EQ(d.cycle_branches.size(), 1u);
  const CycleBranch& branch = d.cycle_branches[0];
  ASSERT_EQ(branch.points.size(), 12u) << branch.stop_reason;
  EXPECT_TRUE(branch.folds.empty());
  EXPECT_TRUE(branch.stability_changes.empty());
  double previous_gamma = gamma_hopf;
  for (const CyclePoint& p : branch.points) {
    EXPECT_LT(p.gamma, previous_gamma);  // supercritical: monotone below gamma_H
    previous_gamma = p.gamma;
    EXPECT_TRUE(p.orbit.orbitally_stable);
  }
  for (const std::size_t k : {std::size_t{2}, std::size_t{11}}) {
    const CyclePoint& p = branch.points[k];
    const PeriodicOrbitSolution fixed =
        SolvePeriodicOrbit(family(p.gamma), p.orbit.x0, p.orbit.period);
    ASSERT_EQ(fixed.status, ShootingStatus::kConverged) << fixed.reason;
    EXPECT_NEAR(fixed.period, p.orbit.period, 1e-8 * p.orbit.period);
    EXPECT_NEAR(fixed.max_nontrivial_modulus, p.orbit.max_nontrivial_modulus, 1e-7);
  }
  // Near gamma_H the amplitude follows the Hopf prediction.
  const CyclePoint& first = branch.points.front();
  EXPECT_NEAR(first.orbit.amplitude.maxCoeff() / first.predicted_amplitude.maxCoeff(), 1.0, 1e-2);
}

// A branch stopped by the span around gamma_H (not by the gamma range) says
// so, naming the option.
TEST(BifurcationDiagram, CycleSpanBoundIsNamedInTheStopReason) {
  const ReducedCase c;
  const double gamma_hopf = AnalyzeReducedGame(c.a, c.b, c.sigma, c.k_s, c.k_s).gamma_hopf;
  BifurcationOptions options;
  options.lyapunov.length_scale = c.sigma;
  options.gamma_points = 40;
  options.cycle_points = 200;
  options.cycle_relative_span = 0.1;
  const BifurcationDiagram d = ComputeBifurcationDiagram(
      ReducedGameGammaFamily(c.a, c.b, c.sigma, c.k_s), Eigen::Vector2d::Zero(), 0.3, 2.0, options);
  ASSERT_EQ(d.cycle_branches.size(), 1u);
  const CycleBranch& branch = d.cycle_branches[0];
  ASSERT_EQ(branch.status, ContinuationStatus::kParameterBound) << branch.stop_reason;
  EXPECT_NEAR(branch.points.back().gamma, 0.9 * gamma_hopf, 1e-12);
  EXPECT_NE(branch.stop_reason.find("(--cycle-span)"), std::string::npos) << branch.stop_reason;
}

TEST(LocateCrossings, FindsHopfAndRealCrossingsInsideOneSampleInterval) {
  // A spectrum with a complex pair crossing at gamma = 1.2 (Re = 1.2 - gamma,
  // unstable below) and a real eigenvalue crossing at gamma = 1.3 (Re =
  // gamma - 1.3, unstable above), both inside one sample interval [1, 2]: the
  // unstable count is 2 at 1 and 1 at 2, so the locator must split.
  const GammaSpectrum spectrum = [](double gamma) {
    Eigen::Matrix2d pair;
    pair << 1.2 - gamma, -3.0, 3.0, 1.2 - gamma;
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(4, 4);
    J.topLeftCorner(2, 2) = pair;
    J(2, 2) = gamma - 1.3;
    J(3, 3) = -5.0;
    return SortedEigenvalues(J);
  };
  const std::vector<EigenvalueLociPoint> loci = {{1.0, spectrum(1.0)}, {2.0, spectrum(2.0)}};
  const std::vector<Bifurcation> crossings = LocateCrossings(spectrum, loci, 1e-12);
  ASSERT_EQ(crossings.size(), 2u);
  EXPECT_EQ(crossings[0].type, "hopf");
  EXPECT_NEAR(crossings[0].gamma, 1.2, 1e-12);
  EXPECT_NEAR(crossings[0].omega, 3.0, 1e-12);
  EXPECT_EQ(crossings[1].type, "real");
  EXPECT_NEAR(crossings[1].gamma, 1.3, 1e-12);
  EXPECT_EQ(crossings[0].unstable_below - crossings[0].unstable_above, 2);
  EXPECT_EQ(crossings[1].unstable_above - crossings[1].unstable_below, 1);
  EXPECT_THROW(LocateCrossings(spectrum, {loci[1], loci[0]}), std::invalid_argument);
  EXPECT_THROW(LocateCrossings(spectrum, loci, 0.0), std::invalid_argument);
}

TEST(BifurcationDiagram, DropsRealCrossings) {
  // x' = (gamma - 1) x, y' = -y: a real eigenvalue crosses at gamma = 1 and no
  // pair is complex, so the diagram lists no Hopf point.
  const SystemFamily family = [](double gamma) {
    AutonomousSystem system;
    system.field = [gamma](const Eigen::VectorXd& v) {
      return Eigen::Vector2d((gamma - 1) * v[0], -v[1]).eval();
    };
    system.jacobian = [gamma](const Eigen::VectorXd&) {
      return Eigen::Matrix2d{{gamma - 1, 0}, {0, -1}}.eval();
    };
    return system;
  };
  BifurcationOptions options;
  options.gamma_points = 20;
  const BifurcationDiagram d =
      ComputeBifurcationDiagram(family, Eigen::Vector2d::Zero(), 0.5, 2.0, options);
  EXPECT_TRUE(d.hopf_points.empty());
  EXPECT_TRUE(d.cycle_branches.empty());
}

TEST(SeededBranch, ContinuesBothWaysFromALargeCycle) {
  // Seed: the large stable cycle of the fold family at gamma = 1.8 (mu = 0.3,
  // r^2 = 1 + sqrt(1 + mu)). Towards higher gamma the branch runs to the
  // bound 2.2; towards lower gamma it meets the fold at gamma = 0.5.
  const double omega = 1.5, T = 2 * std::numbers::pi / omega, gamma_seed = 1.8;
  DetectedCycle cycle;
  cycle.period = T;
  cycle.section_point = Eigen::Vector2d(std::sqrt(1 + std::sqrt(1.3)), 0.0);
  OrbitContinuationOptions options;
  const SeededBranch branch =
      ContinueSeededBranch(FoldFamily(omega), cycle, gamma_seed, 0.3, 2.2, 1.0, 3.0, 40, options);
  ASSERT_GE(branch.towards_lower.orbits, 2u) << branch.towards_lower.reason;
  ASSERT_GE(branch.towards_higher.orbits, 2u) << branch.towards_higher.reason;
  // The seed appears once: both directions start there.
  EXPECT_EQ(branch.points.size(), branch.towards_lower.orbits + branch.towards_higher.orbits - 1);
  for (std::size_t k = 1; k < branch.points.size(); ++k) {
    EXPECT_LT(branch.points[k - 1].arclength, branch.points[k].arclength) << k;
  }
  EXPECT_EQ(branch.towards_higher.status, ContinuationStatus::kParameterBound)
      << branch.towards_higher.reason;
  EXPECT_NEAR(branch.points.back().gamma, 2.2, 1e-12);
  double lowest = gamma_seed;
  for (const ContinuationPoint& p : branch.points) {
    const double r = p.orbit.x0.norm(), mu = p.gamma - 1.5;
    EXPECT_NEAR(mu, r * r * r * r - 2 * r * r, 1e-7) << "r " << r;
    lowest = std::min(lowest, p.gamma);
  }
  // The branch reaches the fold (gamma = 0.5) within 40 steps and no lower.
  EXPECT_NEAR(lowest, 0.5, 1e-6);
  EXPECT_THROW(ContinueSeededBranch(FoldFamily(omega), cycle, 2.5, 0.3, 2.2, 1.0, 3.0, 40, options),
               std::invalid_argument);
}

TEST(BifurcationOptions, GameOptionsTieTheCorrectorToTheFlow) {
  GameParameters params{ConvexPolygon({{0, 0}, {1, 0}, {0, 1}}), 1.0, 1.0, {20.0, 10.0}};
  const BifurcationOptions options = GameBifurcationOptions(params, 1e-7);
  EXPECT_EQ(options.lyapunov.length_scale, 10.0);
  EXPECT_EQ(options.continuation.flow.rtol, 1e-7);
  EXPECT_EQ(options.continuation.residual_tol, 1e-6);
  EXPECT_EQ(options.continuation.step_tol, 1e-6);
  // At a tight flow tolerance the corrector keeps its own defaults.
  const BifurcationOptions tight = GameBifurcationOptions(params, 1e-12);
  EXPECT_EQ(tight.continuation.residual_tol, OrbitContinuationOptions{}.residual_tol);
  EXPECT_THROW(GameBifurcationOptions(params, 1e-3), std::invalid_argument);
  EXPECT_THROW(GameBifurcationOptions(params, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace covgame

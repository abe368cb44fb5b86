// Pseudo-arclength continuation of periodic orbits
// (include/covgame/analysis/continuation.h) through the fold of cycles of a
// normal form with closed-form branch, multipliers and fold.
#include "covgame/analysis/continuation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "support/fold_normal_form.h"

namespace covgame {
namespace {

using testing::FoldNormalForm;

// kOrbit, kSampled: as in periodic_orbit_test.cc (shooting to 1e-9 with the
// flow at rtol 1e-11; extrema read off 256 orbit samples).
constexpr double kOrbit = 1e-7;
constexpr double kSampled = 2e-3;

// Tolerances of the fold test:
// - points on the branch: shooting converges to |phi - x0| <= 1e-9, so
//   |x0| = r and T carry ~1e-9; mu = r^4 - 2 r^2 is checked to 1e-7.
// - located fold: the Illinois iteration stops at |t_mu| <= 1e-7. Near the
//   fold mu(r) = -1 + 4 (r - 1)^2 + ..., and the unit tangent has
//   t_mu ~ dmu/dr = 8 (r - 1), so |r - 1| <~ 1e-7 / 8 and |mu + 1| <~ 4e-16
//   from the iteration; the shooting error 1e-9 dominates: mu to 1e-8,
//   r to 1e-6 (the r error enters mu only quadratically).
// - multipliers: log mu against the closed form 4 T r^2 (1 - r^2) at the
//   computed r, to 1e-5 max(1, |log mu|). Near the fold (|log mu| < 1) that
//   is 1e-5 relative in mu; the contracting multipliers of the large cycles
//   reach e^-34 .. e^-50, below the flow's atol 1e-11, where only the
//   exponent is meaningful (measured: 2e-5 absolute at log mu = -34).
void CheckFoldBranch(const OrbitBranch& branch, double omega) {
  ASSERT_GE(branch.points.size(), 5u) << branch.reason;
  const double T = 2 * std::numbers::pi / omega;
  for (const ContinuationPoint& p : branch.points) {
    const double r = p.orbit.x0.norm();
    EXPECT_NEAR(p.gamma, r * r * r * r - 2 * r * r, 1e-7) << "r " << r;
    EXPECT_NEAR(p.orbit.period, T, kOrbit * T);
    EXPECT_NEAR(p.orbit.amplitude.maxCoeff(), r, kSampled);
    EXPECT_LT(p.orbit.trivial_multiplier_error, kOrbit);
    const double log_mu = 4 * T * r * r * (1 - r * r);
    EXPECT_NEAR(
        std::log(p.orbit.max_nontrivial_modulus), log_mu, 1e-5 * std::max(1.0, std::abs(log_mu)))
        << "r " << r;
    if (!p.fold) {
      EXPECT_EQ(p.orbit.orbitally_stable, r > 1) << "r " << r;
    }
  }
  // Exactly one fold, at r = 1, mu = -1.
  ASSERT_EQ(branch.folds.size(), 1u);
  const ContinuationPoint& fold = branch.points[static_cast<std::size_t>(branch.folds[0])];
  EXPECT_TRUE(fold.fold);
  EXPECT_LE(std::abs(fold.tangent[3]), 1e-7);
  EXPECT_NEAR(fold.gamma, -1.0, 1e-8);
  EXPECT_NEAR(fold.orbit.x0.norm(), 1.0, 1e-6);
  EXPECT_NEAR(fold.orbit.max_nontrivial_modulus, 1.0, 1e-5);
  // The gamma component of the tangent: < 0 before the fold, > 0 after.
  for (std::size_t k = 0; k < branch.points.size(); ++k) {
    if (static_cast<int>(k) == branch.folds[0]) continue;
    EXPECT_EQ(branch.points[k].tangent[3] > 0, static_cast<int>(k) > branch.folds[0]) << k;
  }
  // Exactly one stability change, through +1, at the fold or the next point,
  // from one unstable multiplier to none.
  ASSERT_EQ(branch.stability_changes.size(), 1u);
  const int change = branch.stability_changes[0];
  EXPECT_TRUE(change == branch.folds[0] || change == branch.folds[0] + 1) << change;
  EXPECT_EQ(branch.points[static_cast<std::size_t>(change)].stability_change,
            StabilityChange::kThroughPlusOne);
  EXPECT_EQ(branch.points.front().unstable_multipliers, 1);
  EXPECT_EQ(branch.points.back().unstable_multipliers, 0);
}

TEST(PeriodicOrbitTest, ContinuationPassesTheFoldOfCycles) {
  const double omega = 2.0;
  const SystemFamily family = [=](double mu) { return FoldNormalForm(mu, omega, true); };
  OrbitContinuationOptions options;
  options.gamma_min = -1.5;
  options.gamma_max = 0.5;
  options.max_points = 200;
  // Start on the small (unstable) cycle at mu = -0.5, r^2 = 1 - sqrt(1/2),
  // from a guess 2% off in r and 1% off in T (undamped Newton from 10% off
  // lands on the large cycle), with gamma fixed by the direction e_gamma;
  // continue towards smaller mu (direction -e_gamma).
  const double r = std::sqrt(1 - std::sqrt(0.5));
  Eigen::VectorXd direction = Eigen::VectorXd::Zero(4);
  direction[3] = -1.0;
  const OrbitBranch branch = ContinuePeriodicOrbits(family,
                                                    Eigen::Vector2d(1.02 * r, 0.0),
                                                    1.01 * 2 * std::numbers::pi / omega,
                                                    -0.5,
                                                    direction,
                                                    options);
  EXPECT_NEAR(branch.points.front().gamma, -0.5, 1e-12);
  EXPECT_NEAR(branch.points.front().orbit.x0.norm(), r, 1e-8);
  CheckFoldBranch(branch, omega);
  // The branch went round the fold and ended on the mu = 0.5 bound, on the
  // large stable cycle r^2 = 1 + sqrt(1.5).
  EXPECT_EQ(branch.status, ContinuationStatus::kParameterBound) << branch.reason;
  EXPECT_NEAR(branch.points.back().gamma, 0.5, 1e-12);
  EXPECT_NEAR(branch.points.back().orbit.x0.squaredNorm(), 1 + std::sqrt(1.5), 1e-7);
}

TEST(PeriodicOrbitTest, ContinuationStatuses) {
  const double omega = 1.0;
  // Without a parameter derivative: the central-difference fallback in mu.
  const SystemFamily family = [=](double mu) { return FoldNormalForm(mu, omega, false); };
  Eigen::VectorXd direction = Eigen::VectorXd::Zero(4);
  direction[3] = -1.0;
  OrbitContinuationOptions options;
  options.max_points = 4;
  const double r = std::sqrt(1 - std::sqrt(0.5));
  const OrbitBranch few = ContinuePeriodicOrbits(
      family, Eigen::Vector2d(r, 0.0), 2 * std::numbers::pi, -0.5, direction, options);
  EXPECT_EQ(few.status, ContinuationStatus::kMaxPoints) << few.reason;
  EXPECT_EQ(few.points.size(), 4u);
  for (const ContinuationPoint& p : few.points) {
    EXPECT_NEAR(p.gamma, std::pow(p.orbit.x0.norm(), 4) - 2 * p.orbit.x0.squaredNorm(), 1e-7);
  }
  // A guess far from any cycle (r = 3 at mu = -0.5: r' = r g < 0 fast, the
  // orbit spirals in): the start fails as a status.
  options.max_points = 50;
  const OrbitBranch failed =
      ContinuePeriodicOrbits(family, Eigen::Vector2d(0.0, 1e-3), 1.0, -0.5, direction, options);
  EXPECT_EQ(failed.status, ContinuationStatus::kStartFailed);
  EXPECT_FALSE(failed.reason.empty());
  EXPECT_THROW(ContinuePeriodicOrbits(family, Eigen::Vector2d(r, 0.0), -1.0, -0.5, direction),
               std::invalid_argument);
  EXPECT_THROW(
      ContinuePeriodicOrbits(family, Eigen::Vector2d(r, 0.0), 1.0, -0.5, Eigen::VectorXd::Zero(4)),
      std::invalid_argument);
  // Towards larger mu from the small cycle the branch shrinks into the
  // Hopf point at mu = 0: collapse.
  direction[3] = 1.0;
  options.max_points = 200;
  const OrbitBranch collapsed = ContinuePeriodicOrbits(
      family, Eigen::Vector2d(r, 0.0), 2 * std::numbers::pi, -0.5, direction, options);
  EXPECT_TRUE(collapsed.status == ContinuationStatus::kCollapsed ||
              collapsed.status == ContinuationStatus::kStepTooSmall)
      << ToString(collapsed.status) << ": " << collapsed.reason;
  EXPECT_GT(collapsed.points.back().gamma, -0.05);
}

}  // namespace
}  // namespace covgame

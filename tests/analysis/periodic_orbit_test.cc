// Shooting, monodromy and Floquet multipliers on oscillators with known
// answers (include/covgame/analysis/periodic_orbit.h).
#include "covgame/analysis/periodic_orbit.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "covgame/analysis/finite_difference.h"
#include "covgame/game/reduced_game.h"
#include "support/fold_normal_form.h"
#include "support/test_util.h"

namespace covgame {
namespace {

using testing::FoldNormalForm;

// Tolerances.
// kOrbit: shooting converges to ||phi(x0,T) - x0|| <= 1e-9 with the flow at
//   rtol 1e-11, so periods and multipliers carry ~1e-9 relative error; 1e-7
//   leaves two digits of margin and still rejects any O(h^5) integration bug.
constexpr double kOrbit = 1e-7;
// kSampled: quantities read off the 256 orbit samples (extrema): the
//   sampling error of a maximum is ~x'' (T/256)^2 / 8 ~ 1e-4 of the size.
constexpr double kSampled = 2e-3;

// Stuart-Landau / Hopf normal form
//   x' = mu x - omega y - x (x^2 + y^2),  y' = omega x + mu y - y (x^2 + y^2):
// in polar form r' = r (mu - r^2), theta' = omega, so the cycle r = sqrt(mu)
// has period 2 pi / omega and nontrivial multiplier exp(-2 mu T).
AutonomousSystem StuartLandau(double mu, double omega) {
  AutonomousSystem system;
  system.field = [=](const Eigen::VectorXd& x) {
    const double r2 = x.squaredNorm();
    Eigen::VectorXd f(2);
    f << mu * x[0] - omega * x[1] - x[0] * r2, omega * x[0] + mu * x[1] - x[1] * r2;
    return f;
  };
  system.jacobian = [=](const Eigen::VectorXd& x) {
    const double r2 = x.squaredNorm();
    Eigen::MatrixXd J(2, 2);
    J << mu - r2 - 2 * x[0] * x[0], -omega - 2 * x[0] * x[1],  //
        omega - 2 * x[0] * x[1], mu - r2 - 2 * x[1] * x[1];
    return J;
  };
  return system;
}

// Van der Pol x'' - mu (1 - x^2) x' + x = 0 as x' = y, y' = mu (1 - x^2) y - x.
AutonomousSystem VanDerPol(double mu) {
  AutonomousSystem system;
  system.field = [=](const Eigen::VectorXd& x) {
    Eigen::VectorXd f(2);
    f << x[1], mu * (1 - x[0] * x[0]) * x[1] - x[0];
    return f;
  };
  system.jacobian = [=](const Eigen::VectorXd& x) {
    Eigen::MatrixXd J(2, 2);
    J << 0, 1, -2 * mu * x[0] * x[1] - 1, mu * (1 - x[0] * x[0]);
    return J;
  };
  return system;
}

TEST(PeriodicOrbitTest, MonodromyMatchesFiniteDifferencesOfTheFlow) {
  const AutonomousSystem system = VanDerPol(1.0);
  const Eigen::VectorXd x0 = Eigen::Vector2d(1.3, -0.4);
  const double T = 2.7;
  const FlowResult flow = IntegrateWithMonodromy(system, x0, T, 1);
  ASSERT_EQ(flow.status, FlowStatus::kOk) << flow.reason;
  const auto phi = [&](const Eigen::VectorXd& x) {
    return IntegrateWithMonodromy(system, x, T, 1).x_end;
  };
  // Step 1e-3: the flow is accurate to ~1e-11, so the Richardson FD error is
  // ~1e-11/1e-3 = 1e-8 rounding plus (1e-3)^4 truncation.
  EXPECT_TRUE(
      testing::CompareMatrices(flow.monodromy, FiniteDifferenceJacobian(phi, x0, 1e-3), 1e-6));
}

TEST(PeriodicOrbitTest, StuartLandauPeriodRadiusAndMultipliers) {
  const double mu = 0.5, omega = 2.0;
  const AutonomousSystem system = StuartLandau(mu, omega);
  // A poor guess: 20% off the radius, 10% off the period.
  const PeriodicOrbitSolution orbit =
      SolvePeriodicOrbit(system, Eigen::Vector2d(1.2 * std::sqrt(mu), 0.1), 1.1 * std::numbers::pi);
  ASSERT_EQ(orbit.status, ShootingStatus::kConverged) << orbit.reason;
  const double T = 2 * std::numbers::pi / omega;
  EXPECT_NEAR(orbit.period, T, kOrbit * T);
  EXPECT_NEAR(orbit.x0.norm(), std::sqrt(mu), kOrbit);
  EXPECT_LT(orbit.trivial_multiplier_error, kOrbit);
  const int other = 1 - orbit.trivial_index;
  EXPECT_NEAR(orbit.multipliers[other].real(), std::exp(-2 * mu * T), kOrbit);
  EXPECT_NEAR(orbit.multipliers[other].imag(), 0.0, kOrbit);
  EXPECT_TRUE(orbit.orbitally_stable);
  EXPECT_NEAR(orbit.amplitude[0], std::sqrt(mu), kSampled);
  EXPECT_NEAR(orbit.amplitude[1], std::sqrt(mu), kSampled);
  EXPECT_NEAR(orbit.mean.norm(), 0.0, kSampled);
}

TEST(PeriodicOrbitTest, TimeReversedStuartLandauCycleIsUnstable) {
  // F -> -F reverses time: same cycle, period, multiplier exp(+2 mu T).
  const double mu = 0.3, omega = 1.0;
  const AutonomousSystem forward = StuartLandau(mu, omega);
  AutonomousSystem backward;
  backward.field = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return -forward.field(x); };
  backward.jacobian = [&](const Eigen::VectorXd& x) -> Eigen::MatrixXd {
    return -forward.jacobian(x);
  };
  const PeriodicOrbitSolution orbit =
      SolvePeriodicOrbit(backward, Eigen::Vector2d(0.9 * std::sqrt(mu), 0.0), 6.0);
  ASSERT_EQ(orbit.status, ShootingStatus::kConverged) << orbit.reason;
  const double T = 2 * std::numbers::pi / omega;
  EXPECT_NEAR(orbit.period, T, kOrbit * T);
  EXPECT_FALSE(orbit.orbitally_stable);
  EXPECT_NEAR(orbit.max_nontrivial_modulus, std::exp(2 * mu * T), kOrbit * std::exp(2 * mu * T));
}

TEST(PeriodicOrbitTest, VanDerPolPeriodAndLiouville) {
  const AutonomousSystem system = VanDerPol(1.0);
  const PeriodicOrbitSolution orbit = SolvePeriodicOrbit(system, Eigen::Vector2d(2.0, 0.0), 6.5);
  ASSERT_EQ(orbit.status, ShootingStatus::kConverged) << orbit.reason;
  // The literature value of the mu = 1 limit-cycle period, 6.6632868593
  // (11 digits; an independent reference, not this program's output).
  EXPECT_NEAR(orbit.period, 6.6632868593, 1e-8);
  // Amplitude of x on the mu = 1 cycle, literature value 2.00861986.
  EXPECT_NEAR(orbit.amplitude[0], 2.00861986, kSampled);
  EXPECT_LT(orbit.trivial_multiplier_error, kOrbit);
  // Liouville: det X(T) = exp(\int_0^T tr DF dt); with one multiplier 1 the
  // other is exp(\int_0^T mu (1 - x^2) dt). The trapezoid rule over the
  // periodic samples converges spectrally.
  double integral = 0.0;
  for (std::size_t k = 0; k + 1 < orbit.orbit.size(); ++k) {
    integral += system.jacobian(orbit.orbit[k]).trace();
  }
  integral *= orbit.period / static_cast<double>(orbit.orbit.size() - 1);
  const int other = 1 - orbit.trivial_index;
  EXPECT_NEAR(std::log(orbit.multipliers[other].real()), integral, 1e-6);
  EXPECT_NEAR(orbit.monodromy.determinant(), std::exp(integral), 1e-6);
  EXPECT_TRUE(orbit.orbitally_stable);
}

TEST(PeriodicOrbitTest, FailureIsAStatus) {
  // A field that throws away from the origin: the flow fails, no exception.
  const AutonomousSystem base = StuartLandau(1.0, 1.0);
  AutonomousSystem bounded = base;
  bounded.field = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    if (x.norm() > 0.5) throw std::invalid_argument("outside the domain");
    return base.field(x);
  };
  const PeriodicOrbitSolution orbit = SolvePeriodicOrbit(bounded, Eigen::Vector2d(0.9, 0.0), 6.0);
  EXPECT_EQ(orbit.status, ShootingStatus::kIntegrationFailed);
  EXPECT_FALSE(orbit.reason.empty());
  EXPECT_THROW(SolvePeriodicOrbit(base, Eigen::Vector2d(1, 0), -1.0), std::invalid_argument);
}

TEST(PeriodicOrbitTest, ReducedGameCycleBelowHopf) {
  // The 1-D game on [-1, 1] with sigma = 0.25 (epsilon = 4 > epsilon_c):
  // cycles exist for gamma < gamma_hopf. Start from a simulated point.
  const double a = -1, b = 1, sigma = 0.25, k_s = 1.0;
  const double gamma = 0.9 * AnalyzeReducedGame(a, b, sigma, 1.0, k_s).gamma_hopf;
  const AutonomousSystem system = MakeReducedGameSystem(a, b, sigma, gamma * k_s, k_s);
  const FlowResult transient = IntegrateWithMonodromy(system, Eigen::Vector2d(0.1, 0.3), 200.0, 1);
  ASSERT_EQ(transient.status, FlowStatus::kOk) << transient.reason;
  const double omega = *AnalyzeReducedGame(a, b, sigma, gamma * k_s, k_s).hopf_angular_frequency;
  const PeriodicOrbitSolution orbit =
      SolvePeriodicOrbit(system, transient.x_end, 2 * std::numbers::pi / omega);
  ASSERT_EQ(orbit.status, ShootingStatus::kConverged) << orbit.reason;
  EXPECT_LT(orbit.trivial_multiplier_error, kOrbit);
  EXPECT_TRUE(orbit.orbitally_stable);
  EXPECT_GT(orbit.amplitude.minCoeff(), 1e-3);
  // Symmetry x -> -x of the interval: the cycle is centred on the midpoint.
  EXPECT_NEAR(orbit.mean[0], 0.0, kSampled);
  EXPECT_NEAR(orbit.mean[1], 0.0, kSampled);
}

// ------------------------------------------- pseudo-arclength continuation --

TEST(PeriodicOrbitTest, ParameterSensitivityMatchesFiniteDifferences) {
  // w(T) = d phi / d gamma from (6) against a central difference of the flow
  // in gamma, for the reduced game family (analytic dF/dgamma = [F_p/gamma; 0]).
  const SystemFamily family = ReducedGameGammaFamily(-1, 1, 0.5, 1.0);
  const Eigen::VectorXd x0 = Eigen::Vector2d(0.2, -0.1);
  const double gamma = 0.7, T = 6.0;
  const FlowResult flow = IntegrateWithSensitivities(family(gamma), x0, T, 1);
  ASSERT_EQ(flow.status, FlowStatus::kOk) << flow.reason;
  const double h = 1e-3;
  const auto end = [&](double g) { return IntegrateFlow(family(g), x0, T, 1).x_end; };
  // Richardson-extrapolated central difference: truncation h^4, rounding
  // 1e-11 / h = 1e-8.
  const Eigen::VectorXd d1 = (end(gamma + h) - end(gamma - h)) / (2 * h);
  const Eigen::VectorXd d2 = (end(gamma + h / 2) - end(gamma - h / 2)) / h;
  const Eigen::VectorXd fd = (4 * d2 - d1) / 3;
  EXPECT_TRUE(testing::CompareMatrices(flow.parameter_sensitivity, fd, 1e-6));
  EXPECT_GT(flow.parameter_sensitivity.norm(), 1e-3);  // not trivially zero
  // The monodromy is the same as IntegrateWithMonodromy's.
  EXPECT_TRUE(testing::CompareMatrices(
      flow.monodromy, IntegrateWithMonodromy(family(gamma), x0, T, 1).monodromy, 1e-9));
  // Without a parameter derivative it is a programming error.
  EXPECT_THROW(IntegrateWithSensitivities(MakeReducedGameSystem(-1, 1, 0.5, 0.7, 1.0), x0, T, 1),
               std::invalid_argument);
}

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

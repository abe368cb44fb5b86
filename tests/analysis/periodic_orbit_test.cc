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
#include "support/test_util.h"

namespace covgame {
namespace {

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

}  // namespace
}  // namespace covgame

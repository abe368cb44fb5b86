// First Lyapunov coefficient and the leading-order Hopf cycle
// (include/covgame/analysis/hopf.h), on normal forms with known l1, a 2-D field with
// quadratic terms against the independent Guckenheimer-Holmes formula, and
// the 1-D game against cycles computed by shooting.
#include "covgame/analysis/hopf.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "covgame/analysis/periodic_orbit.h"
#include "covgame/game/reduced_game.h"

namespace covgame {
namespace {

// kForms: B and C from differences of an analytic Jacobian, errors ~1e-9
//   relative at the default steps (hopf.h); 1e-7 leaves two digits.
constexpr double kForms = 1e-7;

// x' = mu x - omega y + f(x, y),  y' = omega x + mu y + g(x, y), with
// f = f20 x^2 + f11 x y + f02 y^2 + f30 x^3 + f12 x y^2,
// g = g20 x^2 + g11 x y + g02 y^2 + g21 x^2 y + g03 y^3.
struct PlanarField {
  double mu = 0.0, omega = 1.0;
  double f20 = 0, f11 = 0, f02 = 0, f30 = 0, f12 = 0;
  double g20 = 0, g11 = 0, g02 = 0, g21 = 0, g03 = 0;

  AutonomousSystem System() const {
    const PlanarField c = *this;
    AutonomousSystem system;
    system.field = [c](const Eigen::VectorXd& v) {
      const double x = v[0], y = v[1];
      Eigen::VectorXd F(2);
      F << c.mu * x - c.omega * y + c.f20 * x * x + c.f11 * x * y + c.f02 * y * y +
               c.f30 * x * x * x + c.f12 * x * y * y,
          c.omega * x + c.mu * y + c.g20 * x * x + c.g11 * x * y + c.g02 * y * y +
              c.g21 * x * x * y + c.g03 * y * y * y;
      return F;
    };
    system.jacobian = [c](const Eigen::VectorXd& v) {
      const double x = v[0], y = v[1];
      Eigen::MatrixXd J(2, 2);
      J << c.mu + 2 * c.f20 * x + c.f11 * y + 3 * c.f30 * x * x + c.f12 * y * y,
          -c.omega + c.f11 * x + 2 * c.f02 * y + 2 * c.f12 * x * y,
          c.omega + 2 * c.g20 * x + c.g11 * y + 2 * c.g21 * x * y,
          c.mu + c.g11 * x + 2 * c.g02 * y + c.g21 * x * x + 3 * c.g03 * y * y;
      return J;
    };
    return system;
  }

  // Guckenheimer-Holmes, Nonlinear Oscillations..., eq. (3.4.11): the cubic
  // coefficient a of r' = (d mu) r + a r^3 in the coordinates w = x + i y.
  double GuckenheimerHolmesA() const {
    const double fxx = 2 * f20, fxy = f11, fyy = 2 * f02, fxxx = 6 * f30, fxyy = 2 * f12;
    const double gxx = 2 * g20, gxy = g11, gyy = 2 * g02, gxxy = 2 * g21, gyyy = 6 * g03;
    return (fxxx + fxyy + gxxy + gyyy) / 16.0 +
           (fxy * (fxx + fyy) - gxy * (gxx + gyy) - fxx * gxx + fyy * gyy) / (16.0 * omega);
  }
};

TEST(HopfTest, StuartLandauSupercriticalAndSubcritical) {
  for (const double a : {-1.0, 1.0, -0.3}) {
    for (const double omega : {1.0, 2.5}) {
      // a x r^2 = a (x^3 + x y^2), a y r^2 = a (x^2 y + y^3).
      PlanarField field;
      field.omega = omega;
      field.f30 = a;
      field.f12 = a;
      field.g21 = a;
      field.g03 = a;
      const HopfAnalysis hopf = AnalyzeHopfPoint(field.System(), Eigen::Vector2d::Zero());
      EXPECT_NEAR(hopf.omega, omega, 1e-14);
      EXPECT_NEAR(hopf.l1, 2 * a / omega, kForms) << "a " << a << " omega " << omega;
      EXPECT_EQ(hopf.supercritical, a < 0);
      EXPECT_NEAR(std::abs(hopf.p.dot(hopf.q) - 1.0), 0.0, 1e-14);
      EXPECT_NEAR(hopf.q.norm(), 1.0, 1e-14);
    }
  }
}

TEST(HopfTest, QuadraticTermsMatchGuckenheimerHolmes) {
  PlanarField field;
  field.omega = 1.7;
  field.f20 = 0.8, field.f11 = -1.3, field.f02 = 0.4, field.f30 = -0.5, field.f12 = 0.5;
  field.g20 = -0.6, field.g11 = 0.9, field.g02 = 1.1, field.g21 = -0.7, field.g03 = 0.3;
  const double expected = 2.0 * field.GuckenheimerHolmesA() / field.omega;
  ASSERT_GT(std::abs(expected), 0.1);  // not accidentally degenerate
  const HopfAnalysis hopf = AnalyzeHopfPoint(field.System(), Eigen::Vector2d::Zero());
  EXPECT_NEAR(hopf.l1, expected, kForms * std::abs(expected));
}

TEST(HopfTest, StuartLandauPredictedAmplitudeIsExact) {
  // The normal form's cycle is exactly r = sqrt(mu / -a) when a < 0, so the
  // leading-order prediction (gamma = mu, gamma_H = 0, alpha' = 1) is exact.
  PlanarField field;
  field.omega = 2.0;
  const double a = -0.5;
  field.f30 = field.f12 = field.g21 = field.g03 = a;
  const Eigen::MatrixXd dA_dmu = Eigen::MatrixXd::Identity(2, 2);
  const HopfAnalysis hopf = AnalyzeHopfPoint(field.System(), Eigen::Vector2d::Zero(), dA_dmu);
  EXPECT_NEAR(hopf.alpha_prime, 1.0, 1e-14);
  EXPECT_EQ(hopf.cycle_side, 1);
  const double mu = 0.04;
  const Eigen::VectorXd amplitude = PredictedAmplitude(hopf, 0.0, mu);
  EXPECT_NEAR(amplitude[0], std::sqrt(mu / -a), kForms);
  EXPECT_NEAR(amplitude[1], std::sqrt(mu / -a), kForms);
  EXPECT_EQ(PredictedAmplitude(hopf, 0.0, -mu).norm(), 0.0);
}

TEST(HopfTest, ThrowsWithoutAComplexPair) {
  AutonomousSystem node;
  node.field = [](const Eigen::VectorXd& x) -> Eigen::VectorXd { return -x; };
  node.jacobian = [](const Eigen::VectorXd& x) -> Eigen::MatrixXd {
    return -Eigen::MatrixXd::Identity(x.size(), x.size());
  };
  EXPECT_THROW(AnalyzeHopfPoint(node, Eigen::Vector2d::Zero()), std::invalid_argument);
}

// The 1-D game on [-1, 1], sigma = 0.5 (epsilon = 2): midpoint equilibrium,
// Hopf at gamma_H = mu4/mu2 - 1 with J(gamma) = [[-gamma k_s, gamma k_s mu2/mu0],
// [-2 k_s, k_s gamma_H]], so dJ/dgamma = k_s [[-1, mu2/mu0], [0, 0]].
struct ReducedCase {
  double a = -1, b = 1, sigma = 0.5, k_s = 1.0;
  ReducedGameMidpoint Midpoint(double gamma) const {
    return AnalyzeReducedGame(a, b, sigma, gamma * k_s, k_s);
  }
};

TEST(HopfTest, ReducedGameIsSupercriticalAndMatchesShootingAmplitudes) {
  const ReducedCase c;
  const double gamma_hopf = c.Midpoint(1.0).gamma_hopf;
  const ReducedGameMidpoint at_hopf = c.Midpoint(gamma_hopf);
  const AutonomousSystem system =
      MakeReducedGameSystem(c.a, c.b, c.sigma, gamma_hopf * c.k_s, c.k_s);
  Eigen::MatrixXd dJ(2, 2);
  dJ << -c.k_s, c.k_s * at_hopf.mu2 / at_hopf.mu0, 0, 0;
  LyapunovOptions options;
  options.length_scale = c.sigma;
  const HopfAnalysis hopf = AnalyzeHopfPoint(system, Eigen::Vector2d::Zero(), dJ, options);
  EXPECT_NEAR(hopf.omega, *at_hopf.hopf_angular_frequency, 1e-12);
  EXPECT_NEAR(hopf.real_part, 0.0, 1e-12);
  // tr J = k_s (gamma_H - gamma) = 2 alpha, so alpha' = -k_s / 2.
  EXPECT_NEAR(hopf.alpha_prime, -0.5 * c.k_s, 1e-12);
  EXPECT_TRUE(hopf.supercritical) << "l1 = " << hopf.l1;
  EXPECT_EQ(hopf.cycle_side, -1);  // cycles below gamma_H, as the paper states

  // Shooting at gamma_H (1 - delta): amplitude / prediction -> 1 as O(delta).
  // (x0 + 2 r Re q is the start; the period guess is 2 pi / omega.)
  double previous_error = 1.0;
  for (const double delta : {4e-2, 1e-2}) {
    const double gamma = gamma_hopf * (1 - delta);
    const Eigen::VectorXd predicted = PredictedAmplitude(hopf, gamma_hopf, gamma);
    const double radius = hopf.radius_coefficient * std::sqrt(gamma_hopf - gamma);
    const Eigen::VectorXd start = 2.0 * radius * hopf.q.real();
    const PeriodicOrbitSolution orbit =
        SolvePeriodicOrbit(MakeReducedGameSystem(c.a, c.b, c.sigma, gamma * c.k_s, c.k_s),
                           start,
                           2 * std::numbers::pi / hopf.omega);
    ASSERT_EQ(orbit.status, ShootingStatus::kConverged)
        << orbit.reason << " l1 " << hopf.l1 << " r " << radius << " q " << hopf.q.transpose();
    EXPECT_TRUE(orbit.orbitally_stable);
    const double error = std::abs(orbit.amplitude[1] / predicted[1] - 1.0);
    // Leading order: relative error O(delta) (the next term of |z|^2 is
    // O(alpha^2)); 2 delta covers a coefficient up to 2.
    EXPECT_LT(error, 2 * delta) << "delta " << delta;
    EXPECT_LT(error, previous_error);
    previous_error = error;
    EXPECT_NEAR(orbit.period * hopf.omega / (2 * std::numbers::pi), 1.0, 4 * delta);
  }
}

}  // namespace
}  // namespace covgame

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
#include "support/fold_normal_form.h"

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

// The subcritical normal form with a fold of cycles (fold_normal_form.h)
// as a family in gamma = mu + 1.5: Hopf at gamma = 1.5 (l1 = 4 / omega > 0:
// the coefficient of r^3 is +2), cycles mu = r^4 - 2 r^2 for mu in [-1, 0)
// (small, unstable) and mu >= -1 (large, stable), fold at gamma = 0.5, r = 1.
// No parameter derivative: the continuation's difference fallback.
SystemFamily FoldFamily(double omega) {
  return [omega](double gamma) { return testing::FoldNormalForm(gamma - 1.5, omega, false); };
}

TEST(HopfTest, DiagramFollowsTheSubcriticalBranchRoundTheFold) {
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

// A branch stopped by the span around gamma_H (not by the gamma range) says
// so, naming the option.
TEST(HopfTest, CycleSpanBoundIsNamedInTheStopReason) {
  const ReducedCase c;
  const double gamma_hopf = c.Midpoint(1.0).gamma_hopf;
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

TEST(HopfTest, ReducedGameBranchMatchesFixedGammaShooting) {
  // The pseudo-arclength branch of the 1-D game against SolvePeriodicOrbit
  // at the branch's own gammas (natural-parameter shooting, an independent
  // solve): periods and multipliers agree to the shooting accuracy.
  const ReducedCase c;
  const double gamma_hopf = c.Midpoint(1.0).gamma_hopf;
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

}  // namespace
}  // namespace covgame

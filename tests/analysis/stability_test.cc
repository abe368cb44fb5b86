// Eigenvalues against gamma and the crossing locator
// (covgame/analysis/stability.h): the reduced 1-D game against its closed
// forms, and the paper's 3v3 equilibrium.
#include "covgame/analysis/stability.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <vector>

#include "covgame/analysis/equilibrium.h"
#include "covgame/analysis/finite_difference.h"
#include "covgame/dynamics/autonomous_system.h"
#include "covgame/dynamics/simulation.h"
#include "covgame/game/derivatives.h"
#include "covgame/game/reduced_game.h"
#include "covgame/io/scenario.h"
#include "support/paper_cases.h"
#include "support/test_util.h"

namespace covgame {
namespace {

using testing::PaperEquilibrium;
using testing::PaperScenario;

using testing::CompareMatrices;

// Richardson-extrapolated central differences of a closed-form field with
// step 1e-3 of the position scale have truncation error ~(h/sigma)^4 ~ 1e-10
// and rounding error ~1e-16 |f| / h ~ 1e-13: 1e-8 relative leaves margin and
// still catches any wrong term (which would be O(1)).
constexpr double kFiniteDifferenceTol = 1e-8;
// Crossings are bracketed to kBifurcationGammaTolerance = 1e-10; the
// requirement is 1e-8.
constexpr double kGammaAccuracy = 1e-8;

// ---- the 1-D game: closed forms against general numerics ----

struct Interval {
  double a, b, sigma;
};

class ReducedGameAtMidpoint : public ::testing::TestWithParam<Interval> {};

TEST_P(ReducedGameAtMidpoint, NumericJacobianEigenvaluesMatchClosedForm) {
  const Interval c = GetParam();
  const double k_p = 1.7, k_s = 0.9;
  const ReducedGameParameters params{c.a, c.b, c.sigma, k_p, k_s};
  const double mid = 0.5 * (c.a + c.b);
  const auto field = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    return ReducedGameField(params, x[0], x[1]);
  };
  // The midpoint is a fixed point.
  EXPECT_LT(ReducedGameField(params, mid, mid).lpNorm<Eigen::Infinity>(), 1e-12 * (c.b - c.a));
  const Eigen::MatrixXd numeric = FiniteDifferenceJacobian(
      field, Eigen::Vector2d(mid, mid), 1e-3 * c.sigma / std::max(1.0, mid));
  const ReducedGameMidpoint closed = AnalyzeReducedGame(c.a, c.b, c.sigma, k_p, k_s);
  EXPECT_TRUE(CompareMatrices(numeric, closed.jacobian, kFiniteDifferenceTol));

  // Eigenvalues: tr/2 +- sqrt(tr^2/4 - det) from the closed-form trace and det.
  const std::complex<double> half_trace(0.5 * closed.trace, 0.0);
  const std::complex<double> root =
      std::sqrt(std::complex<double>(0.25 * closed.trace * closed.trace - closed.det, 0.0));
  Eigen::VectorXcd expected(2);
  expected << half_trace + root, half_trace - root;
  const Eigen::VectorXcd actual = Eigen::EigenSolver<Eigen::MatrixXd>(numeric).eigenvalues();
  const double scale = expected.cwiseAbs().maxCoeff();
  // Match each expected eigenvalue to the closest numeric one.
  for (int k = 0; k < 2; ++k) {
    const double error =
        std::min(std::abs(actual[0] - expected[k]), std::abs(actual[1] - expected[k]));
    EXPECT_LE(error, kFiniteDifferenceTol * scale) << "eigenvalue " << expected[k];
  }
}

TEST_P(ReducedGameAtMidpoint, GammaScanFindsClosedFormHopfGamma) {
  const Interval c = GetParam();
  const ReducedGameMidpoint closed = AnalyzeReducedGame(c.a, c.b, c.sigma, 1.0, 1.0);
  const double mid = 0.5 * (c.a + c.b);
  // D = d(C - X)/dx: the Jacobian with k_p = k_s = 1.
  const Eigen::MatrixXd D = EvaluateReducedGame(c.a, c.b, c.sigma, 1.0, 1.0, mid, mid).jacobian;
  const GammaScan scan =
      ScanGamma(D, /*agent_coordinates=*/1, /*k_s=*/1.0, LogGammaGrid(0.01, 10.0, 200));
  if (closed.epsilon <= closed.epsilon_c) {
    // tr J = k_s (gamma_hopf - gamma) < 0 for all gamma > 0: no crossing.
    EXPECT_TRUE(scan.bifurcations.empty());
    return;
  }
  ASSERT_EQ(scan.bifurcations.size(), 1u);
  const Bifurcation& hopf = scan.bifurcations[0];
  EXPECT_EQ(hopf.type, "hopf");
  EXPECT_NEAR(hopf.gamma, closed.gamma_hopf, kGammaAccuracy);
  ASSERT_TRUE(closed.hopf_angular_frequency.has_value());
  EXPECT_NEAR(hopf.omega, *closed.hopf_angular_frequency, 1e-7);
  EXPECT_EQ(hopf.direction, "stable_to_unstable_as_gamma_decreases");
  EXPECT_EQ(hopf.unstable_below, 2);
  EXPECT_EQ(hopf.unstable_above, 0);
}

// epsilon = (b - a) / (2 sigma): 0.83 (< epsilon_c ~ 1.37), 1.67, 2.5, 4.
INSTANTIATE_TEST_SUITE_P(Intervals,
                         ReducedGameAtMidpoint,
                         ::testing::Values(Interval{0.0, 100.0, 60.0},
                                           Interval{0.0, 100.0, 30.0},
                                           Interval{0.0, 100.0, 20.0},
                                           Interval{-2.0, 6.0, 1.0}));

TEST(CrossingDirection, NamesTheChangeOfTheUnstableCount) {
  EXPECT_EQ(CrossingDirection(2, 0), "stable_to_unstable_as_gamma_decreases");
  EXPECT_EQ(CrossingDirection(0, 2), "stable_to_unstable_as_gamma_increases");
  EXPECT_EQ(CrossingDirection(4, 2), "more_unstable_as_gamma_decreases");
  EXPECT_EQ(CrossingDirection(2, 4), "more_unstable_as_gamma_increases");
  EXPECT_EQ(CrossingDirection(1, 0), "stable_to_unstable_as_gamma_decreases");
}

// ---- gamma scan on the paper's 3v3 equilibrium ----

TEST(ScanGamma, LocatesHopfCrossingsOnPaper3v3) {
  const Scenario scenario = PaperScenario("paper_3v3_gamma3.toml");
  const NewtonResult eq = PaperEquilibrium(scenario);
  ASSERT_EQ(eq.status, NewtonStatus::kConverged) << eq.reason;
  const Eigen::MatrixXd D = CentroidOffsetJacobian(scenario.params, eq.state);
  // D is the gamma-independent factor: diag(k_p, k_s) D is the field Jacobian.
  Eigen::MatrixXd J = D;
  J.topRows(6) *= scenario.params.k_p;
  J.bottomRows(6) *= scenario.params.k_s;
  EXPECT_TRUE(CompareMatrices(J, FieldJacobian(scenario.params, eq.state), 1e-14));

  const GammaScan scan = ScanGamma(D, 6, 1.0, LogGammaGrid(0.5, 5.0, 200));
  ASSERT_FALSE(scan.bifurcations.empty());
  // The paper (Fig. "Eigenvalues"): a complex pair crosses near gamma = 1.2 as
  // gamma decreases; the equilibrium is stable at gamma = 3.
  const Bifurcation& top = scan.bifurcations.back();
  EXPECT_EQ(top.type, "hopf");
  EXPECT_EQ(top.direction, "stable_to_unstable_as_gamma_decreases");
  EXPECT_EQ(top.unstable_above, 0);
  EXPECT_GT(top.gamma, 1.0);
  EXPECT_LT(top.gamma, 1.3);
  EXPECT_GT(top.omega, 0.0);
  // Crossings below the top one are between two unstable sides (a saddle):
  // they are labelled by the change of the unstable count, not as a change
  // of stability.
  int saddle_crossings = 0;
  for (const Bifurcation& crossing : scan.bifurcations) {
    EXPECT_NE(crossing.unstable_below, crossing.unstable_above);
    if (std::min(crossing.unstable_below, crossing.unstable_above) > 0) {
      ++saddle_crossings;
      EXPECT_EQ(crossing.direction,
                crossing.unstable_below > crossing.unstable_above
                    ? "more_unstable_as_gamma_decreases"
                    : "more_unstable_as_gamma_increases")
          << "at gamma = " << crossing.gamma;
    } else {
      EXPECT_EQ(crossing.direction.rfind("stable_to_unstable_", 0), 0u) << crossing.direction;
    }
  }
  EXPECT_GT(saddle_crossings, 0);
  for (const Bifurcation& crossing : scan.bifurcations) {
    // At the root the crossing eigenvalue is on the imaginary axis ...
    const Eigen::VectorXcd at = JacobianEigenvaluesAtGamma(D, 6, crossing.gamma, 1.0);
    const double radius = at.cwiseAbs().maxCoeff();
    EXPECT_LE(std::abs(crossing.real_part), 1e-8 * radius);
    // ... and the unstable count changes within kGammaAccuracy of it.
    auto unstable = [&](double gamma) {
      const Eigen::VectorXcd lambda = JacobianEigenvaluesAtGamma(D, 6, gamma, 1.0);
      return static_cast<int>((lambda.real().array() > 0.0).count());
    };
    EXPECT_EQ(unstable(crossing.gamma - kGammaAccuracy), crossing.unstable_below);
    EXPECT_EQ(unstable(crossing.gamma + kGammaAccuracy), crossing.unstable_above);
  }
}

}  // namespace
}  // namespace covgame

// Equilibrium solver and Nash test (covgame/analysis/equilibrium.h) on the
// paper's scenarios.
#include "covgame/analysis/equilibrium.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "covgame/dynamics/simulation.h"
#include "covgame/io/scenario.h"
#include "support/paper_cases.h"

namespace covgame {
namespace {

using testing::PaperEquilibrium;
using testing::PaperScenario;

// ---- Newton ----

TEST(SolveEquilibrium, ConvergesQuadraticallyOnPaper3v3) {
  const Scenario scenario = PaperScenario("paper_3v3_gamma3.toml");
  const NewtonResult polished = PaperEquilibrium(scenario);
  ASSERT_EQ(polished.status, NewtonStatus::kConverged) << polished.reason;
  // Restart from a perturbation of 0.5 length units (2.5% of sigma) per
  // coordinate to see several iterations.
  Eigen::VectorXd x = polished.state.Flatten();
  for (Eigen::Index k = 0; k < x.size(); ++k) x[k] += (k % 2 == 0 ? 0.5 : -0.5);
  const NewtonResult newton = SolveEquilibrium(scenario.params, GameState::Unflatten(x, 3, 3));
  ASSERT_EQ(newton.status, NewtonStatus::kConverged) << newton.reason;
  EXPECT_LE(newton.iterations, 6);
  EXPECT_LE(newton.residual, NewtonOptions{}.residual_tol);
  EXPECT_LT((newton.state.Flatten() - polished.state.Flatten()).lpNorm<Eigen::Infinity>(), 1e-8);
  // Quadratic convergence: r_{k+1} <= C r_k^2 while r_k is above the
  // rounding floor (1e-9), with C of the order of |J^-1| |f''| (here < 10;
  // linear convergence at rate rho would violate it once r_k < rho / C).
  const std::vector<double>& r = newton.residual_history;
  int checked = 0;
  for (std::size_t k = 0; k + 1 < r.size(); ++k) {
    if (r[k] < 1e-9 || r[k] > 1e-1) continue;
    EXPECT_LE(r[k + 1], 10.0 * r[k] * r[k]) << "step " << k << ": " << r[k] << " -> " << r[k + 1];
    ++checked;
  }
  EXPECT_GE(checked, 2);
}

TEST(SolveEquilibrium, ReportsOutcomesAsStatuses) {
  const Scenario scenario = PaperScenario("paper_3v3_gamma3.toml");
  GameState outside = scenario.initial;
  outside.p[0] = Vec2(-10.0, 5.0);
  const NewtonResult left = SolveEquilibrium(scenario.params, outside);
  EXPECT_EQ(left.status, NewtonStatus::kLeftDomain);
  EXPECT_FALSE(left.reason.empty());
  EXPECT_EQ(left.iterations, 0);

  NewtonOptions one_step;
  one_step.max_iterations = 1;
  const NewtonResult limited = SolveEquilibrium(scenario.params, scenario.initial, one_step);
  EXPECT_EQ(limited.status, NewtonStatus::kMaxIterations);
  EXPECT_EQ(limited.iterations, 1);
  EXPECT_EQ(limited.residual_history.size(), 2u);
  EXPECT_LT(limited.residual_history[1], limited.residual_history[0]);  // Armijo
}

// NewtonOptions::cancel is polled before every step and every line-search
// trial: a request ends the solve at the next poll with kCancelled and the
// last accepted iterate, which is the iterate of the uncancelled solve after
// as many steps.
TEST(SolveEquilibrium, CancelStopsAtTheNextPollWithTheLastIterate) {
  const Scenario scenario = PaperScenario("paper_3v3_gamma3.toml");
  const NewtonResult full = SolveEquilibrium(scenario.params, scenario.initial);
  ASSERT_EQ(full.status, NewtonStatus::kConverged) << full.reason;
  ASSERT_GE(full.iterations, 3);
  for (int stop_at : {1, 2, 4}) {
    SCOPED_TRACE(stop_at);
    int polls = 0;
    NewtonOptions options;
    options.cancel = [&] { return ++polls >= stop_at; };
    const NewtonResult cut = SolveEquilibrium(scenario.params, scenario.initial, options);
    EXPECT_EQ(cut.status, NewtonStatus::kCancelled);
    EXPECT_STREQ(ToString(cut.status), "cancelled");
    EXPECT_FALSE(cut.reason.empty());
    EXPECT_EQ(polls, stop_at);  // nothing polled (or computed) after the request
    EXPECT_LT(cut.iterations, full.iterations);
    ASSERT_EQ(cut.residual_history.size(), static_cast<std::size_t>(cut.iterations) + 1);
    NewtonOptions steps;
    steps.max_iterations = cut.iterations;
    const NewtonResult same = SolveEquilibrium(scenario.params, scenario.initial, steps);
    EXPECT_EQ(cut.state.Flatten(), same.state.Flatten());
  }
  // The first poll is before the first step: the start is returned.
  NewtonOptions at_once;
  at_once.cancel = [] { return true; };
  const NewtonResult none = SolveEquilibrium(scenario.params, scenario.initial, at_once);
  EXPECT_EQ(none.iterations, 0);
  EXPECT_EQ(none.state.Flatten(), scenario.initial.Flatten());
  // A cancel that never fires changes nothing.
  NewtonOptions never;
  never.cancel = [] { return false; };
  const NewtonResult same = SolveEquilibrium(scenario.params, scenario.initial, never);
  EXPECT_EQ(same.status, NewtonStatus::kConverged);
  EXPECT_EQ(same.state.Flatten(), full.state.Flatten());
}

// ---- Nash classification (paper, Section 5, Fig. "3v1 NE") ----

TEST(ClassifyNash, PaperThreeVersusOneSigma60IsLocalNash) {
  const Scenario scenario = PaperScenario("paper_3v1_sigma60.toml");
  const NewtonResult eq = PaperEquilibrium(scenario);
  ASSERT_EQ(eq.status, NewtonStatus::kConverged) << eq.reason;
  const NashClassification nash = ClassifyNash(scenario.params, eq.state);
  EXPECT_EQ(nash.nash, NashClass::kLocalNash);
  EXPECT_GT(nash.pp_eigenvalues.minCoeff(), nash.pp_tolerance);
  EXPECT_LT(nash.ss_eigenvalues.maxCoeff(), -nash.ss_tolerance);
  EXPECT_EQ(nash.pp_eigenvalues.size(), 6);
  EXPECT_EQ(nash.ss_eigenvalues.size(), 2);
}

TEST(ClassifyNash, PaperThreeVersusOneSigma20HasIndefiniteHpp) {
  const Scenario scenario = PaperScenario("paper_3v1_sigma20.toml");
  const NewtonResult eq = PaperEquilibrium(scenario);
  ASSERT_EQ(eq.status, NewtonStatus::kConverged) << eq.reason;
  const NashClassification nash = ClassifyNash(scenario.params, eq.state);
  EXPECT_EQ(nash.nash, NashClass::kNotNash);
  // The paper: H_pp indefinite.
  EXPECT_LT(nash.pp_eigenvalues.minCoeff(), -nash.pp_tolerance);
  EXPECT_GT(nash.pp_eigenvalues.maxCoeff(), nash.pp_tolerance);
}

}  // namespace
}  // namespace covgame

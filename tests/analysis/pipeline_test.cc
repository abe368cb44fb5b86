// The `covgame analyze` pipeline (covgame/analysis/pipeline.h) on the paper's
// 3v3 scenario.
#include "covgame/analysis/pipeline.h"

#include <gtest/gtest.h>

#include <string>

#include "covgame/io/scenario.h"

namespace covgame {
namespace {

Scenario PaperScenario(const char* name) {
  return LoadScenario(std::string(COVGAME_SOURCE_DIR) + "/examples/" + name);
}

TEST(AnalyzeGame, PipelineOnPaper3v3IsStableAtGamma3) {
  const Scenario scenario = PaperScenario("paper_3v3_gamma3.toml");
  AnalysisOptions options;
  options.gamma_lo = 0.5;
  options.gamma_hi = 5.0;
  const AnalysisResult result =
      AnalyzeGame(scenario.params, scenario.initial, scenario.simulation, std::nullopt, options);
  ASSERT_EQ(result.newton.status, NewtonStatus::kConverged);
  EXPECT_EQ(result.start_kind, StartKind::kSimulationConverged);
  EXPECT_TRUE(result.stable);
  EXPECT_DOUBLE_EQ(result.gamma, 3.0);
  EXPECT_EQ(result.scan.loci.size(), 400u);
  EXPECT_EQ(result.eigenvalues.size(), 12);
}

// AnalysisOptions::cancel reaches the pre-simulation and Newton: a request
// during either stops the analysis with `cancelled` and nothing after it.
TEST(AnalyzeGame, CancelStopsThePreSimulationAndNewton) {
  const Scenario scenario = PaperScenario("paper_3v3_gamma3.toml");
  AnalysisOptions options;
  options.gamma_points = 2;
  int polls = 0;
  options.cancel = [&] { return ++polls >= 3; };  // during the pre-simulation
  const AnalysisResult during_run =
      AnalyzeGame(scenario.params, scenario.initial, scenario.simulation, std::nullopt, options);
  EXPECT_TRUE(during_run.cancelled);
  EXPECT_EQ(polls, 3);
  ASSERT_TRUE(during_run.simulation.has_value());
  EXPECT_EQ(during_run.simulation->status, SimulationStatus::kInterrupted);
  EXPECT_EQ(during_run.newton.status, NewtonStatus::kCancelled);
  EXPECT_FALSE(during_run.evaluation.has_value());
  EXPECT_TRUE(during_run.scan.loci.empty());

  // From a given start only Newton polls.
  polls = 0;
  const AnalysisResult during_newton = AnalyzeGame(
      scenario.params, scenario.initial, scenario.simulation, scenario.initial, options);
  EXPECT_TRUE(during_newton.cancelled);
  EXPECT_EQ(polls, 3);
  EXPECT_EQ(during_newton.newton.status, NewtonStatus::kCancelled);
  EXPECT_FALSE(during_newton.nash.has_value());

  options.cancel = [] { return false; };
  const AnalysisResult never = AnalyzeGame(
      scenario.params, scenario.initial, scenario.simulation, scenario.initial, options);
  EXPECT_FALSE(never.cancelled);
  EXPECT_EQ(never.newton.status, NewtonStatus::kConverged);
}

}  // namespace
}  // namespace covgame

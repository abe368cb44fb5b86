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

}  // namespace
}  // namespace covgame
